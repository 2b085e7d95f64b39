// vtkSAMRDecomposition on hand-built vtkOverlappingAMR inputs: a valid 2-level hierarchy
// (exact cover by the leaf blocks, arrays, options) and malformed ones, which must make
// the filter fail with an error naming the problem, without crashing the process.

#include "vtkSAMRDecomposition.h"

#include "SAMRTestUtilities.h"

#include "vtkAMRBox.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkDataSetAttributes.h"
#include "vtkDoubleArray.h"
#include "vtkExecutive.h"
#include "vtkFloatArray.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkOverlappingAMR.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkStructuredData.h"
#include "vtkTestErrorObserver.h"
#include "vtkUniformGrid.h"
#include "vtkUnsignedCharArray.h"

#include <array>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace
{

struct Spec
{
  double Origin[3] = { 1.0, 2.0, 3.0 };
  double H0[3] = { 0.5, 0.5, 0.5 };
  int Ratio = 2;
  bool SetRatios = true;
  int StoredRatio = 0; // if not 0, the ratio stored in the AMR meta data instead of Ratio
  // Per level, the blocks' inclusive cell boxes: lo x, y, z, hi x, y, z.
  std::vector<std::vector<std::array<int, 6>>> Boxes;
  int GhostLevel = -1, GhostBlock = -1; // this block's grid carries one ghost layer
  int ShortLevel = -1, ShortBlock = -1; // this block's 'density' array is one value short
  int NullLevel = -1, NullBlock = -1;   // this block has no grid
};

Spec ValidSpec()
{
  Spec s;
  s.Boxes = {
    { { 0, 0, 0, 7, 7, 7 } },
    { { 4, 4, 4, 7, 7, 7 }, { 8, 4, 4, 11, 9, 7 } },
  };
  return s;
}

vtkSmartPointer<vtkOverlappingAMR> MakeAMR(const Spec& s)
{
  auto amr = vtkSmartPointer<vtkOverlappingAMR>::New();
  std::vector<int> blocksPerLevel;
  for (const auto& level : s.Boxes)
  {
    blocksPerLevel.push_back(static_cast<int>(level.size()));
  }
  amr->Initialize(static_cast<int>(s.Boxes.size()), blocksPerLevel.data());
  amr->SetOrigin(s.Origin);
  amr->SetGridDescription(VTK_XYZ_GRID);

  double h[3] = { s.H0[0], s.H0[1], s.H0[2] };
  for (unsigned int l = 0; l < s.Boxes.size(); ++l)
  {
    if (l > 0)
    {
      for (double& v : h)
      {
        v /= s.Ratio;
      }
    }
    amr->SetSpacing(l, h);
    if (s.SetRatios)
    {
      amr->SetRefinementRatio(l, s.StoredRatio ? s.StoredRatio : s.Ratio);
    }
    for (unsigned int i = 0; i < s.Boxes[l].size(); ++i)
    {
      const auto& b = s.Boxes[l][i];
      const int lo[3] = { b[0], b[1], b[2] };
      const int hi[3] = { b[3], b[4], b[5] };
      amr->SetAMRBox(l, i, vtkAMRBox(lo, hi));
      if (static_cast<int>(l) == s.NullLevel && static_cast<int>(i) == s.NullBlock)
      {
        continue;
      }

      const int ghost = static_cast<int>(l) == s.GhostLevel && static_cast<int>(i) == s.GhostBlock;
      vtkNew<vtkUniformGrid> grid;
      double go[3];
      int dims[3];
      for (int a = 0; a < 3; ++a)
      {
        go[a] = s.Origin[a] + h[a] * (lo[a] - ghost);
        dims[a] = hi[a] - lo[a] + 2 + 2 * ghost;
      }
      grid->SetOrigin(go);
      grid->SetSpacing(h);
      grid->SetDimensions(dims);
      const vtkIdType nc = grid->GetNumberOfCells();
      const vtkIdType np = grid->GetNumberOfPoints();
      const int cdims[3] = { dims[0] - 1, dims[1] - 1, dims[2] - 1 };

      vtkNew<vtkDoubleArray> density;
      density->SetName("density");
      const vtkIdType nd =
        (static_cast<int>(l) == s.ShortLevel && static_cast<int>(i) == s.ShortBlock) ? nc - 1 : nc;
      density->SetNumberOfValues(nd);
      vtkNew<vtkIntArray> count;
      count->SetName("count");
      count->SetNumberOfValues(nc);
      vtkNew<vtkDoubleArray> velocity;
      velocity->SetName("velocity");
      velocity->SetNumberOfComponents(3);
      velocity->SetNumberOfTuples(nc);
      vtkNew<vtkUnsignedCharArray> ghosts;
      ghosts->SetName(vtkDataSetAttributes::GhostArrayName());
      ghosts->SetNumberOfValues(nc);
      for (vtkIdType c = 0; c < nc; ++c)
      {
        int ijk[3];
        vtkStructuredData::ComputeCellStructuredCoords(c, dims, ijk); // point dims
        double x[3];
        for (int a = 0; a < 3; ++a)
        {
          x[a] = go[a] + h[a] * (ijk[a] + 0.5);
        }
        bool isGhost = false;
        for (int a = 0; a < 3; ++a)
        {
          isGhost = isGhost || (ghost && (ijk[a] == 0 || ijk[a] == cdims[a] - 1));
        }
        if (c < nd)
        {
          // Ghost cells hold a value far outside the field's range: they must be stripped.
          density->SetValue(c, isGhost ? 1e6 : x[0] + 2 * x[1] + 3 * x[2]);
        }
        count->SetValue(c, static_cast<int>(l * 1000 + c));
        velocity->SetTuple3(c, x[0], x[1], x[2]);
        ghosts->SetValue(c, isGhost ? vtkDataSetAttributes::DUPLICATECELL : 0);
      }
      vtkNew<vtkFloatArray> temperature;
      temperature->SetName("temperature");
      temperature->SetNumberOfValues(np);
      for (vtkIdType p = 0; p < np; ++p)
      {
        double x[3];
        grid->GetPoint(p, x);
        temperature->SetValue(p, static_cast<float>(x[0] * x[1] - x[2]));
      }
      grid->GetCellData()->AddArray(density);
      grid->GetCellData()->AddArray(count);
      grid->GetCellData()->AddArray(velocity);
      grid->GetCellData()->AddArray(ghosts);
      grid->GetPointData()->AddArray(temperature);
      amr->SetDataSet(l, i, grid);
    }
  }
  return amr;
}

struct Run
{
  bool Ok = false;
  std::string Error;
  int NumBlocks = 0;
};

// Runs the filter with error observers on the filter and its executive (so that errors
// are caught, not printed).
Run Execute(vtkSAMRDecomposition* filter, vtkOverlappingAMR* amr)
{
  vtkNew<vtkTest::ErrorObserver> filterErrors;
  vtkNew<vtkTest::ErrorObserver> executiveErrors;
  const unsigned long t1 = filter->AddObserver(vtkCommand::ErrorEvent, filterErrors);
  const unsigned long t2 =
    filter->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, executiveErrors);
  filter->SetInputData(amr);
  Run r;
  r.Ok = filter->GetExecutive()->Update() != 0 && !filterErrors->GetError();
  r.Error = filterErrors->GetErrorMessage();
  r.NumBlocks = static_cast<int>(filter->GetOutput()->GetNumberOfCells() / 6);
  filter->RemoveObserver(t1);
  filter->GetExecutive()->RemoveObserver(t2);
  return r;
}

int Fail(const std::string& what)
{
  std::cerr << "FAILED: " << what << std::endl;
  return 1;
}

int CheckValid(const char* name, const Spec& spec, std::string* summaryOut = nullptr)
{
  vtkSmartPointer<vtkOverlappingAMR> amr = MakeAMR(spec);
  vtkNew<vtkSAMRDecomposition> filter;
  Run r = Execute(filter, amr);
  if (!r.Ok)
  {
    return Fail(std::string(name) + ": filter failed: " + r.Error);
  }
  int nb = 0;
  std::string why = samrtest::CheckDecomposition(filter->GetOutput(), amr, true, -1, &nb);
  if (!why.empty())
  {
    return Fail(std::string(name) + ": " + why);
  }
  if (nb <= 0)
  {
    return Fail(std::string(name) + ": no blocks");
  }
  const std::string summary = filter->GetSummary();
  std::cout << name << ": " << nb << " leaf blocks\n" << summary;
  if (summaryOut)
  {
    *summaryOut = summary;
  }
  std::ostringstream printed;
  filter->Print(printed);
  if (printed.str().find("LeavesOnly: On") == std::string::npos)
  {
    return Fail(std::string(name) + ": PrintSelf lacks the options");
  }
  // The vector array is listed as skipped (with why), never as an array the core holds.
  for (const char* want : { "array density (cell)", "array count (cell)", "array temperature (point)",
         "array 'velocity' skipped: 3 components" })
  {
    if (summary.find(want) == std::string::npos)
    {
      return Fail(std::string(name) + ": summary lacks '" + want + "'");
    }
  }
  for (const char* unwanted : { "array velocity (", "vtkGhostType" })
  {
    if (summary.find(unwanted) != std::string::npos)
    {
      return Fail(std::string(name) + ": summary should not mention '" + unwanted + "'");
    }
  }
  return 0;
}

int CheckMalformed(const char* name, vtkOverlappingAMR* amr, const std::vector<std::string>& expected)
{
  vtkNew<vtkSAMRDecomposition> filter;
  Run r = Execute(filter, amr);
  if (r.Ok)
  {
    return Fail(std::string(name) + ": the filter accepted a malformed input");
  }
  if (r.Error.empty())
  {
    return Fail(std::string(name) + ": the filter failed without reporting an error");
  }
  for (const std::string& e : expected)
  {
    if (r.Error.find(e) == std::string::npos)
    {
      return Fail(std::string(name) + ": error lacks '" + e + "': " + r.Error);
    }
  }
  if (r.NumBlocks != 0 || std::string(filter->GetSummary()) != "")
  {
    return Fail(std::string(name) + ": a failed run left output behind");
  }
  // Print the message itself, not the "ERROR: In file, line" header (ctest's fail regex).
  std::string message = r.Error.substr(0, r.Error.find_last_not_of('\n') + 1);
  message = message.substr(message.find_last_of('\n') + 1);
  std::cout << name << ": rejected as expected: " << message << "\n";

  // The same filter recovers on a valid input.
  vtkSmartPointer<vtkOverlappingAMR> good = MakeAMR(ValidSpec());
  r = Execute(filter, good);
  if (!r.Ok || r.NumBlocks == 0)
  {
    return Fail(std::string(name) + ": the filter did not recover on a valid input: " + r.Error);
  }
  return 0;
}

} // namespace

int TestSAMRDecomposition(int, char*[])
{
  int failures = 0;

  std::string validSummary, ghostSummary;
  failures += CheckValid("valid", ValidSpec(), &validSummary);
  {
    Spec s = ValidSpec();
    s.SetRatios = false; // the ratio is derived from the spacings
    failures += CheckValid("valid, no ratio meta data", s);
  }
  {
    Spec s = ValidSpec();
    s.GhostLevel = 1;
    s.GhostBlock = 0;
    failures += CheckValid("valid, ghost layer on level 1 block 0", s, &ghostSummary);
    // Once the ghost layer (density 1e6) is stripped, the range of 'density' is the one of
    // the input without ghosts.
    auto densityLine = [](const std::string& text) {
      const std::size_t at = text.find("array density");
      return at == std::string::npos ? std::string() : text.substr(at, text.find('\n', at) - at);
    };
    if (densityLine(validSummary).empty() || densityLine(validSummary) != densityLine(ghostSummary))
    {
      failures += Fail("ghost layer not stripped: '" + densityLine(ghostSummary) + "' vs '" +
        densityLine(validSummary) + "'");
    }
  }
  {
    Spec s = ValidSpec();
    s.Boxes.push_back({ { 16, 8, 8, 19, 11, 11 } }); // level 2 inside level-1 block 1
    failures += CheckValid("valid, 3 levels", s);
  }

  // Options: MaxLevel = 0 gives the level-0 cut, still a cover of the domain; LeavesOnly
  // off adds the refined blocks.
  {
    vtkSmartPointer<vtkOverlappingAMR> amr = MakeAMR(ValidSpec());
    vtkNew<vtkSAMRDecomposition> filter;
    filter->SetMaxLevel(0);
    Run r = Execute(filter, amr);
    int nb = 0;
    std::string why = r.Ok ? samrtest::CheckDecomposition(filter->GetOutput(), amr, true, 0, &nb)
                           : "filter failed: " + r.Error;
    vtkDataArray* level = filter->GetOutput()->GetCellData()->GetArray("level");
    if (why.empty() && level && level->GetRange()[1] != 0)
    {
      why = "blocks above MaxLevel";
    }
    if (!why.empty())
    {
      failures += Fail("MaxLevel 0: " + why);
    }

    filter->SetMaxLevel(-1);
    r = Execute(filter, amr);
    const int leaves = r.NumBlocks;
    filter->LeavesOnlyOff();
    r = Execute(filter, amr);
    why = r.Ok ? samrtest::CheckDecomposition(filter->GetOutput(), amr, false, -1, &nb)
               : "filter failed: " + r.Error;
    vtkDataArray* refined = filter->GetOutput()->GetCellData()->GetArray("refined");
    if (why.empty() && (nb <= leaves || !refined || refined->GetRange()[1] != 1))
    {
      why = "expected refined blocks beside the leaves";
    }
    if (!why.empty())
    {
      failures += Fail("LeavesOnly off: " + why);
    }
    std::cout << "LeavesOnly off: " << nb << " blocks (" << leaves << " leaves)\n";
  }

  // Malformed inputs.
  {
    Spec s = ValidSpec();
    s.Boxes[1] = { { 4, 4, 4, 7, 7, 7 }, { 6, 4, 4, 9, 7, 7 } };
    failures += CheckMalformed("overlapping patches on level 1", MakeAMR(s), { "level 1", "overlap" });
  }
  {
    Spec s = ValidSpec();
    s.ShortLevel = 1;
    s.ShortBlock = 1;
    // One bad array is left out with its reason; the decomposition does not need it.
    vtkSmartPointer<vtkOverlappingAMR> amr = MakeAMR(s);
    vtkNew<vtkSAMRDecomposition> filter;
    vtkNew<vtkTest::ErrorObserver> warnings;
    filter->AddObserver(vtkCommand::WarningEvent, warnings);
    Run r = Execute(filter, amr);
    const std::string summary = filter->GetSummary();
    const std::string warning = warnings->GetWarningMessage();
    if (!r.Ok || r.NumBlocks == 0)
    {
      failures += Fail("array of wrong length: the filter failed: " + r.Error);
    }
    else if (summary.find("array density rejected") == std::string::npos ||
      summary.find("length") == std::string::npos)
    {
      failures += Fail("array of wrong length: the summary does not name it: " + summary);
    }
    else if (warning.find("'density' skipped") == std::string::npos ||
      warning.find("level 1, patch 1") == std::string::npos)
    {
      failures += Fail("array of wrong length: no warning names it: " + warning);
    }
  }
  {
    Spec s = ValidSpec();
    s.Boxes[1] = { { 4, 4, 4, 7, 7, 7 }, { 14, 4, 4, 17, 7, 7 } };
    failures += CheckMalformed("patch outside its parent level", MakeAMR(s), { "level 1" });
  }
  {
    Spec s = ValidSpec();
    s.NullLevel = 1;
    s.NullBlock = 1;
    failures += CheckMalformed("block without data set", MakeAMR(s), { "level 1 block 1 has no data set" });
  }
  {
    Spec s = ValidSpec();
    s.StoredRatio = -2;
    failures +=
      CheckMalformed("negative refinement ratio", MakeAMR(s), { "refinement ratio -2", "positive" });
  }
  {
    vtkNew<vtkOverlappingAMR> empty;
    failures += CheckMalformed("empty input", empty, { "empty AMR input" });
  }

  if (failures)
  {
    std::cerr << failures << " check(s) failed" << std::endl;
    return EXIT_FAILURE;
  }
  return EXIT_SUCCESS;
}
