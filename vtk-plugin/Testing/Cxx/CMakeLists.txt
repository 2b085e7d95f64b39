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

# Memory checks (issue 19): the tests that draw nothing — every filter on every data set,
# the hand-built malformed hierarchies and the sparse volumes — again under valgrind's
# memcheck; an invalid read or write, or a use of uninitialised memory, fails the test.
# (The volume mapper's test loads Mesa's drivers, whose own reports would drown ours.)
find_program(SAMRVIS_VALGRIND valgrind)
if (SAMRVIS_VALGRIND)
  set(samr_memcheck TestSAMRDecomposition= TestSAMRSparseVolume=)
  foreach (filter IN ITEMS Decomposition Slice CellToPoint HeightField Contour)
    foreach (dataset IN LISTS samr_datasets)
      string(REPLACE "=" ";" dataset "${dataset}")
      list(GET dataset 1 argument)
      list(APPEND samr_memcheck "TestSAMR${filter}Data=${argument}")
    endforeach ()
  endforeach ()
  foreach (entry IN LISTS samr_memcheck)
    string(REPLACE "=" ";" entry "${entry}")
    list(GET entry 0 test)
    list(LENGTH entry n)
    set(argument "")
    if (n GREATER 1)
      list(GET entry 1 argument)
    endif ()
    set(name "samrvis-memcheck-${test}")
    if (argument)
      string(APPEND name "-${argument}")
    endif ()
    add_test(NAME "${name}"
      COMMAND "${SAMRVIS_VALGRIND}" --error-exitcode=3 --leak-check=no --track-origins=no -q
              "$<TARGET_FILE:vtkSAMRCxxTests>" "${test}" ${argument})
    set_tests_properties("${name}" PROPERTIES LABELS "memcheck" SKIP_RETURN_CODE 125 TIMEOUT 600)
  endforeach ()
endif ()
