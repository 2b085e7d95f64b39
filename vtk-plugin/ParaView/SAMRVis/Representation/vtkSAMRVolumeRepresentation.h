/**
 * @class   vtkSAMRVolumeRepresentation
 * @brief   ParaView representation that volume renders a vtkOverlappingAMR with
 *          vtkSAMRVolumeMapper
 *
 * The "SAMR Volume" representation type of ParaView's AMR representation: the hierarchy is
 * raycast at the resolution of each block (vtkSAMRVolumeMapper, thesis 5.5), with the colour
 * and opacity transfer functions, scalar opacity unit distance and interpolation type of
 * ParaView's volume representation (vtkVolumeRepresentation), and the mapper's sample
 * distance, adaptive integration, level of detail, finest level and GPU switch.
 *
 * The hierarchy is rendered where it is (builtin session, or the pvserver in client–server
 * sessions, which sends the image): it is never moved between processes. This class only
 * translates pipeline information; the mapper and the samr core do the rendering.
 */
#ifndef vtkSAMRVolumeRepresentation_h
#define vtkSAMRVolumeRepresentation_h

#include "vtkNew.h"                 // for vtkNew
#include "vtkSAMRParaViewModule.h" // for export macro
#include "vtkSmartPointer.h"        // for vtkSmartPointer
#include "vtkVolumeRepresentation.h"

class vtkOverlappingAMR;
class vtkPolyDataMapper;
class vtkSAMRVolumeMapper;

class VTKSAMRPARAVIEW_EXPORT vtkSAMRVolumeRepresentation : public vtkVolumeRepresentation
{
public:
  static vtkSAMRVolumeRepresentation* New();
  vtkTypeMacro(vtkSAMRVolumeRepresentation, vtkVolumeRepresentation);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  int ProcessViewRequest(vtkInformationRequestKey* request_type, vtkInformation* inInfo,
    vtkInformation* outInfo) override;

  ///@{
  /**
   * Forwarded to vtkSAMRVolumeMapper.
   */
  void SetSampleDistance(double distance);
  void SetAdaptive(bool adaptive);
  void SetTolerance(double tolerance);
  void SetLODPixelThreshold(double pixels);
  void SetMaxLevel(int level);
  void SetUseGPU(bool gpu);
  void SetEmptySpaceSkipping(bool skip);
  ///@}

  /**
   * Whether the mapper's last frame was raycast on the GPU.
   */
  bool GetLastFrameOnGPU();

  /**
   * The mapper (for tests and scripts).
   */
  vtkSAMRVolumeMapper* GetMapper();

protected:
  vtkSAMRVolumeRepresentation();
  ~vtkSAMRVolumeRepresentation() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestData(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;
  bool AddToView(vtkView* view) override;
  bool RemoveFromView(vtkView* view) override;

  vtkSmartPointer<vtkOverlappingAMR> Cache;
  vtkNew<vtkSAMRVolumeMapper> Mapper;
  vtkNew<vtkPolyDataMapper> OutlineMapper;

private:
  vtkSAMRVolumeRepresentation(const vtkSAMRVolumeRepresentation&) = delete;
  void operator=(const vtkSAMRVolumeRepresentation&) = delete;
};

#endif
