# C++ tests of samrvis::SAMR. Each data-set test skips (return code 125) when
# SAMRVIS_DATA_DIR or its data set is missing.
set(DecompositionEnzo_ARGS enzo)
set(DecompositionAMReX_ARGS amrex)
set(DecompositionChombo_ARGS chombo)
set(DecompositionSyntheticBox_ARGS synthetic)

vtk_add_test_cxx(vtkSAMRCxxTests tests
  NO_DATA NO_VALID NO_OUTPUT
  TestSAMRDecomposition.cxx
  DecompositionEnzo,TestSAMRDecompositionData.cxx
  DecompositionAMReX,TestSAMRDecompositionData.cxx
  DecompositionChombo,TestSAMRDecompositionData.cxx
  DecompositionSyntheticBox,TestSAMRDecompositionData.cxx)
list(REMOVE_DUPLICATES tests)
vtk_test_cxx_executable(vtkSAMRCxxTests tests
  SAMRTestUtilities.cxx)

target_compile_definitions(vtkSAMRCxxTests PRIVATE
  "SAMRVIS_DATA_DIR=\"${SAMRVIS_DATA_DIR}\"")
