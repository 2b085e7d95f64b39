/**
 * @class   vtkSAMRSlice
 * @brief   planar slice through the leaf cells of a block-structured AMR hierarchy
 *
 * vtkSAMRSlice cuts a vtkOverlappingAMR by the plane through Origin with normal Normal
 * (thesis section 5.4.1). The slice is cut from the leaf cells of the kd decomposition
 * (up to MaxLevel), which are disjoint and cover the domain, so every point of the plane
 * inside the domain is covered by exactly one polygon, on the finest level there: no
 * double-drawn regions between levels.
 *
 * The output is a vtkPolyData of convex polygons with the cell arrays `level` (int) and
 * `patch_id` (int, the patch's block index within its level), plus the selected input
 * array under its own name: cell data for a cell array (the value of the cut cell), point
 * data for a point array (the C0 trilinear interpolant, continuous across levels).
 *
 * The array is chosen with SetInputArrayToProcess(0, 0, 0, association, name), association
 * vtkDataObject::FIELD_ASSOCIATION_CELLS or FIELD_ASSOCIATION_POINTS; without one the first
 * scalar array found on every block is used (none if there is none).
 *
 * Until an origin is set, the plane passes through the centre of the domain's bounds
 * (UseDomainCentre, on by default, is turned off by SetOrigin). A zero normal or an unknown
 * array make the filter report an error and produce no output.
 *
 * All algorithms are implemented in Rust (crate samr); this class only translates
 * pipeline information.
 */

#ifndef vtkSAMRSlice_h
#define vtkSAMRSlice_h

#include "vtkPolyDataAlgorithm.h"
#include "vtkSAMRModule.h" // for export macro

#include <memory> // for std::unique_ptr

class vtkSAMRHierarchyCache;

class VTKSAMR_EXPORT vtkSAMRSlice : public vtkPolyDataAlgorithm
{
public:
  static vtkSAMRSlice* New();
  vtkTypeMacro(vtkSAMRSlice, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /**
   * A point of the plane (default (0, 0, 0)). Setting it turns UseDomainCentre off, so that
   * the plane passes through the origin given; UseDomainCentreOn() afterwards goes back to
   * the domain centre.
   */
  virtual void SetOrigin(double x, double y, double z);
  virtual void SetOrigin(const double origin[3]);
  vtkGetVector3Macro(Origin, double);
  ///@}

  ///@{
  /**
   * The plane normal, any non-zero length (default (0, 0, 1)).
   */
  vtkSetVector3Macro(Normal, double);
  vtkGetVector3Macro(Normal, double);
  ///@}

  ///@{
  /**
   * When on, the plane passes through the centre of the domain's bounds instead of Origin.
   * On by default; SetOrigin turns it off.
   */
  vtkSetMacro(UseDomainCentre, bool);
  vtkGetMacro(UseDomainCentre, bool);
  vtkBooleanMacro(UseDomainCentre, bool);
  ///@}

  ///@{
  /**
   * Finest level whose cells are sliced; negative (the default, -1) means all levels.
   */
  vtkSetMacro(MaxLevel, int);
  vtkGetMacro(MaxLevel, int);
  ///@}

protected:
  vtkSAMRSlice();
  ~vtkSAMRSlice() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestData(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;

  double Origin[3] = { 0.0, 0.0, 0.0 };
  double Normal[3] = { 0.0, 0.0, 1.0 };
  bool UseDomainCentre = true;
  int MaxLevel = -1;

private:
  vtkSAMRSlice(const vtkSAMRSlice&) = delete;
  void operator=(const vtkSAMRSlice&) = delete;

  // The converted input, kept while it is unchanged (other settings reuse it).
  std::unique_ptr<vtkSAMRHierarchyCache> Cache;
};

#endif
