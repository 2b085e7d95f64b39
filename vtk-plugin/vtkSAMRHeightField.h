/**
 * @class   vtkSAMRHeightField
 * @brief   height field over an axis-aligned slice of a block-structured AMR hierarchy
 *
 * vtkSAMRHeightField takes a vtkOverlappingAMR, slices its leaf cells (up to MaxLevel) by
 * the plane x_Axis = Position, and lifts every point to Position + ScaleFactor * value along
 * Axis (thesis section 5.4.2). Cell data gives axis-aligned bars (a flat top per cell,
 * vertical walls between neighbours); point data a triangle mesh of the C0 interpolant
 * without T-vertices at level boundaries (coarse boundary cells are fanned around a central
 * vertex, Fig. 5.9).
 *
 * The output is a vtkPolyData of triangles with the value each point was lifted by as point
 * data, under the input array's name. The array is chosen with
 * SetInputArrayToProcess(0, 0, 0, association, name); without one the first scalar array
 * found on every block is used. Until a position is set, the slice passes through the centre
 * of the domain's bounds along Axis (UseDomainCentre, on by default, is turned off by
 * SetPosition). No array, an unknown array or an axis outside 0..2
 * make the filter report an error and produce no output.
 *
 * All algorithms are implemented in Rust (crate samr); this class only translates
 * pipeline information.
 */

#ifndef vtkSAMRHeightField_h
#define vtkSAMRHeightField_h

#include "vtkPolyDataAlgorithm.h"
#include "vtkSAMRModule.h" // for export macro

#include <memory> // for std::unique_ptr

class vtkSAMRHierarchyCache;

class VTKSAMR_EXPORT vtkSAMRHeightField : public vtkPolyDataAlgorithm
{
public:
  static vtkSAMRHeightField* New();
  vtkTypeMacro(vtkSAMRHeightField, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /**
   * The slice normal and lift direction: 0, 1 or 2 (default 2, z).
   */
  vtkSetMacro(Axis, int);
  vtkGetMacro(Axis, int);
  ///@}

  ///@{
  /**
   * The slice position along Axis (default 0). Setting it turns UseDomainCentre off, so that
   * the slice passes there; UseDomainCentreOn() afterwards goes back to the domain centre.
   */
  virtual void SetPosition(double position);
  vtkGetMacro(Position, double);
  ///@}

  ///@{
  /**
   * When on, the slice passes through the centre of the domain's bounds instead of
   * Position. On by default; SetPosition turns it off.
   */
  vtkSetMacro(UseDomainCentre, bool);
  vtkGetMacro(UseDomainCentre, bool);
  vtkBooleanMacro(UseDomainCentre, bool);
  ///@}

  ///@{
  /**
   * Height per unit of the value (default 1).
   */
  vtkSetMacro(ScaleFactor, double);
  vtkGetMacro(ScaleFactor, double);
  ///@}

  ///@{
  /**
   * Finest level whose cells are used; negative (the default, -1) means all levels.
   */
  vtkSetMacro(MaxLevel, int);
  vtkGetMacro(MaxLevel, int);
  ///@}

protected:
  vtkSAMRHeightField();
  ~vtkSAMRHeightField() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestData(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;

  int Axis = 2;
  double Position = 0.0;
  bool UseDomainCentre = true;
  double ScaleFactor = 1.0;
  int MaxLevel = -1;

private:
  vtkSAMRHeightField(const vtkSAMRHeightField&) = delete;
  void operator=(const vtkSAMRHeightField&) = delete;

  // The converted input, kept while it is unchanged (other settings reuse it).
  std::unique_ptr<vtkSAMRHierarchyCache> Cache;
};

#endif
