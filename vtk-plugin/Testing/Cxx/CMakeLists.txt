# C++ tests of samrvis::SAMR. Each data-set test skips (return code 125) when
# SAMRVIS_DATA_DIR or its data set is missing.
# The data sets, as CMake test-name suffix and argument (the table is SAMRTestUtilities'
# DataSets()); every filter's data test runs on each.
set(samr_datasets Enzo=enzo AMReX=amrex Chombo=chombo SyntheticBox=synthetic)
set(samr_data_tests)
foreach (filter IN ITEMS Decomposition Slice CellToPoint HeightField Contour VolumeMapper)
  foreach (dataset IN LISTS samr_datasets)
    string(REPLACE "=" ";" dataset "${dataset}")
    list(GET dataset 0 suffix)
    list(GET dataset 1 argument)
    set("${filter}${suffix}_ARGS" "${argument}")
    list(APPEND samr_data_tests "${filter}${suffix},TestSAMR${filter}Data.cxx")
  endforeach ()
endforeach ()

vtk_add_test_cxx(vtkSAMRCxxTests tests
  NO_DATA NO_VALID NO_OUTPUT
  TestSAMRDecomposition.cxx
  TestSAMRSparseVolume.cxx
  ${samr_data_tests})
list(REMOVE_DUPLICATES tests)
vtk_test_cxx_executable(vtkSAMRCxxTests tests
  SAMRTestUtilities.cxx)

target_compile_definitions(vtkSAMRCxxTests PRIVATE
  "SAMRVIS_DATA_DIR=\"${SAMRVIS_DATA_DIR}\"")
