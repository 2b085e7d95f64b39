// vtkSAMRDecomposition on the real data sets of SAMRVIS_DATA_DIR, read by VTK 9.1's own
// readers. Argument: enzo | amrex | chombo | synthetic. Skips (return code 125) when the
// data set is missing.

#include "vtkSAMRDecomposition.h"

#include "SAMRTestUtilities.h"

#include "vtkAMREnzoReader.h"
#include "vtkAMReXGridReader.h"
#include "vtkAlgorithm.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkDataArraySelection.h"
#include "vtkExecutive.h"
#include "vtkNew.h"
#include "vtkOverlappingAMR.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkTestErrorObserver.h"
#include "vtkXMLUniformGridAMRReader.h"
#include <vtksys/SystemTools.hxx>

#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

namespace
{
constexpr int SkipReturnCode = 125; // VTK_SKIP_RETURN_CODE

struct DataSet
{
  std::string Path;
  std::vector<std::string> Arrays; // arrays that must reach the samr core
  vtkSmartPointer<vtkAlgorithm> Reader;
};

bool MakeReader(const std::string& which, const std::string& dir, DataSet& d)
{
  if (which == "enzo")
  {
    d.Path = dir + "/enzo_moving7/DD0010/moving7_0010.hierarchy";
    d.Arrays = { "Density", "Temperature", "x-velocity" };
    if (!vtksys::SystemTools::FileExists(d.Path))
    {
      return true;
    }
    vtkNew<vtkAMREnzoReader> r;
    r->SetFileName(d.Path.c_str());
    r->SetMaxLevel(100);
    r->UpdateInformation();
    r->GetCellDataArraySelection()->EnableAllArrays();
    d.Reader = r;
  }
  else if (which == "amrex")
  {
    d.Path = dir + "/amrex_advection_amrcore_3d/plt00000";
    d.Arrays = { "phi" };
    if (!vtksys::SystemTools::FileExists(d.Path + "/Header"))
    {
      return true;
    }
    vtkNew<vtkAMReXGridReader> r;
    r->SetFileName(d.Path.c_str());
    r->SetMaxLevel(100);
    r->UpdateInformation();
    r->GetCellDataArraySelection()->EnableAllArrays();
    d.Reader = r;
  }
  else if (which == "chombo" || which == "synthetic")
  {
    d.Path = which == "chombo"
      ? dir + "/chombo3d/chombo3d_v1.1.vthb"
      : dir + "/vtk_hierarchicalbox_synthetic/HierarchicalBoxDataset.v1.1.vthb";
    d.Arrays = which == "chombo" ? std::vector<std::string>{ "phi" }
                                 : std::vector<std::string>{ "TestX", "Fractal Volume Fraction" };
    if (!vtksys::SystemTools::FileExists(d.Path))
    {
      return true;
    }
    vtkNew<vtkXMLUniformGridAMRReader> r;
    r->SetFileName(d.Path.c_str());
    r->SetMaximumLevelsToReadByDefault(0);
    d.Reader = r;
  }
  else
  {
    return false;
  }
  return true;
}

bool Execute(vtkSAMRDecomposition* filter, std::string& error)
{
  vtkNew<vtkTest::ErrorObserver> filterErrors;
  vtkNew<vtkTest::ErrorObserver> executiveErrors;
  filter->AddObserver(vtkCommand::ErrorEvent, filterErrors);
  filter->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, executiveErrors);
  const bool ok = filter->GetExecutive()->Update() != 0 && !filterErrors->GetError();
  error = filterErrors->GetErrorMessage() + executiveErrors->GetErrorMessage();
  filter->RemoveObservers(vtkCommand::ErrorEvent);
  filter->GetExecutive()->RemoveObservers(vtkCommand::ErrorEvent);
  return ok;
}

} // namespace

int TestSAMRDecompositionData(int argc, char* argv[])
{
  if (argc < 2)
  {
    std::cerr << "usage: TestSAMRDecompositionData enzo|amrex|chombo|synthetic" << std::endl;
    return EXIT_FAILURE;
  }
  const std::string which = argv[1];
  const std::string dir = SAMRVIS_DATA_DIR;
  if (!vtksys::SystemTools::FileIsDirectory(dir))
  {
    std::cout << "data folder " << dir << " is missing: skipping" << std::endl;
    return SkipReturnCode;
  }
  DataSet d;
  if (!MakeReader(which, dir, d))
  {
    std::cerr << "unknown data set '" << which << "'" << std::endl;
    return EXIT_FAILURE;
  }
  if (!d.Reader)
  {
    std::cout << "data set " << d.Path << " is missing: skipping" << std::endl;
    return SkipReturnCode;
  }

  d.Reader->Update();
  vtkOverlappingAMR* amr = vtkOverlappingAMR::SafeDownCast(d.Reader->GetOutputDataObject(0));
  if (!amr || amr->GetNumberOfLevels() == 0)
  {
    std::cerr << "FAILED: " << d.Path << ": the reader produced no vtkOverlappingAMR" << std::endl;
    return EXIT_FAILURE;
  }

  int failures = 0;
  vtkNew<vtkSAMRDecomposition> filter;
  filter->SetInputConnection(d.Reader->GetOutputPort());

  // All levels, leaves only: an exact cover of the domain.
  std::string error;
  if (!Execute(filter, error))
  {
    std::cerr << "FAILED: " << d.Path << ": filter failed: " << error << std::endl;
    return EXIT_FAILURE;
  }
  int nb = 0;
  std::string why = samrtest::CheckDecomposition(filter->GetOutput(), amr, true, -1, &nb);
  const std::string summary = filter->GetSummary();
  std::cout << d.Path << ": " << amr->GetNumberOfLevels() << " levels, "
            << amr->GetTotalNumberOfBlocks() << " blocks, " << nb << " kd leaf blocks\n"
            << summary;
  if (!why.empty())
  {
    std::cerr << "FAILED: all levels: " << why << std::endl;
    ++failures;
  }
  for (const std::string& a : d.Arrays)
  {
    if (summary.find("array " + a + " (cell)") == std::string::npos)
    {
      std::cerr << "FAILED: array '" << a << "' did not reach the samr core" << std::endl;
      ++failures;
    }
  }

  // Each cut of the tree (MaxLevel = 0 .. finest - 1) covers the domain as well.
  for (int maxLevel = 0; maxLevel + 1 < static_cast<int>(amr->GetNumberOfLevels()); ++maxLevel)
  {
    filter->SetMaxLevel(maxLevel);
    if (!Execute(filter, error))
    {
      std::cerr << "FAILED: MaxLevel " << maxLevel << ": filter failed: " << error << std::endl;
      ++failures;
      continue;
    }
    why = samrtest::CheckDecomposition(filter->GetOutput(), amr, true, maxLevel);
    if (!why.empty())
    {
      std::cerr << "FAILED: MaxLevel " << maxLevel << ": " << why << std::endl;
      ++failures;
    }
  }

  // With refined blocks: more blocks, consistent arrays.
  filter->SetMaxLevel(-1);
  filter->LeavesOnlyOff();
  if (!Execute(filter, error))
  {
    std::cerr << "FAILED: LeavesOnly off: filter failed: " << error << std::endl;
    ++failures;
  }
  else
  {
    int all = 0;
    why = samrtest::CheckDecomposition(filter->GetOutput(), amr, false, -1, &all);
    if (why.empty() && amr->GetNumberOfLevels() > 1 && all <= nb)
    {
      why = "no refined blocks beside the leaves";
    }
    if (!why.empty())
    {
      std::cerr << "FAILED: LeavesOnly off: " << why << std::endl;
      ++failures;
    }
  }

  return failures ? EXIT_FAILURE : EXIT_SUCCESS;
}
