#include "vtkSAMROutputBuilder.h"

#include "vtkAMRBox.h"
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
void vtkSAMROutputBuilder::BuildAMR(vtkOverlappingAMR* output, vtkOverlappingAMR* structure,
  const samrcxx::SamrHierarchy& hierarchy, const std::vector<std::string>& fields,
  bool passCellArrays)
{
  std::vector<bool> vertex;
  for (const std::string& f : fields)
  {
    vertex.push_back(hierarchy.field_is_vertex(rust::Str(f.data(), f.size())));
  }

  output->ShallowCopy(structure);
  const double* origin = structure->GetOrigin();
  for (unsigned int l = 0; l < structure->GetNumberOfLevels(); ++l)
  {
    double h[3];
    structure->GetSpacing(l, h);
    for (unsigned int i = 0; i < structure->GetNumberOfDataSets(l); ++i)
    {
      const vtkAMRBox& box = structure->GetAMRBox(l, i);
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
      vtkUniformGrid* in = structure->GetDataSet(l, i);
      if (passCellArrays && SameCells(in, grid, h))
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
}
