// vtkSAMRContour on the real data sets of SAMRVIS_DATA_DIR. Argument: enzo | amrex | chombo |
// synthetic. At the median of the cell array, cell-face (Faces) and resampled (Smooth)
// surfaces, and the surface of the vtkSAMRCellToPoint point data, are watertight after
// merging coincident points: every edge is used by exactly two triangles with opposite
// directions (consistent orientation), except edges on the domain boundary, used once; no
// triangle is degenerate. Skips (return code 125) when the data set is missing.

#include "vtkSAMRCellToPoint.h"
#include "vtkSAMRContour.h"

#include "SAMRTestUtilities.h"

#include "vtkAlgorithm.h"
#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkDataObject.h"
#include "vtkNew.h"
#include "vtkOverlappingAMR.h"
#include "vtkPolyData.h"
#include "vtkUniformGrid.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace
{
double Median(vtkOverlappingAMR* amr, const std::string& name)
{
  std::vector<double> v;
  for (unsigned int l = 0; l < amr->GetNumberOfLevels(); ++l)
  {
    for (unsigned int i = 0; i < amr->GetNumberOfDataSets(l); ++i)
    {
      vtkUniformGrid* g = amr->GetDataSet(l, i);
      vtkDataArray* a = g ? g->GetCellData()->GetArray(name.c_str()) : nullptr;
      for (vtkIdType k = 0; a && k < a->GetNumberOfTuples(); ++k)
      {
        v.push_back(a->GetComponent(k, 0));
      }
    }
  }
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// "" or why `pd` is not a closed, consistently oriented triangle mesh inside `b`.
std::string CheckWatertight(vtkPolyData* pd, const double b[6])
{
  if (pd->GetNumberOfCells() == 0)
  {
    return "no triangles";
  }
  const double tol = 1e-9 * std::max({ b[1] - b[0], b[3] - b[2], b[5] - b[4] });
  // Merge exactly coincident points.
  std::map<std::array<double, 3>, vtkIdType> ids;
  std::vector<vtkIdType> merged(pd->GetNumberOfPoints());
  std::vector<bool> onBoundary(pd->GetNumberOfPoints());
  for (vtkIdType p = 0; p < pd->GetNumberOfPoints(); ++p)
  {
    std::array<double, 3> x;
    pd->GetPoint(p, x.data());
    merged[p] = ids.emplace(x, static_cast<vtkIdType>(ids.size())).first->second;
    bool on = false;
    for (int a = 0; a < 3; ++a)
    {
      on = on || std::abs(x[a] - b[2 * a]) < tol || std::abs(x[a] - b[2 * a + 1]) < tol;
    }
    onBoundary[p] = on;
  }
  std::map<std::pair<vtkIdType, vtkIdType>, int> directed;
  vtkCellArray* tris = pd->GetPolys();
  vtkIdType n;
  const vtkIdType* pts;
  for (tris->InitTraversal(); tris->GetNextCell(n, pts);)
  {
    if (n != 3)
    {
      return "a polygon is not a triangle";
    }
    const vtkIdType t[3] = { merged[pts[0]], merged[pts[1]], merged[pts[2]] };
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
    {
      return "a degenerate triangle";
    }
    for (int k = 0; k < 3; ++k)
    {
      if (++directed[{ t[k], t[(k + 1) % 3] }] > 1)
      {
        return "an edge is traversed twice in the same direction (orientation or > 2 uses)";
      }
    }
  }
  // Boundary points by merged id.
  std::vector<bool> mergedOnBoundary(ids.size(), false);
  for (vtkIdType p = 0; p < pd->GetNumberOfPoints(); ++p)
  {
    mergedOnBoundary[merged[p]] = mergedOnBoundary[merged[p]] || onBoundary[p];
  }
  for (const auto& e : directed)
  {
    const auto rev = std::make_pair(e.first.second, e.first.first);
    if (directed.count(rev) == 0 &&
      !(mergedOnBoundary[e.first.first] && mergedOnBoundary[e.first.second]))
    {
      return "an open edge away from the domain boundary (a crack)";
    }
  }
  return "";
}
}

int TestSAMRContourData(int argc, char* argv[])
{
  vtkSmartPointer<vtkAlgorithm> reader;
  std::string path, array;
  const int status = samrtest::OpenFromArguments(argc, argv, "TestSAMRContourData", reader, path, array);
  if (status >= 0)
  {
    return status;
  }
  vtkOverlappingAMR* amr = vtkOverlappingAMR::SafeDownCast(reader->GetOutputDataObject(0));
  double b[6];
  samrtest::DomainBounds(amr, b);
  const double iso = Median(amr, array);

  int failures = 0;
  std::string error;
  vtkNew<vtkSAMRContour> contour;
  contour->SetValue(0, iso);
  contour->SetInputConnection(reader->GetOutputPort());
  contour->SetInputArrayToProcess(0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_CELLS, array.c_str());
  for (int mode : { vtkSAMRContour::FACES, vtkSAMRContour::SMOOTH })
  {
    contour->SetMode(mode);
    const char* what = mode == vtkSAMRContour::FACES ? "faces" : "smooth";
    if (!samrtest::Execute(contour, error))
    {
      std::cerr << "FAILED: " << what << ": " << error << std::endl;
      ++failures;
      continue;
    }
    const std::string why = CheckWatertight(contour->GetOutput(), b);
    std::cout << path << ": " << what << " at " << iso << ": "
              << contour->GetOutput()->GetNumberOfCells() << " triangles" << std::endl;
    if (!why.empty())
    {
      std::cerr << "FAILED: " << what << ": " << why << std::endl;
      ++failures;
    }
    if (!contour->GetOutput()->GetCellData()->GetArray("level"))
    {
      std::cerr << "FAILED: " << what << ": no level array" << std::endl;
      ++failures;
    }
  }

  // Point data from vtkSAMRCellToPoint: the conforming-split trilinear path.
  vtkNew<vtkSAMRCellToPoint> c2p;
  c2p->SetInputConnection(reader->GetOutputPort());
  c2p->SetInputArrayToProcess(0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_CELLS, array.c_str());
  contour->SetInputConnection(c2p->GetOutputPort());
  contour->SetInputArrayToProcess(0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_POINTS, array.c_str());
  if (!samrtest::Execute(contour, error))
  {
    std::cerr << "FAILED: point data: " << error << std::endl;
    ++failures;
  }
  else
  {
    const std::string why = CheckWatertight(contour->GetOutput(), b);
    std::cout << path << ": point data: " << contour->GetOutput()->GetNumberOfCells()
              << " triangles" << std::endl;
    if (!why.empty())
    {
      std::cerr << "FAILED: point data: " << why << std::endl;
      ++failures;
    }
  }

  contour->SetInputArrayToProcess(0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_POINTS, "no such");
  if (samrtest::Execute(contour, error) || error.empty())
  {
    std::cerr << "FAILED: an unknown array was accepted" << std::endl;
    ++failures;
  }
  return failures ? EXIT_FAILURE : EXIT_SUCCESS;
}
