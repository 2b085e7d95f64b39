# C++ tests of samrvis::SAMR. Each data-set test skips (return code 125) when
# SAMRVIS_DATA_DIR or its data set is missing.
set(DecompositionEnzo_ARGS enzo)
set(DecompositionAMReX_ARGS amrex)
set(DecompositionChombo_ARGS chombo)
set(DecompositionSyntheticBox_ARGS synthetic)
set(SliceEnzo_ARGS enzo)
set(SliceAMReX_ARGS amrex)
set(SliceChombo_ARGS chombo)
set(SliceSyntheticBox_ARGS synthetic)
set(CellToPointEnzo_ARGS enzo)
set(CellToPointAMReX_ARGS amrex)
set(CellToPointChombo_ARGS chombo)
set(CellToPointSyntheticBox_ARGS synthetic)
set(HeightFieldEnzo_ARGS enzo)
set(HeightFieldAMReX_ARGS amrex)
set(HeightFieldChombo_ARGS chombo)
set(HeightFieldSyntheticBox_ARGS synthetic)
set(ContourEnzo_ARGS enzo)
set(ContourAMReX_ARGS amrex)
set(ContourChombo_ARGS chombo)
set(ContourSyntheticBox_ARGS synthetic)
set(VolumeMapperEnzo_ARGS enzo)
set(VolumeMapperAMReX_ARGS amrex)
set(VolumeMapperChombo_ARGS chombo)
set(VolumeMapperSyntheticBox_ARGS synthetic)

vtk_add_test_cxx(vtkSAMRCxxTests tests
  NO_DATA NO_VALID NO_OUTPUT
  TestSAMRDecomposition.cxx
  DecompositionEnzo,TestSAMRDecompositionData.cxx
  DecompositionAMReX,TestSAMRDecompositionData.cxx
  DecompositionChombo,TestSAMRDecompositionData.cxx
  DecompositionSyntheticBox,TestSAMRDecompositionData.cxx
  SliceEnzo,TestSAMRSliceData.cxx
  SliceAMReX,TestSAMRSliceData.cxx
  SliceChombo,TestSAMRSliceData.cxx
  SliceSyntheticBox,TestSAMRSliceData.cxx
  CellToPointEnzo,TestSAMRCellToPointData.cxx
  CellToPointAMReX,TestSAMRCellToPointData.cxx
  CellToPointChombo,TestSAMRCellToPointData.cxx
  CellToPointSyntheticBox,TestSAMRCellToPointData.cxx
  HeightFieldEnzo,TestSAMRHeightFieldData.cxx
  HeightFieldAMReX,TestSAMRHeightFieldData.cxx
  HeightFieldChombo,TestSAMRHeightFieldData.cxx
  HeightFieldSyntheticBox,TestSAMRHeightFieldData.cxx
  ContourEnzo,TestSAMRContourData.cxx
  ContourAMReX,TestSAMRContourData.cxx
  ContourChombo,TestSAMRContourData.cxx
  ContourSyntheticBox,TestSAMRContourData.cxx
  VolumeMapperEnzo,TestSAMRVolumeMapperData.cxx
  VolumeMapperAMReX,TestSAMRVolumeMapperData.cxx
  VolumeMapperChombo,TestSAMRVolumeMapperData.cxx
  VolumeMapperSyntheticBox,TestSAMRVolumeMapperData.cxx)
list(REMOVE_DUPLICATES tests)
vtk_test_cxx_executable(vtkSAMRCxxTests tests
  SAMRTestUtilities.cxx)

target_compile_definitions(vtkSAMRCxxTests PRIVATE
  "SAMRVIS_DATA_DIR=\"${SAMRVIS_DATA_DIR}\"")
