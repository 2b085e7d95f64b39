#include "vtkSAMRContour.h"

#include "vtkSAMRHierarchyCache.h" // includes the cxx bridge header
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

#include <exception>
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
  vtkOverlappingAMR* input = vtkOverlappingAMR::GetData(inputVector[0], 0);
  vtkPolyData* output = vtkPolyData::GetData(outputVector, 0);
  if (!input || !output)
  {
    vtkErrorMacro(<< "expected a vtkOverlappingAMR input and a vtkPolyData output");
    return 0;
  }
  const int numValues = static_cast<int>(this->ContourValues->GetNumberOfContours());
  if (numValues == 0)
  {
    return 1; // nothing asked for: empty output, as vtkContourFilter
  }
  std::vector<double> isovalues(this->ContourValues->GetValues(),
    this->ContourValues->GetValues() + numValues);
  this->UpdateProgress(0.0);

  try
  {
    vtkInformation* arrayInfo = this->GetInputArrayInformation(0);
    const samrcxx::SamrHierarchy& hierarchy = this->Cache->Hierarchy(this, input, arrayInfo);
    this->UpdateProgress(0.1);
    const std::string field =
      vtkSAMRHierarchyConverter::SelectField(arrayInfo, hierarchy);
    if (field.empty())
    {
      vtkErrorMacro(<< "the input has no scalar array to contour");
      return 0;
    }
    const rust::Str name(field.data(), field.size());
    // Smooth cell data is contoured on its resampling to the vertices, kept across
    // executions: the core's Smooth mode would resample it again every time.
    const bool resample = this->Mode == SMOOTH && !hierarchy.field_is_vertex(name);
    const samrcxx::SamrHierarchy& source = resample ? this->Cache->Resampled(field) : hierarchy;

    vtkSAMRProgress progress(this, 0.1, 0.9);
    const samrcxx::ContourResult c = source.contour(name,
      rust::Slice<const double>(isovalues.data(), isovalues.size()), this->Mode == SMOOTH,
      this->MaxLevel, this->Reduction, progress);

    const vtkIdType numPoints = static_cast<vtkIdType>(c.points.size() / 3);
    const vtkIdType numTris = static_cast<vtkIdType>(c.triangles.size() / 3);
    if (c.normals.size() != static_cast<std::size_t>(3 * numPoints) ||
      c.values.size() != static_cast<std::size_t>(numPoints) ||
      c.level.size() != static_cast<std::size_t>(numTris))
    {
      vtkErrorMacro(<< "inconsistent isosurface from the samr core");
      return 0;
    }

    vtkSAMRHierarchyConverter::SetTriangles(output, c.points, c.triangles);

    vtkNew<vtkIntArray> level;
    level->SetName("level");
    level->SetNumberOfValues(numTris);
    for (vtkIdType i = 0; i < numTris; ++i)
    {
      level->SetValue(i, static_cast<int>(c.level[i]));
    }
    output->GetCellData()->AddArray(level);
    if (this->ComputeScalars)
    {
      vtkNew<vtkDoubleArray> scalars;
      scalars->SetName(field.c_str());
      scalars->SetNumberOfValues(numPoints);
      for (vtkIdType i = 0; i < numPoints; ++i)
      {
        scalars->SetValue(i, c.values[i]);
      }
      output->GetPointData()->SetScalars(scalars);
    }
    if (this->ComputeNormals)
    {
      vtkNew<vtkFloatArray> normals;
      normals->SetName("Normals");
      normals->SetNumberOfComponents(3);
      normals->SetNumberOfTuples(numPoints);
      for (vtkIdType i = 0; i < 3 * numPoints; ++i)
      {
        normals->SetValue(i, c.normals[i]);
      }
      output->GetPointData()->SetNormals(normals);
    }
  }
  catch (const std::exception& e)
  {
    output->Initialize();
    if (this->GetAbortExecute())
    {
      return 1; // stopped on request: no output, no error
    }
    vtkErrorMacro(<< e.what());
    return 0;
  }

  this->UpdateProgress(1.0);
  return 1;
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
