#include "vtkSAMRSlice.h"

#include "vtkSAMRHierarchyCache.h" // includes the cxx bridge header

#include "vtkCellData.h"
#include "vtkDoubleArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkOverlappingAMR.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"

#include <exception>
#include <memory>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkSAMRSlice);

//------------------------------------------------------------------------------
vtkSAMRSlice::vtkSAMRSlice()
  : Cache(std::make_unique<vtkSAMRHierarchyCache>())
{
}

//------------------------------------------------------------------------------
vtkSAMRSlice::~vtkSAMRSlice() = default;

//------------------------------------------------------------------------------
int vtkSAMRSlice::FillInputPortInformation(int vtkNotUsed(port), vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkOverlappingAMR");
  return 1;
}

//------------------------------------------------------------------------------
int vtkSAMRSlice::RequestData(vtkInformation* vtkNotUsed(request),
  vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkOverlappingAMR* input = vtkOverlappingAMR::GetData(inputVector[0], 0);
  vtkPolyData* output = vtkPolyData::GetData(outputVector, 0);
  if (!input || !output)
  {
    vtkErrorMacro(<< "expected a vtkOverlappingAMR input and a vtkPolyData output");
    return 0;
  }
  this->UpdateProgress(0.0);

  try
  {
    vtkInformation* arrayInfo = this->GetInputArrayInformation(0);
    const samrcxx::SamrHierarchy& hierarchy = this->Cache->Hierarchy(this, input, arrayInfo);
    if (this->GetAbortExecute())
    {
      return 1;
    }
    this->UpdateProgress(0.4);

    const std::string field =
      vtkSAMRHierarchyConverter::SelectField(arrayInfo, hierarchy);

    double origin[3] = { this->Origin[0], this->Origin[1], this->Origin[2] };
    if (this->UseDomainCentre)
    {
      double b[6];
      input->GetBounds(b);
      for (int a = 0; a < 3; ++a)
      {
        origin[a] = 0.5 * (b[2 * a] + b[2 * a + 1]);
      }
    }

    const samrcxx::SliceResult s = hierarchy.slice(rust::Str(field.data(), field.size()),
      rust::Slice<const double>(origin, 3), rust::Slice<const double>(this->Normal, 3),
      this->MaxLevel);
    this->UpdateProgress(0.8);

    const vtkIdType numPoints = static_cast<vtkIdType>(s.points.size() / 3);
    const vtkIdType numPolys = s.offsets.empty() ? 0 : static_cast<vtkIdType>(s.offsets.size() - 1);
    if (s.points.size() != static_cast<std::size_t>(3 * numPoints) ||
      s.level.size() != static_cast<std::size_t>(numPolys) ||
      s.patch_id.size() != static_cast<std::size_t>(numPolys) ||
      (s.has_point_values && s.point_values.size() != static_cast<std::size_t>(numPoints)) ||
      (s.has_cell_values && s.cell_values.size() != static_cast<std::size_t>(numPolys)))
    {
      vtkErrorMacro(<< "inconsistent slice from the samr core");
      return 0;
    }

    vtkNew<vtkIntArray> level;
    level->SetName("level");
    level->SetNumberOfValues(numPolys);
    vtkNew<vtkIntArray> patchId;
    patchId->SetName("patch_id");
    patchId->SetNumberOfValues(numPolys);
    for (vtkIdType i = 0; i < numPolys; ++i)
    {
      level->SetValue(i, s.level[i]);
      patchId->SetValue(i, s.patch_id[i]);
    }

    vtkSAMRHierarchyConverter::SetPolygons(output, s.points, s.connectivity, s.offsets);
    output->GetCellData()->AddArray(level);
    output->GetCellData()->AddArray(patchId);

    if (s.has_point_values || s.has_cell_values)
    {
      const rust::Vec<double>& v = s.has_point_values ? s.point_values : s.cell_values;
      vtkNew<vtkDoubleArray> values;
      values->SetName(field.c_str());
      values->SetNumberOfValues(static_cast<vtkIdType>(v.size()));
      for (std::size_t i = 0; i < v.size(); ++i)
      {
        values->SetValue(static_cast<vtkIdType>(i), v[i]);
      }
      if (s.has_point_values)
      {
        output->GetPointData()->SetScalars(values);
      }
      else
      {
        output->GetCellData()->SetScalars(values);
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
void vtkSAMRSlice::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Origin: (" << this->Origin[0] << ", " << this->Origin[1] << ", "
     << this->Origin[2] << ")\n";
  os << indent << "Normal: (" << this->Normal[0] << ", " << this->Normal[1] << ", "
     << this->Normal[2] << ")\n";
  os << indent << "UseDomainCentre: " << (this->UseDomainCentre ? "On" : "Off") << "\n";
  os << indent << "MaxLevel: " << this->MaxLevel << "\n";
}
