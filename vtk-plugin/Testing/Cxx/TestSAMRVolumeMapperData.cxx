// vtkSAMRVolumeMapper on the real data sets of SAMRVIS_DATA_DIR. Argument: enzo | amrex |
// chombo | synthetic. The volume renders in an offscreen render window and through the
// windowless RenderImage, with the two images agreeing and the volume visible; an opaque
// square in front of the volume hides it; empty-space skipping on and off give the same image.
// Skips (return code 125) when the data set is
// missing.

#include "vtkSAMRVolumeMapper.h"

#include "SAMRTestUtilities.h"

#include "vtkActor.h"
#include "vtkCamera.h"
#include "vtkCellData.h"
#include "vtkColorTransferFunction.h"
#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkOverlappingAMR.h"
#include "vtkPiecewiseFunction.h"
#include "vtkPlaneSource.h"
#include "vtkPointData.h"
#include "vtkPolyDataMapper.h"
#include "vtkProperty.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkTestErrorObserver.h"
#include "vtkUniformGrid.h"
#include "vtkUnsignedCharArray.h"
#include "vtkVolume.h"
#include "vtkVolumeProperty.h"
#include "vtkWindowToImageFilter.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <string>

namespace
{
constexpr int Size = 64;

void ArrayRange(vtkOverlappingAMR* amr, const std::string& name, double range[2])
{
  range[0] = VTK_DOUBLE_MAX;
  range[1] = VTK_DOUBLE_MIN;
  for (unsigned int l = 0; l < amr->GetNumberOfLevels(); ++l)
  {
    for (unsigned int i = 0; i < amr->GetNumberOfDataSets(l); ++i)
    {
      vtkUniformGrid* g = amr->GetDataSet(l, i);
      vtkDataArray* a = g ? g->GetCellData()->GetArray(name.c_str()) : nullptr;
      if (a)
      {
        double r[2];
        a->GetRange(r);
        range[0] = std::min(range[0], r[0]);
        range[1] = std::max(range[1], r[1]);
      }
    }
  }
}

vtkSmartPointer<vtkUnsignedCharArray> Grab(vtkRenderWindow* win)
{
  win->Render();
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(win);
  grab->ReadFrontBufferOff();
  grab->Update();
  return vtkUnsignedCharArray::SafeDownCast(grab->GetOutput()->GetPointData()->GetScalars());
}
}

int TestSAMRVolumeMapperData(int argc, char* argv[])
{
  vtkSmartPointer<vtkAlgorithm> reader;
  std::string path, array;
  const int status = samrtest::OpenFromArguments(argc, argv, "TestSAMRVolumeMapperData", reader, path, array);
  if (status >= 0)
  {
    return status;
  }
  vtkOverlappingAMR* amr = vtkOverlappingAMR::SafeDownCast(reader->GetOutputDataObject(0));
  double range[2], b[6];
  ArrayRange(amr, array, range);
  samrtest::DomainBounds(amr, b);
  const double diag = std::sqrt((b[1] - b[0]) * (b[1] - b[0]) + (b[3] - b[2]) * (b[3] - b[2]) +
    (b[5] - b[4]) * (b[5] - b[4]));

  vtkNew<vtkColorTransferFunction> colour;
  colour->AddRGBPoint(range[0], 0.1, 0.2, 1.0);
  colour->AddRGBPoint(range[1], 1.0, 0.9, 0.1);
  vtkNew<vtkPiecewiseFunction> opacity;
  opacity->AddPoint(range[0], 0.1);
  opacity->AddPoint(range[1], 0.8);
  vtkNew<vtkVolumeProperty> prop;
  prop->SetColor(colour);
  prop->SetScalarOpacity(opacity);
  prop->SetScalarOpacityUnitDistance(diag / 10.0);
  vtkNew<vtkSAMRVolumeMapper> mapper;
  mapper->SetInputConnection(reader->GetOutputPort());
  mapper->SelectScalarArray(array.c_str());
  vtkNew<vtkVolume> volume;
  volume->SetMapper(mapper);
  volume->SetProperty(prop);
  vtkNew<vtkRenderer> ren;
  ren->AddVolume(volume);
  ren->ResetCamera();
  vtkNew<vtkRenderWindow> win;
  win->SetOffScreenRendering(1);
  win->SetSize(Size, Size);
  win->AddRenderer(ren);
  vtkNew<vtkTest::ErrorObserver> errors;
  mapper->AddObserver(vtkCommand::ErrorEvent, errors);

  int failures = 0;
  vtkSmartPointer<vtkUnsignedCharArray> scene = Grab(win);
  vtkNew<vtkImageData> image;
  if (!mapper->RenderImage(ren->GetActiveCamera(), volume, Size, Size, image) ||
    errors->GetError())
  {
    std::cerr << "FAILED: " << errors->GetErrorMessage() << std::endl;
    return EXIT_FAILURE;
  }
  vtkUnsignedCharArray* rgba =
    vtkUnsignedCharArray::SafeDownCast(image->GetPointData()->GetScalars());
  int lit = 0, differ = 0;
  for (vtkIdType i = 0; i < Size * Size; ++i)
  {
    const double a = rgba->GetTypedComponent(i, 3) / 255.0;
    double worst = 0.0;
    for (int c = 0; c < 3; ++c)
    {
      worst = std::max(worst, std::abs(rgba->GetTypedComponent(i, c) * a - scene->GetTypedComponent(i, c)));
    }
    lit += a > 0.05;
    differ += worst > 6.0;
  }
  std::cout << path << ": " << lit << " of " << Size * Size << " pixels show the volume, "
            << mapper->GetLastEvaluations() << " samples" << std::endl;
  if (lit < Size * Size / 20)
  {
    std::cerr << "FAILED: the volume is (almost) invisible" << std::endl;
    ++failures;
  }
  // Both routes quantise to 8 bits; the scene route blends straight alpha in the frame
  // buffer, which leaves a few percent of pixels a few levels apart.
  if (differ > Size * Size * 3 / 100)
  {
    std::cerr << "FAILED: " << differ << " pixels differ between window and RenderImage" << std::endl;
    ++failures;
  }

  // Empty-space skipping (on by default) leaves the image as it is: with an opacity that is 0
  // over the lower 60 % of the range, RenderImage gives the same bytes with it off, from at
  // most as many samples.
  if (!mapper->GetEmptySpaceSkipping())
  {
    std::cerr << "FAILED: empty-space skipping is off by default" << std::endl;
    ++failures;
  }
  {
    vtkNew<vtkPiecewiseFunction> sparse;
    sparse->AddPoint(range[0], 0.0);
    sparse->AddPoint(range[0] + 0.6 * (range[1] - range[0]), 0.0);
    sparse->AddPoint(range[1], 0.9);
    vtkNew<vtkVolumeProperty> sparseProp;
    sparseProp->SetColor(colour);
    sparseProp->SetScalarOpacity(sparse);
    sparseProp->SetScalarOpacityUnitDistance(diag / 10.0);
    vtkNew<vtkVolume> sparseVolume;
    sparseVolume->SetMapper(mapper);
    sparseVolume->SetProperty(sparseProp);
    vtkNew<vtkImageData> on, off;
    mapper->EmptySpaceSkippingOn();
    const bool okOn = mapper->RenderImage(ren->GetActiveCamera(), sparseVolume, Size, Size, on);
    const vtkTypeUInt64 samplesOn = mapper->GetLastEvaluations();
    mapper->EmptySpaceSkippingOff();
    const bool okOff = mapper->RenderImage(ren->GetActiveCamera(), sparseVolume, Size, Size, off);
    const vtkTypeUInt64 samplesOff = mapper->GetLastEvaluations();
    mapper->EmptySpaceSkippingOn();
    if (!okOn || !okOff || errors->GetError())
    {
      std::cerr << "FAILED: " << errors->GetErrorMessage() << std::endl;
      return EXIT_FAILURE;
    }
    vtkUnsignedCharArray* a = vtkUnsignedCharArray::SafeDownCast(on->GetPointData()->GetScalars());
    vtkUnsignedCharArray* z = vtkUnsignedCharArray::SafeDownCast(off->GetPointData()->GetScalars());
    int bytes = 0;
    for (vtkIdType i = 0; i < 4 * Size * Size; ++i)
    {
      bytes += a->GetValue(i) != z->GetValue(i);
    }
    std::cout << path << ": skipping on " << samplesOn << " samples, off " << samplesOff
              << std::endl;
    if (bytes != 0 || samplesOn > samplesOff || samplesOff == 0)
    {
      std::cerr << "FAILED: skipping on and off differ in " << bytes << " bytes (" << samplesOn
                << " vs " << samplesOff << " samples)" << std::endl;
      ++failures;
    }
  }

  // An opaque square between camera and volume, over the whole view, hides the volume.
  vtkCamera* cam = ren->GetActiveCamera();
  double fp[3], pos[3], c[3];
  cam->GetFocalPoint(fp);
  cam->GetPosition(pos);
  for (int a = 0; a < 3; ++a)
  {
    c[a] = fp[a] + 0.5 * (pos[a] - fp[a]);
  }
  vtkNew<vtkPlaneSource> square;
  square->SetCenter(c);
  square->SetNormal(pos[0] - fp[0], pos[1] - fp[1], pos[2] - fp[2]);
  square->SetOrigin(c[0] - diag, c[1] - diag, c[2]);
  square->SetPoint1(c[0] + diag, c[1] - diag, c[2]);
  square->SetPoint2(c[0] - diag, c[1] + diag, c[2]);
  vtkNew<vtkPolyDataMapper> squareMapper;
  squareMapper->SetInputConnection(square->GetOutputPort());
  vtkNew<vtkActor> actor;
  actor->SetMapper(squareMapper);
  actor->GetProperty()->SetColor(1.0, 0.0, 0.0);
  actor->GetProperty()->LightingOff();
  ren->AddActor(actor);
  ren->ResetCameraClippingRange();
  vtkSmartPointer<vtkUnsignedCharArray> hidden = Grab(win);
  for (vtkIdType i = 0; i < Size * Size; ++i)
  {
    if (hidden->GetTypedComponent(i, 0) < 250 || hidden->GetTypedComponent(i, 1) > 3)
    {
      std::cerr << "FAILED: pixel " << i << " of the volume shows through the opaque square"
                << std::endl;
      ++failures;
      break;
    }
  }
  return failures ? EXIT_FAILURE : EXIT_SUCCESS;
}
