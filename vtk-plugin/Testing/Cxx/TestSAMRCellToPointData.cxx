// vtkSAMRCellToPoint on the real data sets of SAMRVIS_DATA_DIR. Argument: enzo | amrex |
// chombo | synthetic. The output has the input's levels and boxes, each block a point array
// of (nx+1)(ny+1)(nz+1) finite values, and vtkSAMRSlice turns it into point data. Skips
// (return code 125) when the data set is missing.

#include "vtkSAMRCellToPoint.h"
#include "vtkSAMRSlice.h"

#include "SAMRTestUtilities.h"

#include "vtkAMRBox.h"
#include "vtkAlgorithm.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkDataObject.h"
#include "vtkNew.h"
#include "vtkOverlappingAMR.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkUniformGrid.h"

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <string>

int TestSAMRCellToPointData(int argc, char* argv[])
{
  vtkSmartPointer<vtkAlgorithm> reader;
  std::string path, array;
  const int status = samrtest::OpenFromArguments(argc, argv, "TestSAMRCellToPointData", reader, path, array);
  if (status >= 0)
  {
    return status;
  }

  vtkNew<vtkSAMRCellToPoint> c2p;
  c2p->SetInputConnection(reader->GetOutputPort());
  c2p->SetInputArrayToProcess(0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_CELLS, array.c_str());
  std::string error;
  if (!samrtest::Execute(c2p, error))
  {
    std::cerr << "FAILED: " << path << ": " << error << std::endl;
    return EXIT_FAILURE;
  }
  vtkOverlappingAMR* in = vtkOverlappingAMR::SafeDownCast(reader->GetOutputDataObject(0));
  vtkOverlappingAMR* out = c2p->GetOutput();
  int failures = 0;
  if (!in || !out || in->GetNumberOfLevels() < 2 ||
    out->GetNumberOfLevels() != in->GetNumberOfLevels())
  {
    std::cerr << "FAILED: levels differ" << std::endl;
    return EXIT_FAILURE;
  }
  for (unsigned int l = 0; l < in->GetNumberOfLevels(); ++l)
  {
    if (out->GetNumberOfDataSets(l) != in->GetNumberOfDataSets(l))
    {
      std::cerr << "FAILED: level " << l << ": block counts differ" << std::endl;
      ++failures;
      continue;
    }
    for (unsigned int i = 0; i < in->GetNumberOfDataSets(l); ++i)
    {
      const vtkAMRBox& box = in->GetAMRBox(l, i);
      if (!(out->GetAMRBox(l, i) == box))
      {
        std::cerr << "FAILED: level " << l << " block " << i << ": AMR box differs" << std::endl;
        ++failures;
      }
      vtkIdType n = 1;
      for (int a = 0; a < 3; ++a)
      {
        n *= box.GetHiCorner()[a] - box.GetLoCorner()[a] + 2;
      }
      vtkUniformGrid* g = out->GetDataSet(l, i);
      vtkDataArray* values = g ? g->GetPointData()->GetArray(array.c_str()) : nullptr;
      if (!values || values->GetNumberOfTuples() != n || g->GetNumberOfPoints() != n)
      {
        std::cerr << "FAILED: level " << l << " block " << i << ": point array is not " << n
                  << " long" << std::endl;
        ++failures;
        continue;
      }
      for (vtkIdType k = 0; k < n; ++k)
      {
        if (!std::isfinite(values->GetComponent(k, 0)))
        {
          std::cerr << "FAILED: level " << l << " block " << i << ": non-finite value" << std::endl;
          ++failures;
          break;
        }
      }
    }
  }

  vtkNew<vtkSAMRSlice> slice;
  slice->SetInputConnection(c2p->GetOutputPort());
  slice->SetInputArrayToProcess(0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_POINTS, array.c_str());
  if (!samrtest::Execute(slice, error))
  {
    std::cerr << "FAILED: slice of the point data: " << error << std::endl;
    ++failures;
  }
  else
  {
    vtkPolyData* pd = slice->GetOutput();
    vtkDataArray* pv = pd->GetPointData()->GetArray(array.c_str());
    if (pd->GetNumberOfCells() == 0 || !pv || pv->GetNumberOfTuples() != pd->GetNumberOfPoints())
    {
      std::cerr << "FAILED: slice of the point data has no point array" << std::endl;
      ++failures;
    }
  }
  return failures ? EXIT_FAILURE : EXIT_SUCCESS;
}
