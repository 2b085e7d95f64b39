cmake_minimum_required(VERSION 3.16)
project(samrvis VERSION 0.1.0 LANGUAGES CXX C)

# samrvis: VTK classes (module samrvis::SAMR, Python package `samrvis`) on top of the Rust
# core `samr`, reached through the cxx bridge crate `samr-cxx` (cpp-bridge/).

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if (NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE "Release" CACHE STRING "Build type" FORCE)
endif ()

option(SAMRVIS_BUILD_TESTING "Build the samrvis C++ and Python tests" ON)
option(SAMRVIS_WRAP_PYTHON "Wrap the VTK module for Python (package `samrvis`)" ON)
set(SAMRVIS_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH
  "Folder with the real AMR data sets used by the tests (tests skip when it is missing)")

include(GNUInstallDirs)
# Installed binaries find libvtkSAMR beside themselves or, for the Python extension in
# <libdir>/../python3/dist-packages/samrvis, relative to it: the prefix can move.
set(CMAKE_INSTALL_RPATH "$ORIGIN")
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}")
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}")
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_BINDIR}")

set(samrvis_vtk_components
  CommonCore
  CommonDataModel
  CommonExecutionModel
  CommonMisc
  FiltersCore
  FiltersSources
  IOAMR
  IOXML
  IOImage
  RenderingCore
  RenderingOpenGL2
  InteractionStyle
  RenderingFreeType)
if (SAMRVIS_BUILD_TESTING)
  list(APPEND samrvis_vtk_components TestingCore)
endif ()
if (SAMRVIS_WRAP_PYTHON)
  list(APPEND samrvis_vtk_components Python WrappingPythonCore)
endif ()
find_package(VTK 9.1 REQUIRED COMPONENTS ${samrvis_vtk_components})
find_package(Threads REQUIRED)

# --------------------------------------------------------------------------------------
# Rust: the samr-cxx staticlib and its cxx headers, built by cargo with a fixed environment.
find_program(CARGO_EXECUTABLE cargo HINTS "$ENV{HOME}/.cargo/bin" REQUIRED)
set(SAMRVIS_CARGO_TARGET_DIR "${CMAKE_BINARY_DIR}/cargo")
set(SAMRVIS_RUST_LIBRARY "${SAMRVIS_CARGO_TARGET_DIR}/release/libsamr_cxx.a")
set(SAMRVIS_CXXBRIDGE_DIR "${SAMRVIS_CARGO_TARGET_DIR}/cxxbridge")
if (NOT EXISTS "${CMAKE_SOURCE_DIR}/Cargo.lock")
  message(FATAL_ERROR
    "${CMAKE_SOURCE_DIR}/Cargo.lock is missing; run `cargo generate-lockfile` there once "
    "(the build uses `cargo build --locked`).")
endif ()
file(MAKE_DIRECTORY "${SAMRVIS_CXXBRIDGE_DIR}")
# Hand-written bridge headers, found by the generated header as "samr-cxx/include/...".
foreach (header IN ITEMS samr_progress.h samr_shared.h)
  configure_file(
    "${CMAKE_SOURCE_DIR}/cpp-bridge/include/${header}"
    "${SAMRVIS_CXXBRIDGE_DIR}/samr-cxx/include/${header}"
    COPYONLY)
endforeach ()

add_custom_target(samrvis_cargo
  COMMAND "${CMAKE_COMMAND}" -E env
          --unset=RUSTFLAGS --unset=CARGO_BUILD_TARGET --unset=CARGO_BUILD_RUSTFLAGS
          "CARGO_TARGET_DIR=${SAMRVIS_CARGO_TARGET_DIR}"
          "CC=${CMAKE_C_COMPILER}"
          "CXX=${CMAKE_CXX_COMPILER}"
          "CARGO_TERM_COLOR=never"
          "CARGO_TERM_PROGRESS_WHEN=never"
          "${CARGO_EXECUTABLE}" build --release --locked -p samr-cxx
  WORKING_DIRECTORY "${CMAKE_SOURCE_DIR}"
  BYPRODUCTS
    "${SAMRVIS_RUST_LIBRARY}"
    "${SAMRVIS_CXXBRIDGE_DIR}/samr-cxx/src/lib.rs.h"
    "${SAMRVIS_CXXBRIDGE_DIR}/rust/cxx.h"
  COMMENT "cargo build --release --locked -p samr-cxx"
  USES_TERMINAL
  VERBATIM)

add_library(samrvis_rust_static STATIC IMPORTED GLOBAL)
set_target_properties(samrvis_rust_static PROPERTIES
  IMPORTED_LOCATION "${SAMRVIS_RUST_LIBRARY}")

# What C++ code links to reach Rust: the staticlib, the cxx headers (include as
# "samr-cxx/src/lib.rs.h"; only from .cxx files or private headers) and the system
# libraries the Rust standard library needs (`--print native-static-libs`).
add_library(samrvis_rust INTERFACE)
add_library(samrvis::rust ALIAS samrvis_rust)
target_include_directories(samrvis_rust INTERFACE
  "$<BUILD_INTERFACE:${SAMRVIS_CXXBRIDGE_DIR}>")
target_link_libraries(samrvis_rust INTERFACE
  samrvis_rust_static Threads::Threads ${CMAKE_DL_LIBS} m rt util)
add_dependencies(samrvis_rust samrvis_cargo)

# --------------------------------------------------------------------------------------
# The VTK module samrvis::SAMR.
if (SAMRVIS_BUILD_TESTING)
  enable_testing()
  set(samrvis_enable_tests ON)
else ()
  set(samrvis_enable_tests OFF)
endif ()

set(BUILD_SHARED_LIBS ON)
vtk_module_scan(
  MODULE_FILES      "${CMAKE_CURRENT_SOURCE_DIR}/vtk-plugin/vtk.module"
  REQUEST_MODULES   samrvis::SAMR
  PROVIDES_MODULES  samrvis_modules
  ENABLE_TESTS      "${samrvis_enable_tests}")

# Installed in VTK's layout: headers in include/samrvis, the CMake package in
# lib/cmake/samrvis (imported target samrvis::SAMR; the Rust static library is inside the
# shared library, so a consumer needs no cargo).
set(SAMRVIS_CMAKE_DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/samrvis")
vtk_module_build(
  MODULES             ${samrvis_modules}
  PACKAGE             samrvis
  INSTALL_HEADERS     ON
  INSTALL_EXPORT      samrvis
  HEADERS_DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/samrvis"
  CMAKE_DESTINATION   "${SAMRVIS_CMAKE_DESTINATION}"
  VERSION             "${PROJECT_VERSION}"
  SOVERSION           "${PROJECT_VERSION_MAJOR}"
  TEST_DIRECTORY_NAME "Testing")

include(CMakePackageConfigHelpers)
configure_package_config_file(
  "${CMAKE_CURRENT_SOURCE_DIR}/cmake/samrvisConfig.cmake.in"
  "${CMAKE_BINARY_DIR}/${SAMRVIS_CMAKE_DESTINATION}/samrvisConfig.cmake"
  INSTALL_DESTINATION "${SAMRVIS_CMAKE_DESTINATION}")
write_basic_package_version_file(
  "${CMAKE_BINARY_DIR}/${SAMRVIS_CMAKE_DESTINATION}/samrvisConfigVersion.cmake"
  VERSION "${PROJECT_VERSION}"
  COMPATIBILITY SameMinorVersion)
install(
  FILES
    "${CMAKE_BINARY_DIR}/${SAMRVIS_CMAKE_DESTINATION}/samrvisConfig.cmake"
    "${CMAKE_BINARY_DIR}/${SAMRVIS_CMAKE_DESTINATION}/samrvisConfigVersion.cmake"
  DESTINATION "${SAMRVIS_CMAKE_DESTINATION}"
  COMPONENT   development)

if (SAMRVIS_WRAP_PYTHON)
  vtk_module_python_default_destination(SAMRVIS_PYTHON_DESTINATION)
  set(SAMRVIS_PYTHON_SITE_DIR "${CMAKE_BINARY_DIR}/${SAMRVIS_PYTHON_DESTINATION}")
  # The extension module links libvtkSAMR in <libdir>.
  file(RELATIVE_PATH samrvis_lib_from_python
    "${CMAKE_BINARY_DIR}/${SAMRVIS_PYTHON_DESTINATION}/samrvis" "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}")
  list(APPEND CMAKE_INSTALL_RPATH "$ORIGIN/${samrvis_lib_from_python}")
  vtk_module_wrap_python(
    MODULES             ${samrvis_modules}
    TARGET              samrvis::SAMRPythonModules
    PYTHON_PACKAGE      samrvis
    MODULE_DESTINATION  "${SAMRVIS_PYTHON_DESTINATION}"
    LIBRARY_DESTINATION "${CMAKE_INSTALL_LIBDIR}"
    BUILD_STATIC        OFF
    INSTALL_HEADERS     OFF)

  # The wrapper writes no __init__.py: add one next to the wrapped module.
  configure_file(
    "${CMAKE_CURRENT_SOURCE_DIR}/vtk-plugin/Python/__init__.py.in"
    "${SAMRVIS_PYTHON_SITE_DIR}/samrvis/__init__.py"
    @ONLY)
  install(
    FILES       "${SAMRVIS_PYTHON_SITE_DIR}/samrvis/__init__.py"
    DESTINATION "${SAMRVIS_PYTHON_DESTINATION}/samrvis"
    COMPONENT   python)
  # The `samrvis` command: samrvis/cli.py in the package, and a launcher in bin/ that
  # points Debian's /usr/bin/python3 at the package.
  # cli.py and its helpers: precheck.py (checks of the files VTK's readers get and of the
  # command's sizes), guard.py (the supervised child: Ctrl-C, crashes, no tracebacks) and
  # volumes.py (generated uniform volumes for the sparse path's tests, benchmarks and demo).
  foreach (module IN ITEMS cli precheck guard volumes)
    configure_file(
      "${CMAKE_CURRENT_SOURCE_DIR}/vtk-plugin/Python/${module}.py"
      "${SAMRVIS_PYTHON_SITE_DIR}/samrvis/${module}.py"
      COPYONLY)
  endforeach ()
  # The launcher finds the package relative to itself: the same in the build tree and in
  # any install prefix (bin/ and the package's folder keep their relative place).
  file(RELATIVE_PATH SAMRVIS_PYTHON_FROM_BIN
    "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_BINDIR}" "${SAMRVIS_PYTHON_SITE_DIR}")
  configure_file(
    "${CMAKE_CURRENT_SOURCE_DIR}/vtk-plugin/Python/samrvis.in"
    "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_BINDIR}/samrvis"
    @ONLY
    FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
  install(
    FILES       "${SAMRVIS_PYTHON_SITE_DIR}/samrvis/cli.py"
                "${SAMRVIS_PYTHON_SITE_DIR}/samrvis/precheck.py"
                "${SAMRVIS_PYTHON_SITE_DIR}/samrvis/guard.py"
                "${SAMRVIS_PYTHON_SITE_DIR}/samrvis/volumes.py"
    DESTINATION "${SAMRVIS_PYTHON_DESTINATION}/samrvis"
    COMPONENT   python)
  install(
    PROGRAMS    "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_BINDIR}/samrvis"
    DESTINATION "${CMAKE_INSTALL_BINDIR}"
    COMPONENT   python)
  message(STATUS "samrvis: Python package in ${SAMRVIS_PYTHON_SITE_DIR}/samrvis")
endif ()

# --------------------------------------------------------------------------------------
# The ParaView 5.11 plugin SAMRVis (vtk-plugin/ParaView): the same C++ sources and Rust static
# library built a second time against ParaView's own VTK (libvtk*-pv5.11.so), as the separate
# project build/paraview (one project cannot import both VTKs: their targets share names).
# On by default when find_package(ParaView 5.11) succeeds; asked of a probe project for that
# reason too.
if (NOT DEFINED SAMRVIS_PARAVIEW_PLUGIN)
  execute_process(
    COMMAND "${CMAKE_COMMAND}"
            -S "${CMAKE_CURRENT_SOURCE_DIR}/cmake/paraview-probe"
            -B "${CMAKE_BINARY_DIR}/paraview-probe"
            "-DCMAKE_C_COMPILER=${CMAKE_C_COMPILER}"
            "-DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}"
    RESULT_VARIABLE samrvis_paraview_probe
    OUTPUT_QUIET ERROR_QUIET)
  if (samrvis_paraview_probe EQUAL 0)
    set(samrvis_paraview_default ON)
  else ()
    set(samrvis_paraview_default OFF)
  endif ()
  file(REMOVE_RECURSE "${CMAKE_BINARY_DIR}/paraview-probe")
endif ()
option(SAMRVIS_PARAVIEW_PLUGIN
  "Build the ParaView 5.11 plugin SAMRVis (needs paraview-dev)" "${samrvis_paraview_default}")
if (SAMRVIS_PARAVIEW_PLUGIN)
  include(ExternalProject)
  set(SAMRVIS_PARAVIEW_BINARY_DIR "${CMAKE_BINARY_DIR}/paraview")
  # Debian's python3-paraview, unpacked (not installed) by the plugin project: the hierarchy
  # files its wrapping reads and the Python modules pvbatch runs the plugin's tests with.
  set(SAMRVIS_PARAVIEW_PYTHON_ROOT "${SAMRVIS_PARAVIEW_BINARY_DIR}/python3-paraview")
  set(SAMRVIS_PARAVIEW_PLUGIN_FILE
    "${SAMRVIS_PARAVIEW_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/paraview-5.11/plugins/SAMRVis/SAMRVis.so")
  ExternalProject_Add(samrvis_paraview
    SOURCE_DIR        "${CMAKE_CURRENT_SOURCE_DIR}/vtk-plugin/ParaView"
    BINARY_DIR        "${SAMRVIS_PARAVIEW_BINARY_DIR}"
    CMAKE_ARGS
      "-DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE}"
      "-DCMAKE_C_COMPILER=${CMAKE_C_COMPILER}"
      "-DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}"
      "-DCMAKE_INSTALL_LIBDIR=${CMAKE_INSTALL_LIBDIR}"
      "-DSAMRVIS_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}"
      "-DSAMRVIS_RUST_LIBRARY=${SAMRVIS_RUST_LIBRARY}"
      "-DSAMRVIS_CXXBRIDGE_DIR=${SAMRVIS_CXXBRIDGE_DIR}"
      "-DSAMRVIS_PARAVIEW_PYTHON_ROOT=${SAMRVIS_PARAVIEW_PYTHON_ROOT}"
    BUILD_ALWAYS      ON
    INSTALL_COMMAND   ""
    DEPENDS           samrvis_cargo
    USES_TERMINAL_CONFIGURE ON
    USES_TERMINAL_BUILD     ON)
  message(STATUS "samrvis: ParaView plugin in ${SAMRVIS_PARAVIEW_PLUGIN_FILE}")
endif ()

# --------------------------------------------------------------------------------------
# End-to-end tests (Python-VTK pipelines on real data).
if (SAMRVIS_BUILD_TESTING AND SAMRVIS_WRAP_PYTHON)
  add_subdirectory(tests)
endif ()

# --------------------------------------------------------------------------------------
# A Debian package (`cpack -G DEB` in the build folder): the library, the Python package with
# the command, the headers and the CMake package.
set(CPACK_PACKAGE_NAME "samrvis")
set(CPACK_PACKAGE_VENDOR "samrvis")
set(CPACK_PACKAGE_CONTACT "samrvis developers <samrvis@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
  "Visualisation of block-structured AMR data on the hierarchy itself (VTK classes, Python, command)")
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_GENERATOR "DEB")
set(CPACK_PACKAGING_INSTALL_PREFIX "/usr")
set(CPACK_DEBIAN_FILE_NAME "DEB-DEFAULT")
set(CPACK_DEBIAN_PACKAGE_SECTION "science")
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libvtk9.1, python3-vtk9, python3 (>= 3.11), libc6, libstdc++6, libgcc-s1")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "libvtk9-dev")
set(CPACK_INSTALL_CMAKE_PROJECTS "${CMAKE_BINARY_DIR};samrvis;ALL;/")
include(CPack)
