#include "SAMRTestUtilities.h"

#include <iostream>

#include <cstdlib>

#include "vtkTestErrorObserver.h"

#include "vtkExecutive.h"

#include "vtkAMRBox.h"
#include "vtkAMREnzoReader.h"
#include "vtkAMReXGridReader.h"
#include "vtkAlgorithm.h"
#include "vtkDataArraySelection.h"
#include "vtkXMLUniformGridAMRReader.h"
#include <vtksys/SystemTools.hxx>
#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkIdList.h"
#include "vtkNew.h"
#include "vtkOverlappingAMR.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

namespace samrtest
{

double DomainVolume(vtkOverlappingAMR* amr)
{
  double h[3];
  amr->GetSpacing(0, h);
  double cells = 0;
  for (unsigned int i = 0; i < amr->GetNumberOfDataSets(0); ++i)
  {
    const vtkAMRBox& b = amr->GetAMRBox(0, i);
    double n = 1;
    for (int a = 0; a < 3; ++a)
    {
      n *= std::max(1, b.GetHiCorner()[a] - b.GetLoCorner()[a] + 1);
    }
    cells += n;
  }
  return cells * h[0] * h[1] * h[2];
}

void DomainBounds(vtkOverlappingAMR* amr, double bounds[6])
{
  double h[3];
  amr->GetSpacing(0, h);
  const double* o = amr->GetOrigin();
  for (int a = 0; a < 3; ++a)
  {
    bounds[2 * a] = std::numeric_limits<double>::max();
    bounds[2 * a + 1] = -std::numeric_limits<double>::max();
  }
  for (unsigned int i = 0; i < amr->GetNumberOfDataSets(0); ++i)
  {
    const vtkAMRBox& b = amr->GetAMRBox(0, i);
    for (int a = 0; a < 3; ++a)
    {
      bounds[2 * a] = std::min(bounds[2 * a], o[a] + h[a] * b.GetLoCorner()[a]);
      bounds[2 * a + 1] = std::max(bounds[2 * a + 1], o[a] + h[a] * (b.GetHiCorner()[a] + 1));
    }
  }
}

std::string CheckDecomposition(
  vtkPolyData* pd, vtkOverlappingAMR* amr, bool leaves, int maxLevel, int* numBlocksOut)
{
  std::ostringstream why;
  const vtkIdType nc = pd->GetNumberOfCells();
  const vtkIdType np = pd->GetNumberOfPoints();
  if (nc == 0 || nc % 6 != 0)
  {
    why << "expected 6 quads per block, got " << nc << " cells";
    return why.str();
  }
  const vtkIdType nb = nc / 6;
  if (numBlocksOut)
  {
    *numBlocksOut = static_cast<int>(nb);
  }
  if (np != 8 * nb)
  {
    why << "expected 8 points per block (" << 8 * nb << "), got " << np;
    return why.str();
  }
  if (pd->GetNumberOfPolys() != nc)
  {
    why << "expected only quads, got " << pd->GetNumberOfPolys() << " polys of " << nc;
    return why.str();
  }
  const char* names[4] = { "level", "refined", "patch_id", "block_id" };
  vtkDataArray* arrays[4];
  for (int k = 0; k < 4; ++k)
  {
    arrays[k] = pd->GetCellData()->GetArray(names[k]);
    if (!arrays[k] || arrays[k]->GetNumberOfTuples() != nc ||
      arrays[k]->GetNumberOfComponents() != 1)
    {
      why << "cell array '" << names[k] << "' missing or of the wrong size";
      return why.str();
    }
  }
  vtkNew<vtkIdList> ids;
  std::vector<double> boxes(6 * nb);
  const int finest = maxLevel < 0 ? static_cast<int>(amr->GetNumberOfLevels()) - 1 : maxLevel;
  double volume = 0;
  for (vtkIdType b = 0; b < nb; ++b)
  {
    for (int k = 0; k < 4; ++k)
    {
      const double v0 = arrays[k]->GetComponent(6 * b, 0);
      for (int f = 1; f < 6; ++f)
      {
        if (arrays[k]->GetComponent(6 * b + f, 0) != v0)
        {
          why << "block " << b << ": '" << names[k] << "' differs between its faces";
          return why.str();
        }
      }
    }
    const int level = static_cast<int>(arrays[0]->GetComponent(6 * b, 0));
    const int refined = static_cast<int>(arrays[1]->GetComponent(6 * b, 0));
    const int patch = static_cast<int>(arrays[2]->GetComponent(6 * b, 0));
    if (level < 0 || level > finest ||
      patch < 0 || patch >= static_cast<int>(amr->GetNumberOfDataSets(level)))
    {
      why << "block " << b << ": level " << level << " / patch " << patch << " out of range";
      return why.str();
    }
    if (leaves && refined != 0 && level != finest)
    {
      why << "block " << b << " is refined but leaves only were asked for";
      return why.str();
    }
    // Every face uses points of its own block only.
    for (int f = 0; f < 6; ++f)
    {
      pd->GetCellPoints(6 * b + f, ids);
      if (ids->GetNumberOfIds() != 4)
      {
        why << "cell " << 6 * b + f << " is not a quad";
        return why.str();
      }
      for (vtkIdType v = 0; v < 4; ++v)
      {
        if (ids->GetId(v) / 8 != b)
        {
          why << "cell " << 6 * b + f << " uses a point of another block";
          return why.str();
        }
      }
    }
    double* bb = &boxes[6 * b];
    for (int a = 0; a < 3; ++a)
    {
      bb[2 * a] = std::numeric_limits<double>::max();
      bb[2 * a + 1] = -std::numeric_limits<double>::max();
    }
    for (int k = 0; k < 8; ++k)
    {
      double p[3];
      pd->GetPoint(8 * b + k, p);
      for (int a = 0; a < 3; ++a)
      {
        bb[2 * a] = std::min(bb[2 * a], p[a]);
        bb[2 * a + 1] = std::max(bb[2 * a + 1], p[a]);
      }
    }
    const double v = (bb[1] - bb[0]) * (bb[3] - bb[2]) * (bb[5] - bb[4]);
    if (!(v > 0))
    {
      why << "block " << b << " has no volume";
      return why.str();
    }
    volume += v;
  }
  if (!leaves)
  {
    return "";
  }

  const double domain = DomainVolume(amr);
  if (std::abs(volume - domain) > 1e-9 * domain)
  {
    why.precision(17);
    why << "leaf-block volumes add up to " << volume << ", the domain's volume is " << domain;
    return why.str();
  }
  double dom[6];
  DomainBounds(amr, dom);
  const double eps = 1e-9 * std::max({ dom[1] - dom[0], dom[3] - dom[2], dom[5] - dom[4] });
  for (vtkIdType b = 0; b < nb; ++b)
  {
    const double* bb = &boxes[6 * b];
    for (int a = 0; a < 3; ++a)
    {
      if (bb[2 * a] < dom[2 * a] - eps || bb[2 * a + 1] > dom[2 * a + 1] + eps)
      {
        why << "block " << b << " leaves the domain on axis " << a;
        return why.str();
      }
    }
  }
  // Pairwise disjoint interiors: with the volume sum, this makes the blocks an exact cover.
  std::vector<vtkIdType> order(nb);
  for (vtkIdType b = 0; b < nb; ++b)
  {
    order[b] = b;
  }
  std::sort(order.begin(), order.end(),
    [&](vtkIdType p, vtkIdType q) { return boxes[6 * p] < boxes[6 * q]; });
  for (vtkIdType i = 0; i < nb; ++i)
  {
    const double* p = &boxes[6 * order[i]];
    for (vtkIdType j = i + 1; j < nb; ++j)
    {
      const double* q = &boxes[6 * order[j]];
      if (q[0] >= p[1] - eps)
      {
        break;
      }
      double ov = 1;
      for (int a = 0; a < 3; ++a)
      {
        ov *= std::max(0.0, std::min(p[2 * a + 1], q[2 * a + 1]) - std::max(p[2 * a], q[2 * a]));
      }
      const double vp = (p[1] - p[0]) * (p[3] - p[2]) * (p[5] - p[4]);
      const double vq = (q[1] - q[0]) * (q[3] - q[2]) * (q[5] - q[4]);
      if (ov > 1e-9 * std::min(vp, vq))
      {
        why << "blocks " << order[i] << " and " << order[j] << " overlap (volume " << ov << ")";
        return why.str();
      }
    }
  }
  return "";
}


const std::vector<DataSet>& DataSets()
{
  static const std::vector<DataSet> table = {
    { "enzo", "enzo_moving7/DD0010/moving7_0010.hierarchy", "", DataSet::Enzo, "Density",
      { "Density", "Temperature", "x-velocity" } },
    { "amrex", "amrex_advection_amrcore_3d/plt00000", "Header", DataSet::AMReX, "phi",
      { "phi" } },
    { "chombo", "chombo3d/chombo3d_v1.1.vthb", "", DataSet::VTKAMR, "phi", { "phi" } },
    { "synthetic", "vtk_hierarchicalbox_synthetic/HierarchicalBoxDataset.v1.1.vthb", "",
      DataSet::VTKAMR, "TestX", { "TestX", "Fractal Volume Fraction" } },
  };
  return table;
}

const DataSet* FindDataSet(const std::string& name)
{
  for (const DataSet& d : DataSets())
  {
    if (d.Name == name)
    {
      return &d;
    }
  }
  return nullptr;
}

vtkSmartPointer<vtkAlgorithm> OpenDataSet(const DataSet& d, const std::string& dir)
{
  const std::string path = dir + "/" + d.Path;
  if (!vtksys::SystemTools::FileExists(d.ProbeFile.empty() ? path : path + "/" + d.ProbeFile))
  {
    return nullptr;
  }
  switch (d.Reader)
  {
    case DataSet::Enzo:
    {
      vtkNew<vtkAMREnzoReader> r;
      r->SetFileName(path.c_str());
      r->SetMaxLevel(100);
      r->UpdateInformation();
      r->GetCellDataArraySelection()->EnableAllArrays();
      return vtkSmartPointer<vtkAlgorithm>(r.Get());
    }
    case DataSet::AMReX:
    {
      vtkNew<vtkAMReXGridReader> r;
      r->SetFileName(path.c_str());
      r->SetMaxLevel(100);
      r->UpdateInformation();
      r->GetCellDataArraySelection()->EnableAllArrays();
      return vtkSmartPointer<vtkAlgorithm>(r.Get());
    }
    case DataSet::VTKAMR:
    {
      vtkNew<vtkXMLUniformGridAMRReader> r;
      r->SetFileName(path.c_str());
      r->SetMaximumLevelsToReadByDefault(0);
      return vtkSmartPointer<vtkAlgorithm>(r.Get());
    }
  }
  return nullptr;
}

vtkSmartPointer<vtkAlgorithm> OpenDataSet(const std::string& which, const std::string& dir,
  std::string& path, std::string& array, bool& known)
{
  const DataSet* d = FindDataSet(which);
  known = d != nullptr;
  if (!d)
  {
    return nullptr;
  }
  path = dir + "/" + d->Path;
  array = d->Array;
  return OpenDataSet(*d, dir);
}

double PolygonArea(vtkPolyData* pd)
{
  double total = 0.0;
  vtkNew<vtkIdList> ids;
  vtkCellArray* polys = pd->GetPolys();
  for (vtkIdType c = 0; c < polys->GetNumberOfCells(); ++c)
  {
    polys->GetCellAtId(c, ids);
    double p0[3], a[3], b[3], s[3] = { 0, 0, 0 };
    pd->GetPoint(ids->GetId(0), p0);
    for (vtkIdType k = 1; k + 1 < ids->GetNumberOfIds(); ++k)
    {
      pd->GetPoint(ids->GetId(k), a);
      pd->GetPoint(ids->GetId(k + 1), b);
      for (int i = 0; i < 3; ++i)
      {
        a[i] -= p0[i];
        b[i] -= p0[i];
      }
      s[0] += a[1] * b[2] - a[2] * b[1];
      s[1] += a[2] * b[0] - a[0] * b[2];
      s[2] += a[0] * b[1] - a[1] * b[0];
    }
    total += 0.5 * std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
  }
  return total;
}

//------------------------------------------------------------------------------
int OpenFromArguments(int argc, char* argv[], const char* test,
  vtkSmartPointer<vtkAlgorithm>& reader, std::string& path, std::string& array,
  std::vector<std::string>* arrays)
{
  if (argc < 2)
  {
    std::cerr << "usage: " << test << " <data set>: one of";
    for (const DataSet& d : DataSets())
    {
      std::cerr << " " << d.Name;
    }
    std::cerr << std::endl;
    return EXIT_FAILURE;
  }
  const std::string dir = SAMRVIS_DATA_DIR;
  if (!vtksys::SystemTools::FileIsDirectory(dir))
  {
    std::cout << "data folder " << dir << " is missing: skipping" << std::endl;
    return 125;
  }
  bool known = false;
  reader = OpenDataSet(argv[1], dir, path, array, known);
  if (!known)
  {
    std::cerr << "unknown data set '" << argv[1] << "'" << std::endl;
    return EXIT_FAILURE;
  }
  if (arrays)
  {
    *arrays = FindDataSet(argv[1])->Arrays;
  }
  if (!reader)
  {
    std::cout << "data set " << path << " is missing: skipping" << std::endl;
    return 125;
  }
  reader->Update();
  return -1;
}

//------------------------------------------------------------------------------
bool Execute(vtkAlgorithm* filter, std::string& error)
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
}
