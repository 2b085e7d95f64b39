/**
 * @class   vtkSAMRVolumeMapper
 * @brief   volume mapper that raycasts a block-structured AMR hierarchy directly
 *
 * vtkSAMRVolumeMapper renders a vtkOverlappingAMR at the resolution of each of its blocks
 * (thesis 5.5): rays walk the kd blocks front to back, sample each block with a step scaled
 * to its level and the opacity corrected for it (eq. 5.2, no seams between levels), stop
 * early once opaque, and optionally integrate adaptively (4.3) and cut the hierarchy where
 * cells project below LODPixelThreshold pixels (5.5.4). No resampling to a uniform grid.
 *
 * Use it like vtkSmartVolumeMapper: a vtkVolume with a vtkVolumeProperty (colour transfer
 * function, scalar opacity, scalar opacity unit distance, interpolation type) in a renderer.
 * Cell data is sampled per cell with nearest interpolation (the property's default) and C0
 * trilinearly, through the vertex resampling of vtkSAMRCellToPoint (kept across frames),
 * with linear interpolation; point data is always trilinear.
 * Opaque geometry occludes the volume through the depth buffer. The scalar array is chosen
 * with SelectScalarArray (cell or point data; default: GetArrayToRender()).
 * RenderImage() is a windowless path to an image, for batch use and the samrvis command.
 *
 * All algorithms are implemented in Rust (crate samr); this class only translates camera,
 * property and pipeline information.
 */
#ifndef vtkSAMRVolumeMapper_h
#define vtkSAMRVolumeMapper_h

#include "vtkAbstractVolumeMapper.h"
#include "vtkSAMRModule.h" // for export macro

#include <memory> // for std::unique_ptr
#include <string> // for std::string

class vtkCamera;
class vtkImageData;

class VTKSAMR_EXPORT vtkSAMRVolumeMapper : public vtkAbstractVolumeMapper
{
public:
  static vtkSAMRVolumeMapper* New();
  vtkTypeMacro(vtkSAMRVolumeMapper, vtkAbstractVolumeMapper);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /**
   * Level-0 sample distance in world units; finer levels use it divided by their ratio.
   * Non-positive (the default, -1) takes half the smallest level-0 cell size; NaN or infinity
   * makes the frame fail with an error.
   */
  vtkSetMacro(SampleDistance, double);
  vtkGetMacro(SampleDistance, double);
  ///@}

  ///@{
  /**
   * Adaptive trapezoid/Simpson integration (thesis 4.3) with relative Tolerance, instead of
   * fixed steps. Default off, tolerance 3e-3 (the core's default, samr::render::AdaptiveParams).
   */
  vtkSetMacro(Adaptive, bool);
  vtkGetMacro(Adaptive, bool);
  vtkBooleanMacro(Adaptive, bool);
  vtkSetMacro(Tolerance, double);
  vtkGetMacro(Tolerance, double);
  ///@}

  ///@{
  /**
   * Level of detail: a refined block is drawn with its own cells when the finer cells would
   * project to fewer than this many pixels (0, the default, disables it); and the finest
   * level drawn (-1, the default: all).
   */
  vtkSetMacro(LODPixelThreshold, double);
  vtkGetMacro(LODPixelThreshold, double);
  vtkSetMacro(MaxLevel, int);
  vtkGetMacro(MaxLevel, int);
  ///@}

  ///@{
  /**
   * Rays stop once their opacity reaches this value, in (0, 1] (default 0.99).
   */
  vtkSetClampMacro(EarlyTerminationThreshold, double, 1e-6, 1.0);
  vtkGetMacro(EarlyTerminationThreshold, double);
  ///@}

  ///@{
  /**
   * Classify vertex samples before interpolating them (pre-classification) instead of the
   * default post-classification (thesis 3.4.1).
   */
  vtkSetMacro(PreClassification, bool);
  vtkGetMacro(PreClassification, bool);
  vtkBooleanMacro(PreClassification, bool);
  ///@}

  ///@{
  /**
   * Render on the GPU through wgpu (thesis 5.5.1–5.5.2; default off). Used for fixed steps,
   * in RenderImage and in scenes (rays stop at the opaque geometry of the depth buffer as on
   * the CPU); frames with adaptive integration, and machines without a GPU adapter, render
   * on the CPU (with a warning). GetLastFrameOnGPU() tells which ran.
   */
  vtkSetMacro(UseGPU, bool);
  vtkGetMacro(UseGPU, bool);
  vtkBooleanMacro(UseGPU, bool);
  vtkGetMacro(LastFrameOnGPU, bool);
  ///@}

  ///@{
  /**
   * Empty-space skipping (default on): per macro-cell of 8³ cells of every patch the value
   * range is computed once per array, and the samples of macro-cells whose range the transfer
   * function maps to zero opacity are left out, on the CPU and on the GPU. Only samples that
   * would add nothing are left out and the others keep their positions, so the image is the
   * same; off evaluates every step (for comparison, e.g. with GetLastEvaluations()).
   */
  vtkSetMacro(EmptySpaceSkipping, bool);
  vtkGetMacro(EmptySpaceSkipping, bool);
  vtkBooleanMacro(EmptySpaceSkipping, bool);
  ///@}

  /**
   * Renders the volume as `camera` sees it into `output` (width × height, 4-component
   * unsigned char RGBA, straight alpha over a transparent background) without a window.
   * Returns 1 on success, 0 on failure (with an error reported).
   */
  int RenderImage(vtkCamera* camera, vtkVolume* volume, int width, int height, vtkImageData* output);

  /**
   * The name of the array this mapper renders for its input as it is now (update the input
   * first): the one SelectScalarArray named, else the default every samrvis algorithm uses
   * (the first scalar cell array on every block, by name; else the first scalar point array
   * on every block); "" without input or array. The samrvis command takes its default
   * colour range from this array.
   */
  std::string GetArrayToRender();

  /**
   * Field evaluations of the last frame (benchmarks compare fixed and adaptive integration).
   */
  vtkGetMacro(LastEvaluations, vtkTypeUInt64);

  /**
   * Memory after the last frame, in bytes (benchmarks): the rendered array's samples as
   * converted from the input; the acceleration structures kept across frames (kd trees and
   * the vertex tables of the render cache); and, for cell data rendered with linear
   * interpolation, the samples of the cached C0 vertex resampling (0 otherwise).
   */
  vtkGetMacro(LastHierarchyBytes, vtkTypeUInt64);
  vtkGetMacro(LastAccelerationBytes, vtkTypeUInt64);
  vtkGetMacro(LastResampledBytes, vtkTypeUInt64);

  void Render(vtkRenderer* ren, vtkVolume* vol) override;
  double* GetBounds() override;
  using vtkAbstractVolumeMapper::GetBounds;

protected:
  vtkSAMRVolumeMapper();
  ~vtkSAMRVolumeMapper() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;

  double SampleDistance = -1.0;
  bool Adaptive = false;
  double Tolerance = 3e-3;
  double LODPixelThreshold = 0.0;
  int MaxLevel = -1;
  double EarlyTerminationThreshold = 0.99;
  bool PreClassification = false;
  bool UseGPU = false;
  bool EmptySpaceSkipping = true;
  bool LastFrameOnGPU = false;
  vtkTypeUInt64 LastEvaluations = 0;
  vtkTypeUInt64 LastHierarchyBytes = 0;
  vtkTypeUInt64 LastAccelerationBytes = 0;
  vtkTypeUInt64 LastResampledBytes = 0;

private:
  vtkSAMRVolumeMapper(const vtkSAMRVolumeMapper&) = delete;
  void operator=(const vtkSAMRVolumeMapper&) = delete;

  struct Internals;
  std::unique_ptr<Internals> Internal;
};

#endif
