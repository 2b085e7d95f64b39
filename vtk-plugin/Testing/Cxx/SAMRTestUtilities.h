// Shared checks for the samrvis C++ tests.
#ifndef SAMRTestUtilities_h
#define SAMRTestUtilities_h

#include "vtkSmartPointer.h"

#include <string>
#include <vector>

class vtkAlgorithm;
class vtkOverlappingAMR;
class vtkPolyData;

namespace samrtest
{
/// Volume of the domain: the union of the (disjoint) level-0 boxes, from the VTK meta
/// data alone (independent of samr).
double DomainVolume(vtkOverlappingAMR* amr);

/// Bounds (xmin, xmax, ymin, ymax, zmin, zmax) of the level-0 boxes.
void DomainBounds(vtkOverlappingAMR* amr, double bounds[6]);

/// Checks a vtkSAMRDecomposition output: 8 points and 6 quads per block, the cell
/// arrays level / refined / patch_id / block_id with one value per quad, constant over
/// the 6 faces of a block. With `leaves` it also checks that the blocks are leaves
/// (refined == 0, unless on maxLevel), lie inside the domain, do not overlap, and that
/// their volumes add up to the domain volume (relative 1e-9). Returns "" or the reason.
std::string CheckDecomposition(
  vtkPolyData* pd, vtkOverlappingAMR* amr, bool leaves, int maxLevel, int* numBlocks = nullptr);

/// One of the shared data sets of SAMRVIS_DATA_DIR: the tests' only table of them.
struct DataSet
{
  enum Format
  {
    Enzo,   ///< vtkAMREnzoReader
    AMReX,  ///< vtkAMReXGridReader
    VTKAMR, ///< vtkXMLUniformGridAMRReader (.vthb)
  };
  std::string Name;                // the tests' argument: enzo | amrex | chombo | synthetic
  std::string Path;                // relative to the data folder
  std::string ProbeFile;           // relative to Path ("" for Path itself): present if the data are
  Format Reader;                   // which VTK 9.1 reader opens it
  std::string Array;               // a cell array the tests use
  std::vector<std::string> Arrays; // cell arrays that must reach the samr core
};

/// The data-set table.
const std::vector<DataSet>& DataSets();

/// The entry of DataSets() called `name`, or null.
const DataSet* FindDataSet(const std::string& name);

/// A VTK 9.1 reader of `d` under `dir`, set to load all levels and arrays (not updated);
/// null if the data set is missing.
vtkSmartPointer<vtkAlgorithm> OpenDataSet(const DataSet& d, const std::string& dir);

/// A VTK 9.1 reader, set to load all levels and arrays, for one of the shared data sets
/// (enzo | amrex | chombo | synthetic) under `dir`. `path` receives the file; `array` a cell
/// array of the data set. Returns null if the data set is missing; `known` is false for an
/// unknown name.
vtkSmartPointer<vtkAlgorithm> OpenDataSet(const std::string& which, const std::string& dir,
  std::string& path, std::string& array, bool& known);

/// The data-set tests' common start: argv[1] names the data set, opened from
/// SAMRVIS_DATA_DIR. Returns -1 to go on (with `reader` updated), else the exit code:
/// EXIT_FAILURE for a bad argument, 125 (skip) when the data are missing. `arrays`, when
/// given, receives the data set's Arrays.
int OpenFromArguments(int argc, char* argv[], const char* test,
  vtkSmartPointer<vtkAlgorithm>& reader, std::string& path, std::string& array,
  std::vector<std::string>* arrays = nullptr);

/// Updates `filter`; false if it failed or reported an error. `error` receives the messages
/// of the filter and of its executive.
bool Execute(vtkAlgorithm* filter, std::string& error);

/// Sum of the areas of the polygons of `pd`.
double PolygonArea(vtkPolyData* pd);
}

#endif
