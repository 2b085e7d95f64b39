#include "vtkSAMRVolumeRepresentation.h"

#include "vtkAlgorithmOutput.h"
#include "vtkDataObject.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkMath.h"
#include "vtkObjectFactory.h"
#include "vtkOutlineSource.h"
#include "vtkOverlappingAMR.h"
#include "vtkPVLODVolume.h"
#include "vtkPVRenderView.h"
#include "vtkPolyDataMapper.h"
#include "vtkRenderer.h"
#include "vtkSAMRVolumeMapper.h"

vtkStandardNewMacro(vtkSAMRVolumeRepresentation);

//------------------------------------------------------------------------------
vtkSAMRVolumeRepresentation::vtkSAMRVolumeRepresentation()
{
  this->Actor->SetMapper(this->Mapper);
  this->OutlineMapper->SetInputConnection(this->OutlineSource->GetOutputPort());
  this->Actor->SetLODMapper(this->OutlineMapper);
}

//------------------------------------------------------------------------------
vtkSAMRVolumeRepresentation::~vtkSAMRVolumeRepresentation() = default;

//------------------------------------------------------------------------------
vtkSAMRVolumeMapper* vtkSAMRVolumeRepresentation::GetMapper()
{
  return this->Mapper;
}

//------------------------------------------------------------------------------
int vtkSAMRVolumeRepresentation::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkOverlappingAMR");
  info->Set(vtkAlgorithm::INPUT_IS_OPTIONAL(), 1);
  return 1;
}

//------------------------------------------------------------------------------
int vtkSAMRVolumeRepresentation::RequestData(
  vtkInformation* request, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  this->Cache = nullptr;
  vtkMath::UninitializeBounds(this->DataBounds);
  this->DataSize = 0;
  if (inputVector[0]->GetNumberOfInformationObjects() == 1)
  {
    if (auto* input = vtkOverlappingAMR::GetData(inputVector[0], 0))
    {
      this->Cache = vtkSmartPointer<vtkOverlappingAMR>::New();
      this->Cache->ShallowCopy(input);
      input->GetBounds(this->DataBounds);
      this->DataSize = input->GetActualMemorySize();
      this->OutlineSource->SetBounds(this->DataBounds);
    }
  }
  return this->Superclass::RequestData(request, inputVector, outputVector);
}

//------------------------------------------------------------------------------
int vtkSAMRVolumeRepresentation::ProcessViewRequest(
  vtkInformationRequestKey* request_type, vtkInformation* inInfo, vtkInformation* outInfo)
{
  if (!this->Superclass::ProcessViewRequest(request_type, inInfo, outInfo))
  {
    return 0;
  }
  if (request_type == vtkPVView::REQUEST_UPDATE())
  {
    vtkPVView::SetPiece(inInfo, this, this->Cache, this->DataSize);
    vtkPVRenderView::SetGeometryBounds(inInfo, this, this->DataBounds);
    // The hierarchy is rendered where it is: a client (pvserver sessions) gets the image,
    // never the data (ParaView's data movers do not carry vtkOverlappingAMR).
    vtkPVRenderView::SetRequiresDistributedRendering(inInfo, this, true);
  }
  else if (request_type == vtkPVView::REQUEST_UPDATE_LOD())
  {
    this->OutlineSource->Update();
    vtkPVView::SetPieceLOD(inInfo, this, this->OutlineSource->GetOutputDataObject(0));
  }
  else if (request_type == vtkPVView::REQUEST_RENDER())
  {
    this->Mapper->SetInputDataObject(vtkPVView::GetPiece(inInfo, this));
    this->OutlineMapper->SetInputConnection(vtkPVRenderView::GetPieceProducerLOD(inInfo, this));
    // The colour array: ColorArrayName, through vtkAlgorithm's input array 0.
    vtkInformation* array = this->GetInputArrayInformation(0);
    if (array && array->Has(vtkDataObject::FIELD_NAME()))
    {
      this->Mapper->SelectScalarArray(array->Get(vtkDataObject::FIELD_NAME()));
    }
  }
  return 1;
}

//------------------------------------------------------------------------------
bool vtkSAMRVolumeRepresentation::AddToView(vtkView* view)
{
  if (auto* rview = vtkPVRenderView::SafeDownCast(view))
  {
    rview->GetRenderer()->AddActor(this->Actor);
    return this->Superclass::AddToView(view);
  }
  return false;
}

//------------------------------------------------------------------------------
bool vtkSAMRVolumeRepresentation::RemoveFromView(vtkView* view)
{
  if (auto* rview = vtkPVRenderView::SafeDownCast(view))
  {
    rview->GetRenderer()->RemoveActor(this->Actor);
    return this->Superclass::RemoveFromView(view);
  }
  return false;
}

//------------------------------------------------------------------------------
void vtkSAMRVolumeRepresentation::SetSampleDistance(double distance)
{
  this->Mapper->SetSampleDistance(distance);
}

void vtkSAMRVolumeRepresentation::SetAdaptive(bool adaptive)
{
  this->Mapper->SetAdaptive(adaptive);
}

void vtkSAMRVolumeRepresentation::SetTolerance(double tolerance)
{
  this->Mapper->SetTolerance(tolerance);
}

void vtkSAMRVolumeRepresentation::SetLODPixelThreshold(double pixels)
{
  this->Mapper->SetLODPixelThreshold(pixels);
}

void vtkSAMRVolumeRepresentation::SetMaxLevel(int level)
{
  this->Mapper->SetMaxLevel(level);
}

void vtkSAMRVolumeRepresentation::SetUseGPU(bool gpu)
{
  this->Mapper->SetUseGPU(gpu);
}

void vtkSAMRVolumeRepresentation::SetEmptySpaceSkipping(bool skip)
{
  this->Mapper->SetEmptySpaceSkipping(skip);
}

bool vtkSAMRVolumeRepresentation::GetLastFrameOnGPU()
{
  return this->Mapper->GetLastFrameOnGPU();
}

//------------------------------------------------------------------------------
void vtkSAMRVolumeRepresentation::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Mapper:\n";
  this->Mapper->PrintSelf(os, indent.GetNextIndent());
}
