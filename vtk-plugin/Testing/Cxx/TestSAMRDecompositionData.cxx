// vtkSAMRDecomposition on the real data sets of SAMRVIS_DATA_DIR, read by VTK 9.1's own
// readers. Argument: enzo | amrex | chombo | synthetic. Skips (return code 125) when the
// data set is missing.

#include "vtkSAMRDecomposition.h"

#include "SAMRTestUtilities.h"

#include "vtkAlgorithm.h"
#include "vtkNew.h"
#include "vtkOverlappingAMR.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"

#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

int TestSAMRDecompositionData(int argc, char* argv[])
{
  vtkSmartPointer<vtkAlgorithm> reader;
  std::string path, array;
  std::vector<std::string> arrays; // arrays that must reach the samr core
  const int status = samrtest::OpenFromArguments(
    argc, argv, "TestSAMRDecompositionData", reader, path, array, &arrays);
  if (status >= 0)
  {
    return status;
  }
  vtkOverlappingAMR* amr = vtkOverlappingAMR::SafeDownCast(reader->GetOutputDataObject(0));
  if (!amr || amr->GetNumberOfLevels() == 0)
  {
    std::cerr << "FAILED: " << path << ": the reader produced no vtkOverlappingAMR" << std::endl;
    return EXIT_FAILURE;
  }

  int failures = 0;
  vtkNew<vtkSAMRDecomposition> filter;
  filter->SetInputConnection(reader->GetOutputPort());

  // All levels, leaves only: an exact cover of the domain.
  std::string error;
  if (!samrtest::Execute(filter, error))
  {
    std::cerr << "FAILED: " << path << ": filter failed: " << error << std::endl;
    return EXIT_FAILURE;
  }
  int nb = 0;
  std::string why = samrtest::CheckDecomposition(filter->GetOutput(), amr, true, -1, &nb);
  const std::string summary = filter->GetSummary();
  std::cout << path << ": " << amr->GetNumberOfLevels() << " levels, "
            << amr->GetTotalNumberOfBlocks() << " blocks, " << nb << " kd leaf blocks\n"
            << summary;
  if (!why.empty())
  {
    std::cerr << "FAILED: all levels: " << why << std::endl;
    ++failures;
  }
  for (const std::string& a : arrays)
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
    if (!samrtest::Execute(filter, error))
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
  if (!samrtest::Execute(filter, error))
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
