#include "vtkSAMRCellToPoint.h"

#include "vtkSAMRArraySelection.h"
#include "vtkSAMRExecution.h"
#include "vtkSAMRHierarchyConverter.h" // includes the cxx bridge header
#include "vtkSAMROutputBuilder.h"

#include "vtkCellData.h"
#include "vtkDoubleArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkObjectFactory.h"
#include "vtkOverlappingAMR.h"
#include "vtkPointData.h"
#include "vtkUniformGrid.h"

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkSAMRCellToPoint);

//------------------------------------------------------------------------------
vtkSAMRCellToPoint::vtkSAMRCellToPoint() = default;

//------------------------------------------------------------------------------
vtkSAMRCellToPoint::~vtkSAMRCellToPoint() = default;

//------------------------------------------------------------------------------
int vtkSAMRCellToPoint::RequestData(vtkInformation* vtkNotUsed(request),
  vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  return vtkSAMRExecution::RequestData<vtkOverlappingAMR>(this, inputVector, outputVector,
    [this](vtkOverlappingAMR* input, vtkOverlappingAMR* output) {
      vtkInformation* arrayInfo = this->GetInputArrayInformation(0);
      // Read in place: the hierarchy lives only while this request runs.
      rust::Box<samrcxx::SamrHierarchy> hierarchy = vtkSAMRHierarchyConverter::Convert(this,
        input, vtkSAMRArraySelection::ArrayToConvert(arrayInfo, input, /*cellOnly=*/true),
        /*inPlace=*/true);
      const std::array<bool, 3> flat = vtkSAMRHierarchyConverter::FlatAxes(input);
      if (flat[0] || flat[1] || flat[2])
      {
        throw std::runtime_error("2-D AMR input is not supported: vertex data needs 3-D boxes");
      }
      const std::string field =
        vtkSAMRArraySelection::SelectField(arrayInfo, *hierarchy, /*cellOnly=*/true);
      if (field.empty())
      {
        throw std::runtime_error("the input has no scalar cell array on every block to resample");
      }
      if (this->GetAbortExecute())
      {
        return false;
      }
      this->UpdateProgress(0.2);

      // The output's blocks with the input's other cell arrays, then one point array per
      // block that the core fills in place (issue 18: no copy of the resampled field beside
      // VTK's).
      vtkSAMROutputBuilder::BuildAMR(output, input, *hierarchy, {}, /*passCellArrays=*/true);
      std::vector<std::size_t> buffers, lengths;
      for (unsigned int l = 0; l < output->GetNumberOfLevels(); ++l)
      {
        for (unsigned int i = 0; i < output->GetNumberOfDataSets(l); ++i)
        {
          vtkUniformGrid* grid = output->GetDataSet(l, i);
          if (!grid) // another process' block (vtkSAMRParallel)
          {
            buffers.push_back(0);
            lengths.push_back(0);
            continue;
          }
          grid->GetCellData()->RemoveArray(field.c_str());
          vtkNew<vtkDoubleArray> values;
          values->SetName(field.c_str());
          values->SetNumberOfTuples(grid->GetNumberOfPoints());
          grid->GetPointData()->SetScalars(values);
          buffers.push_back(reinterpret_cast<std::size_t>(values->GetPointer(0)));
          lengths.push_back(static_cast<std::size_t>(values->GetNumberOfTuples()));
        }
      }
      this->UpdateProgress(0.3);
      hierarchy->cell_to_vertex_into(rust::Str(field.data(), field.size()),
        rust::Slice<const std::size_t>(buffers.data(), buffers.size()),
        rust::Slice<const std::size_t>(lengths.data(), lengths.size()));
      return true;
    });
}

//------------------------------------------------------------------------------
void vtkSAMRCellToPoint::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
}
