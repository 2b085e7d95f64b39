/**
 * @class   vtkSAMRCellToPoint
 * @brief   resamples a cell array of a block-structured AMR hierarchy to C0 point data
 *
 * vtkSAMRCellToPoint takes a vtkOverlappingAMR with a cell array and produces a
 * vtkOverlappingAMR with the same levels, boxes, origin and spacing whose blocks carry the
 * array resampled to the vertices (thesis section 5.3): a non-dangling vertex gets the
 * mean of the 8 cell samples around it on the finest level there (eq. 5.1), dangling
 * vertices the value of the coarse cell they lie on, so per-block trilinear interpolation of
 * the result is continuous across levels. Linear functions are reproduced exactly away from
 * the domain boundary.
 *
 * Each output block is a new vtkUniformGrid spanning the block's AMR box (no ghost layers)
 * with the point array under the input array's name. When the input grid had no ghost
 * layers, its other cell arrays are passed on too (the resampled array is not: its name now
 * belongs to the point array).
 *
 * The array is chosen with SetInputArrayToProcess(0, 0, 0,
 * vtkDataObject::FIELD_ASSOCIATION_CELLS, name); without one the first cell array found on
 * every block is used. No cell array, an unknown array, or 2-D input make the filter report
 * an error and produce no output.
 *
 * All algorithms are implemented in Rust (crate samr); this class only translates
 * pipeline information.
 */

#ifndef vtkSAMRCellToPoint_h
#define vtkSAMRCellToPoint_h

#include "vtkOverlappingAMRAlgorithm.h"
#include "vtkSAMRModule.h" // for export macro

class VTKSAMR_EXPORT vtkSAMRCellToPoint : public vtkOverlappingAMRAlgorithm
{
public:
  static vtkSAMRCellToPoint* New();
  vtkTypeMacro(vtkSAMRCellToPoint, vtkOverlappingAMRAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

protected:
  vtkSAMRCellToPoint();
  ~vtkSAMRCellToPoint() override;

  int RequestData(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;

private:
  vtkSAMRCellToPoint(const vtkSAMRCellToPoint&) = delete;
  void operator=(const vtkSAMRCellToPoint&) = delete;
};

#endif
