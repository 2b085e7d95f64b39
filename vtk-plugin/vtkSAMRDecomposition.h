/**
 * @class   vtkSAMRDecomposition
 * @brief   kd-tree block decomposition of a block-structured AMR hierarchy
 *
 * vtkSAMRDecomposition takes a vtkOverlappingAMR (the output of vtkAMReXGridReader,
 * vtkAMREnzoReader, vtkAMRFlashReader, vtkXMLUniformGridAMRReader, or a
 * vtkHierarchicalBoxDataSet built by hand) and produces the blocks of the kd-tree that
 * the samr core builds over the same-level patches (thesis section 5.2): every block is
 * an axis-aligned box of cells of one level. With LeavesOnly on, the blocks tile the
 * domain exactly once: each point of the domain lies in exactly one block, on the finest
 * level that covers it (up to MaxLevel).
 *
 * The output is a vtkPolyData with 8 points and 6 quads per block (the box's faces) and
 * cell arrays, one value per quad, repeated for the 6 faces of a block:
 * - `level` (int): the block's refinement level
 * - `refined` (unsigned char): 1 if finer cells cover the block, 0 for a leaf
 * - `patch_id` (int): the index of the block's patch within its level (VTK block index)
 * - `block_id` (int): the kd-tree block id
 *
 * The input is validated (overlapping patches on a level, boxes not aligned to the
 * refinement ratio, improper nesting); an invalid input makes the filter report an error
 * naming the level, block and rule, and produce no output. An array that fails its own
 * checks (wrong length, NaN or Inf samples) is skipped with a warning naming the reason,
 * and the summary lists it as rejected.
 *
 * All algorithms are implemented in Rust (crate samr); this class only translates
 * pipeline information.
 */

#ifndef vtkSAMRDecomposition_h
#define vtkSAMRDecomposition_h

#include "vtkPolyDataAlgorithm.h"
#include "vtkSAMRModule.h" // for export macro

#include <string> // for std::string

class VTKSAMR_EXPORT vtkSAMRDecomposition : public vtkPolyDataAlgorithm
{
public:
  static vtkSAMRDecomposition* New();
  vtkTypeMacro(vtkSAMRDecomposition, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /**
   * Finest level whose blocks are produced; a negative value (the default, -1) means all
   * levels. Refined blocks on MaxLevel count as leaves of the cut tree.
   */
  vtkSetMacro(MaxLevel, int);
  vtkGetMacro(MaxLevel, int);
  ///@}

  ///@{
  /**
   * When on (the default), only leaf blocks are produced, which tile the domain exactly
   * once. When off, refined (covered) blocks are produced as well.
   */
  vtkSetMacro(LeavesOnly, bool);
  vtkGetMacro(LeavesOnly, bool);
  vtkBooleanMacro(LeavesOnly, bool);
  ///@}

  /**
   * Human-readable summary of the last executed input, from the samr core: levels,
   * patches, ratios, fields and kd leaf blocks per patch. Empty before the first
   * successful execution or after a failed one.
   */
  const char* GetSummary() { return this->Summary.c_str(); }

protected:
  vtkSAMRDecomposition();
  ~vtkSAMRDecomposition() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestData(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;

  int MaxLevel = -1;
  bool LeavesOnly = true;
  std::string Summary;

private:
  vtkSAMRDecomposition(const vtkSAMRDecomposition&) = delete;
  void operator=(const vtkSAMRDecomposition&) = delete;
};

#endif
