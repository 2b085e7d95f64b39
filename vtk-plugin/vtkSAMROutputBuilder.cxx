#include "vtkSAMROutputBuilder.h"

#include "vtkAMRBox.h"
#include "vtkAMRInformation.h"
#include "vtkAMRUtilities.h"
#include "vtkAbstractArray.h"
#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDoubleArray.h"
#include "vtkIdTypeArray.h"
#include "vtkNew.h"
#include "vtkOverlappingAMR.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkType.h"
#include "vtkTypeInt32Array.h"
#include "vtkTypeInt64Array.h"
#include "vtkUniformGrid.h"

#include <cmath>
#include <sstream>

namespace
{
/// The points of a flat x, y, z array.
vtkSmartPointer<vtkPoints> PointsOf(const rust::Vec<double>& points)
{
  if (points.size() % 3 != 0)
  {
    throw std::runtime_error("point coordinates from the samr core are not x, y, z triples");
  }
  vtkNew<vtkPoints> pts;
  pts->SetData(vtkSAMROutputBuilder::NewArray<vtkDoubleArray>(nullptr, points, 3));
  return pts.Get();
}

/// Triangles of point ids < numPoints as a vtkCellArray stored in `Ids` arrays.
template <typename Ids>
vtkSmartPointer<vtkCellArray> TriangleCells(
  const rust::Vec<std::uint32_t>& triangles, vtkIdType numPoints)
{
  const vtkIdType numCells = static_cast<vtkIdType>(triangles.size() / 3);
  vtkNew<Ids> off;
  off->SetNumberOfValues(numCells + 1);
  auto* o = off->GetPointer(0);
  for (vtkIdType i = 0; i <= numCells; ++i)
  {
    o[i] = static_cast<typename Ids::ValueType>(3 * i);
  }
  vtkNew<Ids> conn;
  conn->SetNumberOfValues(static_cast<vtkIdType>(triangles.size()));
  auto* c = conn->GetPointer(0);
  for (std::size_t i = 0; i < triangles.size(); ++i)
  {
    if (static_cast<vtkIdType>(triangles[i]) >= numPoints)
    {
      throw std::runtime_error("triangle point id out of range from the samr core");
    }
    c[i] = static_cast<typename Ids::ValueType>(triangles[i]);
  }
  vtkNew<vtkCellArray> cells;
  cells->SetData(off, conn);
  return cells.Get();
}

/// Whether `in` covers exactly the cells of `grid` (no ghost layers).
bool SameCells(vtkUniformGrid* in, vtkUniformGrid* grid, const double h[3])
{
  if (!in || in->GetNumberOfCells() != grid->GetNumberOfCells())
  {
    return false;
  }
  double io[3], o[3];
  int idims[3], dims[3];
  in->GetOrigin(io);
  in->GetDimensions(idims);
  grid->GetOrigin(o);
  grid->GetDimensions(dims);
  for (int a = 0; a < 3; ++a)
  {
    if (idims[a] != dims[a] || std::abs(io[a] - o[a]) > 1e-6 * h[a])
    {
      return false;
    }
  }
  return true;
}
}

//------------------------------------------------------------------------------
void vtkSAMROutputBuilder::SetPolygons(vtkPolyData* out, const rust::Vec<double>& points,
  const rust::Vec<std::int64_t>& connectivity, const rust::Vec<std::int64_t>& offsets)
{
  vtkSmartPointer<vtkPoints> pts = PointsOf(points);
  const vtkIdType numPoints = pts->GetNumberOfPoints();
  const vtkIdType numCells = offsets.empty() ? 0 : static_cast<vtkIdType>(offsets.size() - 1);
  vtkNew<vtkIdTypeArray> off;
  off->SetNumberOfValues(numCells + 1);
  for (vtkIdType i = 0; i <= numCells; ++i)
  {
    off->SetValue(i, offsets.empty() ? 0 : static_cast<vtkIdType>(offsets[i]));
  }
  if (off->GetValue(numCells) != static_cast<vtkIdType>(connectivity.size()))
  {
    throw std::runtime_error("inconsistent polygons from the samr core");
  }
  vtkNew<vtkIdTypeArray> conn;
  conn->SetNumberOfValues(static_cast<vtkIdType>(connectivity.size()));
  for (std::size_t i = 0; i < connectivity.size(); ++i)
  {
    const vtkIdType id = static_cast<vtkIdType>(connectivity[i]);
    if (id < 0 || id >= numPoints)
    {
      throw std::runtime_error("polygon point id out of range from the samr core");
    }
    conn->SetValue(static_cast<vtkIdType>(i), id);
  }
  vtkNew<vtkCellArray> polys;
  polys->SetData(off, conn);
  out->SetPoints(pts);
  out->SetPolys(polys);
}

//------------------------------------------------------------------------------
void vtkSAMROutputBuilder::SetTriangles(
  vtkPolyData* out, const rust::Vec<double>& points, const rust::Vec<std::uint32_t>& triangles)
{
  if (triangles.size() % 3 != 0)
  {
    throw std::runtime_error("triangle ids from the samr core are not triples");
  }
  vtkSmartPointer<vtkPoints> pts = PointsOf(points);
  // 32-bit storage where every offset fits (ids are 32-bit anyway): half the bytes of
  // vtkIdType arrays to write, and VTK's filters read either.
  const bool fits = triangles.size() <= static_cast<std::size_t>(VTK_TYPE_INT32_MAX) &&
    pts->GetNumberOfPoints() <= VTK_TYPE_INT32_MAX;
  out->SetPoints(pts);
  out->SetPolys(fits ? TriangleCells<vtkTypeInt32Array>(triangles, pts->GetNumberOfPoints())
                     : TriangleCells<vtkTypeInt64Array>(triangles, pts->GetNumberOfPoints()));
}

//------------------------------------------------------------------------------
namespace
{
/// Levels, spacings, ratios and AMR boxes of `output` from the core's layout of a hierarchy.
void InitializeFromLayout(vtkOverlappingAMR* output, const samrcxx::HierarchyLayout& layout)
{
  const std::size_t numLevels = layout.patches_per_level.size();
  std::vector<int> blocks(layout.patches_per_level.begin(), layout.patches_per_level.end());
  for (std::size_t l = 1; l < numLevels; ++l)
  {
    const std::int64_t* r = &layout.ratio[3 * l];
    if (r[0] != r[1] || r[0] != r[2])
    {
      std::ostringstream s;
      s << "level " << l << " refines by " << r[0] << "x" << r[1] << "x" << r[2]
        << ", but vtkOverlappingAMR stores one ratio per level";
      throw std::runtime_error(s.str());
    }
  }
  output->Initialize(static_cast<int>(numLevels), blocks.data());
  output->SetOrigin(layout.origin.data());
  output->SetGridDescription(VTK_XYZ_GRID);
  std::size_t patch = 0;
  for (std::size_t l = 0; l < numLevels; ++l)
  {
    const unsigned int level = static_cast<unsigned int>(l);
    output->SetSpacing(level, &layout.spacing[3 * l]);
    // VTK keeps the ratio from level l to l + 1 on level l; the finest level's is unused and
    // set to the ratio that made it, as VTK's readers leave a valid number there.
    const std::size_t from = l + 1 < numLevels ? l + 1 : l;
    output->SetRefinementRatio(level, std::max<int>(1, static_cast<int>(layout.ratio[3 * from])));
    for (unsigned int i = 0; i < layout.patches_per_level[l]; ++i, ++patch)
    {
      const std::int64_t* b = &layout.boxes[6 * patch];
      const int lo[3] = { static_cast<int>(b[0]), static_cast<int>(b[1]), static_cast<int>(b[2]) };
      const int hi[3] = { static_cast<int>(b[3]), static_cast<int>(b[4]), static_cast<int>(b[5]) };
      output->SetAMRBox(level, i, vtkAMRBox(lo, hi));
    }
  }
}
}

void vtkSAMROutputBuilder::BuildAMR(vtkOverlappingAMR* output, vtkOverlappingAMR* structure,
  const samrcxx::SamrHierarchy& hierarchy, const std::vector<std::string>& fields,
  bool passCellArrays)
{
  std::vector<bool> vertex;
  for (const std::string& f : fields)
  {
    vertex.push_back(hierarchy.field_is_vertex(rust::Str(f.data(), f.size())));
  }

  if (structure)
  {
    // The structure's meta data (boxes, spacings, blanking), not its blocks: VTK 9.1's
    // SetDataSet over existing blocks appends a duplicate and bubbles it into place, O(n)
    // per block, which made 10⁵ patches take minutes; blocks set in order into an empty
    // container cost O(1) each.
    const unsigned int numLevels = structure->GetNumberOfLevels();
    std::vector<int> blocks(numLevels);
    for (unsigned int l = 0; l < numLevels; ++l)
    {
      blocks[l] = static_cast<int>(structure->GetNumberOfDataSets(l));
    }
    output->Initialize(static_cast<int>(numLevels), blocks.data());
    vtkNew<vtkAMRInformation> info;
    info->DeepCopy(structure->GetAMRInfo());
    output->SetAMRInfo(info);
  }
  else
  {
    InitializeFromLayout(output, hierarchy.layout());
  }
  const double* origin = output->GetOrigin();
  // Distributed (vtkSAMRParallel): the other processes' blocks stay null, as in the input.
  const rust::Vec<bool> local = hierarchy.layout().local;
  std::size_t patch = 0;
  for (unsigned int l = 0; l < output->GetNumberOfLevels(); ++l)
  {
    double h[3];
    output->GetSpacing(l, h);
    for (unsigned int i = 0; i < output->GetNumberOfDataSets(l); ++i, ++patch)
    {
      if (patch < local.size() && !local[patch])
      {
        continue;
      }
      const vtkAMRBox& box = output->GetAMRBox(l, i);
      int dims[3];
      double o[3];
      for (int a = 0; a < 3; ++a)
      {
        dims[a] = box.GetHiCorner()[a] - box.GetLoCorner()[a] + 2;
        o[a] = origin[a] + h[a] * box.GetLoCorner()[a];
      }
      vtkNew<vtkUniformGrid> grid;
      grid->SetOrigin(o);
      grid->SetSpacing(h);
      grid->SetDimensions(dims);

      bool pointScalars = false, cellScalars = false;
      for (std::size_t k = 0; k < fields.size(); ++k)
      {
        const std::string& name = fields[k];
        const rust::Vec<double> values =
          hierarchy.patch_values(rust::Str(name.data(), name.size()), l, i);
        const vtkIdType expected = vertex[k] ? grid->GetNumberOfPoints() : grid->GetNumberOfCells();
        if (values.size() != static_cast<std::size_t>(expected))
        {
          std::ostringstream s;
          s << "level " << l << " block " << i << ": " << values.size()
            << (vertex[k] ? " vertex" : " cell") << " values from the samr core for "
            << expected << (vertex[k] ? " points" : " cells");
          throw std::runtime_error(s.str());
        }
        vtkSmartPointer<vtkDoubleArray> arr = NewArray<vtkDoubleArray>(name.c_str(), values);
        bool& active = vertex[k] ? pointScalars : cellScalars;
        vtkDataSetAttributes* attrs = vertex[k]
          ? static_cast<vtkDataSetAttributes*>(grid->GetPointData())
          : static_cast<vtkDataSetAttributes*>(grid->GetCellData());
        if (active)
        {
          attrs->AddArray(arr);
        }
        else
        {
          attrs->SetScalars(arr);
          active = true;
        }
      }

      // Without ghost layers the input grid has the same cells: pass its cell arrays on,
      // all but the fields written (one name, one field).
      vtkUniformGrid* in = structure ? structure->GetDataSet(l, i) : nullptr;
      if (passCellArrays && in && SameCells(in, grid, h))
      {
        vtkCellData* cd = in->GetCellData();
        for (int k = 0; k < cd->GetNumberOfArrays(); ++k)
        {
          vtkAbstractArray* a = cd->GetAbstractArray(k);
          if (a &&
            (!a->GetName() || std::find(fields.begin(), fields.end(), a->GetName()) == fields.end()))
          {
            grid->GetCellData()->AddArray(a);
          }
        }
      }
      output->SetDataSet(l, i, grid);
    }
  }
  if (!structure)
  {
    // A new structure has no blanking yet: VTK's own AMR consumers need it.
    output->GenerateParentChildInformation();
    vtkAMRUtilities::BlankCells(output);
  }
}
