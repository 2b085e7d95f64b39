# Module samrvis::SAMRParaView: what only ParaView needs (a representation); built by
# paraview_add_plugin in ../CMakeLists.txt, never by the VTK 9.1 build.
vtk_module_add_module(samrvis::SAMRParaView
  CLASSES vtkSAMRVolumeRepresentation)
