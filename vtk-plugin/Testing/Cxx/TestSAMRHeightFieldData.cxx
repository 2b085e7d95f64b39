// vtkSAMRHeightField on the real data sets of SAMRVIS_DATA_DIR. Argument: enzo | amrex |
// chombo | synthetic. Cell data (bars) and resampled point data (vtkSAMRCellToPoint) give
// triangle meshes with one value per point, lifted by ScaleFactor * value; point data also
// has no non-manifold edge. A bad axis is an error, not a crash. Skips (return code 125)
// when the data set is missing.

#include "vtkSAMRCellToPoint.h"
#include "vtkSAMRHeightField.h"

#include "SAMRTestUtilities.h"

#include "vtkAlgorithm.h"
#include "vtkCellArray.h"
#include "vtkDataArray.h"
#include "vtkDataObject.h"
#include "vtkNew.h"
#include "vtkOverlappingAMR.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <map>
#include <string>
#include <utility>

namespace
{
// "" or why `pd` is not a triangle mesh lifted by `scale` * the point array `name`.
std::string CheckMesh(vtkPolyData* pd, const std::string& name, double position, double scale,
  double tol, bool manifold)
{
  if (pd->GetNumberOfCells() == 0 || pd->GetPolys()->GetMaxCellSize() != 3)
  {
    return "no triangles";
  }
  vtkDataArray* v = pd->GetPointData()->GetArray(name.c_str());
  if (!v || v->GetNumberOfTuples() != pd->GetNumberOfPoints())
  {
    return "no point array '" + name + "' with one value per point";
  }
  for (vtkIdType p = 0; p < pd->GetNumberOfPoints(); ++p)
  {
    double x[3];
    pd->GetPoint(p, x);
    if (std::abs(x[2] - (position + scale * v->GetComponent(p, 0))) > tol)
    {
      return "point " + std::to_string(p) + " is not at its height";
    }
  }
  if (manifold)
  {
    // The samr core welds its points exactly: count the uses of each edge by point ids.
    std::map<std::pair<vtkIdType, vtkIdType>, int> uses;
    vtkCellArray* tris = pd->GetPolys();
    vtkIdType n;
    const vtkIdType* ids;
    for (tris->InitTraversal(); tris->GetNextCell(n, ids);)
    {
      for (vtkIdType k = 0; k < n; ++k)
      {
        vtkIdType a = ids[k], b = ids[(k + 1) % n];
        if (a > b)
        {
          std::swap(a, b);
        }
        if (++uses[{ a, b }] > 2)
        {
          return "an edge is used by more than 2 triangles";
        }
      }
    }
  }
  return "";
}
}

int TestSAMRHeightFieldData(int argc, char* argv[])
{
  vtkSmartPointer<vtkAlgorithm> reader;
  std::string path, array;
  const int status = samrtest::OpenFromArguments(argc, argv, "TestSAMRHeightFieldData", reader, path, array);
  if (status >= 0)
  {
    return status;
  }
  vtkOverlappingAMR* amr = vtkOverlappingAMR::SafeDownCast(reader->GetOutputDataObject(0));
  double b[6];
  amr->GetBounds(b);
  const double position = 0.5 * (b[4] + b[5]);
  const double scale = 0.25;
  // Some readers keep the AMR bounds (and so the default Position) in float precision.
  const double tol = 1e-6 * (b[5] - b[4]);

  int failures = 0;
  std::string error;
  vtkNew<vtkSAMRHeightField> height;
  height->SetInputConnection(reader->GetOutputPort());
  height->SetScaleFactor(scale);
  height->SetInputArrayToProcess(0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_CELLS, array.c_str());
  if (!samrtest::Execute(height, error))
  {
    std::cerr << "FAILED: cell data: " << error << std::endl;
    ++failures;
  }
  else
  {
    const std::string why = CheckMesh(height->GetOutput(), array, position, scale, tol, false);
    std::cout << path << ": bars: " << height->GetOutput()->GetNumberOfCells() << " triangles"
              << std::endl;
    if (!why.empty())
    {
      std::cerr << "FAILED: cell data: " << why << std::endl;
      ++failures;
    }
  }

  vtkNew<vtkSAMRCellToPoint> c2p;
  c2p->SetInputConnection(reader->GetOutputPort());
  c2p->SetInputArrayToProcess(0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_CELLS, array.c_str());
  height->SetInputConnection(c2p->GetOutputPort());
  height->SetInputArrayToProcess(0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_POINTS, array.c_str());
  if (!samrtest::Execute(height, error))
  {
    std::cerr << "FAILED: point data: " << error << std::endl;
    ++failures;
  }
  else
  {
    const std::string why = CheckMesh(height->GetOutput(), array, position, scale, tol, true);
    std::cout << path << ": C0 mesh: " << height->GetOutput()->GetNumberOfCells() << " triangles"
              << std::endl;
    if (!why.empty())
    {
      std::cerr << "FAILED: point data: " << why << std::endl;
      ++failures;
    }
  }

  height->SetAxis(5);
  if (samrtest::Execute(height, error) || error.empty() || height->GetOutput()->GetNumberOfCells() != 0)
  {
    std::cerr << "FAILED: Axis 5 was accepted" << std::endl;
    ++failures;
  }
  return failures ? EXIT_FAILURE : EXIT_SUCCESS;
}
