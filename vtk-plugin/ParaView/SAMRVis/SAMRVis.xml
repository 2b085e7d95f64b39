<ServerManagerConfiguration>
  <!-- Server-manager proxies of the SAMRVis plugin: the samrvis VTK classes (vtk-plugin/)
       as ParaView filters for vtkOverlappingAMR inputs (AMReX, Enzo, FLASH, .vthb readers).
       Menu Filters > SAMR. -->
  <ProxyGroup name="representations">
    <!-- ================================================================================= -->
    <RepresentationProxy name="SAMRVolumeRepresentation" class="vtkSAMRVolumeRepresentation"
      processes="client|renderserver|dataserver">
      <Documentation>
        Volume rendering of a vtkOverlappingAMR on the hierarchy itself (vtkSAMRVolumeMapper):
        rays walk the kd blocks front to back and sample each block at its own resolution,
        the opacity corrected per level, no resampling to a uniform grid.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection">
        <DataTypeDomain name="input_type">
          <DataType value="vtkOverlappingAMR"/>
        </DataTypeDomain>
        <InputArrayDomain name="input_array_any" attribute_type="any"/>
      </InputProperty>
      <StringVectorProperty name="ColorArrayName" command="SetInputArrayToProcess"
        element_types="0 0 0 0 2" number_of_elements="5" default_values="0 0 0 0 ">
        <RepresentedArrayListDomain name="array_list" input_domain_name="input_array_any">
          <RequiredProperties>
            <Property function="Input" name="Input"/>
          </RequiredProperties>
        </RepresentedArrayListDomain>
        <Documentation>The array to render.</Documentation>
      </StringVectorProperty>
      <ProxyProperty name="LookupTable" command="SetColor">
        <ProxyGroupDomain name="groups">
          <Group name="transfer_functions"/>
        </ProxyGroupDomain>
        <Documentation>The colour transfer function.</Documentation>
      </ProxyProperty>
      <ProxyProperty name="ScalarOpacityFunction" command="SetScalarOpacity">
        <ProxyGroupDomain name="groups">
          <Group name="piecewise_functions"/>
        </ProxyGroupDomain>
        <Documentation>The opacity transfer function.</Documentation>
      </ProxyProperty>
      <DoubleVectorProperty name="ScalarOpacityUnitDistance" command="SetScalarOpacityUnitDistance"
        number_of_elements="1" default_values="1">
        <BoundsDomain name="bounds" mode="approximate_cell_length">
          <RequiredProperties>
            <Property function="Input" name="Input"/>
          </RequiredProperties>
        </BoundsDomain>
        <Documentation>
          The distance over which the opacity of the transfer function is reached.
        </Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="InterpolationType" command="SetInterpolationType"
        number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry text="Nearest" value="0"/>
          <Entry text="Linear" value="1"/>
        </EnumerationDomain>
        <Documentation>
          Cell data: Nearest samples each cell's value; Linear the C0 vertex resampling of
          the hierarchy (SAMR Cell To Point), trilinearly. Point data is always trilinear.
        </Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="SampleDistance" label="Sample Distance" command="SetSampleDistance"
        number_of_elements="1" default_values="-1">
        <Documentation>
          The level-0 sample distance in world units (finer levels divide it by their
          refinement ratio); -1 takes half the smallest level-0 cell size.
        </Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="Adaptive" command="SetAdaptive" number_of_elements="1"
        default_values="0">
        <BooleanDomain name="bool"/>
        <Documentation>Adaptive trapezoid/Simpson integration instead of fixed steps.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="Tolerance" command="SetTolerance" number_of_elements="1"
        default_values="0.003" panel_visibility="advanced">
        <Documentation>The relative tolerance of the adaptive integration.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="LODPixelThreshold" label="LOD Pixel Threshold"
        command="SetLODPixelThreshold" number_of_elements="1" default_values="0">
        <DoubleRangeDomain name="range" min="0"/>
        <Documentation>
          Level of detail: a refined block is drawn with its own cells when the finer cells
          would project to fewer than this many pixels (0: off).
        </Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="MaxLevel" label="Max Level" command="SetMaxLevel"
        number_of_elements="1" default_values="-1">
        <IntRangeDomain name="range" min="-1"/>
        <Documentation>The finest level drawn; -1 (the default) draws all.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="UseGPU" label="Use GPU" command="SetUseGPU" number_of_elements="1"
        default_values="0">
        <BooleanDomain name="bool"/>
        <Documentation>Raycast on the GPU (wgpu; fixed steps).</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="EmptySpaceSkipping" label="Empty Space Skipping"
        command="SetEmptySpaceSkipping" number_of_elements="1" default_values="1">
        <BooleanDomain name="bool"/>
        <Documentation>Leave out the steps in 8³-cell blocks that the transfer function makes
          fully transparent (the image stays the same; off only to compare).</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="LastFrameOnGPU" command="GetLastFrameOnGPU" information_only="1">
        <SimpleIntInformationHelper/>
        <Documentation>Whether the last frame was raycast on the GPU.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="Position" command="SetPosition" number_of_elements="3"
        default_values="0 0 0">
        <DoubleRangeDomain name="range"/>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="Scale" command="SetScale" number_of_elements="3"
        default_values="1 1 1">
        <DoubleRangeDomain name="range"/>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="Orientation" command="SetOrientation" number_of_elements="3"
        default_values="0 0 0">
        <DoubleRangeDomain name="range"/>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="Origin" command="SetOrigin" number_of_elements="3"
        default_values="0 0 0">
        <DoubleRangeDomain name="range"/>
      </DoubleVectorProperty>
      <IntVectorProperty name="Pickable" command="SetPickable" number_of_elements="1"
        default_values="1">
        <BooleanDomain name="bool"/>
      </IntVectorProperty>
    </RepresentationProxy>

    <!-- "SAMR Volume" among the representation types of AMR data. -->
    <Extension name="AMRRepresentation">
      <RepresentationType subproxy="SAMRVolumeRepresentation" text="SAMR Volume"/>
      <SubProxy>
        <Proxy name="SAMRVolumeRepresentation" proxygroup="representations"
          proxyname="SAMRVolumeRepresentation"/>
        <ShareProperties subproxy="VolumeRepresentation">
          <Exception name="Input"/>
        </ShareProperties>
        <ExposedProperties>
          <PropertyGroup label="SAMR Volume">
            <Property name="SampleDistance"/>
            <Property name="Adaptive"/>
            <Property name="Tolerance"/>
            <Property name="LODPixelThreshold"/>
            <Property name="MaxLevel"/>
            <Property name="UseGPU"/>
            <Property name="EmptySpaceSkipping"/>
            <Property name="LastFrameOnGPU"/>
            <Hints>
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                property="Representation" value="SAMR Volume"/>
            </Hints>
          </PropertyGroup>
        </ExposedProperties>
      </SubProxy>
    </Extension>
  </ProxyGroup>

  <ProxyGroup name="sources">
    <!-- ================================================================================= -->
    <SourceProxy name="SAMRSeriesReader" class="vtkSAMRSeriesReader" label="SAMR Series Reader">
      <Documentation
        short_help="A time series of AMR files as one time-aware source."
        long_help="AMReX plotfiles, Enzo hierarchies or VTK .vthb files, one key frame each, as one source with time steps.">
        SAMR Series Reader reports the time of each file (the AMReX plotfile Header's time,
        the Enzo parameter file's InitialTime) as its time steps and produces, for a time,
        the vtkOverlappingAMR of the latest file at or before it, with every level and array
        read. Connect SAMR Temporal Interpolator to get any time in between. Times that do
        not increase, a file of unknown format and a .vthb (which stores no time) are errors
        naming the file.
      </Documentation>
      <StringVectorProperty name="FileNames" command="AddFileName" clean_command="RemoveAllFileNames"
        repeat_command="1" number_of_elements_per_command="1" animateable="0">
        <FileListDomain name="files"/>
        <Documentation>
          The key frames in time order: AMReX plotfile folders or Enzo .hierarchy files.
        </Documentation>
      </StringVectorProperty>
      <DoubleVectorProperty name="TimestepValues" repeatable="1" information_only="1">
        <TimeStepsInformationHelper/>
        <Documentation>The times of the files.</Documentation>
      </DoubleVectorProperty>
      <Hints>
        <ShowInMenu category="SAMR"/>
      </Hints>
    </SourceProxy>
  </ProxyGroup>

  <ProxyGroup name="filters">

    <!-- ================================================================================= -->
    <SourceProxy name="SAMRContour" class="vtkSAMRContour" label="SAMR Contour">
      <Documentation
        short_help="Crack-free isosurfaces of an AMR hierarchy."
        long_help="Watertight isosurfaces of a vtkOverlappingAMR across all refinement levels.">
        SAMR Contour extracts isosurfaces on the leaf cells of the kd decomposition of the
        hierarchy, so the surface is one welded, watertight mesh across level boundaries
        with any level jump, unlike the Contour filter, which contours every block on its
        own and leaves cracks where levels meet. Point data is contoured trilinearly, with a
        conforming split of the cells at level boundaries. Cell data is contoured either as
        the faces between cells on opposite sides of the value (Mode Faces) or through a
        cell-to-vertex resampling of the hierarchy (Mode Smooth). The output has the
        isovalue as point scalars, point normals and a cell array `level`.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkOverlappingAMR"/>
        </DataTypeDomain>
        <InputArrayDomain name="input_array" attribute_type="any-except-field" number_of_components="1"/>
        <Documentation>The AMR hierarchy (vtkOverlappingAMR) to contour.</Documentation>
      </InputProperty>
      <StringVectorProperty name="ContourBy" label="Contour By" command="SetInputArrayToProcess"
        number_of_elements="5" element_types="0 0 0 0 2" animateable="0">
        <ArrayListDomain name="array_list" attribute_type="Scalars" input_domain_name="input_array">
          <RequiredProperties>
            <Property name="Input" function="Input"/>
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>
          The point or cell array to contour (one component).
        </Documentation>
      </StringVectorProperty>
      <DoubleVectorProperty name="ContourValues" label="Isosurfaces" command="SetValue"
        number_of_elements="1" default_values="0" number_of_elements_per_command="1"
        repeat_command="1" set_number_command="SetNumberOfContours" use_index="1">
        <ArrayRangeDomain name="scalar_range">
          <RequiredProperties>
            <Property name="Input" function="Input"/>
            <Property name="ContourBy" function="ArraySelection"/>
          </RequiredProperties>
        </ArrayRangeDomain>
        <Documentation>
          The isovalues: one surface per value, each watertight (default: the middle of the
          array's range).
        </Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="Mode" command="SetMode" number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Faces"/>
          <Entry value="1" text="Smooth"/>
        </EnumerationDomain>
        <Documentation>
          How cell data is contoured: Faces (the cell faces between cells on opposite sides
          of the value, nearest-neighbour interpolation) or Smooth (trilinear, through the
          cell-to-vertex resampling of the hierarchy). Point data is always contoured
          trilinearly.
        </Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="MaxLevel" label="Max Level" command="SetMaxLevel"
        number_of_elements="1" default_values="-1">
        <IntRangeDomain name="range" min="-1"/>
        <Documentation>
          The finest level used; -1 (the default) uses all levels.
        </Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="Reduction" command="SetReduction" number_of_elements="1"
        default_values="1" panel_visibility="advanced">
        <BooleanDomain name="bool"/>
        <Documentation>
          Triangle reduction of the trilinear path: the split cells at level boundaries are
          re-triangulated without their interior points, and the surface is merged across
          aligned groups of cells (within 0.1 cell of the trilinear isosurface). Fewer
          triangles, still watertight.
        </Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="ComputeScalars" label="Compute Scalars" command="SetComputeScalars"
        number_of_elements="1" default_values="1">
        <BooleanDomain name="bool"/>
        <Documentation>
          Output the isovalue as point scalars, named like the input array.
        </Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="ComputeNormals" label="Compute Normals" command="SetComputeNormals"
        number_of_elements="1" default_values="1">
        <BooleanDomain name="bool"/>
        <Documentation>
          Output point normals from the gradient of the field.
        </Documentation>
      </IntVectorProperty>
      <Hints>
        <ShowInMenu category="SAMR" icon=":/pqWidgets/Icons/pqIsosurface.svg"/>
      </Hints>
    </SourceProxy>

    <!-- ================================================================================= -->
    <SourceProxy name="SAMRSlice" class="vtkSAMRSlice" label="SAMR Slice">
      <Documentation
        short_help="Planar slice through the leaf cells of an AMR hierarchy."
        long_help="A slice of any orientation through a vtkOverlappingAMR, finest level first, no region covered twice.">
        SAMR Slice cuts the leaf cells of the kd decomposition of the hierarchy by a plane.
        The leaf cells are disjoint and cover the domain, so every point of the plane inside
        the domain is covered by exactly one polygon, on the finest level there. The output
        has the cell arrays `level` and `patch_id` and the selected array: cell data for a
        cell array, the C0 trilinear interpolant as point data for a point array.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkOverlappingAMR"/>
        </DataTypeDomain>
        <InputArrayDomain name="input_array" attribute_type="any-except-field" number_of_components="1"/>
        <Documentation>The AMR hierarchy (vtkOverlappingAMR) to slice.</Documentation>
      </InputProperty>
      <StringVectorProperty name="SelectInputScalars" label="Scalars" command="SetInputArrayToProcess"
        number_of_elements="5" element_types="0 0 0 0 2" animateable="0">
        <ArrayListDomain name="array_list" attribute_type="Scalars" input_domain_name="input_array">
          <RequiredProperties>
            <Property name="Input" function="Input"/>
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>The point or cell array sampled on the slice.</Documentation>
      </StringVectorProperty>
      <DoubleVectorProperty name="Origin" command="SetOrigin" number_of_elements="3"
        default_values="0 0 0">
        <BoundsDomain name="range" mode="normal" default_mode="mid">
          <RequiredProperties>
            <Property name="Input" function="Input"/>
          </RequiredProperties>
        </BoundsDomain>
        <Documentation>A point of the plane (default: the centre of the domain).</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="Normal" command="SetNormal" number_of_elements="3"
        default_values="0 0 1">
        <Documentation>The plane normal, any non-zero length.</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="MaxLevel" label="Max Level" command="SetMaxLevel"
        number_of_elements="1" default_values="-1">
        <IntRangeDomain name="range" min="-1"/>
        <Documentation>The finest level whose cells are sliced; -1 (the default) uses all levels.</Documentation>
      </IntVectorProperty>
      <PropertyGroup label="Plane Parameters" panel_widget="InteractivePlane">
        <Property function="Origin" name="Origin"/>
        <Property function="Normal" name="Normal"/>
        <Property function="Input" name="Input"/>
      </PropertyGroup>
      <Hints>
        <ShowInMenu category="SAMR" icon=":/pqWidgets/Icons/pqCut.svg"/>
      </Hints>
    </SourceProxy>

    <!-- ================================================================================= -->
    <SourceProxy name="SAMRHeightField" class="vtkSAMRHeightField" label="SAMR Height Field">
      <Documentation
        short_help="Height field over an axis-aligned slice of an AMR hierarchy."
        long_help="The leaf cells of a vtkOverlappingAMR sliced by an axis-aligned plane, lifted by the array's value.">
        SAMR Height Field slices the leaf cells by the plane Axis = Position and lifts every
        point to Position + Scale Factor * value along Axis. Cell data gives axis-aligned
        bars (a flat top per cell, vertical walls between neighbours); point data gives a
        triangle mesh of the C0 interpolant without T-vertices at level boundaries.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkOverlappingAMR"/>
        </DataTypeDomain>
        <InputArrayDomain name="input_array" attribute_type="any-except-field" number_of_components="1"/>
        <Documentation>The AMR hierarchy (vtkOverlappingAMR).</Documentation>
      </InputProperty>
      <StringVectorProperty name="SelectInputScalars" label="Scalars" command="SetInputArrayToProcess"
        number_of_elements="5" element_types="0 0 0 0 2" animateable="0">
        <ArrayListDomain name="array_list" attribute_type="Scalars" input_domain_name="input_array">
          <RequiredProperties>
            <Property name="Input" function="Input"/>
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>The point or cell array that lifts the slice.</Documentation>
      </StringVectorProperty>
      <IntVectorProperty name="Axis" command="SetAxis" number_of_elements="1" default_values="2">
        <EnumerationDomain name="enum">
          <Entry value="0" text="X"/>
          <Entry value="1" text="Y"/>
          <Entry value="2" text="Z"/>
        </EnumerationDomain>
        <Documentation>The axis normal to the slice; points are lifted along it.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="Position" command="SetPosition" number_of_elements="1"
        default_values="0">
        <Documentation>
          Where the slice crosses Axis (used when Use Domain Centre is off).
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="enabled_state"
            property="UseDomainCentre" value="0"/>
        </Hints>
      </DoubleVectorProperty>
      <IntVectorProperty name="UseDomainCentre" label="Use Domain Centre"
        command="SetUseDomainCentre" number_of_elements="1" default_values="1">
        <BooleanDomain name="bool"/>
        <Documentation>
          Slice through the centre of the domain's bounds along Axis instead of at Position.
        </Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="ScaleFactor" label="Scale Factor" command="SetScaleFactor"
        number_of_elements="1" default_values="1">
        <Documentation>How far a unit of the array lifts a point along Axis.</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="MaxLevel" label="Max Level" command="SetMaxLevel"
        number_of_elements="1" default_values="-1">
        <IntRangeDomain name="range" min="-1"/>
        <Documentation>The finest level used; -1 (the default) uses all levels.</Documentation>
      </IntVectorProperty>
      <Hints>
        <ShowInMenu category="SAMR" icon=":/pqWidgets/Icons/pqWarp.svg"/>
      </Hints>
    </SourceProxy>

    <!-- ================================================================================= -->
    <SourceProxy name="SAMRDecomposition" class="vtkSAMRDecomposition" label="SAMR Decomposition">
      <Documentation
        short_help="The kd-tree blocks of an AMR hierarchy."
        long_help="The blocks of the kd-tree over the same-level patches of a vtkOverlappingAMR, as box surfaces.">
        SAMR Decomposition validates the hierarchy and produces the blocks of the kd-tree
        over its same-level patches: every block is an axis-aligned box of cells of one
        level. With Leaves Only on, the blocks tile the domain exactly once, each point in
        the block of the finest level that covers it. The output has 6 quads per block and
        the cell arrays `level`, `refined`, `patch_id` and `block_id`. An invalid hierarchy
        is an error naming the level, block and rule.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkOverlappingAMR"/>
        </DataTypeDomain>
        <Documentation>The AMR hierarchy (vtkOverlappingAMR).</Documentation>
      </InputProperty>
      <IntVectorProperty name="MaxLevel" label="Max Level" command="SetMaxLevel"
        number_of_elements="1" default_values="-1">
        <IntRangeDomain name="range" min="-1"/>
        <Documentation>The finest level used; -1 (the default) uses all levels.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="LeavesOnly" label="Leaves Only" command="SetLeavesOnly"
        number_of_elements="1" default_values="1">
        <BooleanDomain name="bool"/>
        <Documentation>
          Only the leaf blocks (which tile the domain once); off: every block of every level.
        </Documentation>
      </IntVectorProperty>
      <StringVectorProperty name="Summary" command="GetSummary" information_only="1">
        <SimpleStringInformationHelper/>
        <Documentation>Levels, patches, blocks and the arrays accepted or rejected.</Documentation>
      </StringVectorProperty>
      <Hints>
        <ShowInMenu category="SAMR" icon=":/pqWidgets/Icons/pqOutline.svg"/>
      </Hints>
    </SourceProxy>

    <!-- ================================================================================= -->
    <SourceProxy name="SAMRCellToPoint" class="vtkSAMRCellToPoint" label="SAMR Cell To Point">
      <Documentation
        short_help="C0 point data from a cell array of an AMR hierarchy."
        long_help="Resamples a cell array of a vtkOverlappingAMR to the vertices, continuous across levels.">
        SAMR Cell To Point produces a vtkOverlappingAMR with the same levels and boxes whose
        blocks carry the array resampled to the vertices: a vertex gets the mean of the cell
        samples around it on the finest level there, a dangling vertex the value of the
        coarse cell it lies on, so trilinear interpolation of the result is continuous across
        levels (unlike Cell Data to Point Data per block).
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkOverlappingAMR"/>
        </DataTypeDomain>
        <InputArrayDomain name="input_array" attribute_type="cell" number_of_components="1"/>
        <Documentation>The AMR hierarchy (vtkOverlappingAMR) with a cell array.</Documentation>
      </InputProperty>
      <StringVectorProperty name="SelectInputScalars" label="Scalars" command="SetInputArrayToProcess"
        number_of_elements="5" element_types="0 0 0 0 2" animateable="0">
        <ArrayListDomain name="array_list" attribute_type="Scalars" input_domain_name="input_array">
          <RequiredProperties>
            <Property name="Input" function="Input"/>
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>The cell array to resample.</Documentation>
      </StringVectorProperty>
      <Hints>
        <ShowInMenu category="SAMR" icon=":/pqWidgets/Icons/pqCellDataToPointData.svg"/>
      </Hints>
    </SourceProxy>

    <!-- ================================================================================= -->
    <SourceProxy name="SAMRTemporalInterpolator" class="vtkSAMRTemporalInterpolator"
      label="SAMR Temporal Interpolator">
      <Documentation
        short_help="An AMR hierarchy at any time between key frames whose patches move."
        long_help="Interpolates a time series of vtkOverlappingAMR to the requested time, with patches that move, appear and vanish.">
        SAMR Temporal Interpolator merges the grids of the key frames around the requested
        time (per level the union of their cells, re-cut into disjoint boxes), projects each
        key frame onto that grid and blends them: Linear, cubic Hermite (Catmull-Rom
        derivatives) or Flux (Hermite with derivatives from the flux -div(rho v); needs the
        density and velocity arrays). Unlike Temporal Interpolator, it does not need the
        blocks of the key frames to match.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkOverlappingAMR"/>
        </DataTypeDomain>
        <InputArrayDomain name="input_array" attribute_type="cell"/>
        <Documentation>A time-aware source of vtkOverlappingAMR key frames.</Documentation>
      </InputProperty>
      <IntVectorProperty name="InterpolationMethod" label="Interpolation Method"
        command="SetInterpolationMethod" number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Linear"/>
          <Entry value="1" text="Hermite"/>
          <Entry value="2" text="Flux"/>
        </EnumerationDomain>
        <Documentation>How the key frames are blended.</Documentation>
      </IntVectorProperty>
      <StringVectorProperty name="DensityArray" label="Density Array" command="SetDensityArray"
        number_of_elements="1" default_values="">
        <ArrayListDomain name="array_list" input_domain_name="input_array">
          <RequiredProperties>
            <Property name="Input" function="Input"/>
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>The density array of the Flux method.</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
            property="InterpolationMethod" value="2"/>
        </Hints>
      </StringVectorProperty>
      <StringVectorProperty name="VelocityArrays" label="Velocity Arrays" command="SetVelocityArrays"
        number_of_elements="3" default_values=";;" default_values_delimiter=";">
        <Documentation>
          The three velocity component arrays (x, y, z) of the Flux method.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
            property="InterpolationMethod" value="2"/>
        </Hints>
      </StringVectorProperty>
      <DoubleVectorProperty name="ClusterEfficiency" label="Cluster Efficiency"
        command="SetClusterEfficiency" number_of_elements="1" default_values="0.8"
        panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0.000001" max="1"/>
        <Documentation>
          Berger-Rigoutsos efficiency when the merged cells of a level are re-cut into boxes.
        </Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="MinimumBoxExtent" label="Minimum Box Extent"
        command="SetMinimumBoxExtent" number_of_elements="1" default_values="2"
        panel_visibility="advanced">
        <IntRangeDomain name="range" min="1"/>
        <Documentation>The smallest box edge, in cells, of the re-cut merged grid.</Documentation>
      </IntVectorProperty>
      <StringVectorProperty name="Summary" command="GetSummary" information_only="1">
        <SimpleStringInformationHelper/>
        <Documentation>The key frames used and the merged grid.</Documentation>
      </StringVectorProperty>
      <Hints>
        <ShowInMenu category="SAMR"/>
      </Hints>
    </SourceProxy>

    <!-- ================================================================================= -->
    <SourceProxy name="SAMRSparseVolume" class="vtkSAMRSparseVolume" label="SAMR Sparse Volume">
      <Documentation
        short_help="An AMR hierarchy whose finest blocks enclose the relevant voxels of an image."
        long_help="Turns a sparse uniform volume (vtkImageData) into a vtkOverlappingAMR for SAMR Volume rendering.">
        SAMR Sparse Volume builds a min-max pyramid of the image (Subsampling Factor) and
        clusters, subgrid by subgrid, the relevant cells into finer levels down to the
        original voxels (Method AMR, Berger-Rigoutsos), or covers them with an octree of
        bricks (Method Octree, for comparison). A cell is relevant when the opacity it can
        reach under Scalar Opacity Function exceeds Opacity Threshold, or, with Labels set,
        when it touches a voxel holding one of them. Render the output with the SAMR Volume
        representation: samples are spent only where the transfer function is not
        transparent.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkImageData"/>
        </DataTypeDomain>
        <InputArrayDomain name="input_array" attribute_type="any-except-field" number_of_components="1"/>
        <Documentation>The uniform volume (3-D, one-component array).</Documentation>
      </InputProperty>
      <StringVectorProperty name="SelectInputScalars" label="Scalars" command="SetInputArrayToProcess"
        number_of_elements="5" element_types="0 0 0 0 2" animateable="0">
        <ArrayListDomain name="array_list" attribute_type="Scalars" input_domain_name="input_array">
          <RequiredProperties>
            <Property name="Input" function="Input"/>
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>
          The array: point data becomes vertex data of the hierarchy, cell data cell data.
        </Documentation>
      </StringVectorProperty>
      <IntVectorProperty name="Method" command="SetMethod" number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="AMR"/>
          <Entry value="1" text="Octree"/>
        </EnumerationDomain>
        <Documentation>The cover built: the AMR hierarchy (default) or an octree of bricks.</Documentation>
      </IntVectorProperty>
      <ProxyProperty name="ScalarOpacityFunction" label="Scalar Opacity Function"
        command="SetScalarOpacity">
        <ProxyGroupDomain name="groups">
          <Group name="piecewise_functions"/>
        </ProxyGroupDomain>
        <Documentation>
          The opacity transfer function that decides relevance (in Python, e.g.
          GetOpacityTransferFunction('RTData')); the one of the SAMR Volume rendering.
        </Documentation>
      </ProxyProperty>
      <DoubleVectorProperty name="ScalarOpacityUnitDistance" label="Scalar Opacity Unit Distance"
        command="SetScalarOpacityUnitDistance" number_of_elements="1" default_values="1">
        <Documentation>The length the opacities of the function refer to.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="OpacityThreshold" label="Opacity Threshold"
        command="SetOpacityThreshold" number_of_elements="1" default_values="0.03">
        <DoubleRangeDomain name="range" min="0" max="1"/>
        <Documentation>The opacity a cell must be able to reach to be relevant.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="Labels" command="AddLabel" clean_command="RemoveAllLabels"
        repeat_command="1" number_of_elements_per_command="1" number_of_elements="0">
        <Documentation>
          Labels of a segmented image: when any is set, a cell is relevant when it touches a
          voxel holding one of them (the opacity function is not used).
        </Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="SubsamplingFactor" label="Subsampling Factor"
        command="SetSubsamplingFactor" number_of_elements="1" default_values="2">
        <IntRangeDomain name="range" min="2" max="64"/>
        <Documentation>The pyramid's subsampling factor: the refinement ratio of every level.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="NumberOfLevels" label="Number Of Levels" command="SetNumberOfLevels"
        number_of_elements="1" default_values="0">
        <IntRangeDomain name="range" min="0"/>
        <Documentation>
          Levels including the original resolution; 0 subsamples while an axis has more than
          32 cells.
        </Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="Efficiency" command="SetEfficiency" number_of_elements="1"
        default_values="0.85" panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" max="1"/>
        <Documentation>Berger-Rigoutsos: the fraction of relevant cells at which a block is accepted.</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="MinimumExtent" label="Minimum Extent" command="SetMinimumExtent"
        number_of_elements="1" default_values="8" panel_visibility="advanced">
        <IntRangeDomain name="range" min="1"/>
        <Documentation>Berger-Rigoutsos: the thinnest cut-off piece, in cells.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="OctreeLeafSize" label="Octree Leaf Size" command="SetOctreeLeafSize"
        number_of_elements="1" default_values="16" panel_visibility="advanced">
        <Documentation>Octree: the edge of the smallest bricks in voxels (a power of two).</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="OctreeFillRatio" label="Octree Fill Ratio"
        command="SetOctreeFillRatio" number_of_elements="1" default_values="1"
        panel_visibility="advanced">
        <Documentation>Octree: the fraction of a node its bricks must cover to become one brick.</Documentation>
      </DoubleVectorProperty>
      <IdTypeVectorProperty name="NumberOfBricks" command="GetNumberOfBricks" information_only="1">
        <SimpleIdTypeInformationHelper/>
        <Documentation>Blocks at the original resolution.</Documentation>
      </IdTypeVectorProperty>
      <IdTypeVectorProperty name="CoveredCells" command="GetCoveredCells" information_only="1">
        <SimpleIdTypeInformationHelper/>
        <Documentation>Cells inside those blocks.</Documentation>
      </IdTypeVectorProperty>
      <IdTypeVectorProperty name="RelevantCells" command="GetRelevantCells" information_only="1">
        <SimpleIdTypeInformationHelper/>
        <Documentation>The relevant cells of the volume.</Documentation>
      </IdTypeVectorProperty>
      <IdTypeVectorProperty name="EnclosedRelevantCells" command="GetEnclosedRelevantCells"
        information_only="1">
        <SimpleIdTypeInformationHelper/>
        <Documentation>The relevant cells inside blocks (all of them for a complete cover).</Documentation>
      </IdTypeVectorProperty>
      <Hints>
        <ShowInMenu category="SAMR"/>
      </Hints>
    </SourceProxy>

  </ProxyGroup>
</ServerManagerConfiguration>
