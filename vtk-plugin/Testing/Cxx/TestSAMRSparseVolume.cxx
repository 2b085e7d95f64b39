// vtkSAMRSparseVolume on generated vtkImageData inputs: a sparse point-data volume (complete
// cover, voxels kept on the finest level, octree), labels of an integer cell image, and bad
// input (2-D, several components, no criterion), which must fail with an error naming it.

#include "vtkSAMRSparseVolume.h"

#include "SAMRTestUtilities.h"

#include "vtkAMRBox.h"
#include "vtkCellData.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkOverlappingAMR.h"
#include "vtkPiecewiseFunction.h"
#include "vtkPointData.h"
#include "vtkUniformGrid.h"
#include "vtkUnsignedShortArray.h"

#include <cmath>
#include <iostream>
#include <string>

namespace
{
// n³ point samples over the unit cube: a Gaussian blob at (0.3, 0.6, 0.5), `components` each.
vtkNew<vtkImageData> Blob(int n, int nz, int components = 1)
{
  vtkNew<vtkImageData> img;
  img->SetDimensions(n, n, nz);
  img->SetSpacing(1.0 / (n - 1), 1.0 / (n - 1), nz > 1 ? 1.0 / (nz - 1) : 1.0);
  vtkNew<vtkFloatArray> a;
  a->SetName("density");
  a->SetNumberOfComponents(components);
  a->SetNumberOfTuples(static_cast<vtkIdType>(n) * n * nz);
  for (int k = 0; k < nz; ++k)
  {
    for (int j = 0; j < n; ++j)
    {
      for (int i = 0; i < n; ++i)
      {
        const double x = i / (n - 1.0), y = j / (n - 1.0), z = nz > 1 ? k / (nz - 1.0) : 0.5;
        const double r2 = (x - 0.3) * (x - 0.3) + (y - 0.6) * (y - 0.6) + (z - 0.5) * (z - 0.5);
        for (int c = 0; c < components; ++c)
        {
          a->SetComponent((static_cast<vtkIdType>(k) * n + j) * n + i, c, std::exp(-r2 / 0.004));
        }
      }
    }
  }
  img->GetPointData()->SetScalars(a);
  return img;
}

bool Fail(const std::string& what)
{
  std::cerr << "TestSAMRSparseVolume: " << what << "\n";
  return false;
}

bool ValidVolume()
{
  vtkNew<vtkImageData> img = Blob(65, 65);
  vtkNew<vtkPiecewiseFunction> opacity;
  opacity->AddPoint(0.0, 0.0);
  opacity->AddPoint(0.4, 0.0);
  opacity->AddPoint(1.0, 0.6);
  for (int method : { vtkSAMRSparseVolume::AMR, vtkSAMRSparseVolume::OCTREE })
  {
    vtkNew<vtkSAMRSparseVolume> sparse;
    sparse->SetInputData(img);
    sparse->SetScalarOpacity(opacity);
    sparse->SetScalarOpacityUnitDistance(1.0 / 64);
    sparse->SetMethod(method);
    sparse->SetOctreeLeafSize(8);
    std::string error;
    if (!samrtest::Execute(sparse, error))
    {
      return Fail("valid volume failed: " + error);
    }
    vtkOverlappingAMR* amr = sparse->GetOutput();
    const unsigned int levels = amr->GetNumberOfLevels();
    if (levels < 2 || sparse->GetNumberOfBricks() < 1 ||
      sparse->GetNumberOfBricks() != static_cast<vtkIdType>(amr->GetNumberOfDataSets(levels - 1)))
    {
      return Fail("unexpected levels or bricks");
    }
    if (sparse->GetRelevantCells() < 1 ||
      sparse->GetEnclosedRelevantCells() != sparse->GetRelevantCells() ||
      sparse->GetCoveredCells() >= sparse->GetVolumeCells() / 4)
    {
      return Fail("the cover is incomplete or loose");
    }
    // The finest level holds the voxels themselves.
    const vtkAMRBox& box = amr->GetAMRBox(levels - 1, 0);
    vtkUniformGrid* grid = amr->GetDataSet(levels - 1, 0);
    const int* lo = box.GetLoCorner();
    vtkDataArray* values = grid ? grid->GetPointData()->GetArray("density") : nullptr;
    if (!values)
    {
      return Fail("no 'density' point array on the finest level");
    }
    const vtkIdType voxel = (static_cast<vtkIdType>(lo[2]) * 65 + lo[1]) * 65 + lo[0];
    if (values->GetComponent(0, 0) != img->GetPointData()->GetScalars()->GetComponent(voxel, 0))
    {
      return Fail("the finest level's first sample is not the voxel's");
    }
  }
  return true;
}

bool Labels()
{
  vtkNew<vtkImageData> img;
  img->SetDimensions(41, 33, 25); // 40 × 32 × 24 cells
  vtkNew<vtkUnsignedShortArray> a;
  a->SetName("label");
  a->SetNumberOfTuples(40 * 32 * 24);
  for (vtkIdType i = 0; i < a->GetNumberOfTuples(); ++i)
  {
    const int x = i % 40, y = (i / 40) % 32, z = static_cast<int>(i / 1280);
    a->SetValue(i, (x >= 20 && x < 30 && y < 10 && z >= 12) ? 7 : 0);
  }
  img->GetCellData()->SetScalars(a);
  vtkNew<vtkSAMRSparseVolume> sparse;
  sparse->SetInputData(img);
  sparse->AddLabel(7);
  sparse->SetNumberOfLevels(3);
  std::string error;
  if (!samrtest::Execute(sparse, error))
  {
    return Fail("labels failed: " + error);
  }
  if (sparse->GetRelevantCells() != 10 * 10 * 12 ||
    sparse->GetEnclosedRelevantCells() != sparse->GetRelevantCells())
  {
    return Fail("label cells: " + std::to_string(sparse->GetRelevantCells()));
  }
  vtkUniformGrid* grid = sparse->GetOutput()->GetDataSet(2, 0);
  if (!grid || !grid->GetCellData()->GetArray("label"))
  {
    return Fail("no 'label' cell array on the finest level");
  }
  return true;
}

bool Refused(vtkImageData* img, bool withOpacity, const std::string& needle)
{
  vtkNew<vtkPiecewiseFunction> opacity;
  opacity->AddPoint(0.0, 0.0);
  opacity->AddPoint(1.0, 0.5);
  vtkNew<vtkSAMRSparseVolume> sparse;
  sparse->SetInputData(img);
  if (withOpacity)
  {
    sparse->SetScalarOpacity(opacity);
  }
  std::string error;
  if (samrtest::Execute(sparse, error))
  {
    return Fail("accepted input that should fail with '" + needle + "'");
  }
  if (error.find(needle) == std::string::npos)
  {
    return Fail("expected an error naming '" + needle + "', got: " + error);
  }
  return sparse->GetOutput()->GetNumberOfLevels() == 0 || Fail("output left after an error");
}
} // namespace

int TestSAMRSparseVolume(int, char*[])
{
  bool ok = ValidVolume();
  ok = Labels() && ok;
  ok = Refused(Blob(17, 1), true, "3-D volume") && ok;
  ok = Refused(Blob(9, 9, 3), true, "3 components") && ok;
  ok = Refused(Blob(9, 9), false, "no relevance criterion") && ok;
  return ok ? EXIT_SUCCESS : EXIT_FAILURE;
}
