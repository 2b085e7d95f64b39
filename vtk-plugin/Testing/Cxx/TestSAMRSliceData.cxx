// vtkSAMRSlice on the real data sets of SAMRVIS_DATA_DIR. Argument: enzo | amrex | chombo |
// synthetic. Axis-aligned slices through the domain centre cover the domain's cross-section
// exactly (the domains are boxes), the arrays have one value per polygon, and a zero normal
// is an error, not a crash. Skips (return code 125) when the data set is missing.

#include "vtkSAMRSlice.h"

#include "SAMRTestUtilities.h"

#include "vtkAlgorithm.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkDataObject.h"
#include "vtkNew.h"
#include "vtkOverlappingAMR.h"
#include "vtkPolyData.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <string>

int TestSAMRSliceData(int argc, char* argv[])
{
  vtkSmartPointer<vtkAlgorithm> reader;
  std::string path, array;
  const int status = samrtest::OpenFromArguments(argc, argv, "TestSAMRSliceData", reader, path, array);
  if (status >= 0)
  {
    return status;
  }
  vtkOverlappingAMR* amr = vtkOverlappingAMR::SafeDownCast(reader->GetOutputDataObject(0));
  if (!amr || amr->GetNumberOfLevels() < 2)
  {
    std::cerr << "FAILED: " << path << ": no multi-level vtkOverlappingAMR" << std::endl;
    return EXIT_FAILURE;
  }
  double b[6];
  samrtest::DomainBounds(amr, b);
  const double boxVolume = (b[1] - b[0]) * (b[3] - b[2]) * (b[5] - b[4]);
  if (std::abs(boxVolume - samrtest::DomainVolume(amr)) > 1e-9 * boxVolume)
  {
    std::cerr << "FAILED: " << path << ": the domain is not a box" << std::endl;
    return EXIT_FAILURE;
  }

  int failures = 0;
  vtkNew<vtkSAMRSlice> slice;
  slice->SetInputConnection(reader->GetOutputPort());
  slice->SetInputArrayToProcess(0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_CELLS, array.c_str());
  std::string error;
  for (int axis = 0; axis < 3; ++axis)
  {
    double n[3] = { 0, 0, 0 };
    n[axis] = 1;
    slice->SetNormal(n);
    if (!samrtest::Execute(slice, error))
    {
      std::cerr << "FAILED: axis " << axis << ": " << error << std::endl;
      ++failures;
      continue;
    }
    vtkPolyData* pd = slice->GetOutput();
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    const double expected = (b[2 * u + 1] - b[2 * u]) * (b[2 * v + 1] - b[2 * v]);
    const double area = samrtest::PolygonArea(pd);
    std::cout << path << ": axis " << axis << ": " << pd->GetNumberOfCells() << " polygons, area "
              << area << " (expected " << expected << ")" << std::endl;
    if (std::abs(area - expected) > 1e-9 * expected)
    {
      std::cerr << "FAILED: axis " << axis << ": area " << area << " != " << expected << std::endl;
      ++failures;
    }
    vtkDataArray* level = pd->GetCellData()->GetArray("level");
    vtkDataArray* values = pd->GetCellData()->GetArray(array.c_str());
    if (!level || !values || level->GetNumberOfTuples() != pd->GetNumberOfCells() ||
      values->GetNumberOfTuples() != pd->GetNumberOfCells())
    {
      std::cerr << "FAILED: axis " << axis << ": missing or short cell arrays" << std::endl;
      ++failures;
    }
  }

  // An origin set places the plane there (UseDomainCentre is on by default); switching
  // UseDomainCentre back on returns to the centre.
  {
    const double z = b[4] + 0.3 * (b[5] - b[4]);
    const double centre = 0.5 * (b[4] + b[5]);
    slice->SetNormal(0, 0, 1);
    slice->SetOrigin(b[0], b[2], z);
    for (const double want : { z, centre })
    {
      if (want == centre)
      {
        slice->UseDomainCentreOn();
      }
      if (!samrtest::Execute(slice, error))
      {
        std::cerr << "FAILED: plane at z = " << want << ": " << error << std::endl;
        ++failures;
        continue;
      }
      vtkPolyData* pd = slice->GetOutput();
      double worst = pd->GetNumberOfPoints() == 0 ? 1.0 : 0.0;
      for (vtkIdType p = 0; p < pd->GetNumberOfPoints(); ++p)
      {
        worst = std::max(worst, std::abs(pd->GetPoint(p)[2] - want));
      }
      // Some readers keep the AMR bounds (and so the domain centre) in float precision.
      if (worst > 1e-6 * (b[5] - b[4]))
      {
        std::cerr << "FAILED: the plane asked at z = " << want << " is off by " << worst
                  << " (UseDomainCentre " << slice->GetUseDomainCentre() << ")" << std::endl;
        ++failures;
      }
    }
  }

  slice->SetNormal(0, 0, 0);
  if (samrtest::Execute(slice, error) || error.empty() || slice->GetOutput()->GetNumberOfCells() != 0)
  {
    std::cerr << "FAILED: a zero normal was accepted" << std::endl;
    ++failures;
  }
  return failures ? EXIT_FAILURE : EXIT_SUCCESS;
}
