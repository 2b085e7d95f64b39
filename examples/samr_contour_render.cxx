// Reads an AMR file (AMReX plotfile folder, Enzo .hierarchy or .vthb), writes a crack-free
// isosurface of a cell array as .vtp and a volume rendering as .png, with samrvis.
//   samr_contour_render FILE ARRAY ISOVALUE OUT.vtp OUT.png
#include "vtkSAMRContour.h"
#include "vtkSAMRVolumeMapper.h"

#include <vtkAMREnzoReader.h>
#include <vtkAMReXGridReader.h>
#include <vtkCamera.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkColorTransferFunction.h>
#include <vtkDataArraySelection.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkOverlappingAMR.h>
#include <vtkPNGWriter.h>
#include <vtkPiecewiseFunction.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkUniformGrid.h>
#include <vtkVolume.h>
#include <vtkVolumeProperty.h>
#include <vtkXMLPolyDataWriter.h>
#include <vtkXMLUniformGridAMRReader.h>

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <string>

int main(int argc, char* argv[])
{
  if (argc != 6)
  {
    std::cerr << "usage: " << argv[0] << " FILE ARRAY ISOVALUE OUT.vtp OUT.png\n";
    return 2;
  }
  const std::string file = argv[1];
  vtkSmartPointer<vtkAlgorithm> reader;
  if (file.size() > 10 && file.substr(file.size() - 10) == ".hierarchy")
  {
    auto enzo = vtkSmartPointer<vtkAMREnzoReader>::New();
    enzo->SetFileName(file.c_str());
    enzo->SetMaxLevel(100); // VTK's AMR readers read level 0 and no arrays unless told
    enzo->GetCellDataArraySelection()->EnableAllArrays();
    reader = enzo;
  }
  else if (file.size() > 5 && file.substr(file.size() - 5) == ".vthb")
  {
    auto xml = vtkSmartPointer<vtkXMLUniformGridAMRReader>::New();
    xml->SetFileName(file.c_str());
    xml->SetMaximumLevelsToReadByDefault(0);
    reader = xml;
  }
  else
  {
    auto amrex = vtkSmartPointer<vtkAMReXGridReader>::New();
    amrex->SetFileName(file.c_str());
    amrex->SetMaxLevel(100);
    amrex->GetCellDataArraySelection()->EnableAllArrays();
    reader = amrex;
  }

  vtkNew<vtkSAMRContour> contour; // one watertight surface across all levels
  contour->SetInputConnection(reader->GetOutputPort());
  contour->SetInputArrayToProcess(0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_CELLS, argv[2]);
  contour->SetValue(0, std::atof(argv[3]));
  contour->SetModeToSmooth();
  vtkNew<vtkXMLPolyDataWriter> surface;
  surface->SetInputConnection(contour->GetOutputPort());
  surface->SetFileName(argv[4]);
  if (surface->Write() != 1 || surface->GetErrorCode() != 0)
  {
    std::cerr << "could not write " << argv[4] << "\n";
    return 1;
  }
  std::cout << argv[4] << ": " << contour->GetOutput()->GetNumberOfCells() << " triangles\n";

  double range[2];
  vtkOverlappingAMR::SafeDownCast(reader->GetOutputDataObject(0))
    ->GetDataSet(0, 0)
    ->GetCellData()
    ->GetArray(argv[2])
    ->GetRange(range);
  // Colour and opacity rising over the decades of the range (densities span many), linearly
  // where the range is not positive.
  vtkNew<vtkColorTransferFunction> colour;
  vtkNew<vtkPiecewiseFunction> opacity;
  const bool decades = range[0] > 0 && range[1] > 100 * range[0];
  for (int k = 0; k <= 4; ++k)
  {
    const double f = k / 4.0;
    const double v = decades ? range[0] * std::pow(range[1] / range[0], f)
                             : range[0] + f * (range[1] - range[0]);
    colour->AddRGBPoint(v, 0.1 + 0.8 * f, 0.3 + 0.4 * f * (1 - f), 0.9 - 0.8 * f);
    opacity->AddPoint(v, 0.9 * f * f);
  }
  vtkNew<vtkVolumeProperty> property;
  property->SetColor(colour);
  property->SetScalarOpacity(opacity);
  property->SetInterpolationTypeToLinear();
  vtkNew<vtkSAMRVolumeMapper> mapper; // the hierarchy itself, no resampling
  mapper->SetInputConnection(reader->GetOutputPort());
  mapper->SelectScalarArray(argv[2]);
  vtkNew<vtkVolume> volume;
  volume->SetMapper(mapper);
  volume->SetProperty(property);
  double b[6];
  mapper->GetBounds(b);
  vtkNew<vtkCamera> camera;
  camera->SetFocalPoint(0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), 0.5 * (b[4] + b[5]));
  camera->SetPosition(0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), b[5] + 2.0 * (b[1] - b[0]));
  vtkNew<vtkImageData> image;
  if (mapper->RenderImage(camera, volume, 256, 256, image) != 1)
  {
    std::cerr << "rendering failed\n";
    return 1;
  }
  vtkNew<vtkPNGWriter> png;
  png->SetInputData(image);
  png->SetFileName(argv[5]);
  png->Write();
  if (png->GetErrorCode() != 0)
  {
    std::cerr << "could not write " << argv[5] << "\n";
    return 1;
  }
  std::cout << argv[5] << ": 256x256 volume rendering\n";
  return 0;
}
