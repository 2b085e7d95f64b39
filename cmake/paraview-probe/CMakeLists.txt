# Configured by the top-level CMakeLists.txt (execute_process) to decide the default of
# SAMRVIS_PARAVIEW_PLUGIN: succeeds when find_package(ParaView 5.11 ...) does. A separate
# project because ParaView's VTK targets carry the same names as VTK 9.1's.
cmake_minimum_required(VERSION 3.16)
project(samrvis_paraview_probe LANGUAGES C CXX)
include("${CMAKE_CURRENT_SOURCE_DIR}/../samrvisParaView.cmake")
samrvis_paraview_predefine_targets()
# The components the plugin needs (RemotingViews for its SAMR Volume representation).
find_package(ParaView 5.11 REQUIRED
  COMPONENTS RemotingCore RemotingServerManager VTKExtensionsCore RemotingViews)
message(STATUS "ParaView ${ParaView_VERSION} in ${ParaView_DIR}")
