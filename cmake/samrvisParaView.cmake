# Debian's ParaView 5.11 without python3-paraview, for the plugin build (vtk-plugin/ParaView)
# and the probe that decides its default (cmake/paraview-probe).
#
# python3-paraview conflicts with python3-vtk9 (installing it removes Debian's VTK Python,
# which samrvis uses), yet ParaView's CMake package imports targets whose files come with it:
# its Python modules (vtk/VTKPython-targets.cmake, ParaViewPython-targets.cmake) and pvpython
# (ParaViewTools-targets.cmake). A generated targets file fails when a file is missing, unless
# every target of it is already defined, in which case it returns at once. So, before
# find_package(ParaView):
#
#   samrvis_paraview_predefine_targets([UNPACK_INTO <folder>])
#
# defines the targets of every targets file that misses a file, with the locations that file
# gives them; with UNPACK_INTO, python3-paraview is unpacked into <folder> (once; apt-get
# download + dpkg-deb -x, nothing installed) and the missing files are taken from there.
# Without it (the probe) they are left where they are missing: nothing links them.

# Unpacks python3-paraview into `root` unless done before.
function (samrvis_unpack_python3_paraview root)
  set(stamp "${root}/unpacked.stamp")
  if (EXISTS "${stamp}")
    return ()
  endif ()
  file(REMOVE_RECURSE "${root}")
  file(MAKE_DIRECTORY "${root}/deb")
  find_program(SAMRVIS_APT_GET apt-get REQUIRED)
  find_program(SAMRVIS_DPKG_DEB dpkg-deb REQUIRED)
  message(STATUS "samrvis: apt-get download python3-paraview, unpacked into ${root} (not installed)")
  execute_process(
    COMMAND "${SAMRVIS_APT_GET}" download python3-paraview
    WORKING_DIRECTORY "${root}/deb"
    RESULT_VARIABLE download
    OUTPUT_QUIET)
  file(GLOB deb "${root}/deb/python3-paraview_*.deb")
  if (NOT deb)
    # No package lists yet (a fresh machine whose packages came preinstalled): as root, fetch
    # them and try once more.
    execute_process(COMMAND id -u OUTPUT_VARIABLE uid OUTPUT_STRIP_TRAILING_WHITESPACE)
    if (uid STREQUAL "0")
      execute_process(COMMAND "${SAMRVIS_APT_GET}" update -q OUTPUT_QUIET)
      execute_process(
        COMMAND "${SAMRVIS_APT_GET}" download python3-paraview
        WORKING_DIRECTORY "${root}/deb"
        RESULT_VARIABLE download
        OUTPUT_QUIET)
      file(GLOB deb "${root}/deb/python3-paraview_*.deb")
    endif ()
  endif ()
  if (NOT download EQUAL 0 OR NOT deb)
    message(FATAL_ERROR "`apt-get download python3-paraview` failed (${download}): the "
      "ParaView plugin needs its files. Configure samrvis with -DSAMRVIS_PARAVIEW_PLUGIN=OFF "
      "to build without the plugin.")
  endif ()
  list(GET deb 0 deb)
  execute_process(COMMAND "${SAMRVIS_DPKG_DEB}" -x "${deb}" "${root}" RESULT_VARIABLE unpack)
  if (NOT unpack EQUAL 0)
    message(FATAL_ERROR "dpkg-deb -x ${deb} ${root} failed (${unpack})")
  endif ()
  file(REMOVE_RECURSE "${root}/deb")
  file(TOUCH "${stamp}")
endfunction ()

function (samrvis_paraview_predefine_targets)
  cmake_parse_arguments(PARSE_ARGV 0 arg "" "UNPACK_INTO" "")
  find_path(SAMRVIS_PARAVIEW_CMAKE_DIR paraview-config.cmake
    HINTS "${ParaView_DIR}"
    PATH_SUFFIXES "lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/paraview-5.11" "lib/cmake/paraview-5.11"
    DOC "ParaView's CMake package folder")
  if (NOT SAMRVIS_PARAVIEW_CMAKE_DIR)
    return ()
  endif ()
  string(REGEX REPLACE "/lib/.*" "" prefix "${SAMRVIS_PARAVIEW_CMAKE_DIR}")
  file(GLOB targets_files
    "${SAMRVIS_PARAVIEW_CMAKE_DIR}/*-targets.cmake" "${SAMRVIS_PARAVIEW_CMAKE_DIR}/vtk/*-targets.cmake")
  foreach (targets_file IN LISTS targets_files)
    string(REGEX REPLACE "\\.cmake$" "" stem "${targets_file}")
    file(GLOB per_config "${stem}-*.cmake")
    set(missing OFF)
    foreach (config_file IN LISTS per_config)
      file(STRINGS "${config_file}" locations REGEX "IMPORTED_LOCATION_[A-Z]+ ")
      foreach (location IN LISTS locations)
        if (location MATCHES "[$][{]_IMPORT_PREFIX[}](/[^\"]*)\"")
          if (NOT EXISTS "${prefix}${CMAKE_MATCH_1}")
            set(missing ON)
          endif ()
        endif ()
      endforeach ()
    endforeach ()
    if (NOT missing)
      continue ()
    endif ()
    if (arg_UNPACK_INTO)
      samrvis_unpack_python3_paraview("${arg_UNPACK_INTO}")
    endif ()
    file(STRINGS "${targets_file}" added REGEX "^add_(library|executable)\\(")
    set(defined)
    foreach (line IN LISTS added)
      if (line MATCHES "^add_library\\(([^ ]+) ([A-Z]+) IMPORTED\\)")
        add_library("${CMAKE_MATCH_1}" "${CMAKE_MATCH_2}" IMPORTED)
        list(APPEND defined "${CMAKE_MATCH_1}")
      elseif (line MATCHES "^add_executable\\(([^ ]+) IMPORTED\\)")
        add_executable("${CMAKE_MATCH_1}" IMPORTED)
        list(APPEND defined "${CMAKE_MATCH_1}")
      endif ()
    endforeach ()
    # The per-configuration files set the locations (relative to _IMPORT_PREFIX).
    set(_IMPORT_PREFIX "${prefix}")
    foreach (config_file IN LISTS per_config)
      include("${config_file}")
    endforeach ()
    if (NOT arg_UNPACK_INTO)
      continue ()
    endif ()
    foreach (target IN LISTS defined)
      get_property(configs TARGET "${target}" PROPERTY IMPORTED_CONFIGURATIONS)
      foreach (config IN LISTS configs)
        get_property(location TARGET "${target}" PROPERTY "IMPORTED_LOCATION_${config}")
        if (location AND NOT EXISTS "${location}")
          set_property(TARGET "${target}" PROPERTY "IMPORTED_LOCATION_${config}"
            "${arg_UNPACK_INTO}${location}")
        endif ()
      endforeach ()
    endforeach ()
  endforeach ()
endfunction ()
