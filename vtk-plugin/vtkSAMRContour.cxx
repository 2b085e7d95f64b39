#include "vtkSAMRContour.h"

#include "vtkSAMRArraySelection.h"
#include "vtkSAMRExecution.h"
#include "vtkSAMRHierarchyCache.h" // includes the cxx bridge header
#include "vtkSAMROutputBuilder.h"
#include "vtkSAMRProgress.h"

#include "vtkCellData.h"
#include "vtkDoubleArray.h"
#include "vtkFloatArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkObjectFactory.h"
#include "vtkOverlappingAMR.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"

#include <stdexcept>
#include <memory>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkSAMRContour);

//------------------------------------------------------------------------------
vtkSAMRContour::vtkSAMRContour()
  : Cache(std::make_unique<vtkSAMRHierarchyCache>())
{
}

//------------------------------------------------------------------------------
vtkSAMRContour::~vtkSAMRContour() = default;

//------------------------------------------------------------------------------
vtkMTimeType vtkSAMRContour::GetMTime()
{
  const vtkMTimeType own = this->Superclass::GetMTime();
  const vtkMTimeType values = this->ContourValues->GetMTime();
  return own > values ? own : values;
}

//------------------------------------------------------------------------------
int vtkSAMRContour::FillInputPortInformation(int vtkNotUsed(port), vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkOverlappingAMR");
  return 1;
}

//------------------------------------------------------------------------------
int vtkSAMRContour::RequestData(vtkInformation* vtkNotUsed(request),
  vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  const int numValues = static_cast<int>(this->ContourValues->GetNumberOfContours());
  if (numValues == 0)
  {
    return 1; // nothing asked for: empty output, as vtkContourFilter
  }
  const std::vector<double> isovalues(
    this->ContourValues->GetValues(), this->ContourValues->GetValues() + numValues);

  return vtkSAMRExecution::RequestData<vtkPolyData>(this, inputVector, outputVector,
    [this, &isovalues](vtkOverlappingAMR* input, vtkPolyData* output) {
      vtkInformation* arrayInfo = this->GetInputArrayInformation(0);
      const samrcxx::SamrHierarchy& hierarchy = this->Cache->Hierarchy(this, input, arrayInfo);
      this->UpdateProgress(0.1);
      const std::string field = vtkSAMRArraySelection::SelectField(arrayInfo, hierarchy);
      if (field.empty())
      {
        throw std::runtime_error("the input has no scalar array to contour");
      }
      const rust::Str name(field.data(), field.size());
      // Smooth cell data is contoured on its resampling to the vertices, kept across
      // executions: the core's Smooth mode would resample it again every time.
      const bool resample = this->Mode == SMOOTH && !hierarchy.field_is_vertex(name);
      const samrcxx::SamrHierarchy& source =
        resample ? this->Cache->Resampled(field) : hierarchy;

      vtkSAMRProgress progress(this, 0.1, 0.9);
      const samrcxx::ContourResult c = source.contour(name,
        rust::Slice<const double>(isovalues.data(), isovalues.size()), this->Mode == SMOOTH,
        this->MaxLevel, this->Reduction, progress);

      using Out = vtkSAMROutputBuilder;
      const std::size_t numPoints = c.points.size() / 3;
      Out::CheckSize(c.normals.size(), 3 * numPoints, "isosurface normals");
      Out::CheckSize(c.values.size(), numPoints, "isosurface values");
      Out::CheckSize(c.level.size(), c.triangles.size() / 3, "isosurface levels");

      Out::SetTriangles(output, c.points, c.triangles);
      output->GetCellData()->AddArray(Out::NewArray<vtkIntArray>("level", c.level));
      if (this->ComputeScalars)
      {
        output->GetPointData()->SetScalars(Out::NewArray<vtkDoubleArray>(field.c_str(), c.values));
      }
      if (this->ComputeNormals)
      {
        output->GetPointData()->SetNormals(Out::NewArray<vtkFloatArray>("Normals", c.normals, 3));
      }
      return true;
    });
}

//------------------------------------------------------------------------------
void vtkSAMRContour::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  this->ContourValues->PrintSelf(os, indent.GetNextIndent());
  os << indent << "Mode: " << (this->Mode == SMOOTH ? "Smooth" : "Faces") << "\n";
  os << indent << "MaxLevel: " << this->MaxLevel << "\n";
  os << indent << "Reduction: " << (this->Reduction ? "On" : "Off") << "\n";
  os << indent << "ComputeScalars: " << (this->ComputeScalars ? "On" : "Off") << "\n";
  os << indent << "ComputeNormals: " << (this->ComputeNormals ? "On" : "Off") << "\n";
}
