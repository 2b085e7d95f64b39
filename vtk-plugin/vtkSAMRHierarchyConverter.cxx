#include "vtkSAMRHierarchyConverter.h"

#include "vtkAMRBox.h"
#include "vtkAMRInformation.h"
#include "vtkAOSDataArrayTemplate.h"
#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkDataObject.h"
#include "vtkDataSetAttributes.h"
#include "vtkDoubleArray.h"
#include "vtkIdTypeArray.h"
#include "vtkInformation.h"
#include "vtkNew.h"
#include "vtkObject.h"
#include "vtkOverlappingAMR.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkTypeInt32Array.h"
#include "vtkTypeInt64Array.h"
#include "vtkType.h"
#include "vtkUniformGrid.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <sstream>
#include <stdexcept>

namespace
{

struct FieldRef
{
  std::string Name;
  bool VertexCentred = false;
  std::size_t Id = 0;
};

[[noreturn]] void Fail(const std::string& msg)
{
  throw std::runtime_error(msg);
}

std::string BlockName(unsigned int level, unsigned int index)
{
  std::ostringstream s;
  s << "level " << level << " block " << index;
  return s.str();
}

// A scalar array usable as a field: 1 component, numeric, named, not the ghost array.
bool IsScalarField(vtkDataArray* a)
{
  return a && a->GetName() && a->GetName()[0] != '\0' &&
    std::string(a->GetName()) != vtkDataSetAttributes::GhostArrayName() &&
    a->GetNumberOfComponents() == 1;
}

// The scalar arrays of the blocks: on how many blocks each name is a cell / point array,
// and the non-scalar arrays (name → components). Null blocks are left out (Convert rejects
// them before it reads the census).
struct ArrayCensus
{
  std::size_t NumBlocks = 0;
  std::map<std::string, std::size_t> Cell, Point;
  std::map<std::string, int> NotScalar;

  // Whether `name` is in `count` (Cell or Point) for every block.
  bool OnEveryBlock(
    const std::map<std::string, std::size_t>& count, const std::string& name) const
  {
    const auto it = count.find(name);
    return it != count.end() && it->second == this->NumBlocks;
  }

  // The first name (in map order) of `count` that is on every block, or "".
  std::string FirstOnEveryBlock(const std::map<std::string, std::size_t>& count) const
  {
    for (const auto& c : count)
    {
      if (c.second == this->NumBlocks)
      {
        return c.first;
      }
    }
    return std::string();
  }
};

ArrayCensus TakeCensus(vtkOverlappingAMR* amr)
{
  ArrayCensus c;
  for (unsigned int l = 0; l < amr->GetNumberOfLevels(); ++l)
  {
    for (unsigned int i = 0; i < amr->GetNumberOfDataSets(l); ++i)
    {
      vtkUniformGrid* g = amr->GetDataSet(l, i);
      if (!g)
      {
        continue;
      }
      ++c.NumBlocks;
      for (int pass = 0; pass < 2; ++pass)
      {
        vtkDataSetAttributes* attrs = pass == 0 ? static_cast<vtkDataSetAttributes*>(g->GetCellData())
                                                : static_cast<vtkDataSetAttributes*>(g->GetPointData());
        auto& count = pass == 0 ? c.Cell : c.Point;
        for (int k = 0; k < attrs->GetNumberOfArrays(); ++k)
        {
          vtkDataArray* a = attrs->GetArray(k);
          if (IsScalarField(a))
          {
            ++count[a->GetName()];
          }
          else if (a && a->GetName() &&
            std::string(a->GetName()) != vtkDataSetAttributes::GhostArrayName())
          {
            c.NotScalar[a->GetName()] = a->GetNumberOfComponents();
          }
        }
      }
    }
  }
  return c;
}

// The degenerate axes of 2-D data (VTK stores hi = lo - 1 there in level 0 block 0's box),
// each a single cell layer for Rust. Any other hi < lo is an empty box, which Rust rejects.
std::array<bool, 3> FlatAxes(vtkOverlappingAMR* amr)
{
  const vtkAMRBox& b = amr->GetAMRBox(0, 0);
  std::array<bool, 3> flat{};
  for (int a = 0; a < 3; ++a)
  {
    flat[a] = b.GetHiCorner()[a] == b.GetLoCorner()[a] - 1;
  }
  return flat;
}

// Hands one array to Rust without loss: float and double as they are, other numeric
// types widened to double.
void SetSamples(samrcxx::Builder& builder, std::size_t field, unsigned int level,
  unsigned int index, const std::array<std::int64_t, 3>& lo, const std::array<std::int64_t, 3>& hi,
  vtkDataArray* a)
{
  const rust::Slice<const std::int64_t> slo(lo.data(), 3);
  const rust::Slice<const std::int64_t> shi(hi.data(), 3);
  const auto n = static_cast<std::size_t>(a->GetNumberOfTuples());
  switch (a->GetDataType())
  {
    case VTK_FLOAT:
    {
      if (auto* f = vtkAOSDataArrayTemplate<float>::FastDownCast(a))
      {
        builder.set_samples_f32(
          field, level, index, slo, shi, rust::Slice<const float>(f->GetPointer(0), n));
      }
      else
      {
        std::vector<float> v(n);
        for (std::size_t i = 0; i < n; ++i)
        {
          v[i] = static_cast<float>(a->GetComponent(static_cast<vtkIdType>(i), 0));
        }
        builder.set_samples_f32(field, level, index, slo, shi, rust::Slice<const float>(v.data(), n));
      }
      return;
    }
    case VTK_DOUBLE:
      if (auto* d = vtkAOSDataArrayTemplate<double>::FastDownCast(a))
      {
        builder.set_samples_f64(
          field, level, index, slo, shi, rust::Slice<const double>(d->GetPointer(0), n));
        return;
      }
      VTK_FALLTHROUGH;
    default:
    {
      std::vector<double> v(n);
      for (std::size_t i = 0; i < n; ++i)
      {
        v[i] = a->GetComponent(static_cast<vtkIdType>(i), 0);
      }
      builder.set_samples_f64(field, level, index, slo, shi, rust::Slice<const double>(v.data(), n));
      return;
    }
  }
}

} // namespace

//------------------------------------------------------------------------------
rust::Box<samrcxx::SamrHierarchy> vtkSAMRHierarchyConverter::Convert(vtkOverlappingAMR* amr,
  std::vector<std::string>* warnings, std::vector<std::string>* notes, const std::string& only)
{
  auto warn = [warnings](const std::string& w) {
    if (warnings)
    {
      warnings->push_back(w);
    }
  };
  auto note = [notes](const std::string& w) {
    if (notes)
    {
      notes->push_back(w);
    }
  };

  if (!amr)
  {
    Fail("no input: expected a vtkOverlappingAMR");
  }
  const unsigned int numLevels = amr->GetNumberOfLevels();
  if (numLevels == 0 || amr->GetTotalNumberOfBlocks() == 0)
  {
    Fail("empty AMR input: the vtkOverlappingAMR has no levels or no blocks (did the reader "
         "run, and does it load any level?)");
  }
  vtkAMRInformation* info = amr->GetAMRInfo();
  if (!info)
  {
    Fail("the vtkOverlappingAMR has no AMR meta data (vtkAMRInformation)");
  }

  // Every block must carry its grid: the geometry of a block comes from its AMR box, but
  // the ghost layers and the arrays come from the vtkUniformGrid.
  std::vector<std::vector<vtkUniformGrid*>> grids(numLevels);
  for (unsigned int l = 0; l < numLevels; ++l)
  {
    const unsigned int n = amr->GetNumberOfDataSets(l);
    if (n == 0)
    {
      std::ostringstream s;
      s << "level " << l << " has no blocks";
      Fail(s.str());
    }
    grids[l].resize(n);
    for (unsigned int i = 0; i < n; ++i)
    {
      vtkUniformGrid* g = amr->GetDataSet(l, i);
      if (!g)
      {
        Fail(BlockName(l, i) +
          " has no data set (did the reader load all levels? SetMaxLevel / "
          "SetMaximumLevelsToReadByDefault(0))");
      }
      grids[l][i] = g;
    }
  }

  // Spacing per level: the AMR meta data, or else the first block's grid.
  std::vector<std::array<double, 3>> spacing(numLevels);
  for (unsigned int l = 0; l < numLevels; ++l)
  {
    if (info->HasSpacing(l))
    {
      amr->GetSpacing(l, spacing[l].data());
    }
    else
    {
      grids[l][0]->GetSpacing(spacing[l].data());
    }
  }

  const std::array<bool, 3> flatAxes = FlatAxes(amr);

  double origin[3];
  {
    const double* o = amr->GetOrigin();
    if (!o)
    {
      Fail("the vtkOverlappingAMR has no origin");
    }
    origin[0] = o[0];
    origin[1] = o[1];
    origin[2] = o[2];
  }

  rust::Box<samrcxx::Builder> builder =
    samrcxx::new_builder(rust::Slice<const double>(origin, 3));

  // Levels and patches.
  const bool hasRatios = info->HasRefinementRatio();
  for (unsigned int l = 0; l < numLevels; ++l)
  {
    std::array<double, 3> h = spacing[l];
    std::array<std::int64_t, 3> ratio = { 1, 1, 1 };
    if (l > 0)
    {
      const int r = hasRatios ? amr->GetRefinementRatio(l - 1) : 0;
      for (int a = 0; a < 3; ++a)
      {
        if (flatAxes[a])
        {
          ratio[a] = 1;
        }
        else if (r >= 1)
        {
          ratio[a] = r;
        }
        else
        {
          ratio[a] = static_cast<std::int64_t>(std::llround(spacing[l - 1][a] / spacing[l][a]));
        }
      }
    }
    for (int a = 0; a < 3; ++a)
    {
      if (flatAxes[a] && !(h[a] > 0.0))
      {
        h[a] = l > 0 ? spacing[l - 1][a] : 1.0;
        spacing[l][a] = h[a];
      }
    }
    builder->add_level(rust::Slice<const double>(h.data(), 3),
      rust::Slice<const std::int64_t>(ratio.data(), 3));

    for (unsigned int i = 0; i < static_cast<unsigned int>(grids[l].size()); ++i)
    {
      const vtkAMRBox& box = amr->GetAMRBox(l, i);
      std::array<std::int64_t, 3> lo, hi;
      for (int a = 0; a < 3; ++a)
      {
        lo[a] = box.GetLoCorner()[a];
        hi[a] = flatAxes[a] ? lo[a] : box.GetHiCorner()[a];
        if (flatAxes[a] && box.GetHiCorner()[a] != box.GetLoCorner()[a] - 1)
        {
          std::ostringstream m;
          m << BlockName(l, i) << ": AMR box spans cells " << box.GetLoCorner()[a] << ".."
            << box.GetHiCorner()[a] << " on axis " << a
            << ", which is flat (2-D) in level 0 block 0";
          Fail(m.str());
        }
      }
      builder->add_patch(
        l, rust::Slice<const std::int64_t>(lo.data(), 3), rust::Slice<const std::int64_t>(hi.data(), 3));
    }
  }

  // Fields: the scalar arrays present on every block (cell data = cell-centred, point
  // data = vertex-centred); only the requested one where it can be used, else all (so that
  // SelectField's error lists what there is).
  const ArrayCensus census = TakeCensus(amr);
  const bool flat = flatAxes[0] || flatAxes[1] || flatAxes[2];
  const bool onlyOne = !only.empty() &&
    (census.OnEveryBlock(census.Cell, only) ||
      (!flat && census.OnEveryBlock(census.Point, only)));
  auto wanted = [&](const std::string& name) { return !onlyOne || name == only; };

  for (const auto& s : census.NotScalar)
  {
    if (!wanted(s.first))
    {
      continue;
    }
    std::ostringstream w;
    w << "array '" << s.first << "' skipped: " << s.second << " components (only scalar arrays are used)";
    note(w.str());
  }

  std::vector<FieldRef> fields;
  for (int pass = 0; pass < 2; ++pass)
  {
    const bool vertex = pass == 1;
    for (const auto& c : vertex ? census.Point : census.Cell)
    {
      if (!wanted(c.first))
      {
        continue;
      }
      if (c.second != census.NumBlocks)
      {
        warn("array '" + c.first + "' skipped: it is not on every block");
        continue;
      }
      if (vertex && flat)
      {
        warn("point array '" + c.first + "' skipped: vertex data of 2-D AMR is not supported");
        continue;
      }
      FieldRef f;
      f.Name = c.first;
      f.VertexCentred = vertex;
      f.Id = builder->add_field(rust::Str(f.Name.data(), f.Name.size()), vertex);
      fields.push_back(f);
    }
  }

  // Samples: the cell box each grid spans in its level's index space (ghosts included).
  for (unsigned int l = 0; l < numLevels; ++l)
  {
    for (unsigned int i = 0; i < static_cast<unsigned int>(grids[l].size()); ++i)
    {
      vtkUniformGrid* g = grids[l][i];
      double go[3];
      int dims[3];
      g->GetOrigin(go);
      g->GetDimensions(dims);
      std::array<std::int64_t, 3> lo, hi;
      for (int a = 0; a < 3; ++a)
      {
        const std::int64_t cells = dims[a] > 1 ? dims[a] - 1 : 1;
        if (!(std::isfinite(spacing[l][a]) && spacing[l][a] > 0.0))
        {
          // No lattice to place the grid on: Rust's build rejects the level's spacing.
          lo[a] = 0;
          hi[a] = cells - 1;
          continue;
        }
        const double rel = (go[a] - origin[a]) / spacing[l][a];
        lo[a] = static_cast<std::int64_t>(std::llround(rel));
        if (!std::isfinite(rel) || std::abs(rel - static_cast<double>(lo[a])) > 1e-3)
        {
          std::ostringstream s;
          s << BlockName(l, i) << ": grid origin " << go[a] << " on axis " << a
            << " is not on the level's cell lattice (AMR origin " << origin[a] << ", spacing "
            << spacing[l][a] << ")";
          Fail(s.str());
        }
        hi[a] = lo[a] + cells - 1;
      }
      for (const FieldRef& f : fields)
      {
        vtkDataSetAttributes* attrs = f.VertexCentred
          ? static_cast<vtkDataSetAttributes*>(g->GetPointData())
          : static_cast<vtkDataSetAttributes*>(g->GetCellData());
        vtkDataArray* a = attrs->GetArray(f.Name.c_str());
        SetSamples(*builder, f.Id, l, i, lo, hi, a);
      }
    }
  }

  rust::Box<samrcxx::SamrHierarchy> hierarchy = builder->build();
  // A bad array does not stop the others from being used; it is named here, and an
  // algorithm that asks for it fails with the reason (SelectField).
  for (const samrcxx::RejectedField& r : hierarchy->rejected_fields())
  {
    warn("array '" + std::string(r.name) + "' skipped: " + std::string(r.reason));
  }
  return hierarchy;
}

//------------------------------------------------------------------------------
rust::Box<samrcxx::SamrHierarchy> vtkSAMRHierarchyConverter::Convert(
  vtkObject* reporter, vtkOverlappingAMR* amr, const std::string& only)
{
  std::vector<std::string> warnings;
  rust::Box<samrcxx::SamrHierarchy> hierarchy = Convert(amr, &warnings, nullptr, only);
  for (const std::string& w : warnings)
  {
    vtkWarningWithObjectMacro(reporter, << w);
  }
  return hierarchy;
}

//------------------------------------------------------------------------------
namespace
{
/// The points of a flat x, y, z array.
vtkSmartPointer<vtkPoints> PointsOf(const rust::Vec<double>& points)
{
  if (points.size() % 3 != 0)
  {
    throw std::runtime_error("point coordinates from the samr core are not x, y, z triples");
  }
  vtkNew<vtkDoubleArray> coords;
  coords->SetNumberOfComponents(3);
  coords->SetNumberOfTuples(static_cast<vtkIdType>(points.size() / 3));
  std::copy(points.begin(), points.end(), coords->GetPointer(0));
  vtkNew<vtkPoints> pts;
  pts->SetData(coords);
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
}

void vtkSAMRHierarchyConverter::SetPolygons(vtkPolyData* out, const rust::Vec<double>& points,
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

void vtkSAMRHierarchyConverter::SetTriangles(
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
std::string vtkSAMRHierarchyConverter::RequestedArray(vtkInformation* arrayInfo)
{
  const char* name = arrayInfo && arrayInfo->Has(vtkDataObject::FIELD_NAME())
    ? arrayInfo->Get(vtkDataObject::FIELD_NAME())
    : nullptr;
  return name ? std::string(name) : std::string();
}

//------------------------------------------------------------------------------
std::string vtkSAMRHierarchyConverter::ArrayToConvert(
  vtkInformation* arrayInfo, vtkOverlappingAMR* amr, bool cellOnly)
{
  const std::string requested = RequestedArray(arrayInfo);
  // Nothing to choose from on input Convert rejects (it says why).
  if (!requested.empty() || !amr || !amr->GetAMRInfo() || amr->GetNumberOfLevels() == 0 ||
    amr->GetNumberOfDataSets(0) == 0)
  {
    return requested;
  }
  // The default: what SelectField picks without a name from a full conversion.
  const ArrayCensus census = TakeCensus(amr);
  const std::string cell = census.FirstOnEveryBlock(census.Cell);
  const std::array<bool, 3> flat = FlatAxes(amr);
  if (!cell.empty() || cellOnly || flat[0] || flat[1] || flat[2])
  {
    return cell;
  }
  return census.FirstOnEveryBlock(census.Point);
}

//------------------------------------------------------------------------------
std::string vtkSAMRHierarchyConverter::SelectField(vtkInformation* arrayInfo,
  const samrcxx::SamrHierarchy& hierarchy, bool cellOnly, bool* vertex)
{
  const rust::Vec<rust::String> names = hierarchy.field_names();
  auto has = [&names](const std::string& n) {
    for (const rust::String& f : names)
    {
      if (std::string(f) == n)
      {
        return true;
      }
    }
    return false;
  };
  const std::string name = RequestedArray(arrayInfo);
  if (!name.empty())
  {
    const int assoc = arrayInfo->Has(vtkDataObject::FIELD_ASSOCIATION())
      ? arrayInfo->Get(vtkDataObject::FIELD_ASSOCIATION())
      : vtkDataObject::FIELD_ASSOCIATION_POINTS_THEN_CELLS;
    for (const samrcxx::RejectedField& r : hierarchy.rejected_fields())
    {
      if (std::string(r.name) == name)
      {
        Fail("array '" + name + "' cannot be used: " + std::string(r.reason));
      }
    }
    if (!has(name))
    {
      Fail("unknown array '" + name +
        "': it is not a scalar array on every block of the input (available: " +
        [&names] {
          std::string all;
          for (const rust::String& f : names)
          {
            all += (all.empty() ? "" : ", ") + std::string(f);
          }
          return all.empty() ? std::string("none") : all;
        }() + ")");
    }
    const bool isVertex = hierarchy.field_is_vertex(rust::Str(name.data(), name.size()));
    if ((assoc == vtkDataObject::FIELD_ASSOCIATION_CELLS && isVertex) ||
      (assoc == vtkDataObject::FIELD_ASSOCIATION_POINTS && !isVertex))
    {
      Fail("array '" + name + "' is " + (isVertex ? "point" : "cell") + " data, not " +
        (isVertex ? "cell" : "point") + " data");
    }
    if (cellOnly && isVertex)
    {
      Fail("array '" + name + "' is point data; a cell array is needed");
    }
    if (vertex)
    {
      *vertex = isVertex;
    }
    return name;
  }
  for (const rust::String& f : names)
  {
    const bool isVertex = hierarchy.field_is_vertex(rust::Str(f.data(), f.size()));
    if (cellOnly && isVertex)
    {
      continue;
    }
    if (vertex)
    {
      *vertex = isVertex;
    }
    return std::string(f);
  }
  // The default array (ArrayToConvert) was the one converted and failed validation.
  const rust::Vec<samrcxx::RejectedField> rejected = hierarchy.rejected_fields();
  if (!rejected.empty())
  {
    Fail("array '" + std::string(rejected[0].name) + "' (the default) cannot be used: " +
      std::string(rejected[0].reason) + "; choose another with SetInputArrayToProcess");
  }
  if (vertex)
  {
    *vertex = false;
  }
  return std::string();
}
