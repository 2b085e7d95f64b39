#include "vtkSAMRSparseVolume.h"

#include "vtkSAMRExecution.h"
#include "vtkSAMROutputBuilder.h" // includes the cxx bridge header
#include "vtkSAMRProgress.h"

#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkMatrix3x3.h"
#include "vtkObjectFactory.h"
#include "vtkOverlappingAMR.h"
#include "vtkPiecewiseFunction.h"
#include "vtkPointData.h"

#include <algorithm>
#include <optional>
#include <stdexcept>
#include <string>

vtkStandardNewMacro(vtkSAMRSparseVolume);

namespace
{
// Entries of the opacity table handed to the core (as vtkSAMRVolumeMapper's).
constexpr int TableSize = 256;
}

// The core's volume with its pyramid, kept while the input array and the pyramid settings
// stay the same (a new opacity function then costs only the clustering, thesis 4.4.6).
struct vtkSAMRSparseVolume::Internals
{
  std::optional<rust::Box<samrcxx::SamrSparseVolume>> Volume;
  vtkDataArray* Array = nullptr;
  vtkMTimeType ArrayTime = 0;
  vtkMTimeType ImageTime = 0;
  int Factor = 0;
  int Levels = -1;
};

//------------------------------------------------------------------------------
vtkSAMRSparseVolume::vtkSAMRSparseVolume()
  : Internal(std::make_unique<Internals>())
{
}

//------------------------------------------------------------------------------
vtkSAMRSparseVolume::~vtkSAMRSparseVolume() = default;

//------------------------------------------------------------------------------
void vtkSAMRSparseVolume::SetScalarOpacity(vtkPiecewiseFunction* opacity)
{
  if (this->ScalarOpacity != opacity)
  {
    this->ScalarOpacity = opacity;
    this->Modified();
  }
}

//------------------------------------------------------------------------------
vtkPiecewiseFunction* vtkSAMRSparseVolume::GetScalarOpacity()
{
  return this->ScalarOpacity;
}

//------------------------------------------------------------------------------
void vtkSAMRSparseVolume::AddLabel(double label)
{
  this->Labels.push_back(label);
  this->Modified();
}

//------------------------------------------------------------------------------
void vtkSAMRSparseVolume::RemoveAllLabels()
{
  if (!this->Labels.empty())
  {
    this->Labels.clear();
    this->Modified();
  }
}

//------------------------------------------------------------------------------
int vtkSAMRSparseVolume::GetNumberOfLabels()
{
  return static_cast<int>(this->Labels.size());
}

//------------------------------------------------------------------------------
vtkMTimeType vtkSAMRSparseVolume::GetMTime()
{
  vtkMTimeType t = this->Superclass::GetMTime();
  return this->ScalarOpacity ? std::max(t, this->ScalarOpacity->GetMTime()) : t;
}

//------------------------------------------------------------------------------
int vtkSAMRSparseVolume::FillInputPortInformation(int vtkNotUsed(port), vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkImageData");
  return 1;
}

//------------------------------------------------------------------------------
int vtkSAMRSparseVolume::RequestData(vtkInformation* vtkNotUsed(request),
  vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  this->NumberOfBricks = this->CoveredCells = this->VolumeCells = 0;
  this->RelevantCells = this->EnclosedRelevantCells = 0;
  this->HierarchyBytes = this->VolumeBytes = 0;
  return vtkSAMRExecution::RequestData<vtkOverlappingAMR, vtkImageData>(this, inputVector,
    outputVector, [this](vtkImageData* image, vtkOverlappingAMR* output) {
      int association = vtkDataObject::FIELD_ASSOCIATION_POINTS;
      vtkInformation* chosen = this->GetInputArrayInformation(0);
      vtkDataArray* array = nullptr;
      if (chosen->Has(vtkDataObject::FIELD_NAME()))
      {
        array = this->GetInputArrayToProcess(0, image, association);
        if (!array)
        {
          throw std::runtime_error(std::string("the image has no array '") +
            chosen->Get(vtkDataObject::FIELD_NAME()) + "'");
        }
      }
      else
      {
        array = image->GetPointData()->GetScalars();
        association = vtkDataObject::FIELD_ASSOCIATION_POINTS;
        if (!array)
        {
          array = image->GetCellData()->GetScalars();
          association = vtkDataObject::FIELD_ASSOCIATION_CELLS;
        }
      }
      if (!array)
      {
        throw std::runtime_error("the image has no scalar array (point or cell) to cover");
      }
      const std::string name = array->GetName() ? array->GetName() : "scalars";
      if (array->GetNumberOfComponents() != 1)
      {
        throw std::runtime_error("array '" + name + "' has " +
          std::to_string(array->GetNumberOfComponents()) +
          " components; a sparse volume needs a scalar array");
      }
      if (!image->GetDirectionMatrix()->IsIdentity())
      {
        throw std::runtime_error("oriented images (a direction matrix other than the identity) "
                                 "are not supported");
      }

      Internals& in = *this->Internal;
      const bool same = in.Volume && in.Array == array && in.ArrayTime == array->GetMTime() &&
        in.ImageTime == image->GetMTime() && in.Factor == this->SubsamplingFactor &&
        in.Levels == this->NumberOfLevels;
      if (!same)
      {
        in.Volume.reset();
        int extent[6];
        image->GetExtent(extent);
        double origin[3], spacing[3];
        image->GetOrigin(origin);
        image->GetSpacing(spacing);
        samrcxx::SparseVolumeDesc d;
        d.name = name;
        for (int a = 0; a < 3; ++a)
        {
          d.origin[a] = origin[a] + extent[2 * a] * spacing[a];
          d.spacing[a] = spacing[a];
          d.cells[a] = extent[2 * a + 1] - extent[2 * a];
        }
        d.factor = this->SubsamplingFactor;
        d.vertex_centred = association == vtkDataObject::FIELD_ASSOCIATION_POINTS;
        d.levels = this->NumberOfLevels;
        const std::size_t n = static_cast<std::size_t>(array->GetNumberOfTuples());
        if (auto* f = vtkFloatArray::FastDownCast(array))
        {
          in.Volume =
            samrcxx::new_sparse_volume_f32(d, rust::Slice<const float>(f->GetPointer(0), n));
        }
        else if (auto* g = vtkDoubleArray::FastDownCast(array))
        {
          in.Volume =
            samrcxx::new_sparse_volume_f64(d, rust::Slice<const double>(g->GetPointer(0), n));
        }
        else
        {
          // Other types as float: exact for 8- and 16-bit voxels (microscopy, labels); wider
          // integers beyond 2^24 are rounded.
          std::vector<float> values(n);
          for (std::size_t i = 0; i < n; ++i)
          {
            values[i] = static_cast<float>(array->GetComponent(static_cast<vtkIdType>(i), 0));
          }
          in.Volume =
            samrcxx::new_sparse_volume_f32(d, rust::Slice<const float>(values.data(), n));
        }
        in.Array = array;
        in.ArrayTime = array->GetMTime();
        in.ImageTime = image->GetMTime();
        in.Factor = this->SubsamplingFactor;
        in.Levels = this->NumberOfLevels;
      }
      if (this->GetAbortExecute())
      {
        return false;
      }
      this->UpdateProgress(0.2);

      samrcxx::SparseOptions o;
      for (double l : this->Labels)
      {
        o.labels.push_back(l);
      }
      if (this->Labels.empty())
      {
        if (!this->ScalarOpacity || this->ScalarOpacity->GetSize() == 0)
        {
          throw std::runtime_error(
            "no relevance criterion: set a scalar opacity function or add labels");
        }
        double range[2];
        this->ScalarOpacity->GetRange(range);
        if (!(range[1] > range[0]))
        {
          // One point: a constant opacity; any range with it does.
          range[1] = range[0] + 1.0;
        }
        o.vmin = range[0];
        o.vmax = range[1];
        for (int i = 0; i < TableSize; ++i)
        {
          const double v = range[0] + (range[1] - range[0]) * i / (TableSize - 1);
          const double a = std::min(1.0, std::max(0.0, this->ScalarOpacity->GetValue(v)));
          for (double c : { 1.0, 1.0, 1.0, a })
          {
            o.table.push_back(c);
          }
        }
      }
      else
      {
        o.vmin = 0.0;
        o.vmax = 1.0;
      }
      o.unit_distance = this->ScalarOpacityUnitDistance;
      o.threshold = this->OpacityThreshold;
      o.octree = this->Method == OCTREE;
      o.octree_leaf = this->OctreeLeafSize;
      o.octree_fill = this->OctreeFillRatio;
      o.efficiency = this->Efficiency;
      o.min_extent = this->MinimumExtent;

      vtkSAMRProgress progress(this, 0.2, 0.9);
      rust::Box<samrcxx::SamrSparseResult> result = (*in.Volume)->cover(o, progress);
      const samrcxx::SparseCover c = result->counts();
      rust::Box<samrcxx::SamrHierarchy> hierarchy = result->take_hierarchy();
      vtkSAMROutputBuilder::BuildAMR(output, nullptr, *hierarchy, { name });
      this->NumberOfBricks = static_cast<vtkIdType>(c.bricks);
      this->CoveredCells = static_cast<vtkIdType>(c.covered_cells);
      this->VolumeCells = static_cast<vtkIdType>(c.volume_cells);
      this->RelevantCells = static_cast<vtkIdType>(c.relevant_cells);
      this->EnclosedRelevantCells = static_cast<vtkIdType>(c.enclosed_relevant);
      this->HierarchyBytes = static_cast<vtkIdType>(c.hierarchy_bytes);
      this->VolumeBytes = static_cast<vtkIdType>(c.volume_bytes);
      return true;
    });
}

//------------------------------------------------------------------------------
void vtkSAMRSparseVolume::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Method: " << (this->Method == OCTREE ? "Octree" : "AMR") << "\n";
  os << indent << "ScalarOpacity: " << this->ScalarOpacity.Get() << "\n";
  os << indent << "ScalarOpacityUnitDistance: " << this->ScalarOpacityUnitDistance << "\n";
  os << indent << "OpacityThreshold: " << this->OpacityThreshold << "\n";
  os << indent << "NumberOfLabels: " << this->Labels.size() << "\n";
  os << indent << "SubsamplingFactor: " << this->SubsamplingFactor << "\n";
  os << indent << "NumberOfLevels: " << this->NumberOfLevels << "\n";
  os << indent << "Efficiency: " << this->Efficiency << "\n";
  os << indent << "MinimumExtent: " << this->MinimumExtent << "\n";
  os << indent << "OctreeLeafSize: " << this->OctreeLeafSize << "\n";
  os << indent << "OctreeFillRatio: " << this->OctreeFillRatio << "\n";
  os << indent << "NumberOfBricks: " << this->NumberOfBricks << "\n";
}
