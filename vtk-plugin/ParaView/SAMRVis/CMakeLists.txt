# The ParaView plugin SAMRVis: the VTK module samrvis::SAMR (vtk-plugin/vtk.module, the same
# sources as the VTK 9.1 build) with the server-manager proxies of SAMRVis.xml.
paraview_add_plugin(SAMRVis
  VERSION             "${PROJECT_VERSION}"
  MODULES             samrvis::SAMR
  MODULE_FILES        "${SAMRVIS_SOURCE_DIR}/vtk-plugin/vtk.module"
  MODULE_ARGS         TEST_DIRECTORY_NAME NONE
  SERVER_MANAGER_XML  SAMRVis.xml
  XML_DOCUMENTATION   OFF)
