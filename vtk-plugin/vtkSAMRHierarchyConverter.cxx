#include "vtkSAMRHierarchyConverter.h"

#include "vtkSAMRArraySelection.h" // the array census
#include "vtkSAMRParallel.h"

#include "vtkAMRBox.h"
#include "vtkAMRInformation.h"
#include "vtkAOSDataArrayTemplate.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkDataSetAttributes.h"
#include "vtkMultiProcessController.h"
#include "vtkObject.h"
#include "vtkOverlappingAMR.h"
#include "vtkPointData.h"
#include "vtkSmartPointer.h"
#include "vtkType.h"
#include "vtkUniformGrid.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <optional>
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

// What keeps an array read in place (set_samples_shared_*) alive: a reference to it.
class SharedArray final : public samrcxx::SharedArray
{
public:
  explicit SharedArray(vtkDataArray* a)
    : Array(a)
  {
  }

private:
  vtkSmartPointer<vtkDataArray> Array;
};

samrcxx::SampleTarget Target(std::size_t field, unsigned int level, unsigned int index,
  const std::array<std::int64_t, 3>& lo, const std::array<std::int64_t, 3>& hi)
{
  samrcxx::SampleTarget t;
  t.field = field;
  t.level = level;
  t.index = index;
  for (int a = 0; a < 3; ++a)
  {
    t.data_lo[a] = lo[a];
    t.data_hi[a] = hi[a];
  }
  return t;
}

// The bridge's setters of each sample type: copying, and reading in place.
template <typename T>
struct Setters;
template <>
struct Setters<float>
{
  static constexpr auto Copy = &samrcxx::Builder::set_samples_f32;
  static constexpr auto InPlace = &samrcxx::Builder::set_samples_shared_f32;
};
template <>
struct Setters<double>
{
  static constexpr auto Copy = &samrcxx::Builder::set_samples_f64;
  static constexpr auto InPlace = &samrcxx::Builder::set_samples_shared_f64;
};

// Hands `a` to Rust as T samples: read in place (`inPlace`) or copied from a contiguous T
// array, else converted value by value.
template <typename T>
void SetTyped(
  samrcxx::Builder& builder, const samrcxx::SampleTarget& t, vtkDataArray* a, bool inPlace)
{
  const rust::Slice<const std::int64_t> lo(t.data_lo.data(), 3);
  const rust::Slice<const std::int64_t> hi(t.data_hi.data(), 3);
  const auto n = static_cast<std::size_t>(a->GetNumberOfTuples());
  if (auto* typed = vtkAOSDataArrayTemplate<T>::FastDownCast(a))
  {
    if (inPlace)
    {
      (builder.*Setters<T>::InPlace)(t, typed->GetPointer(0), n, std::make_unique<SharedArray>(a));
    }
    else
    {
      (builder.*Setters<T>::Copy)(
        t.field, t.level, t.index, lo, hi, rust::Slice<const T>(typed->GetPointer(0), n));
    }
    return;
  }
  std::vector<T> v(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    v[i] = static_cast<T>(a->GetComponent(static_cast<vtkIdType>(i), 0));
  }
  (builder.*Setters<T>::Copy)(t.field, t.level, t.index, lo, hi, rust::Slice<const T>(v.data(), n));
}

// Hands one array to Rust without loss: float as float, every other numeric type as double.
void SetSamples(samrcxx::Builder& builder, std::size_t field, unsigned int level,
  unsigned int index, const std::array<std::int64_t, 3>& lo, const std::array<std::int64_t, 3>& hi,
  vtkDataArray* a, bool inPlace)
{
  const samrcxx::SampleTarget t = Target(field, level, index, lo, hi);
  if (a->GetDataType() == VTK_FLOAT)
  {
    SetTyped<float>(builder, t, a, inPlace);
  }
  else
  {
    SetTyped<double>(builder, t, a, inPlace);
  }
}

} // namespace


//------------------------------------------------------------------------------
rust::Box<samrcxx::SamrHierarchy> vtkSAMRHierarchyConverter::Convert(vtkOverlappingAMR* amr,
  std::vector<std::string>* warnings, std::vector<std::string>* notes, const std::string& only,
  bool inPlace)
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
  // Under MPI the other processes' blocks are null; the census (collective) comes first, so
  // that a failure below cannot leave the others waiting in it.
  vtkMultiProcessController* mp = vtkSAMRParallel::Controller();
  const vtkSAMRArraySelection::Census census = vtkSAMRArraySelection::TakeCensus(amr);
  if (!mp)
  {
    rust::Box<samrcxx::Builder> builder = Build(amr, census, nullptr, warn, note, only, inPlace);
    return Finish(builder->build(), warn);
  }
  std::string error;
  std::vector<bool> held;
  std::optional<rust::Box<samrcxx::Builder>> builder;
  try
  {
    builder = Build(amr, census, &held, warn, note, only, inPlace);
  }
  catch (const std::exception& e)
  {
    error = e.what();
  }
  vtkSAMRParallel::Agree(mp, error);
  std::vector<std::string> names;
  for (unsigned int l = 0; l < amr->GetNumberOfLevels(); ++l)
  {
    for (unsigned int i = 0; i < amr->GetNumberOfDataSets(l); ++i)
    {
      names.push_back(BlockName(l, i));
    }
  }
  const std::vector<std::uint32_t> holder = vtkSAMRParallel::Holders(mp, held, names);
  const char* balance = std::getenv("SAMRVIS_MPI_BALANCE");
  std::optional<rust::Box<samrcxx::SamrDistribution>> distribution;
  try
  {
    distribution = (*builder)->distribution(
      rust::Slice<const std::uint32_t>(holder.data(), holder.size()),
      static_cast<std::uint32_t>(mp->GetLocalProcessId()),
      static_cast<std::uint32_t>(mp->GetNumberOfProcesses()),
      balance && std::string(balance) == "1");
  }
  catch (const std::exception& e)
  {
    error = e.what();
  }
  vtkSAMRParallel::Agree(mp, error);
  samrcxx::SamrDistribution& d = **distribution;
  vtkSAMRParallel::Exchange(mp, d, **builder);
  if (std::getenv("SAMRVIS_MPI_REPORT"))
  {
    // For benchmarks (tools/bench_mpi.py): what the halo exchange moved.
    const samrcxx::ExchangeCounts n = d.exchange_counts();
    std::cerr << "samrvis: process " << mp->GetLocalProcessId() << " of "
              << mp->GetNumberOfProcesses() << ": " << n.local_cells << " cells output, "
              << n.cells_sent << " sent, " << n.cells_received << " received\n";
  }
  // The last step that can fail on one process alone: agreed, so that the processes stay
  // in step for whatever collective comes after the conversion.
  std::optional<rust::Box<samrcxx::SamrHierarchy>> part;
  try
  {
    part = (*builder)->build_part(d);
  }
  catch (const std::exception& e)
  {
    error = e.what();
  }
  vtkSAMRParallel::Agree(mp, error);
  // The array asked for, rejected on one process only (a NaN in a block outside the others'
  // halos), is unusable everywhere: every process fails with that process' reason, rather
  // than one process failing and the others outputting their parts. (Converting every
  // array, for the decomposition and its summary, only warns, as serially.)
  std::string rejected;
  for (const samrcxx::RejectedField& r : (*part)->rejected_fields())
  {
    rejected += "array '" + std::string(r.name) + "' skipped: " + std::string(r.reason) + "\n";
  }
  const std::vector<std::string> everyone = vtkSAMRParallel::AllGather(mp, rejected);
  if (!only.empty() &&
    std::any_of(everyone.begin(), everyone.end(),
      [&](const std::string& e) { return e != everyone.front(); }))
  {
    const auto culprit = static_cast<std::size_t>(
      std::find_if(everyone.begin(), everyone.end(), [](const std::string& e) { return !e.empty(); }) -
      everyone.begin());
    const std::string& theirs = everyone[culprit];
    Fail("process " + std::to_string(culprit) + ": " + theirs.substr(0, theirs.find('\n')) +
      " (there alone; so it is unusable on every process)");
  }
  return Finish(std::move(*part), warn);
}

//------------------------------------------------------------------------------
rust::Box<samrcxx::Builder> vtkSAMRHierarchyConverter::Build(vtkOverlappingAMR* amr,
  const vtkSAMRArraySelection::Census& census, std::vector<bool>* held,
  const std::function<void(const std::string&)>& warn,
  const std::function<void(const std::string&)>& note, const std::string& only, bool inPlace)
{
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
  // the ghost layers and the arrays come from the vtkUniformGrid. Distributed (`held`), a
  // block is null where another process holds it.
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
      if (held)
      {
        held->push_back(g != nullptr);
      }
      if (!g && !held)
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
    const auto grid = std::find_if(
      grids[l].begin(), grids[l].end(), [](vtkUniformGrid* g) { return g != nullptr; });
    if (info->HasSpacing(l))
    {
      amr->GetSpacing(l, spacing[l].data());
    }
    else if (grid != grids[l].end())
    {
      (*grid)->GetSpacing(spacing[l].data());
    }
    else
    {
      Fail("level " + std::to_string(l) +
        " has no spacing in the AMR meta data and no block on this process to take it from");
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
      // 0 is "not set" (the ratio then follows from the spacings); a negative one is corrupt.
      const int r = hasRatios ? amr->GetRefinementRatio(l - 1) : 0;
      if (r < 0)
      {
        Fail("level " + std::to_string(l - 1) + " has the refinement ratio " + std::to_string(r) +
          " (it must be a positive integer)");
      }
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
  // SelectField's error lists what there is). The census counts every process' blocks.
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
      if (!g)
      {
        continue; // another process'
      }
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
        SetSamples(*builder, f.Id, l, i, lo, hi, a, inPlace);
      }
    }
  }

  return builder;
}

//------------------------------------------------------------------------------
rust::Box<samrcxx::SamrHierarchy> vtkSAMRHierarchyConverter::Finish(
  rust::Box<samrcxx::SamrHierarchy> hierarchy, const std::function<void(const std::string&)>& warn)
{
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
  vtkObject* reporter, vtkOverlappingAMR* amr, const std::string& only, bool inPlace)
{
  std::vector<std::string> warnings;
  rust::Box<samrcxx::SamrHierarchy> hierarchy = Convert(amr, &warnings, nullptr, only, inPlace);
  for (const std::string& w : warnings)
  {
    vtkWarningWithObjectMacro(reporter, << w);
  }
  return hierarchy;
}

//------------------------------------------------------------------------------
std::array<bool, 3> vtkSAMRHierarchyConverter::FlatAxes(vtkOverlappingAMR* amr)
{
  const vtkAMRBox& b = amr->GetAMRBox(0, 0);
  std::array<bool, 3> flat{};
  for (int a = 0; a < 3; ++a)
  {
    flat[a] = b.GetHiCorner()[a] == b.GetLoCorner()[a] - 1;
  }
  return flat;
}


//------------------------------------------------------------------------------
void vtkSAMRHierarchyConverter::DomainBounds(vtkOverlappingAMR* amr, double bounds[6])
{
  vtkAMRInformation* info = amr->GetAMRInfo();
  if (!info || !info->HasSpacing(0) || amr->GetNumberOfLevels() == 0)
  {
    amr->GetBounds(bounds); // no meta data to do better with
    return;
  }
  const double* origin = amr->GetOrigin();
  double h[3];
  amr->GetSpacing(0, h);
  for (int a = 0; a < 3; ++a)
  {
    bounds[2 * a] = VTK_DOUBLE_MAX;
    bounds[2 * a + 1] = -VTK_DOUBLE_MAX;
  }
  for (unsigned int i = 0; i < amr->GetNumberOfDataSets(0); ++i)
  {
    const vtkAMRBox& box = amr->GetAMRBox(0, i);
    for (int a = 0; a < 3; ++a)
    {
      const int lo = box.GetLoCorner()[a];
      const int hi = std::max(box.GetHiCorner()[a] + 1, lo); // flat: lo = hi + 1
      bounds[2 * a] = std::min(bounds[2 * a], origin[a] + h[a] * lo);
      bounds[2 * a + 1] = std::max(bounds[2 * a + 1], origin[a] + h[a] * hi);
    }
  }
}
