# Module samrvis::SAMR (processed by vtk_module_build from the top-level CMakeLists.txt).
set(classes
  vtkSAMRContour
  vtkSAMRDecomposition
  vtkSAMRCellToPoint
  vtkSAMRHeightField
  vtkSAMRSeriesReader
  vtkSAMRSlice
  vtkSAMRSparseVolume
  vtkSAMRTemporalInterpolator
  vtkSAMRVolumeMapper)

# Not wrapped, not installed: these include the cxx-generated header.
set(private_classes
  vtkSAMRArraySelection
  vtkSAMRHierarchyCache
  vtkSAMRHierarchyConverter
  vtkSAMROutputBuilder
  vtkSAMRParallel)

vtk_module_add_module(samrvis::SAMR
  CLASSES         ${classes}
  PRIVATE_CLASSES ${private_classes}
  PRIVATE_HEADERS vtkSAMRBridge.h vtkSAMRExecution.h vtkSAMRProgress.h)

# The Rust staticlib stays private, and its symbols stay out of the module's exports.
vtk_module_link(samrvis::SAMR PRIVATE samrvis::rust)
vtk_module_link_options(samrvis::SAMR PRIVATE "LINKER:--exclude-libs,ALL")
