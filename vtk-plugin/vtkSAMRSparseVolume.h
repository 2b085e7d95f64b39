/**
 * @class   vtkSAMRSparseVolume
 * @brief   turns a sparse uniform volume into an AMR hierarchy whose finest blocks enclose
 *          the relevant voxels (thesis 4.4)
 *
 * vtkSAMRSparseVolume takes a vtkImageData (a microscopy stack, a vessel tree, a density
 * cube of which a few percent matter) and produces a vtkOverlappingAMR: the coarsest level of
 * a pyramid subsampled by SubsamplingFactor covers the whole volume, and Berger–Rigoutsos
 * clusters, subgrid by subgrid, the relevant cells into finer levels down to the original
 * voxels (MethodToAMR, the default), or an octree of power-of-two bricks over one coarse
 * level does (MethodToOctree, for comparison). vtkSAMRVolumeMapper then renders a large
 * volume through it, spending its samples only where the transfer function is not
 * transparent.
 *
 * A cell is relevant when the opacity it can reach along its diagonal, under ScalarOpacity
 * (with ScalarOpacityUnitDistance, as in vtkVolumeProperty), exceeds OpacityThreshold
 * (default 0.03); or, with labels added by AddLabel, when it touches a voxel holding one of
 * them. The pyramid of value ranges is kept while the input and the array stay the same, so
 * a new opacity function costs only the clustering.
 *
 * The array is chosen with SetInputArrayToProcess(0, 0, 0, association, name): point data
 * becomes vertex-centred data (the voxels are the vertices of the cells), cell data
 * cell-centred; without a choice, the active point scalars, else the active cell scalars.
 * Any numeric type is accepted (converted to float unless it is float or double); the array
 * must have one component. Axes whose cell count is not a multiple of the pyramid's factors
 * (thin ones included, since every level has one ratio) are padded at the high end to whole
 * root cells by repeating the border voxels.
 *
 * After an update, GetNumberOfBricks() (blocks at the original resolution), GetCoveredCells(),
 * GetRelevantCells(), GetEnclosedRelevantCells() and GetHierarchyBytes() describe the cover
 * (the quantities of the thesis' tables 4.2–4.6).
 *
 * 2-D images, arrays with several components, non-finite values, oriented images and an
 * absent relevance criterion make the filter report an error and produce no output. An
 * entirely transparent volume gives the root level alone.
 *
 * All algorithms are implemented in Rust (crate samr); this class only translates
 * pipeline information.
 */

#ifndef vtkSAMRSparseVolume_h
#define vtkSAMRSparseVolume_h

#include "vtkOverlappingAMRAlgorithm.h"
#include "vtkSAMRModule.h" // for export macro
#include "vtkSmartPointer.h" // for the opacity function

#include <memory> // for std::unique_ptr
#include <vector> // for the labels

class vtkPiecewiseFunction;

class VTKSAMR_EXPORT vtkSAMRSparseVolume : public vtkOverlappingAMRAlgorithm
{
public:
  static vtkSAMRSparseVolume* New();
  vtkTypeMacro(vtkSAMRSparseVolume, vtkOverlappingAMRAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum Methods
  {
    AMR = 0,
    OCTREE = 1
  };

  ///@{
  /**
   * The cover built: the AMR hierarchy of thesis 4.4.5 (default) or the octree of 4.4.4.
   */
  vtkSetClampMacro(Method, int, AMR, OCTREE);
  vtkGetMacro(Method, int);
  void SetMethodToAMR() { this->SetMethod(AMR); }
  void SetMethodToOctree() { this->SetMethod(OCTREE); }
  ///@}

  ///@{
  /**
   * The opacity transfer function that decides relevance (as the volume property's scalar
   * opacity), and the length its opacities refer to (default 1).
   */
  void SetScalarOpacity(vtkPiecewiseFunction* opacity);
  vtkPiecewiseFunction* GetScalarOpacity();
  vtkSetMacro(ScalarOpacityUnitDistance, double);
  vtkGetMacro(ScalarOpacityUnitDistance, double);
  ///@}

  ///@{
  /**
   * The opacity a cell must be able to reach to be relevant, in (0, 1) (default 0.03).
   */
  vtkSetMacro(OpacityThreshold, double);
  vtkGetMacro(OpacityThreshold, double);
  ///@}

  ///@{
  /**
   * Labels of a segmented image: when any is set, a cell is relevant when it touches a voxel
   * with one of these values, and the opacity function is not used.
   */
  void AddLabel(double label);
  void RemoveAllLabels();
  int GetNumberOfLabels();
  ///@}

  ///@{
  /**
   * Pyramid subsampling factor, the refinement ratio of every level (default 2; one for all
   * axes, as vtkOverlappingAMR stores one ratio per level), and number of levels including the
   * original resolution (0, the default: subsample while an axis has more than 32 cells).
   */
  vtkSetClampMacro(SubsamplingFactor, int, 2, 64);
  vtkGetMacro(SubsamplingFactor, int);
  vtkSetMacro(NumberOfLevels, int);
  vtkGetMacro(NumberOfLevels, int);
  ///@}

  ///@{
  /**
   * Berger–Rigoutsos parameters of the AMR cover: the fraction of relevant cells at which a
   * block is accepted (default 0.85) and the thinnest cut-off piece in cells (default 8).
   */
  vtkSetMacro(Efficiency, double);
  vtkGetMacro(Efficiency, double);
  vtkSetMacro(MinimumExtent, int);
  vtkGetMacro(MinimumExtent, int);
  ///@}

  ///@{
  /**
   * Octree parameters: edge of the smallest bricks in voxels (a power of two, default 16) and
   * the fraction of a node its bricks must cover for the node to become one brick (default 1).
   */
  vtkSetMacro(OctreeLeafSize, int);
  vtkGetMacro(OctreeLeafSize, int);
  vtkSetMacro(OctreeFillRatio, double);
  vtkGetMacro(OctreeFillRatio, double);
  ///@}

  ///@{
  /**
   * The cover of the last update: blocks at the original resolution, cells inside them, the
   * relevant cells of the volume and those inside blocks (equal for a complete cover), and
   * the bytes of the hierarchy's samples against those of the volume.
   */
  vtkGetMacro(NumberOfBricks, vtkIdType);
  vtkGetMacro(CoveredCells, vtkIdType);
  vtkGetMacro(VolumeCells, vtkIdType);
  vtkGetMacro(RelevantCells, vtkIdType);
  vtkGetMacro(EnclosedRelevantCells, vtkIdType);
  vtkGetMacro(HierarchyBytes, vtkIdType);
  vtkGetMacro(VolumeBytes, vtkIdType);
  ///@}

  vtkMTimeType GetMTime() override;

protected:
  vtkSAMRSparseVolume();
  ~vtkSAMRSparseVolume() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestData(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;

  int Method = AMR;
  double ScalarOpacityUnitDistance = 1.0;
  double OpacityThreshold = 0.03;
  int SubsamplingFactor = 2;
  int NumberOfLevels = 0;
  double Efficiency = 0.85;
  int MinimumExtent = 8;
  int OctreeLeafSize = 16;
  double OctreeFillRatio = 1.0;

  vtkIdType NumberOfBricks = 0;
  vtkIdType CoveredCells = 0;
  vtkIdType VolumeCells = 0;
  vtkIdType RelevantCells = 0;
  vtkIdType EnclosedRelevantCells = 0;
  vtkIdType HierarchyBytes = 0;
  vtkIdType VolumeBytes = 0;

private:
  vtkSAMRSparseVolume(const vtkSAMRSparseVolume&) = delete;
  void operator=(const vtkSAMRSparseVolume&) = delete;

  vtkSmartPointer<vtkPiecewiseFunction> ScalarOpacity;
  std::vector<double> Labels;
  struct Internals;
  std::unique_ptr<Internals> Internal;
};

#endif
