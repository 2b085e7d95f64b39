#include "vtkSAMRCellToPoint.h"

#include "vtkSAMRHierarchyConverter.h" // includes the cxx bridge header

#include "vtkAMRBox.h"
#include "vtkAbstractArray.h"
#include "vtkCellData.h"
#include "vtkDoubleArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkOverlappingAMR.h"
#include "vtkPointData.h"
#include "vtkUniformGrid.h"

#include <cmath>
#include <exception>
#include <sstream>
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
  vtkOverlappingAMR* input = vtkOverlappingAMR::GetData(inputVector[0], 0);
  vtkOverlappingAMR* output = vtkOverlappingAMR::GetData(outputVector, 0);
  if (!input || !output)
  {
    vtkErrorMacro(<< "expected a vtkOverlappingAMR input and output");
    return 0;
  }
  this->UpdateProgress(0.0);

  try
  {
    vtkInformation* arrayInfo = this->GetInputArrayInformation(0);
    rust::Box<samrcxx::SamrHierarchy> hierarchy = vtkSAMRHierarchyConverter::Convert(
      this, input, vtkSAMRHierarchyConverter::ArrayToConvert(arrayInfo, input, /*cellOnly=*/true));
    const vtkAMRBox& first = input->GetAMRBox(0, 0);
    for (int a = 0; a < 3; ++a)
    {
      if (first.GetHiCorner()[a] < first.GetLoCorner()[a])
      {
        throw std::runtime_error("2-D AMR input is not supported: vertex data needs 3-D boxes");
      }
    }
    const std::string field = vtkSAMRHierarchyConverter::SelectField(
      arrayInfo, *hierarchy, /*cellOnly=*/true);
    if (field.empty())
    {
      throw std::runtime_error("the input has no scalar cell array on every block to resample");
    }
    if (this->GetAbortExecute())
    {
      return 1;
    }
    this->UpdateProgress(0.2);

    const rust::Str name(field.data(), field.size());
    rust::Box<samrcxx::SamrHierarchy> vertex = hierarchy->cell_to_vertex(name);
    this->UpdateProgress(0.7);

    output->ShallowCopy(input);
    const double* origin = input->GetOrigin();
    const unsigned int numLevels = input->GetNumberOfLevels();
    for (unsigned int l = 0; l < numLevels; ++l)
    {
      double h[3];
      input->GetSpacing(l, h);
      for (unsigned int i = 0; i < input->GetNumberOfDataSets(l); ++i)
      {
        const vtkAMRBox& box = input->GetAMRBox(l, i);
        int dims[3];
        double o[3];
        for (int a = 0; a < 3; ++a)
        {
          dims[a] = box.GetHiCorner()[a] - box.GetLoCorner()[a] + 2;
          o[a] = origin[a] + h[a] * box.GetLoCorner()[a];
        }
        const rust::Vec<double> values = vertex->patch_values(name, l, i);
        vtkNew<vtkUniformGrid> grid;
        grid->SetOrigin(o);
        grid->SetSpacing(h);
        grid->SetDimensions(dims);
        if (values.size() != static_cast<std::size_t>(grid->GetNumberOfPoints()))
        {
          std::ostringstream s;
          s << "level " << l << " block " << i << ": " << values.size()
            << " vertex values from the samr core for " << grid->GetNumberOfPoints() << " points";
          throw std::runtime_error(s.str());
        }
        vtkNew<vtkDoubleArray> arr;
        arr->SetName(field.c_str());
        arr->SetNumberOfValues(static_cast<vtkIdType>(values.size()));
        for (std::size_t k = 0; k < values.size(); ++k)
        {
          arr->SetValue(static_cast<vtkIdType>(k), values[k]);
        }
        grid->GetPointData()->SetScalars(arr);

        // Without ghost layers the input grid has the same cells: pass its cell arrays on.
        vtkUniformGrid* in = input->GetDataSet(l, i);
        if (in && in->GetNumberOfCells() == grid->GetNumberOfCells())
        {
          double io[3];
          in->GetOrigin(io);
          int idims[3];
          in->GetDimensions(idims);
          bool same = true;
          for (int a = 0; a < 3; ++a)
          {
            same = same && idims[a] == dims[a] && std::abs(io[a] - o[a]) <= 1e-6 * h[a];
          }
          if (same)
          {
            // All but the resampled array: one name, one field (point data now).
            vtkCellData* cd = in->GetCellData();
            for (int k = 0; k < cd->GetNumberOfArrays(); ++k)
            {
              vtkAbstractArray* a = cd->GetAbstractArray(k);
              if (a && (!a->GetName() || field != a->GetName()))
              {
                grid->GetCellData()->AddArray(a);
              }
            }
          }
        }
        output->SetDataSet(l, i, grid);
      }
    }
  }
  catch (const std::exception& e)
  {
    output->Initialize();
    vtkErrorMacro(<< e.what());
    return 0;
  }

  this->UpdateProgress(1.0);
  return 1;
}

//------------------------------------------------------------------------------
void vtkSAMRCellToPoint::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
}
