#include "vtkSAMRCellToPoint.h"

#include "vtkSAMRArraySelection.h"
#include "vtkSAMRExecution.h"
#include "vtkSAMRHierarchyConverter.h" // includes the cxx bridge header
#include "vtkSAMROutputBuilder.h"

#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkObjectFactory.h"
#include "vtkOverlappingAMR.h"

#include <array>
#include <stdexcept>
#include <string>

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
      rust::Box<samrcxx::SamrHierarchy> hierarchy = vtkSAMRHierarchyConverter::Convert(this,
        input, vtkSAMRArraySelection::ArrayToConvert(arrayInfo, input, /*cellOnly=*/true));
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

      rust::Box<samrcxx::SamrHierarchy> vertex =
        hierarchy->cell_to_vertex(rust::Str(field.data(), field.size()));
      this->UpdateProgress(0.7);

      vtkSAMROutputBuilder::BuildAMR(output, input, *vertex, { field }, /*passCellArrays=*/true);
      return true;
    });
}

//------------------------------------------------------------------------------
void vtkSAMRCellToPoint::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
}
