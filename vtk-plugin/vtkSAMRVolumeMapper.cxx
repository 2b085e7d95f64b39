#include "vtkSAMRVolumeMapper.h"

#include "vtkSAMRArraySelection.h"
#include "vtkSAMRHierarchyCache.h" // includes the cxx bridge header
#include "vtkSAMRProgress.h"

#include "vtkCamera.h"
#include "vtkColorTransferFunction.h"
#include "vtkDataObject.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkMath.h"
#include "vtkMatrix4x4.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkOverlappingAMR.h"
#include "vtkPiecewiseFunction.h"
#include "vtkPointData.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkSmartPointer.h"
#include "vtkUnsignedCharArray.h"
#include "vtkVolume.h"
#include "vtkVolumeProperty.h"

#include <algorithm>
#include <exception>
#include <limits>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkSAMRVolumeMapper);

struct vtkSAMRVolumeMapper::Internals
{
  // The converted input and, for linear interpolation of cell data, its resampling to the
  // vertices (5.3.0.2), kept across frames.
  vtkSAMRHierarchyCache Cache;

  // Converts the input (cached across frames) and renders one frame of `self`'s settings;
  // false after an error. `stops` is empty or per pixel the world point of opaque geometry.
  bool Frame(vtkSAMRVolumeMapper* self, vtkCamera* cam, vtkVolume* vol, int width, int height,
    rust::Vec<double>&& stops, samrcxx::RenderResult& out);
};

namespace
{
// Entries of the transfer-function table handed to the core.
constexpr int TableSize = 256;
}

//------------------------------------------------------------------------------
vtkSAMRVolumeMapper::vtkSAMRVolumeMapper()
  : Internal(std::make_unique<Internals>())
{
}

//------------------------------------------------------------------------------
vtkSAMRVolumeMapper::~vtkSAMRVolumeMapper() = default;

//------------------------------------------------------------------------------
int vtkSAMRVolumeMapper::FillInputPortInformation(int vtkNotUsed(port), vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkOverlappingAMR");
  return 1;
}

//------------------------------------------------------------------------------
double* vtkSAMRVolumeMapper::GetBounds()
{
  vtkOverlappingAMR* amr = vtkOverlappingAMR::SafeDownCast(this->GetInputDataObject(0, 0));
  if (!amr || amr->GetNumberOfLevels() == 0)
  {
    vtkMath::UninitializeBounds(this->Bounds);
  }
  else
  {
    amr->GetBounds(this->Bounds);
  }
  return this->Bounds;
}

namespace
{
// Fills the camera and transfer-function part of a request; "" or why it cannot.
std::string Describe(vtkCamera* cam, vtkVolumeProperty* prop, int width, int height,
  samrcxx::RenderRequest& r)
{
  if (!cam || !prop)
  {
    return "a camera and a volume property are needed";
  }
  if (width <= 0 || height <= 0)
  {
    return "image size " + std::to_string(width) + "x" + std::to_string(height) + " has no pixels";
  }
  double p[3], f[3], u[3];
  cam->GetPosition(p);
  cam->GetFocalPoint(f);
  cam->GetViewUp(u);
  for (int a = 0; a < 3; ++a)
  {
    r.eye[a] = p[a];
    r.target[a] = f[a];
    r.up[a] = u[a];
  }
  r.perspective = !cam->GetParallelProjection();
  r.view_angle_or_scale = r.perspective ? cam->GetViewAngle() : cam->GetParallelScale();
  r.width = static_cast<std::size_t>(width);
  r.height = static_cast<std::size_t>(height);

  vtkPiecewiseFunction* opacity = prop->GetScalarOpacity(0);
  const bool gray = prop->GetColorChannels(0) == 1;
  vtkColorTransferFunction* colour = gray ? nullptr : prop->GetRGBTransferFunction(0);
  vtkPiecewiseFunction* grayTF = gray ? prop->GetGrayTransferFunction(0) : nullptr;
  double range[2];
  opacity->GetRange(range);
  if (colour && colour->GetSize() > 0)
  {
    const double* cr = colour->GetRange();
    range[0] = std::min(range[0], cr[0]);
    range[1] = std::max(range[1], cr[1]);
  }
  if (!(range[1] > range[0]))
  {
    return "the volume property's transfer functions span no scalar range";
  }
  r.vmin = range[0];
  r.vmax = range[1];
  r.table.clear();
  for (int i = 0; i < TableSize; ++i)
  {
    const double v = range[0] + (range[1] - range[0]) * i / (TableSize - 1);
    double rgb[3] = { 1.0, 1.0, 1.0 };
    if (colour)
    {
      colour->GetColor(v, rgb);
    }
    else if (grayTF)
    {
      rgb[0] = rgb[1] = rgb[2] = grayTF->GetValue(v);
    }
    for (double c : { rgb[0], rgb[1], rgb[2], opacity->GetValue(v) })
    {
      r.table.push_back(std::min(1.0, std::max(0.0, c)));
    }
  }
  r.unit_distance = prop->GetScalarOpacityUnitDistance(0);
  for (int k = 0; k < 4; ++k)
  {
    r.background[k] = 0.0;
  }
  return "";
}
}

//------------------------------------------------------------------------------
void vtkSAMRVolumeMapper::Render(vtkRenderer* ren, vtkVolume* vol)
{
  if (vtkAlgorithm* alg = this->GetInputAlgorithm())
  {
    alg->Update();
  }
  const int* size = ren->GetSize();
  const int* origin = ren->GetOrigin();
  const int w = size[0], h = size[1];
  if (w <= 0 || h <= 0)
  {
    return;
  }
  vtkCamera* cam = ren->GetActiveCamera();

  // Opaque geometry already drawn stops the rays: unproject the depth buffer to world points.
  std::vector<float> depth(static_cast<std::size_t>(w) * h);
  ren->GetRenderWindow()->GetZbufferData(
    origin[0], origin[1], origin[0] + w - 1, origin[1] + h - 1, depth.data());
  vtkNew<vtkMatrix4x4> toWorld;
  toWorld->DeepCopy(cam->GetCompositeProjectionTransformMatrix(ren->GetTiledAspectRatio(), -1, 1));
  toWorld->Invert();
  rust::Vec<double> stops;
  stops.reserve(3 * depth.size());
  bool any = false;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int row = 0; row < h; ++row)
  {
    const int y = h - 1 - row; // the core's rows run top to bottom
    for (int x = 0; x < w; ++x)
    {
      const float z = depth[static_cast<std::size_t>(y) * w + x];
      if (!(z < 1.0f))
      {
        stops.push_back(nan);
        stops.push_back(nan);
        stops.push_back(nan);
        continue;
      }
      any = true;
      const double ndc[4] = { 2.0 * (x + 0.5) / w - 1.0, 2.0 * (y + 0.5) / h - 1.0,
        2.0 * z - 1.0, 1.0 };
      double world[4];
      toWorld->MultiplyPoint(ndc, world);
      for (int a = 0; a < 3; ++a)
      {
        stops.push_back(world[a] / world[3]);
      }
    }
  }
  if (!any)
  {
    stops.clear();
  }

  samrcxx::RenderResult frame;
  if (!this->Internal->Frame(this, cam, vol, w, h, std::move(stops), frame))
  {
    return;
  }

  // Straight-alpha RGBA8, rows bottom to top, blended over the frame buffer pixel for pixel
  // (the rays already stopped at the geometry, so what lies in front of the volume stays).
  std::vector<unsigned char> image(4 * static_cast<std::size_t>(w) * h);
  const std::size_t rowBytes = 4 * static_cast<std::size_t>(w);
  for (int row = 0; row < h; ++row)
  {
    std::copy_n(frame.rgba8.data() + row * rowBytes, rowBytes,
      image.data() + static_cast<std::size_t>(h - 1 - row) * rowBytes);
  }
  ren->GetRenderWindow()->SetRGBACharPixelData(
    origin[0], origin[1], origin[0] + w - 1, origin[1] + h - 1, image.data(), 0, 1);
}

//------------------------------------------------------------------------------
int vtkSAMRVolumeMapper::RenderImage(
  vtkCamera* camera, vtkVolume* volume, int width, int height, vtkImageData* output)
{
  if (!output)
  {
    vtkErrorMacro(<< "RenderImage needs an output image");
    return 0;
  }
  if (vtkAlgorithm* alg = this->GetInputAlgorithm())
  {
    alg->Update();
  }
  samrcxx::RenderResult frame;
  if (!this->Internal->Frame(this, camera, volume, width, height, rust::Vec<double>(), frame))
  {
    return 0;
  }
  output->SetDimensions(width, height, 1);
  vtkNew<vtkUnsignedCharArray> rgba;
  rgba->SetName("RGBA");
  rgba->SetNumberOfComponents(4);
  rgba->SetNumberOfTuples(static_cast<vtkIdType>(width) * height);
  const std::size_t rowBytes = 4 * static_cast<std::size_t>(width);
  for (int row = 0; row < height; ++row)
  {
    std::copy_n(frame.rgba8.data() + row * rowBytes, rowBytes,
      rgba->GetPointer(4 * static_cast<vtkIdType>(height - 1 - row) * width));
  }
  output->GetPointData()->SetScalars(rgba);
  return 1;
}

//------------------------------------------------------------------------------
bool vtkSAMRVolumeMapper::Internals::Frame(vtkSAMRVolumeMapper* self, vtkCamera* cam,
  vtkVolume* vol, int width, int height, rust::Vec<double>&& stops, samrcxx::RenderResult& out)
{
  Internals& in = *this;
  vtkOverlappingAMR* amr = vtkOverlappingAMR::SafeDownCast(self->GetInputDataObject(0, 0));
  if (!amr)
  {
    vtkErrorWithObjectMacro(self, << "vtkSAMRVolumeMapper needs a vtkOverlappingAMR input");
    return false;
  }
  try
  {
    vtkNew<vtkInformation> arrayInfo;
    if (self->GetArrayName() && self->GetArrayName()[0] != '\0')
    {
      arrayInfo->Set(vtkDataObject::FIELD_NAME(), self->GetArrayName());
    }
    const samrcxx::SamrHierarchy& hierarchy = in.Cache.Hierarchy(self, amr, arrayInfo);
    const std::string field = vtkSAMRArraySelection::SelectField(arrayInfo, hierarchy);
    if (field.empty())
    {
      vtkErrorWithObjectMacro(self, << "the input has no scalar array to render");
      return false;
    }
    samrcxx::RenderRequest r;
    const std::string why =
      Describe(cam, vol ? vol->GetProperty() : nullptr, width, height, r);
    if (!why.empty())
    {
      vtkErrorWithObjectMacro(self, << why);
      return false;
    }
    r.sample_distance = self->GetSampleDistance();
    r.max_level = self->GetMaxLevel();
    r.lod_pixels = self->GetLODPixelThreshold();
    r.early_termination = self->GetEarlyTerminationThreshold();
    r.adaptive = self->GetAdaptive();
    r.tolerance = self->GetTolerance();
    r.pre_classification = self->GetPreClassification();
    r.gpu = self->GetUseGPU();
    r.empty_space_skipping = self->GetEmptySpaceSkipping();
    r.stop_points = std::move(stops);
    // The property's interpolation type decides how cell data is sampled: nearest (VTK's
    // default) per cell, linear through the C0 vertex resampling, kept across frames.
    // Vertex data is always trilinear.
    const rust::Str name(field.data(), field.size());
    const samrcxx::SamrHierarchy* source = &hierarchy;
    if (vol->GetProperty()->GetInterpolationType() == VTK_LINEAR_INTERPOLATION &&
      !hierarchy.field_is_vertex(name))
    {
      source = &in.Cache.Resampled(field);
    }
    vtkSAMRProgress progress(self, 0.0, 1.0);
    out = source->render(name, r, progress);
    if (out.rgba8.size() != 4 * static_cast<std::size_t>(width) * height)
    {
      vtkErrorWithObjectMacro(self, << "inconsistent image from the samr core");
      return false;
    }
    self->LastEvaluations = out.evaluations;
    self->LastFrameOnGPU = out.on_gpu;
    const samrcxx::MemoryUse own = hierarchy.memory_use(name);
    self->LastHierarchyBytes = own.field_bytes;
    self->LastAccelerationBytes = own.kd_bytes + own.cache_bytes;
    self->LastResampledBytes = 0;
    if (source != &hierarchy)
    {
      const samrcxx::MemoryUse resampled = source->memory_use(name);
      // The resampling's kd tree shares the input's nodes: counted once.
      self->LastAccelerationBytes +=
        (resampled.kd_shared ? 0 : resampled.kd_bytes) + resampled.cache_bytes;
      self->LastResampledBytes = resampled.field_bytes;
    }
    if (self->GetUseGPU() && !out.on_gpu)
    {
      vtkWarningWithObjectMacro(self,
        << "UseGPU is on, but this frame was rendered on the CPU (no GPU adapter, or "
           "adaptive integration)");
    }
  }
  catch (const std::exception& e)
  {
    if (!self->GetAbortExecute())
    {
      vtkErrorWithObjectMacro(self, << e.what());
    }
    return false;
  }
  return true;
}

//------------------------------------------------------------------------------
std::string vtkSAMRVolumeMapper::GetArrayToRender()
{
  if (this->GetArrayName() && this->GetArrayName()[0] != '\0')
  {
    return this->GetArrayName();
  }
  if (this->GetNumberOfInputConnections(0) == 0)
  {
    return std::string();
  }
  return vtkSAMRArraySelection::DefaultArray(
    vtkOverlappingAMR::SafeDownCast(this->GetInputDataObject(0, 0)));
}

//------------------------------------------------------------------------------
void vtkSAMRVolumeMapper::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "SampleDistance: " << this->SampleDistance << "\n";
  os << indent << "Adaptive: " << (this->Adaptive ? "On" : "Off") << "\n";
  os << indent << "Tolerance: " << this->Tolerance << "\n";
  os << indent << "LODPixelThreshold: " << this->LODPixelThreshold << "\n";
  os << indent << "MaxLevel: " << this->MaxLevel << "\n";
  os << indent << "EarlyTerminationThreshold: " << this->EarlyTerminationThreshold << "\n";
  os << indent << "PreClassification: " << (this->PreClassification ? "On" : "Off") << "\n";
  os << indent << "UseGPU: " << (this->UseGPU ? "On" : "Off") << "\n";
  os << indent << "EmptySpaceSkipping: " << (this->EmptySpaceSkipping ? "On" : "Off") << "\n";
}
