/**
 * @class   vtkSAMRTemporalInterpolator
 * @brief   any time between the key frames of a time-dependent AMR series, patches moving
 *
 * Upstream reports TIME_STEPS (the key frames, e.g. one per root-level step of an AMReX or
 * Enzo run); vtkSAMRTemporalInterpolator answers any UPDATE_TIME_STEP in their range with a
 * vtkOverlappingAMR (thesis section 5.6). It requests the 2 key frames around the time (4 for
 * Hermite interpolation), merges their grids into one intermediate hierarchy — per level the
 * union of the key frames' cells, re-cut into disjoint boxes by Berger–Rigoutsos clustering
 * per parent box — projects every key frame's arrays onto it (cell data: finest covering cell;
 * point data: the C0 interpolant) and blends them in time. The merged grid and projections
 * are kept while the key frames stay the same, so another time between them costs only the
 * blend. Unlike vtkTemporalInterpolator, which pairs blocks by index, this works when the
 * patches move, appear and vanish between key frames.
 *
 * InterpolationMethod: LINEAR (eq. 5.6), HERMITE (cubic, Catmull-Rom derivatives from the
 * neighbouring key frames, eq. 5.7–5.8), or FLUX (cubic Hermite of the density array with
 * derivatives −div(ρv) from DensityArray and the three VelocityArrays, eq. 5.9–5.10; other
 * arrays linear). At a key frame's own time the output is that key frame, unchanged.
 *
 * Every array present on every block of every key frame is carried (as double). The output
 * reports TIME_RANGE and no TIME_STEPS: time is continuous. A time outside the key frames,
 * key frames whose root grids or refinement ratios differ, missing arrays and a method that
 * needs more key frames than there are fail the request with an error naming the cause.
 *
 * All algorithms are implemented in Rust (crate samr); this class only translates
 * pipeline information.
 */

#ifndef vtkSAMRTemporalInterpolator_h
#define vtkSAMRTemporalInterpolator_h

#include "vtkMultiTimeStepAlgorithm.h"
#include "vtkSAMRModule.h" // for export macro

#include <memory> // for std::unique_ptr
#include <string> // for std::string
#include <vector> // for std::vector

class VTKSAMR_EXPORT vtkSAMRTemporalInterpolator : public vtkMultiTimeStepAlgorithm
{
public:
  static vtkSAMRTemporalInterpolator* New();
  vtkTypeMacro(vtkSAMRTemporalInterpolator, vtkMultiTimeStepAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum
  {
    LINEAR = 0,
    HERMITE = 1,
    FLUX = 2
  };

  ///@{
  /**
   * The temporal interpolant (default LINEAR).
   */
  vtkSetClampMacro(InterpolationMethod, int, LINEAR, FLUX);
  vtkGetMacro(InterpolationMethod, int);
  void SetInterpolationMethodToLinear() { this->SetInterpolationMethod(LINEAR); }
  void SetInterpolationMethodToHermite() { this->SetInterpolationMethod(HERMITE); }
  void SetInterpolationMethodToFlux() { this->SetInterpolationMethod(FLUX); }
  ///@}

  ///@{
  /**
   * The density and velocity cell arrays of FLUX interpolation.
   */
  vtkSetStringMacro(DensityArray);
  vtkGetStringMacro(DensityArray);
  void SetVelocityArrays(const char* vx, const char* vy, const char* vz);
  const char* GetVelocityArray(int component) const;
  ///@}

  ///@{
  /**
   * Berger–Rigoutsos efficiency (0, 1] (default 0.8) and minimal box extent (default 2) of the
   * merged grid's boxes: higher efficiency gives more, tighter boxes.
   */
  vtkSetClampMacro(ClusterEfficiency, double, 1e-6, 1.0);
  vtkGetMacro(ClusterEfficiency, double);
  vtkSetClampMacro(MinimumBoxExtent, int, 1, VTK_INT_MAX);
  vtkGetMacro(MinimumBoxExtent, int);
  ///@}

  /**
   * After an update between key frames: per level of the merged grid its cells and boxes
   * beside the union of the key frames' cells and the largest key frame's; empty otherwise.
   */
  const char* GetSummary() const { return this->Summary.c_str(); }

protected:
  vtkSAMRTemporalInterpolator();
  ~vtkSAMRTemporalInterpolator() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int FillOutputPortInformation(int port, vtkInformation* info) override;
  int RequestDataObject(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestUpdateExtent(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int Execute(vtkInformation* request, const std::vector<vtkSmartPointer<vtkDataObject>>& inputs,
    vtkInformationVector* outputVector) override;

private:
  vtkSAMRTemporalInterpolator(const vtkSAMRTemporalInterpolator&) = delete;
  void operator=(const vtkSAMRTemporalInterpolator&) = delete;

  int InterpolationMethod = LINEAR;
  char* DensityArray = nullptr;
  std::string VelocityArrays[3];
  double ClusterEfficiency = 0.8;
  int MinimumBoxExtent = 2;

  /// The input's key-frame times, the key frames requested and the time asked for.
  std::vector<double> InputTimes;
  std::vector<double> RequestedTimes;
  double RequestedTime = 0.0;
  bool TimeOutside = false;
  std::string Summary;

  struct Cache;
  std::unique_ptr<Cache> KeyFrames;
};

#endif
