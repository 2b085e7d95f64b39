#include "vtkSAMRDecomposition.h"

#include "vtkSAMRHierarchyConverter.h" // includes the cxx bridge header

#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkIdTypeArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkOverlappingAMR.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkUnsignedCharArray.h"

#include <exception>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkSAMRDecomposition);

namespace
{
constexpr int FacesPerBlock = 6;
constexpr int PointsPerBlock = 8;
// Point k of a block is corner (k & 1, (k >> 1) & 1, (k >> 2) & 1) of its bounds; the
// faces are listed -x, +x, -y, +y, -z, +z, each ordered so that its normal points out.
constexpr vtkIdType Faces[FacesPerBlock][4] = {
  { 0, 4, 6, 2 },
  { 1, 3, 7, 5 },
  { 0, 1, 5, 4 },
  { 2, 6, 7, 3 },
  { 0, 2, 3, 1 },
  { 4, 5, 7, 6 },
};
}

//------------------------------------------------------------------------------
vtkSAMRDecomposition::vtkSAMRDecomposition() = default;

//------------------------------------------------------------------------------
vtkSAMRDecomposition::~vtkSAMRDecomposition() = default;

//------------------------------------------------------------------------------
int vtkSAMRDecomposition::FillInputPortInformation(int vtkNotUsed(port), vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkOverlappingAMR");
  return 1;
}

//------------------------------------------------------------------------------
int vtkSAMRDecomposition::RequestData(vtkInformation* vtkNotUsed(request),
  vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  this->Summary.clear();
  vtkOverlappingAMR* input = vtkOverlappingAMR::GetData(inputVector[0], 0);
  vtkPolyData* output = vtkPolyData::GetData(outputVector, 0);
  if (!input || !output)
  {
    vtkErrorMacro(<< "expected a vtkOverlappingAMR input and a vtkPolyData output");
    return 0;
  }
  this->UpdateProgress(0.0);

  try
  {
    std::vector<std::string> warnings, notes;
    rust::Box<samrcxx::SamrHierarchy> hierarchy =
      vtkSAMRHierarchyConverter::Convert(input, &warnings, &notes);
    for (const std::string& w : warnings)
    {
      vtkWarningMacro(<< w);
    }
    for (const std::string& n : notes)
    {
      vtkDebugMacro(<< n);
    }
    if (this->GetAbortExecute())
    {
      return 1;
    }
    this->UpdateProgress(0.5);

    const samrcxx::BlockList blocks = hierarchy->kd_blocks(this->MaxLevel, this->LeavesOnly);
    const vtkIdType numBlocks = static_cast<vtkIdType>(blocks.level.size());
    if (blocks.bounds.size() != static_cast<std::size_t>(6 * numBlocks) ||
      blocks.refined.size() != blocks.level.size() ||
      blocks.patch_id.size() != blocks.level.size() ||
      blocks.block_id.size() != blocks.level.size())
    {
      vtkErrorMacro(<< "inconsistent block list from the samr core");
      return 0;
    }

    vtkNew<vtkPoints> points;
    points->SetDataTypeToDouble();
    points->SetNumberOfPoints(PointsPerBlock * numBlocks);

    vtkNew<vtkIdTypeArray> offsets;
    vtkNew<vtkIdTypeArray> connectivity;
    offsets->SetNumberOfValues(FacesPerBlock * numBlocks + 1);
    connectivity->SetNumberOfValues(4 * FacesPerBlock * numBlocks);

    vtkNew<vtkIntArray> level;
    level->SetName("level");
    level->SetNumberOfValues(FacesPerBlock * numBlocks);
    vtkNew<vtkUnsignedCharArray> refined;
    refined->SetName("refined");
    refined->SetNumberOfValues(FacesPerBlock * numBlocks);
    vtkNew<vtkIntArray> patchId;
    patchId->SetName("patch_id");
    patchId->SetNumberOfValues(FacesPerBlock * numBlocks);
    vtkNew<vtkIntArray> blockId;
    blockId->SetName("block_id");
    blockId->SetNumberOfValues(FacesPerBlock * numBlocks);

    for (vtkIdType b = 0; b < numBlocks; ++b)
    {
      const double* bb = blocks.bounds.data() + 6 * b;
      for (int k = 0; k < PointsPerBlock; ++k)
      {
        points->SetPoint(PointsPerBlock * b + k, bb[(k & 1) ? 1 : 0], bb[((k >> 1) & 1) ? 3 : 2],
          bb[((k >> 2) & 1) ? 5 : 4]);
      }
      for (int f = 0; f < FacesPerBlock; ++f)
      {
        const vtkIdType cell = FacesPerBlock * b + f;
        offsets->SetValue(cell, 4 * cell);
        for (int v = 0; v < 4; ++v)
        {
          connectivity->SetValue(4 * cell + v, PointsPerBlock * b + Faces[f][v]);
        }
        level->SetValue(cell, blocks.level[b]);
        refined->SetValue(cell, blocks.refined[b]);
        patchId->SetValue(cell, blocks.patch_id[b]);
        blockId->SetValue(cell, blocks.block_id[b]);
      }
    }
    offsets->SetValue(FacesPerBlock * numBlocks, 4 * FacesPerBlock * numBlocks);

    vtkNew<vtkCellArray> quads;
    quads->SetData(offsets, connectivity);

    output->SetPoints(points);
    output->SetPolys(quads);
    output->GetCellData()->AddArray(level);
    output->GetCellData()->AddArray(refined);
    output->GetCellData()->AddArray(patchId);
    output->GetCellData()->AddArray(blockId);

    const rust::String summary = hierarchy->summary();
    this->Summary.assign(summary.data(), summary.size());
  }
  catch (const std::exception& e)
  {
    output->Initialize();
    this->Summary.clear();
    vtkErrorMacro(<< e.what());
    return 0;
  }

  this->UpdateProgress(1.0);
  return 1;
}

//------------------------------------------------------------------------------
void vtkSAMRDecomposition::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "MaxLevel: " << this->MaxLevel << "\n";
  os << indent << "LeavesOnly: " << (this->LeavesOnly ? "On" : "Off") << "\n";
  os << indent << "Summary: " << (this->Summary.empty() ? "(none)" : "(available)") << "\n";
}
