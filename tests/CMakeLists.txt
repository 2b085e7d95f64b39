# End-to-end tests across layers, run by ctest with Debian's /usr/bin/python3 against the
# Python package in the build tree.
find_package(Python3 REQUIRED COMPONENTS Interpreter)

set(samrvis_python_tests
  temporal
  decomposition
  contour
  slice
  cell_to_point
  height_field
  sparse
  volume_mapper)

foreach (name IN LISTS samrvis_python_tests)
  add_test(
    NAME    "samrvis-python-${name}"
    COMMAND "${Python3_EXECUTABLE}" -m pytest -v -p no:cacheprovider
            "${CMAKE_CURRENT_SOURCE_DIR}/python/test_${name}.py")
  set_tests_properties("samrvis-python-${name}" PROPERTIES
    ENVIRONMENT
      "PYTHONPATH=${SAMRVIS_PYTHON_SITE_DIR};SAMRVIS_DATA_DIR=${SAMRVIS_DATA_DIR};PYTHONDONTWRITEBYTECODE=1"
    LABELS "python")
endforeach ()

# The filters on hierarchies spread over MPI processes (tests/mpi, issue 21): mpirun with 1,
# 2, 3 and 4 processes, the gathered output against the serial one.
add_test(
  NAME    "samrvis-mpi"
  COMMAND "${Python3_EXECUTABLE}" -m pytest -v -p no:cacheprovider
          "${CMAKE_CURRENT_SOURCE_DIR}/mpi/test_mpi.py")
set_tests_properties("samrvis-mpi" PROPERTIES
  ENVIRONMENT
    "PYTHONPATH=${SAMRVIS_PYTHON_SITE_DIR};SAMRVIS_CLI=${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_BINDIR}/samrvis;SAMRVIS_DATA_DIR=${SAMRVIS_DATA_DIR};PYTHONDONTWRITEBYTECODE=1"
  TIMEOUT 1200
  LABELS "python;mpi")

# Memory checks of the Python route (issue 19): the Python tests of the filters that draw
# nothing, under valgrind's memcheck (Python's own allocator off, so that valgrind sees every
# block); an invalid read or write, or a use of uninitialised memory, fails the test.
find_program(SAMRVIS_VALGRIND valgrind)
if (SAMRVIS_VALGRIND)
  foreach (name IN ITEMS decomposition slice cell_to_point height_field contour)
    add_test(
      NAME    "samrvis-memcheck-python-${name}"
      COMMAND "${SAMRVIS_VALGRIND}" --error-exitcode=3 --leak-check=no --track-origins=no -q
              "${Python3_EXECUTABLE}" -m pytest -q -p no:cacheprovider
              "${CMAKE_CURRENT_SOURCE_DIR}/python/test_${name}.py")
    set_tests_properties("samrvis-memcheck-python-${name}" PROPERTIES
      ENVIRONMENT
        "PYTHONMALLOC=malloc;PYTHONPATH=${SAMRVIS_PYTHON_SITE_DIR};SAMRVIS_DATA_DIR=${SAMRVIS_DATA_DIR};PYTHONDONTWRITEBYTECODE=1"
      TIMEOUT 900
      LABELS "python;memcheck")
  endforeach ()
endif ()

# The `samrvis` command (tests/cli), through the launcher in the build tree.
add_test(
  NAME    "samrvis-cli"
  COMMAND "${Python3_EXECUTABLE}" -m pytest -v -p no:cacheprovider
          "${CMAKE_CURRENT_SOURCE_DIR}/cli/test_cli.py")
set_tests_properties("samrvis-cli" PROPERTIES
  ENVIRONMENT
    "SAMRVIS_CLI=${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_BINDIR}/samrvis;SAMRVIS_DATA_DIR=${SAMRVIS_DATA_DIR};PYTHONDONTWRITEBYTECODE=1"
  LABELS "cli")

# The fault suite of the command (tests/faults, issue 19): corrupted and truncated copies of
# the shared data, absurd arguments, unwritable outputs, Ctrl-C during a long render. Each
# case has its own timeout; the whole suite one more.
add_test(
  NAME    "samrvis-faults"
  COMMAND "${Python3_EXECUTABLE}" -m pytest -v -p no:cacheprovider
          "${CMAKE_CURRENT_SOURCE_DIR}/faults/test_faults.py")
set_tests_properties("samrvis-faults" PROPERTIES
  ENVIRONMENT
    "SAMRVIS_CLI=${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_BINDIR}/samrvis;SAMRVIS_DATA_DIR=${SAMRVIS_DATA_DIR};PYTHONDONTWRITEBYTECODE=1"
  TIMEOUT 2400
  LABELS "cli;faults")

# Fuzzing of those file checks (issue 19): randomly mutated copies of the shared data sets
# must be accepted or refused with the checks' one error, never raise anything else or hang.
add_test(
  NAME    "samrvis-precheck-fuzz"
  COMMAND "${Python3_EXECUTABLE}" -m pytest -v -p no:cacheprovider
          "${CMAKE_CURRENT_SOURCE_DIR}/faults/test_precheck_fuzz.py")
set_tests_properties("samrvis-precheck-fuzz" PROPERTIES
  ENVIRONMENT
    "PYTHONPATH=${SAMRVIS_PYTHON_SITE_DIR};SAMRVIS_DATA_DIR=${SAMRVIS_DATA_DIR};PYTHONDONTWRITEBYTECODE=1"
  TIMEOUT 600
  LABELS "cli;faults")

# The ParaView 5.11 plugin (issue 20): pvbatch (and pvpython connected to a pvserver) loads it
# and builds reader → SAMR filter pipelines through ParaView's proxies, and renders the SAMR
# Volume representation, checked against the VTK module on the same input. ParaView's
# programs run with python3-paraview's Python modules, unpacked (not installed) by the plugin
# build, and without python3-vtk9's. Rendering needs an X display (CI: xvfb-run).
if (SAMRVIS_PARAVIEW_PLUGIN)
  find_program(SAMRVIS_PVBATCH pvbatch REQUIRED)
  find_program(SAMRVIS_PVSERVER pvserver REQUIRED)
  add_test(
    NAME    "samrvis-paraview-plugin"
    COMMAND "${Python3_EXECUTABLE}" -m pytest -v -p no:cacheprovider
            "${CMAKE_CURRENT_SOURCE_DIR}/paraview/test_paraview_plugin.py")
  set_tests_properties("samrvis-paraview-plugin" PROPERTIES
    ENVIRONMENT
      "PYTHONPATH=${SAMRVIS_PYTHON_SITE_DIR};SAMRVIS_DATA_DIR=${SAMRVIS_DATA_DIR};PYTHONDONTWRITEBYTECODE=1;SAMRVIS_PVBATCH=${SAMRVIS_PVBATCH};SAMRVIS_PVSERVER=${SAMRVIS_PVSERVER};SAMRVIS_PVPYTHON=${SAMRVIS_PARAVIEW_PYTHON_ROOT}/usr/bin/pvpython;SAMRVIS_PARAVIEW_PLUGIN=${SAMRVIS_PARAVIEW_PLUGIN_FILE};SAMRVIS_PARAVIEW_PYTHON=${SAMRVIS_PARAVIEW_PYTHON_ROOT}/usr/lib/python3/dist-packages"
    TIMEOUT 900
    LABELS  "paraview")
endif ()
