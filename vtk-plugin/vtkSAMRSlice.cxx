#include "vtkSAMRSlice.h"

#include "vtkSAMRArraySelection.h"
#include "vtkSAMRHierarchyConverter.h"
#include "vtkSAMRExecution.h"
#include "vtkSAMRHierarchyCache.h" // includes the cxx bridge header
#include "vtkSAMROutputBuilder.h"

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
void vtkSAMRSlice::SetOrigin(double x, double y, double z)
{
  if (this->Origin[0] != x || this->Origin[1] != y || this->Origin[2] != z ||
    this->UseDomainCentre)
  {
    this->Origin[0] = x;
    this->Origin[1] = y;
    this->Origin[2] = z;
    this->UseDomainCentre = false; // an origin given places the plane there
    this->Modified();
  }
}

//------------------------------------------------------------------------------
void vtkSAMRSlice::SetOrigin(const double origin[3])
{
  this->SetOrigin(origin[0], origin[1], origin[2]);
}

//------------------------------------------------------------------------------
int vtkSAMRSlice::RequestData(vtkInformation* vtkNotUsed(request),
  vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  return vtkSAMRExecution::RequestData<vtkPolyData>(this, inputVector, outputVector,
    [this](vtkOverlappingAMR* input, vtkPolyData* output) {
      vtkInformation* arrayInfo = this->GetInputArrayInformation(0);
      const samrcxx::SamrHierarchy& hierarchy = this->Cache->Hierarchy(this, input, arrayInfo);
      if (this->GetAbortExecute())
      {
        return false;
      }
      this->UpdateProgress(0.4);

      const std::string field = vtkSAMRArraySelection::SelectField(arrayInfo, hierarchy);

      double origin[3] = { this->Origin[0], this->Origin[1], this->Origin[2] };
      if (this->UseDomainCentre)
      {
        double b[6];
        vtkSAMRHierarchyConverter::DomainBounds(input, b);
        for (int a = 0; a < 3; ++a)
        {
          origin[a] = 0.5 * (b[2 * a] + b[2 * a + 1]);
        }
      }

      const samrcxx::SliceResult s = hierarchy.slice(rust::Str(field.data(), field.size()),
        rust::Slice<const double>(origin, 3), rust::Slice<const double>(this->Normal, 3),
        this->MaxLevel);
      this->UpdateProgress(0.8);

      const std::size_t numPoints = s.points.size() / 3;
      const std::size_t numPolys = s.offsets.empty() ? 0 : s.offsets.size() - 1;
      using Out = vtkSAMROutputBuilder;
      Out::CheckSize(s.level.size(), numPolys, "slice levels");
      Out::CheckSize(s.patch_id.size(), numPolys, "slice patch ids");
      if (s.has_point_values)
      {
        Out::CheckSize(s.point_values.size(), numPoints, "slice point values");
      }
      else if (s.has_cell_values)
      {
        Out::CheckSize(s.cell_values.size(), numPolys, "slice cell values");
      }

      Out::SetPolygons(output, s.points, s.connectivity, s.offsets);
      output->GetCellData()->AddArray(Out::NewArray<vtkIntArray>("level", s.level));
      output->GetCellData()->AddArray(Out::NewArray<vtkIntArray>("patch_id", s.patch_id));
      if (s.has_point_values)
      {
        output->GetPointData()->SetScalars(
          Out::NewArray<vtkDoubleArray>(field.c_str(), s.point_values));
      }
      else if (s.has_cell_values)
      {
        output->GetCellData()->SetScalars(
          Out::NewArray<vtkDoubleArray>(field.c_str(), s.cell_values));
      }
      return true;
    });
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
