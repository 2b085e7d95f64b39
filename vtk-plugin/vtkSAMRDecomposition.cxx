#include "vtkSAMRDecomposition.h"

#include "vtkSAMRExecution.h"
#include "vtkSAMRHierarchyConverter.h" // includes the cxx bridge header
#include "vtkSAMROutputBuilder.h"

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
  return vtkSAMRExecution::RequestData<vtkPolyData>(this, inputVector, outputVector,
    [this](vtkOverlappingAMR* input, vtkPolyData* output) {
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
        return false;
      }
      this->UpdateProgress(0.5);

      const samrcxx::BlockList blocks = hierarchy->kd_blocks(this->MaxLevel, this->LeavesOnly);
      const std::size_t n = blocks.level.size();
      using Out = vtkSAMROutputBuilder;
      Out::CheckSize(blocks.bounds.size(), 6 * n, "block bounds");
      Out::CheckSize(blocks.refined.size(), n, "block list");
      Out::CheckSize(blocks.patch_id.size(), n, "block list");
      Out::CheckSize(blocks.block_id.size(), n, "block list");
      const vtkIdType numBlocks = static_cast<vtkIdType>(n);

      vtkNew<vtkPoints> points;
      points->SetDataTypeToDouble();
      points->SetNumberOfPoints(PointsPerBlock * numBlocks);
      vtkNew<vtkIdTypeArray> offsets;
      vtkNew<vtkIdTypeArray> connectivity;
      offsets->SetNumberOfValues(FacesPerBlock * numBlocks + 1);
      connectivity->SetNumberOfValues(4 * FacesPerBlock * numBlocks);
      for (vtkIdType b = 0; b < numBlocks; ++b)
      {
        const double* bb = blocks.bounds.data() + 6 * b;
        for (int k = 0; k < PointsPerBlock; ++k)
        {
          points->SetPoint(PointsPerBlock * b + k, bb[(k & 1) ? 1 : 0],
            bb[((k >> 1) & 1) ? 3 : 2], bb[((k >> 2) & 1) ? 5 : 4]);
        }
        for (int f = 0; f < FacesPerBlock; ++f)
        {
          const vtkIdType cell = FacesPerBlock * b + f;
          offsets->SetValue(cell, 4 * cell);
          for (int v = 0; v < 4; ++v)
          {
            connectivity->SetValue(4 * cell + v, PointsPerBlock * b + Faces[f][v]);
          }
        }
      }
      offsets->SetValue(FacesPerBlock * numBlocks, 4 * FacesPerBlock * numBlocks);
      vtkNew<vtkCellArray> quads;
      quads->SetData(offsets, connectivity);
      output->SetPoints(points);
      output->SetPolys(quads);

      // One value per block, on each of its faces.
      vtkCellData* cd = output->GetCellData();
      cd->AddArray(Out::NewRepeatedArray<vtkIntArray>("level", blocks.level, FacesPerBlock));
      cd->AddArray(
        Out::NewRepeatedArray<vtkUnsignedCharArray>("refined", blocks.refined, FacesPerBlock));
      cd->AddArray(
        Out::NewRepeatedArray<vtkIntArray>("patch_id", blocks.patch_id, FacesPerBlock));
      cd->AddArray(
        Out::NewRepeatedArray<vtkIntArray>("block_id", blocks.block_id, FacesPerBlock));

      const rust::String summary = hierarchy->summary();
      this->Summary.assign(summary.data(), summary.size());
      // The arrays the core never saw (vectors, tensors) are listed too, with why.
      for (const std::string& n : notes)
      {
        this->Summary += n + "\n";
      }
      return true;
    });
}

//------------------------------------------------------------------------------
void vtkSAMRDecomposition::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "MaxLevel: " << this->MaxLevel << "\n";
  os << indent << "LeavesOnly: " << (this->LeavesOnly ? "On" : "Off") << "\n";
  os << indent << "Summary: " << (this->Summary.empty() ? "(none)" : "(available)") << "\n";
}
