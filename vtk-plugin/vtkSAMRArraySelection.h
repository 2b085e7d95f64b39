/**
 * @class   vtkSAMRArraySelection
 * @brief   which input array an algorithm converts and uses (private helper)
 *
 * One rule for every samrvis algorithm: the array named with SetInputArrayToProcess (or the
 * mapper's SelectScalarArray); without a name, the default: the first scalar (1-component)
 * cell array present on every block, by name; else (not for 2-D data, and not where a cell
 * array is needed) the first scalar point array on every block.
 *
 * DefaultArray() and ArrayToConvert() read the VTK arrays alone (no conversion), so a caller
 * can ask which array will be used before converting (vtkSAMRVolumeMapper::GetArrayToRender
 * does). SelectField() resolves the same choice on a converted hierarchy and fails naming the
 * reason when the array is unusable.
 *
 * Not wrapped and not installed: it includes the cxx-generated bridge header.
 */

#ifndef vtkSAMRArraySelection_h
#define vtkSAMRArraySelection_h

#include "vtkSAMRBridge.h" // samrcxx::SamrHierarchy

#include <cstddef>
#include <map>
#include <string>

class vtkDataArray;
class vtkInformation;
class vtkOverlappingAMR;

class vtkSAMRArraySelection
{
public:
  /**
   * The scalar arrays of the blocks of a vtkOverlappingAMR: on how many blocks each name is
   * a cell / point array, and the non-scalar arrays (name → components). Null blocks are
   * left out (the converter rejects them).
   */
  struct Census
  {
    std::size_t NumBlocks = 0;
    std::map<std::string, std::size_t> Cell, Point;
    std::map<std::string, int> NotScalar;

    /// Whether `name` is in `count` (Cell or Point) for every block.
    bool OnEveryBlock(
      const std::map<std::string, std::size_t>& count, const std::string& name) const;

    /// The first name (in name order) of `count` that is on every block, or "".
    std::string FirstOnEveryBlock(const std::map<std::string, std::size_t>& count) const;
  };

  /// The census of `amr`'s blocks: every process' under MPI (vtkSAMRParallel; collective).
  static Census TakeCensus(vtkOverlappingAMR* amr);

  /// A scalar array usable as a field: 1 component, numeric, named, not the ghost array.
  static bool IsScalarField(vtkDataArray* a);

  /**
   * The array name an algorithm's input array 0 asks for (`arrayInfo` as
   * vtkAlgorithm::GetInputArrayInformation(0) returns it), or "" if it names none.
   */
  static std::string RequestedArray(vtkInformation* arrayInfo);

  /**
   * The default array of `amr`: the first scalar cell array on every block, by name; else
   * (unless `cellOnly`, and not for 2-D data) the first scalar point array on every block;
   * "" if there is none, or for input the converter rejects.
   */
  static std::string DefaultArray(vtkOverlappingAMR* amr, bool cellOnly = false);

  /**
   * The array to convert (vtkSAMRHierarchyConverter::Convert's `only`) for an algorithm's
   * input array 0: the requested one, else DefaultArray().
   */
  static std::string ArrayToConvert(
    vtkInformation* arrayInfo, vtkOverlappingAMR* amr, bool cellOnly = false);

  /**
   * The field to use for an algorithm's input array 0: `arrayInfo` is what
   * vtkAlgorithm::GetInputArrayInformation(0) returns. A named array must be a field of
   * `hierarchy` with the matching centring (cell data: cell-centred, point data:
   * vertex-centred), else std::runtime_error. Without a name: the first field (the first
   * cell-centred one with `cellOnly`); std::runtime_error if there is none because the
   * default array failed validation, else "". `vertex` receives whether the chosen field is
   * vertex-centred.
   */
  static std::string SelectField(vtkInformation* arrayInfo,
    const samrcxx::SamrHierarchy& hierarchy, bool cellOnly = false, bool* vertex = nullptr);

  vtkSAMRArraySelection() = delete;
};

#endif
