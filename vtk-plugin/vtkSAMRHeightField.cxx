#include "vtkSAMRHeightField.h"

#include "vtkSAMRArraySelection.h"
#include "vtkSAMRHierarchyConverter.h"
#include "vtkSAMRExecution.h"
#include "vtkSAMRHierarchyCache.h" // includes the cxx bridge header
#include "vtkSAMROutputBuilder.h"

#include "vtkDoubleArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkOverlappingAMR.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"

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
void vtkSAMRHeightField::SetPosition(double position)
{
  if (this->Position != position || this->UseDomainCentre)
  {
    this->Position = position;
    this->UseDomainCentre = false; // a position given places the slice there
    this->Modified();
  }
}

//------------------------------------------------------------------------------
int vtkSAMRHeightField::RequestData(vtkInformation* vtkNotUsed(request),
  vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  return vtkSAMRExecution::RequestData<vtkPolyData>(this, inputVector, outputVector,
    [this](vtkOverlappingAMR* input, vtkPolyData* output) {
      if (this->Axis < 0 || this->Axis > 2)
      {
        throw std::runtime_error("Axis " + std::to_string(this->Axis) + " is not 0, 1 or 2");
      }
      vtkInformation* arrayInfo = this->GetInputArrayInformation(0);
      const samrcxx::SamrHierarchy& hierarchy = this->Cache->Hierarchy(this, input, arrayInfo);
      if (this->GetAbortExecute())
      {
        return false;
      }
      this->UpdateProgress(0.4);

      const std::string field = vtkSAMRArraySelection::SelectField(arrayInfo, hierarchy);
      if (field.empty())
      {
        throw std::runtime_error("the input has no scalar array on every block to lift");
      }
      double position = this->Position;
      if (this->UseDomainCentre)
      {
        double b[6];
        vtkSAMRHierarchyConverter::DomainBounds(input, b);
        position = 0.5 * (b[2 * this->Axis] + b[2 * this->Axis + 1]);
      }

      const samrcxx::HeightResult m = hierarchy.height_field(
        rust::Str(field.data(), field.size()), this->Axis, position, this->ScaleFactor,
        this->MaxLevel);
      this->UpdateProgress(0.8);

      vtkSAMROutputBuilder::CheckSize(m.values.size(), m.points.size() / 3, "height field");
      vtkSAMROutputBuilder::SetTriangles(output, m.points, m.triangles);
      output->GetPointData()->SetScalars(
        vtkSAMROutputBuilder::NewArray<vtkDoubleArray>(field.c_str(), m.values));
      return true;
    });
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
