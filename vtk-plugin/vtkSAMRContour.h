/**
 * @class   vtkSAMRContour
 * @brief   crack-free isosurfaces of a block-structured AMR hierarchy
 *
 * vtkSAMRContour extracts isosurfaces from a vtkOverlappingAMR on the leaf cells of its kd
 * decomposition (thesis 5.4.3), so the surface is one welded, watertight mesh across level
 * boundaries with any level jump — unlike vtkContourFilter per block, which leaves cracks.
 *
 * - Point (vertex) data: trilinear contouring; leaf cells touching a finer level are split
 *   conformingly so no cracks or T-vertices appear (5.4.3.2–5.4.3.3).
 * - Cell data, Mode Faces (default): the faces between cells on opposite sides of the value
 *   (nearest-neighbour interpolation, 5.4.3.1), finer faces between levels.
 * - Cell data, Mode Smooth: the cell data is resampled to the vertices (5.3.0.2) first.
 *
 * Contour values are set as in vtkContourFilter (SetValue, SetNumberOfContours,
 * GenerateValues). The array comes from SetInputArrayToProcess(0, 0, 0, association, name);
 * without one the first scalar array is used. The output has the isovalue as point scalars
 * (ComputeScalars, named like the input array), point normals from the field (ComputeNormals),
 * and a cell array `level`. MaxLevel limits the levels used (-1: all). Reduction (default
 * on) re-triangulates the split cells at level boundaries of the trilinear path without
 * their interior points, and merges the surface across aligned groups of cells (compact
 * cubes, within 0.1 cell of the trilinear isosurface): fewer triangles, the same boundary,
 * still watertight.
 *
 * All algorithms are implemented in Rust (crate samr); this class only translates
 * pipeline information. Progress is reported and AbortExecute honoured.
 */
#ifndef vtkSAMRContour_h
#define vtkSAMRContour_h

#include "vtkContourValues.h" // for inline contour value methods
#include "vtkNew.h"           // for vtkNew member
#include "vtkPolyDataAlgorithm.h"
#include "vtkSAMRModule.h" // for export macro

#include <memory> // for std::unique_ptr

class vtkSAMRHierarchyCache;

class VTKSAMR_EXPORT vtkSAMRContour : public vtkPolyDataAlgorithm
{
public:
  static vtkSAMRContour* New();
  vtkTypeMacro(vtkSAMRContour, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum Modes
  {
    FACES = 0,
    SMOOTH = 1
  };

  ///@{
  /**
   * How cell data is contoured: FACES (nearest neighbour, the default) or SMOOTH (through
   * the cell → vertex resampling). Point data is always contoured trilinearly.
   */
  vtkSetClampMacro(Mode, int, FACES, SMOOTH);
  vtkGetMacro(Mode, int);
  void SetModeToFaces() { this->SetMode(FACES); }
  void SetModeToSmooth() { this->SetMode(SMOOTH); }
  ///@}

  ///@{
  /**
   * Contour values, as in vtkContourFilter: the values' own modification time counts in
   * GetMTime(), so setting a value it already has does not execute the filter again.
   */
  void SetValue(int i, double value) { this->ContourValues->SetValue(i, value); }
  double GetValue(int i) { return this->ContourValues->GetValue(i); }
  void SetNumberOfContours(int n) { this->ContourValues->SetNumberOfContours(n); }
  vtkIdType GetNumberOfContours() { return this->ContourValues->GetNumberOfContours(); }
  void GenerateValues(int n, double rangeStart, double rangeEnd)
  {
    this->ContourValues->GenerateValues(n, rangeStart, rangeEnd);
  }
  ///@}

  ///@{
  /**
   * Finest level used; negative (the default, -1) means all levels.
   */
  vtkSetMacro(MaxLevel, int);
  vtkGetMacro(MaxLevel, int);
  ///@}

  ///@{
  /**
   * Triangle reduction of the trilinear path (point data, Mode Smooth), default on.
   */
  vtkSetMacro(Reduction, bool);
  vtkGetMacro(Reduction, bool);
  vtkBooleanMacro(Reduction, bool);
  ///@}

  ///@{
  /**
   * Whether to output the isovalue as point scalars (default on) and point normals from
   * the field gradient (default on).
   */
  vtkSetMacro(ComputeScalars, bool);
  vtkGetMacro(ComputeScalars, bool);
  vtkBooleanMacro(ComputeScalars, bool);
  vtkSetMacro(ComputeNormals, bool);
  vtkGetMacro(ComputeNormals, bool);
  vtkBooleanMacro(ComputeNormals, bool);
  ///@}

  vtkMTimeType GetMTime() override;

protected:
  vtkSAMRContour();
  ~vtkSAMRContour() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestData(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;

  vtkNew<vtkContourValues> ContourValues;
  int Mode = FACES;
  int MaxLevel = -1;
  bool Reduction = true;
  bool ComputeScalars = true;
  bool ComputeNormals = true;

private:
  vtkSAMRContour(const vtkSAMRContour&) = delete;
  void operator=(const vtkSAMRContour&) = delete;

  // The converted input and its resampling for Mode Smooth, kept while the input is
  // unchanged (new isovalues, modes or levels reuse them).
  std::unique_ptr<vtkSAMRHierarchyCache> Cache;
};

#endif
