# The ParaView 5.11 plugin SAMRVis: the C++ sources of vtk-plugin/ and the Rust static library
# (with its cxx headers) of the main samrvis build, built a second time against ParaView's own
# VTK (libvtk*-pv5.11.so). A separate CMake project, configured and built by the top-level
# CMakeLists.txt (ExternalProject samrvis_paraview, option SAMRVIS_PARAVIEW_PLUGIN), since one
# project cannot import both VTK 9.1's and ParaView's VTK targets (they share their names).
cmake_minimum_required(VERSION 3.16)
project(samrvis_paraview VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if (NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE "Release" CACHE STRING "Build type" FORCE)
endif ()

set(SAMRVIS_SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../.." CACHE PATH "The samrvis source tree")
set(SAMRVIS_RUST_LIBRARY "" CACHE FILEPATH
  "libsamr_cxx.a of the main samrvis build (<build>/cargo/release/libsamr_cxx.a)")
set(SAMRVIS_CXXBRIDGE_DIR "" CACHE PATH
  "The cxx headers of the main samrvis build (<build>/cargo/cxxbridge)")
set(SAMRVIS_PARAVIEW_PYTHON_ROOT "${CMAKE_BINARY_DIR}/python3-paraview" CACHE PATH
  "Where Debian's python3-paraview is unpacked (not installed: it conflicts with python3-vtk9)")
foreach (var IN ITEMS SAMRVIS_RUST_LIBRARY SAMRVIS_CXXBRIDGE_DIR)
  if (NOT ${var})
    message(FATAL_ERROR "${var} is not set: this project is built by the top-level samrvis "
      "CMakeLists.txt (option SAMRVIS_PARAVIEW_PLUGIN), which passes it.")
  endif ()
endforeach ()

# --------------------------------------------------------------------------------------
# Debian's python3-paraview conflicts with python3-vtk9, which the rest of samrvis uses: it is
# unpacked into SAMRVIS_PARAVIEW_PYTHON_ROOT (not installed), and ParaView's CMake package is
# made to accept its files there (cmake/samrvisParaView.cmake).
include("${SAMRVIS_SOURCE_DIR}/cmake/samrvisParaView.cmake")
samrvis_paraview_predefine_targets(UNPACK_INTO "${SAMRVIS_PARAVIEW_PYTHON_ROOT}")
# RemotingViews: the SAMR Volume representation (SAMRVis/Representation).
find_package(ParaView 5.11 REQUIRED
  COMPONENTS RemotingCore RemotingServerManager VTKExtensionsCore RemotingViews)
find_package(Threads REQUIRED)
include(GNUInstallDirs)

# --------------------------------------------------------------------------------------
# ParaView's client-server wrapping reads the wrapping hierarchy files of the VTK and ParaView
# modules (vtk/hierarchy/ParaView/*-hierarchy.txt). Debian ships them in python3-paraview,
# which conflicts with python3-vtk9: point the imported targets at the unpacked files.
get_directory_property(samrvis_pv_imported IMPORTED_TARGETS)
foreach (target IN LISTS samrvis_pv_imported)
  get_property(hierarchy TARGET "${target}" PROPERTY INTERFACE_vtk_module_hierarchy)
  if (hierarchy AND NOT EXISTS "${hierarchy}")
    samrvis_unpack_python3_paraview("${SAMRVIS_PARAVIEW_PYTHON_ROOT}")
    if (EXISTS "${SAMRVIS_PARAVIEW_PYTHON_ROOT}${hierarchy}")
      set_property(TARGET "${target}" PROPERTY INTERFACE_vtk_module_hierarchy
        "${SAMRVIS_PARAVIEW_PYTHON_ROOT}${hierarchy}")
    endif ()
  endif ()
endforeach ()

# --------------------------------------------------------------------------------------
# The Rust static library and cxx headers of the main build, as there (target samrvis::rust,
# which vtk-plugin/CMakeLists.txt links privately).
add_library(samrvis_rust_static STATIC IMPORTED GLOBAL)
set_target_properties(samrvis_rust_static PROPERTIES IMPORTED_LOCATION "${SAMRVIS_RUST_LIBRARY}")
add_library(samrvis_rust INTERFACE)
add_library(samrvis::rust ALIAS samrvis_rust)
target_include_directories(samrvis_rust INTERFACE "$<BUILD_INTERFACE:${SAMRVIS_CXXBRIDGE_DIR}>")
target_link_libraries(samrvis_rust INTERFACE
  samrvis_rust_static Threads::Threads ${CMAKE_DL_LIBS} m rt util)

# --------------------------------------------------------------------------------------
# The plugin: <build>/lib/paraview-5.11/plugins/SAMRVis/SAMRVis.so (with libvtkSAMR.so beside
# it) and <build>/lib/paraview-5.11/plugins/samrvis.plugins.xml for PV_PLUGIN_CONFIG_FILE.
set(BUILD_SHARED_LIBS ON)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}")
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_BINDIR}")
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}")
set(SAMRVIS_PARAVIEW_PLUGIN_SUBDIR
  "paraview-${ParaView_VERSION_MAJOR}.${ParaView_VERSION_MINOR}/plugins")
paraview_plugin_scan(
  PLUGIN_FILES      "${CMAKE_CURRENT_SOURCE_DIR}/SAMRVis/paraview.plugin"
  PROVIDES_PLUGINS  samrvis_paraview_plugins
  ENABLE_BY_DEFAULT ON
  HIDE_PLUGINS_FROM_CACHE ON)
paraview_plugin_build(
  PLUGINS              ${samrvis_paraview_plugins}
  TARGET               samrvis::paraview_plugins
  LIBRARY_SUBDIRECTORY "${SAMRVIS_PARAVIEW_PLUGIN_SUBDIR}"
  PLUGINS_FILE_NAME    "samrvis.plugins.xml"
  INSTALL_HEADERS      OFF)
