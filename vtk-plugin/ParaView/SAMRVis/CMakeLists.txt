# The ParaView plugin SAMRVis: the VTK module samrvis::SAMR (vtk-plugin/vtk.module, the same
# sources as the VTK 9.1 build), the ParaView-only module samrvis::SAMRParaView
# (Representation/: the SAMR Volume representation) and the server-manager proxies of
# SAMRVis.xml.
paraview_add_plugin(SAMRVis
  VERSION             "${PROJECT_VERSION}"
  MODULES             samrvis::SAMR samrvis::SAMRParaView
  MODULE_FILES        "${SAMRVIS_SOURCE_DIR}/vtk-plugin/vtk.module"
                      "${CMAKE_CURRENT_SOURCE_DIR}/Representation/vtk.module"
  MODULE_ARGS         TEST_DIRECTORY_NAME NONE
  SERVER_MANAGER_XML  SAMRVis.xml
  XML_DOCUMENTATION   OFF)
