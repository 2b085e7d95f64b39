# A C++ application built against an installed samrvis:
#   cmake -S examples -B build-example -Dsamrvis_DIR=<prefix>/lib/cmake/samrvis
cmake_minimum_required(VERSION 3.16)
project(samrvis_example LANGUAGES CXX C)
set(CMAKE_CXX_STANDARD 17)

find_package(samrvis REQUIRED)
find_package(VTK 9.1 REQUIRED COMPONENTS IOAMR IOXML IOImage RenderingCore RenderingOpenGL2)

add_executable(samr_contour_render samr_contour_render.cxx)
target_link_libraries(samr_contour_render PRIVATE samrvis::SAMR ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS samr_contour_render MODULES ${VTK_LIBRARIES})
