#include "vtkSAMRHeightField.h"

#include "vtkSAMRHierarchyCache.h" // includes the cxx bridge header

#include "vtkDoubleArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkOverlappingAMR.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"

#include <exception>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkSAMRHeightField);

//------------------------------------------------------------------------------
vtkSAMRHeightField::vtkSAMRHeightField()
  : Cache(std::make_unique<vtkSAMRHierarchyCache>())
{
}

//------------------------------------------------------------------------------
vtkSAMRHeightField::~vtkSAMRHeightField() = default;

//------------------------------------------------------------------------------
int vtkSAMRHeightField::FillInputPortInformation(int vtkNotUsed(port), vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkOverlappingAMR");
  return 1;
}

//------------------------------------------------------------------------------
int vtkSAMRHeightField::RequestData(vtkInformation* vtkNotUsed(request),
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
    if (this->Axis < 0 || this->Axis > 2)
    {
      throw std::runtime_error("Axis " + std::to_string(this->Axis) + " is not 0, 1 or 2");
    }
    vtkInformation* arrayInfo = this->GetInputArrayInformation(0);
    const samrcxx::SamrHierarchy& hierarchy = this->Cache->Hierarchy(this, input, arrayInfo);
    if (this->GetAbortExecute())
    {
      return 1;
    }
    this->UpdateProgress(0.4);

    const std::string field =
      vtkSAMRHierarchyConverter::SelectField(arrayInfo, hierarchy);
    if (field.empty())
    {
      throw std::runtime_error("the input has no scalar array on every block to lift");
    }
    double position = this->Position;
    if (this->UseDomainCentre)
    {
      double b[6];
      input->GetBounds(b);
      position = 0.5 * (b[2 * this->Axis] + b[2 * this->Axis + 1]);
    }

    const samrcxx::HeightResult m = hierarchy.height_field(rust::Str(field.data(), field.size()),
      this->Axis, position, this->ScaleFactor, this->MaxLevel);
    this->UpdateProgress(0.8);

    const vtkIdType numPoints = static_cast<vtkIdType>(m.points.size() / 3);
    const vtkIdType numTriangles = static_cast<vtkIdType>(m.triangles.size() / 3);
    if (m.points.size() != static_cast<std::size_t>(3 * numPoints) ||
      m.triangles.size() != static_cast<std::size_t>(3 * numTriangles) ||
      m.values.size() != static_cast<std::size_t>(numPoints))
    {
      vtkErrorMacro(<< "inconsistent height field from the samr core");
      return 0;
    }

    vtkNew<vtkDoubleArray> values;
    values->SetName(field.c_str());
    values->SetNumberOfValues(numPoints);
    for (vtkIdType i = 0; i < numPoints; ++i)
    {
      values->SetValue(i, m.values[i]);
    }
    vtkSAMRHierarchyConverter::SetTriangles(output, m.points, m.triangles);
    output->GetPointData()->SetScalars(values);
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
void vtkSAMRHeightField::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Axis: " << this->Axis << "\n";
  os << indent << "Position: " << this->Position << "\n";
  os << indent << "UseDomainCentre: " << (this->UseDomainCentre ? "On" : "Off") << "\n";
  os << indent << "ScaleFactor: " << this->ScaleFactor << "\n";
  os << indent << "MaxLevel: " << this->MaxLevel << "\n";
}
