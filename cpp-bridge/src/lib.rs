//! cxx bridge from the `samr` crate to C++: type conversions only, no algorithm.
//!
//! Every entry point returns `Result` (cxx turns `Err` into a C++ `rust::Error`) and runs
//! inside `catch_unwind`, because a panic unwinding into C++ aborts the process.
#![deny(unsafe_op_in_unsafe_fn)]

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::pin::Pin;
use std::sync::Arc;

use cxx::UniquePtr;
use samr::decompose::{KdTree, NodeKind};
use samr::distribute::{Distribution, HALO_WIDTH};
use samr::iso::{IsoMode, IsoRequest};
use samr::model::{Centering, Hierarchy, HierarchyBuilder, IndexBox, SampleBuf, Samples};

/// A VTK array's ownership handle, held by the samples that read it in place.
struct Kept(#[allow(dead_code)] UniquePtr<ffi::SharedArray>);

// SAFETY: the handle is only destroyed, never used: its destructor releases a reference to
// a vtkDataArray, which VTK counts atomically, so any thread may do it (samr_shared.h).
unsafe impl Send for Kept {}
unsafe impl Sync for Kept {}

#[cxx::bridge(namespace = "samrcxx")]
mod ffi {
    /// kd blocks as flat arrays, one entry per block.
    struct BlockList {
        /// xmin, xmax, ymin, ymax, zmin, zmax per block (VTK bounds order).
        bounds: Vec<f64>,
        level: Vec<i32>,
        /// 1 for a refined block (its cells are covered by a finer level), 0 for a leaf.
        refined: Vec<u8>,
        /// Index of the block's patch within its level (VTK's block index).
        patch_id: Vec<i32>,
        block_id: Vec<i32>,
    }

    /// A slice as flat arrays (VTK polygon storage).
    struct SliceResult {
        /// x, y, z per point.
        points: Vec<f64>,
        /// Polygon `i` is `connectivity[offsets[i]..offsets[i + 1]]`; `offsets[0] = 0`.
        offsets: Vec<i64>,
        connectivity: Vec<i64>,
        /// Level of each polygon's cell.
        level: Vec<i32>,
        /// Index of each polygon's patch within its level (VTK block index).
        patch_id: Vec<i32>,
        has_point_values: bool,
        /// One value per point (vertex data), empty unless `has_point_values`.
        point_values: Vec<f64>,
        has_cell_values: bool,
        /// One value per polygon (cell data), empty unless `has_cell_values`.
        cell_values: Vec<f64>,
    }

    /// An isosurface triangle mesh as flat arrays.
    struct ContourResult {
        /// x, y, z per point.
        points: Vec<f64>,
        /// Three point ids per triangle.
        triangles: Vec<u32>,
        /// Unit normal per point (x, y, z), towards larger values.
        normals: Vec<f32>,
        /// The isovalue of each point.
        values: Vec<f64>,
        /// Level of the leaf cell each triangle was made in.
        level: Vec<u32>,
    }

    /// Camera, transfer function and options of one volume-rendered frame.
    struct RenderRequest {
        /// eye, focal point and view-up, 3 each.
        eye: [f64; 3],
        target: [f64; 3],
        up: [f64; 3],
        /// Perspective: vertical view angle in degrees; orthographic: half the view height.
        perspective: bool,
        view_angle_or_scale: f64,
        width: usize,
        height: usize,
        /// Transfer function: `table` holds N RGBA entries over [vmin, vmax]; alpha is the
        /// opacity of a segment of length `unit_distance`.
        vmin: f64,
        vmax: f64,
        table: Vec<f64>,
        unit_distance: f64,
        /// Level-0 sample distance (≤ 0: automatic; NaN: an error), finer levels by their ratio.
        sample_distance: f64,
        max_level: i32,
        lod_pixels: f64,
        early_termination: f64,
        adaptive: bool,
        tolerance: f64,
        pre_classification: bool,
        /// Straight-alpha RGBA behind the volume.
        background: [f64; 4],
        /// Empty, or per pixel (rows top to bottom) the world point x, y, z where an opaque
        /// surface stops the ray (NaN where none): intermixing with geometry.
        stop_points: Vec<f64>,
        /// Render on the GPU (wgpu) where it can: fixed steps (stop points are honoured there
        /// too); with adaptive integration, and where no adapter is found, on the CPU.
        gpu: bool,
        /// Leave out the samples of macro-cells the transfer function makes fully
        /// transparent (same image; off evaluates every step).
        empty_space_skipping: bool,
    }

    /// A volume-rendered frame: straight-alpha RGBA, 8 bits per channel, rows top to bottom.
    struct RenderResult {
        rgba8: Vec<u8>,
        width: usize,
        height: usize,
        /// Field evaluations and rays that hit the domain (for benchmarks; the GPU path
        /// counts none).
        evaluations: u64,
        rays: u64,
        /// Whether the frame was rendered on the GPU.
        on_gpu: bool,
    }

    /// Sizes of one process' halo exchange, in cells.
    struct ExchangeCounts {
        cells_sent: u64,
        cells_received: u64,
        /// Cells of the patches this process outputs.
        local_cells: u64,
    }

    /// Bytes held for one field of a hierarchy (for benchmarks).
    struct MemoryUse {
        /// The field's samples over all patches.
        field_bytes: u64,
        /// The kd tree.
        kd_bytes: u64,
        /// Whether the kd tree's nodes are shared with another hierarchy's (a resampling).
        kd_shared: bool,
        /// The render cache (vertex tables of all fields rendered so far).
        cache_bytes: u64,
    }

    /// A field left out of a hierarchy because its arrays failed validation.
    struct RejectedField {
        name: String,
        /// The validation error, naming level, patch and rule.
        reason: String,
    }

    /// A height-field triangle mesh as flat arrays.
    struct HeightResult {
        /// x, y, z per point.
        points: Vec<f64>,
        /// Three point ids per triangle.
        triangles: Vec<u32>,
        /// One value per point.
        values: Vec<f64>,
    }

    unsafe extern "C++" {
        include!("samr-cxx/include/samr_progress.h");
        /// Implemented by the VTK classes: forwards to UpdateProgress / GetAbortExecute.
        type ProgressHandle;
        fn report(self: Pin<&mut ProgressHandle>, fraction: f64) -> bool;

        include!("samr-cxx/include/samr_shared.h");
        /// Implemented by the VTK classes: keeps a data array alive while Rust reads it.
        type SharedArray;
    }

    extern "Rust" {
        type Builder;
        type SamrHierarchy;

        fn new_builder(origin: &[f64]) -> Result<Box<Builder>>;
        /// `ratio` refines the previous level into this one (ignored for level 0).
        fn add_level(self: &mut Builder, spacing: &[f64], ratio: &[i64]) -> Result<usize>;
        /// Inclusive cell box in the level's index space; returns the index in the level.
        fn add_patch(self: &mut Builder, level: usize, lo: &[i64], hi: &[i64]) -> Result<usize>;
        fn add_field(self: &mut Builder, name: &str, vertex_centred: bool) -> usize;
        /// Samples over the cell box [data_lo, data_hi] ⊇ the patch box (ghosts are stripped).
        fn set_samples_f32(
            self: &mut Builder,
            field: usize,
            level: usize,
            index: usize,
            data_lo: &[i64],
            data_hi: &[i64],
            values: &[f32],
        ) -> Result<()>;
        fn set_samples_f64(
            self: &mut Builder,
            field: usize,
            level: usize,
            index: usize,
            data_lo: &[i64],
            data_hi: &[i64],
            values: &[f64],
        ) -> Result<()>;
        /// The same, reading the `len` values at `values` in place instead of copying them.
        ///
        /// # Safety
        /// The values must stay allocated and unchanged until `keep` is destroyed (by the
        /// last hierarchy holding them, on any thread).
        unsafe fn set_samples_shared_f32(
            self: &mut Builder,
            target: &SampleTarget,
            values: *const f32,
            len: usize,
            keep: UniquePtr<SharedArray>,
        ) -> Result<()>;
        unsafe fn set_samples_shared_f64(
            self: &mut Builder,
            target: &SampleTarget,
            values: *const f64,
            len: usize,
            keep: UniquePtr<SharedArray>,
        ) -> Result<()>;
        /// Validates and freezes the hierarchy; the builder is left empty.
        fn build(self: &mut Builder) -> Result<Box<SamrHierarchy>>;

        type SamrDistribution;
        /// The halo exchange of process `rank` of `ranks` for the builder's levels and patches
        /// (samr::distribute): patch `p` (level order) has its samples on process `holder[p]`;
        /// with `balance` the output owners are balanced by cells, else each patch's holder.
        fn distribution(
            self: &Builder,
            holder: &[u32],
            rank: u32,
            ranks: u32,
            balance: bool,
        ) -> Result<Box<SamrDistribution>>;
        /// The samples to send to process `dest`.
        fn outgoing(self: &SamrDistribution, builder: &Builder, dest: u32) -> Result<Vec<f64>>;
        /// Takes in what process `src` sent.
        fn incoming(
            self: &mut SamrDistribution,
            builder: &Builder,
            src: u32,
            data: &[f64],
        ) -> Result<()>;
        fn exchange_counts(self: &SamrDistribution) -> Result<ExchangeCounts>;
        /// This process' part of the hierarchy (once; the builder is left empty).
        fn build_part(self: &mut Builder, d: &mut SamrDistribution) -> Result<Box<SamrHierarchy>>;

        /// Human-readable summary: levels, patches, ratios, fields, kd leaf blocks per patch.
        fn summary(self: &SamrHierarchy) -> Result<String>;
        /// The bytes of `field`'s samples, the kd tree and the render cache.
        fn memory_use(self: &SamrHierarchy, field: &str) -> Result<MemoryUse>;
        /// The kd-tree blocks up to `max_level` (< 0: all levels); `leaves_only` drops refined
        /// blocks (a refined block at `max_level` counts as a leaf of the cut tree).
        fn kd_blocks(self: &SamrHierarchy, max_level: i32, leaves_only: bool) -> Result<BlockList>;
        /// Names of the valid fields, in the order they were added.
        fn field_names(self: &SamrHierarchy) -> Vec<String>;
        /// The fields whose arrays failed validation, with the reason.
        fn rejected_fields(self: &SamrHierarchy) -> Vec<RejectedField>;
        /// Whether field `name` is vertex-centred (point data); fails for an unknown field.
        fn field_is_vertex(self: &SamrHierarchy, name: &str) -> Result<bool>;
        /// The slice of the leaf cells up to `max_level` (< 0: all levels) by the plane through
        /// `origin` with normal `normal`; `field` (empty: none) gives point or cell values.
        fn slice(
            self: &SamrHierarchy,
            field: &str,
            origin: &[f64],
            normal: &[f64],
            max_level: i32,
        ) -> Result<SliceResult>;
        /// The height field of `field` over the slice `x_axis = position` (leaf cells up to
        /// `max_level`, < 0: all), lifted by `scale * value` along `axis`.
        fn height_field(
            self: &SamrHierarchy,
            field: &str,
            axis: i32,
            position: f64,
            scale: f64,
            max_level: i32,
        ) -> Result<HeightResult>;
        /// Isosurfaces of `field` for each of `isovalues`; `smooth` contours cell data through
        /// the cell → vertex resampling instead of as cell faces (vertex data: ignored);
        /// `reduce` switches the triangle reduction of the trilinear path.
        fn contour(
            self: &SamrHierarchy,
            field: &str,
            isovalues: &[f64],
            smooth: bool,
            max_level: i32,
            reduce: bool,
            progress: Pin<&mut ProgressHandle>,
        ) -> Result<ContourResult>;
        /// Raycasts `field` (5.5): kd-ordered blocks, per-level steps with opacity correction,
        /// optional adaptive integration and LOD.
        fn render(
            self: &SamrHierarchy,
            field: &str,
            request: &RenderRequest,
            progress: Pin<&mut ProgressHandle>,
        ) -> Result<RenderResult>;
        /// Cell field `field` resampled to the vertices: same levels and patches, one vertex
        /// field of the same name.
        fn cell_to_vertex(self: &SamrHierarchy, field: &str) -> Result<Box<SamrHierarchy>>;
        /// The same values written into the caller's arrays, one per patch in level order:
        /// `buffers[p]` the address of `lengths[p]` doubles (the patch's vertices, x fastest),
        /// 0 for none (a block this process does not output).
        ///
        /// # Safety
        /// Every non-zero address points to `lengths[p]` writable doubles that nothing else
        /// reads or writes during the call, and no two of them overlap.
        unsafe fn cell_to_vertex_into(
            self: &SamrHierarchy,
            field: &str,
            buffers: &[usize],
            lengths: &[usize],
        ) -> Result<()>;
        /// The samples of `field` on patch `index` of `level` (ghosts stripped), x fastest:
        /// (nx+1)(ny+1)(nz+1) values for vertex data, nx·ny·nz for cell data.
        fn patch_values(
            self: &SamrHierarchy,
            field: &str,
            level: usize,
            index: usize,
        ) -> Result<Vec<f64>>;
    }

    /// Where samples set in place go: field, level and patch index in the level, and the
    /// inclusive cell box the samples span (⊇ the patch box; ghosts are stripped).
    struct SampleTarget {
        field: usize,
        level: usize,
        index: usize,
        data_lo: [i64; 3],
        data_hi: [i64; 3],
    }

    /// Levels and patch boxes of a hierarchy, for building a vtkOverlappingAMR from it.
    struct HierarchyLayout {
        origin: [f64; 3],
        /// h_l, 3 per level.
        spacing: Vec<f64>,
        /// Ratio refining level l−1 into l, 3 per level (1, 1, 1 on level 0).
        ratio: Vec<i64>,
        /// Patches per level.
        patches_per_level: Vec<u32>,
        /// lo x, y, z, hi x, y, z per patch, in level order.
        boxes: Vec<i64>,
        /// Per patch, in level order: whether this process outputs it (false for the other
        /// processes' patches of a distributed hierarchy).
        local: Vec<bool>,
    }

    /// Key frames for temporal interpolation (thesis 5.6): what to project.
    struct KeyFrameOptions {
        /// Fields to carry; empty: every field valid in all key frames.
        fields: Vec<String>,
        /// Density and three velocity fields for flux-based derivatives; empty: none.
        density: String,
        velocity: Vec<String>,
        /// Berger–Rigoutsos efficiency and minimal extent of the merged subgrids.
        efficiency: f64,
        min_extent: i64,
    }

    extern "Rust" {
        type KeyFrameList;
        type SamrKeyFrames;

        fn layout(self: &SamrHierarchy) -> HierarchyLayout;
        fn new_key_frame_list() -> Box<KeyFrameList>;
        /// Appends a key frame at `time` (shares the hierarchy, copies nothing).
        fn add(self: &mut KeyFrameList, time: f64, frame: &SamrHierarchy);
        /// Merges the key frames' grids and projects their fields onto the merged grid.
        fn project(self: &KeyFrameList, options: &KeyFrameOptions) -> Result<Box<SamrKeyFrames>>;
        /// The hierarchy at `time`; `method` is "linear", "hermite" or "flux".
        fn interpolate(self: &SamrKeyFrames, time: f64, method: &str)
            -> Result<Box<SamrHierarchy>>;
        /// Per level of the merged grid: merged cells, union of the key frames' cells, the
        /// largest key frame's cells, merged patches, the most patches of a key frame.
        fn merge_counts(self: &SamrKeyFrames) -> Vec<u64>;
    }

    /// A uniform volume to turn into a hierarchy (thesis 4.4).
    struct SparseVolumeDesc {
        name: String,
        origin: [f64; 3],
        spacing: [f64; 3],
        /// Cells per axis (points − 1 for a vtkImageData).
        cells: [i64; 3],
        /// Point data (one sample per vertex) rather than cell data.
        vertex_centred: bool,
        /// Pyramid subsampling factor (every axis), and levels (≤ 0: automatic).
        factor: i64,
        levels: i32,
    }

    /// The relevance criterion and the cover to build.
    struct SparseOptions {
        /// Non-empty: a cell is relevant when it reads one of these labels; the transfer
        /// function below is then unused.
        labels: Vec<f64>,
        /// Opacity transfer function as for RenderRequest (N RGBA entries over [vmin, vmax],
        /// alpha per `unit_distance`), and α_thres.
        vmin: f64,
        vmax: f64,
        table: Vec<f64>,
        unit_distance: f64,
        threshold: f64,
        /// The octree of 4.4.4 (leaf edge, fill ratio) instead of the AMR cover.
        octree: bool,
        octree_leaf: i64,
        octree_fill: f64,
        /// Berger–Rigoutsos efficiency and minimal extent.
        efficiency: f64,
        min_extent: i64,
    }

    /// What a cover holds (samr::sparse::Cover).
    struct SparseCover {
        bricks: usize,
        levels: usize,
        patches: usize,
        volume_cells: u64,
        covered_cells: u64,
        relevant_cells: u64,
        enclosed_relevant: u64,
        hierarchy_bytes: usize,
        volume_bytes: usize,
        pyramid_bytes: usize,
    }

    extern "Rust" {
        type SamrSparseVolume;
        type SamrSparseResult;

        /// Checks the volume (copies the samples once) and lays out its pyramid.
        fn new_sparse_volume_f32(
            desc: &SparseVolumeDesc,
            samples: &[f32],
        ) -> Result<Box<SamrSparseVolume>>;
        fn new_sparse_volume_f64(
            desc: &SparseVolumeDesc,
            samples: &[f64],
        ) -> Result<Box<SamrSparseVolume>>;
        /// The cover for `options`; the value pyramid is built once and kept for later calls.
        fn cover(
            self: &SamrSparseVolume,
            options: &SparseOptions,
            progress: Pin<&mut ProgressHandle>,
        ) -> Result<Box<SamrSparseResult>>;
        fn counts(self: &SamrSparseResult) -> SparseCover;
        /// The cover's hierarchy (once; afterwards an error).
        fn take_hierarchy(self: &mut SamrSparseResult) -> Result<Box<SamrHierarchy>>;
    }
}

pub struct Builder(Option<HierarchyBuilder>);

pub struct SamrHierarchy {
    hierarchy: Arc<Hierarchy>,
    kd: KdTree,
    /// The core's per-hierarchy frame cache (vertex tables), kept with the hierarchy so that
    /// a mapper's repeated frames reuse it; behind a mutex because cxx hands out `&self`.
    render_cache: std::sync::Mutex<samr::render::RenderCache>,
    /// The same for isosurfaces (what does not depend on the isovalue: block value ranges,
    /// unit vertex tables, split-cell parts), so that a moving isovalue reuses them.
    contour_cache: std::sync::Mutex<samr::iso::ContourCache>,
}

/// A cache, locked. A panic during an earlier call poisons the lock; a cache only holds
/// results, so a fresh one is as good.
fn locked<T: Default>(cache: &std::sync::Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    cache.lock().unwrap_or_else(|poisoned| {
        let mut c = poisoned.into_inner();
        *c = T::default();
        c
    })
}

/// Runs `f`, turning a panic into an error so it never unwinds into C++.
fn guarded<T>(what: &str, f: impl FnOnce() -> Result<T, String>) -> Result<T, String> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(p) => {
            let msg = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(format!("internal error in samr {what}: {msg}"))
        }
    }
}

fn triple<T: Copy>(what: &str, v: &[T]) -> Result<[T; 3], String> {
    <[T; 3]>::try_from(v).map_err(|_| format!("{what} needs 3 components, got {}", v.len()))
}

fn new_builder(origin: &[f64]) -> Result<Box<Builder>, String> {
    guarded("new_builder", || {
        Ok(Box::new(Builder(Some(HierarchyBuilder::new(triple(
            "origin", origin,
        )?)))))
    })
}

impl Builder {
    fn inner(&mut self) -> Result<&mut HierarchyBuilder, String> {
        self.0
            .as_mut()
            .ok_or_else(|| "builder was already used by build()".to_string())
    }

    fn add_level(&mut self, spacing: &[f64], ratio: &[i64]) -> Result<usize, String> {
        guarded("add_level", || {
            let (s, r) = (triple("spacing", spacing)?, triple("ratio", ratio)?);
            Ok(self.inner()?.add_level(s, r))
        })
    }

    fn add_patch(&mut self, level: usize, lo: &[i64], hi: &[i64]) -> Result<usize, String> {
        guarded("add_patch", || {
            let b = IndexBox::new(triple("lo", lo)?, triple("hi", hi)?);
            self.inner()?.add_patch(level, b).map_err(|e| e.to_string())
        })
    }

    fn add_field(&mut self, name: &str, vertex_centred: bool) -> usize {
        let c = if vertex_centred {
            Centering::Vertex
        } else {
            Centering::Cell
        };
        self.0
            .as_mut()
            .map(|b| b.add_field(name, c))
            .unwrap_or(usize::MAX)
    }

    fn set_samples(
        &mut self,
        field: usize,
        level: usize,
        index: usize,
        data_lo: &[i64],
        data_hi: &[i64],
        values: Samples,
    ) -> Result<(), String> {
        guarded("set_samples", || {
            let b = IndexBox::new(triple("data_lo", data_lo)?, triple("data_hi", data_hi)?);
            self.inner()?
                .set_samples(field, level, index, b, values)
                .map_err(|e| e.to_string())
        })
    }

    fn set_samples_f32(
        &mut self,
        field: usize,
        level: usize,
        index: usize,
        data_lo: &[i64],
        data_hi: &[i64],
        values: &[f32],
    ) -> Result<(), String> {
        self.set_samples(
            field,
            level,
            index,
            data_lo,
            data_hi,
            Samples::from_f32(values.to_vec()),
        )
    }

    fn set_samples_f64(
        &mut self,
        field: usize,
        level: usize,
        index: usize,
        data_lo: &[i64],
        data_hi: &[i64],
        values: &[f64],
    ) -> Result<(), String> {
        self.set_samples(
            field,
            level,
            index,
            data_lo,
            data_hi,
            Samples::from_f64(values.to_vec()),
        )
    }

    unsafe fn set_samples_shared_f32(
        &mut self,
        t: &ffi::SampleTarget,
        values: *const f32,
        len: usize,
        keep: UniquePtr<ffi::SharedArray>,
    ) -> Result<(), String> {
        // SAFETY: the caller's contract (set_samples_shared_f32 in the bridge).
        let buf = unsafe { SampleBuf::external(values, len, Arc::new(Kept(keep))) };
        let s = Samples::F32(buf);
        self.set_samples(t.field, t.level, t.index, &t.data_lo, &t.data_hi, s)
    }

    unsafe fn set_samples_shared_f64(
        &mut self,
        t: &ffi::SampleTarget,
        values: *const f64,
        len: usize,
        keep: UniquePtr<ffi::SharedArray>,
    ) -> Result<(), String> {
        // SAFETY: the caller's contract (set_samples_shared_f64 in the bridge).
        let buf = unsafe { SampleBuf::external(values, len, Arc::new(Kept(keep))) };
        let s = Samples::F64(buf);
        self.set_samples(t.field, t.level, t.index, &t.data_lo, &t.data_hi, s)
    }

    fn build(&mut self) -> Result<Box<SamrHierarchy>, String> {
        guarded("build", || {
            let b = self
                .0
                .take()
                .ok_or_else(|| "builder was already used by build()".to_string())?;
            let hierarchy = b.build().map_err(|e| e.to_string())?;
            let kd = KdTree::build(&hierarchy).map_err(|e| e.to_string())?;
            Ok(Box::new(SamrHierarchy::new(hierarchy, kd)))
        })
    }
}

pub struct SamrDistribution(Option<Distribution>);

impl SamrDistribution {
    fn inner(&self) -> Result<&Distribution, String> {
        self.0
            .as_ref()
            .ok_or_else(|| "the distribution was already used by build_part()".to_string())
    }

    fn outgoing(&self, builder: &Builder, dest: u32) -> Result<Vec<f64>, String> {
        guarded("outgoing", || {
            let b = builder
                .0
                .as_ref()
                .ok_or("builder was already used by build()")?;
            self.inner()?.outgoing(b, dest).map_err(|e| e.to_string())
        })
    }

    fn incoming(&mut self, builder: &Builder, src: u32, data: &[f64]) -> Result<(), String> {
        guarded("incoming", || {
            let b = builder
                .0
                .as_ref()
                .ok_or("builder was already used by build()")?;
            let d = self.0.as_mut().ok_or("the distribution was already used")?;
            d.incoming(b, src, data).map_err(|e| e.to_string())
        })
    }

    fn exchange_counts(&self) -> Result<ffi::ExchangeCounts, String> {
        let c = self.inner()?.counts();
        Ok(ffi::ExchangeCounts {
            cells_sent: c.cells_sent,
            cells_received: c.cells_received,
            local_cells: c.local_cells,
        })
    }
}

impl Builder {
    fn distribution(
        &self,
        holder: &[u32],
        rank: u32,
        ranks: u32,
        balance: bool,
    ) -> Result<Box<SamrDistribution>, String> {
        guarded("distribution", || {
            let b = self
                .0
                .as_ref()
                .ok_or("builder was already used by build()")?;
            let structure = b.structure().map_err(|e| e.to_string())?;
            let owner = if balance {
                samr::distribute::balanced(&structure, ranks)
            } else {
                holder.to_vec()
            };
            let d = Distribution::new(structure, holder.to_vec(), owner, rank, ranks, HALO_WIDTH)
                .map_err(|e| e.to_string())?;
            Ok(Box::new(SamrDistribution(Some(d))))
        })
    }

    fn build_part(&mut self, d: &mut SamrDistribution) -> Result<Box<SamrHierarchy>, String> {
        guarded("build_part", || {
            let b = self.0.take().ok_or("builder was already used by build()")?;
            let d = d.0.take().ok_or("the distribution was already used")?;
            let hierarchy = d.finish(b).map_err(|e| e.to_string())?;
            let kd = KdTree::build(&hierarchy).map_err(|e| e.to_string())?;
            Ok(Box::new(SamrHierarchy::new(hierarchy, kd)))
        })
    }
}

impl SamrHierarchy {
    fn new(hierarchy: Arc<Hierarchy>, kd: KdTree) -> SamrHierarchy {
        SamrHierarchy {
            hierarchy,
            kd,
            render_cache: Default::default(),
            contour_cache: Default::default(),
        }
    }

    fn render_cache(&self) -> std::sync::MutexGuard<'_, samr::render::RenderCache> {
        locked(&self.render_cache)
    }

    fn memory_use(&self, field: &str) -> Result<ffi::MemoryUse, String> {
        guarded("memory_use", || {
            let f = self.hierarchy.field(field).map_err(|e| e.to_string())?;
            Ok(ffi::MemoryUse {
                field_bytes: f.bytes() as u64,
                kd_bytes: self.kd.heap_bytes() as u64,
                kd_shared: self.kd.is_shared(),
                cache_bytes: self.render_cache().heap_bytes() as u64,
            })
        })
    }

    fn summary(&self) -> Result<String, String> {
        guarded("summary", || {
            Ok(samr::decompose::summary(&self.hierarchy, &self.kd))
        })
    }

    fn kd_blocks(&self, max_level: i32, leaves_only: bool) -> Result<ffi::BlockList, String> {
        guarded("kd_blocks", || {
            let h = &self.hierarchy;
            let max_level = if max_level < 0 {
                h.finest_level()
            } else {
                max_level as usize
            };
            let mut out = ffi::BlockList {
                bounds: Vec::new(),
                level: Vec::new(),
                refined: Vec::new(),
                patch_id: Vec::new(),
                block_id: Vec::new(),
            };
            for (id, kind, block) in self.kd.blocks(max_level) {
                let refined = kind == NodeKind::Refined;
                // A distributed part lists its own blocks (the others' are theirs).
                if (leaves_only && refined && block.level < max_level) || !h.is_local(block.patch) {
                    continue;
                }
                let (lo, hi) = h.box_bounds(block.level, &block.cells);
                out.bounds
                    .extend([lo[0], hi[0], lo[1], hi[1], lo[2], hi[2]]);
                out.level.push(block.level as i32);
                out.refined.push(refined as u8);
                out.patch_id
                    .push(h.patch(block.patch).index_in_level as i32);
                out.block_id.push(id as i32);
            }
            Ok(out)
        })
    }

    fn max_level(&self, max_level: i32) -> usize {
        if max_level < 0 {
            self.hierarchy.finest_level()
        } else {
            max_level as usize
        }
    }

    fn field_names(&self) -> Vec<String> {
        self.hierarchy
            .fields()
            .iter()
            .map(|f| f.name.clone())
            .collect()
    }

    fn rejected_fields(&self) -> Vec<ffi::RejectedField> {
        self.hierarchy
            .rejected_fields()
            .iter()
            .map(|(name, e)| ffi::RejectedField {
                name: name.clone(),
                reason: e.to_string(),
            })
            .collect()
    }

    fn field_is_vertex(&self, name: &str) -> Result<bool, String> {
        guarded("field_is_vertex", || {
            let f = self.hierarchy.field(name).map_err(|e| e.to_string())?;
            Ok(f.centering == Centering::Vertex)
        })
    }

    fn slice(
        &self,
        field: &str,
        origin: &[f64],
        normal: &[f64],
        max_level: i32,
    ) -> Result<ffi::SliceResult, String> {
        guarded("slice", || {
            let (o, n) = (triple("origin", origin)?, triple("normal", normal)?);
            let field = (!field.is_empty()).then_some(field);
            let m = samr::slice::slice(&self.kd, field, o, n, self.max_level(max_level))
                .map_err(|e| e.to_string())?;
            let h = &self.hierarchy;
            Ok(ffi::SliceResult {
                points: m.points.iter().flatten().copied().collect(),
                offsets: m.offsets.iter().map(|&v| v as i64).collect(),
                connectivity: m.connectivity.iter().map(|&v| v as i64).collect(),
                level: m.cell_level.iter().map(|&l| l as i32).collect(),
                patch_id: m
                    .cell_patch
                    .iter()
                    .map(|&p| h.patch(p).index_in_level as i32)
                    .collect(),
                has_point_values: m.point_values.is_some(),
                point_values: m.point_values.unwrap_or_default(),
                has_cell_values: m.cell_values.is_some(),
                cell_values: m.cell_values.unwrap_or_default(),
            })
        })
    }

    fn contour(
        &self,
        field: &str,
        isovalues: &[f64],
        smooth: bool,
        max_level: i32,
        reduce: bool,
        mut progress: Pin<&mut ffi::ProgressHandle>,
    ) -> Result<ffi::ContourResult, String> {
        guarded("contour", || {
            let mode = if smooth {
                IsoMode::Smooth
            } else {
                IsoMode::Faces
            };
            let req = IsoRequest {
                field,
                isovalues,
                mode,
                max_level: self.max_level(max_level),
                reduce,
            };
            let m = locked(&self.contour_cache)
                .contour(&self.kd, &req, &mut |f| progress.as_mut().report(f))
                .map_err(|e| e.to_string())?;
            // Flattened in place: the arrays cross as they are, without a copy each.
            Ok(ffi::ContourResult {
                points: m.points.into_flattened(),
                triangles: m.triangles.into_flattened(),
                normals: m.normals.into_flattened(),
                values: m.values,
                level: m.level,
            })
        })
    }

    fn render(
        &self,
        field: &str,
        r: &ffi::RenderRequest,
        mut progress: Pin<&mut ffi::ProgressHandle>,
    ) -> Result<ffi::RenderResult, String> {
        use samr::render::{
            AdaptiveParams, Camera, Classification, Integration, RenderParams, RenderRequest,
        };
        guarded("render", || {
            let camera = if r.perspective {
                Camera::perspective(
                    r.eye,
                    r.target,
                    r.up,
                    r.view_angle_or_scale,
                    r.width,
                    r.height,
                )
            } else {
                Camera::orthographic(
                    r.eye,
                    r.target,
                    r.up,
                    r.view_angle_or_scale,
                    r.width,
                    r.height,
                )
            };
            let err = |e: samr::Error| e.to_string();
            let tf = transfer_function(r.vmin, r.vmax, &r.table, r.unit_distance)?;
            let params = RenderParams {
                max_level: self.max_level(r.max_level),
                lod_pixels: r.lod_pixels,
                // ≤ 0 asks for the automatic step; NaN is passed on, so the core names it.
                step: (r.sample_distance > 0.0 || r.sample_distance.is_nan())
                    .then_some(r.sample_distance),
                classification: if r.pre_classification {
                    Classification::Pre
                } else {
                    Classification::Post
                },
                integration: if r.adaptive {
                    Integration::Adaptive(AdaptiveParams {
                        c_tol: r.tolerance,
                        ..Default::default()
                    })
                } else {
                    Integration::Fixed
                },
                early_termination: r.early_termination,
                background: r.background,
                empty_space_skipping: r.empty_space_skipping,
                ..Default::default()
            };
            let stops = if r.stop_points.is_empty() {
                None
            } else {
                if r.stop_points.len() != 3 * r.width * r.height {
                    return Err(format!(
                        "{} stop-point coordinates for a {}×{} image",
                        r.stop_points.len(),
                        r.width,
                        r.height
                    ));
                }
                Some(
                    r.stop_points
                        .chunks_exact(3)
                        .map(|c| [c[0], c[1], c[2]])
                        .collect::<Vec<_>>(),
                )
            };
            let mut cache = self.render_cache();
            let req = RenderRequest {
                field,
                camera: &camera,
                tf: &tf,
                params: &params,
                stops: stops.as_deref(),
            };
            let (img, on_gpu) = cache
                .render_preferring_gpu(r.gpu, &self.kd, &req, &mut |f| progress.as_mut().report(f))
                .map_err(err)?;
            Ok(ffi::RenderResult {
                width: img.width,
                height: img.height,
                evaluations: img.stats.evaluations,
                rays: img.stats.rays,
                rgba8: img.to_rgba8(),
                on_gpu,
            })
        })
    }

    fn height_field(
        &self,
        field: &str,
        axis: i32,
        position: f64,
        scale: f64,
        max_level: i32,
    ) -> Result<ffi::HeightResult, String> {
        guarded("height_field", || {
            let axis =
                usize::try_from(axis).map_err(|_| format!("axis {axis} is not 0, 1 or 2"))?;
            let m = samr::heightfield::height_field(
                &self.kd,
                field,
                axis,
                position,
                scale,
                self.max_level(max_level),
            )
            .map_err(|e| e.to_string())?;
            Ok(ffi::HeightResult {
                points: m.points.into_flattened(),
                triangles: m.triangles.into_flattened(),
                values: m.values,
            })
        })
    }

    fn cell_to_vertex(&self, field: &str) -> Result<Box<SamrHierarchy>, String> {
        guarded("cell_to_vertex", || {
            let hierarchy =
                samr::interp::cell_to_vertex(&self.kd, field).map_err(|e| e.to_string())?;
            let kd = self.kd.shared_with(&hierarchy).map_err(|e| e.to_string())?;
            Ok(Box::new(SamrHierarchy::new(hierarchy, kd)))
        })
    }

    unsafe fn cell_to_vertex_into(
        &self,
        field: &str,
        buffers: &[usize],
        lengths: &[usize],
    ) -> Result<(), String> {
        if buffers.len() != lengths.len() {
            return Err(format!(
                "cell_to_vertex_into: {} buffers, {} lengths",
                buffers.len(),
                lengths.len()
            ));
        }
        let mut out: Vec<Option<&mut [f64]>> = buffers
            .iter()
            .zip(lengths)
            .map(|(&addr, &len)| {
                // SAFETY: the caller's contract (cell_to_vertex_into in the bridge).
                (addr != 0)
                    .then(|| unsafe { std::slice::from_raw_parts_mut(addr as *mut f64, len) })
            })
            .collect();
        guarded("cell_to_vertex_into", || {
            samr::interp::cell_to_vertex_into(&self.kd, field, &mut out).map_err(|e| e.to_string())
        })
    }

    fn patch_values(&self, field: &str, level: usize, index: usize) -> Result<Vec<f64>, String> {
        guarded("patch_values", || {
            let h = &self.hierarchy;
            let f = h.field(field).map_err(|e| e.to_string())?;
            let pid = *h
                .levels()
                .get(level)
                .ok_or_else(|| format!("no level {level}"))?
                .patches
                .get(index)
                .ok_or_else(|| format!("level {level} has no patch {index}"))?;
            let s = &f.data[pid];
            Ok((0..s.len()).map(|i| s.get(i)).collect())
        })
    }
}

impl SamrHierarchy {
    fn layout(&self) -> ffi::HierarchyLayout {
        let h = &self.hierarchy;
        ffi::HierarchyLayout {
            origin: h.origin(),
            spacing: h.levels().iter().flat_map(|l| l.spacing).collect(),
            ratio: h.levels().iter().flat_map(|l| l.ratio).collect(),
            patches_per_level: h.levels().iter().map(|l| l.patches.len() as u32).collect(),
            boxes: h
                .patches()
                .iter()
                .flat_map(|p| p.cells.lo.into_iter().chain(p.cells.hi))
                .collect(),
            local: (0..h.num_patches()).map(|p| h.is_local(p)).collect(),
        }
    }
}

/// Key frames gathered from C++ before projection.
#[derive(Default)]
pub struct KeyFrameList(Vec<(f64, Arc<Hierarchy>)>);

pub struct SamrKeyFrames(samr::temporal::KeyFrames);

fn new_key_frame_list() -> Box<KeyFrameList> {
    Box::default()
}

impl KeyFrameList {
    fn add(&mut self, time: f64, frame: &SamrHierarchy) {
        self.0.push((time, frame.hierarchy.clone()));
    }

    fn project(&self, options: &ffi::KeyFrameOptions) -> Result<Box<SamrKeyFrames>, String> {
        guarded("project", || {
            let flux = if options.density.is_empty() {
                None
            } else {
                let velocity = <[String; 3]>::try_from(options.velocity.clone()).map_err(|v| {
                    format!(
                        "flux interpolation needs 3 velocity fields, got {}",
                        v.len()
                    )
                })?;
                Some(samr::temporal::FluxFields {
                    density: options.density.clone(),
                    velocity,
                })
            };
            let request = samr::temporal::KeyFrameRequest {
                fields: options.fields.clone(),
                cluster: samr::regrid::ClusterParams {
                    efficiency: options.efficiency,
                    min_extent: options.min_extent,
                },
                flux,
            };
            samr::temporal::KeyFrames::new(&self.0, &request)
                .map(|k| Box::new(SamrKeyFrames(k)))
                .map_err(|e| e.to_string())
        })
    }
}

impl SamrKeyFrames {
    fn interpolate(&self, time: f64, method: &str) -> Result<Box<SamrHierarchy>, String> {
        guarded("interpolate", || {
            use samr::temporal::Interpolant;
            let method = match method {
                "linear" => Interpolant::Linear,
                "hermite" => Interpolant::Hermite,
                "flux" => Interpolant::Flux,
                other => {
                    return Err(format!(
                        "unknown interpolation method '{other}' (linear, hermite or flux)"
                    ))
                }
            };
            let h = self
                .0
                .interpolate(time, method)
                .map_err(|e| e.to_string())?;
            let kd = KdTree::build(&h).map_err(|e| e.to_string())?;
            Ok(Box::new(SamrHierarchy::new(h, kd)))
        })
    }

    fn merge_counts(&self) -> Vec<u64> {
        self.0
            .grid()
            .counts
            .iter()
            .flat_map(|c| {
                [
                    c.merged_cells,
                    c.union_cells,
                    c.max_frame_cells,
                    c.merged_patches as u64,
                    c.max_frame_patches as u64,
                ]
            })
            .collect()
    }
}

/// A transfer function from the bridge's flat form: `table` holds N RGBA entries.
fn transfer_function(
    vmin: f64,
    vmax: f64,
    table: &[f64],
    unit_distance: f64,
) -> Result<samr::render::TransferFunction, String> {
    if !table.len().is_multiple_of(4) {
        return Err(format!(
            "transfer table length {} is not a multiple of 4",
            table.len()
        ));
    }
    let entries = table
        .chunks_exact(4)
        .map(|c| [c[0], c[1], c[2], c[3]])
        .collect();
    samr::render::TransferFunction::new(vmin, vmax, entries)
        .and_then(|t| t.with_unit_distance(unit_distance))
        .map_err(|e| e.to_string())
}

pub struct SamrSparseVolume(samr::sparse::SparseVolume);

pub struct SamrSparseResult {
    hierarchy: Option<Arc<Hierarchy>>,
    cover: samr::sparse::Cover,
}

fn new_sparse_volume(
    d: &ffi::SparseVolumeDesc,
    samples: Samples,
) -> Result<Box<SamrSparseVolume>, String> {
    use samr::sparse::{PyramidParams, SparseVolume, UniformVolume};
    let centering = if d.vertex_centred {
        Centering::Vertex
    } else {
        Centering::Cell
    };
    let err = |e: samr::Error| e.to_string();
    let vol = UniformVolume::new(&d.name, d.origin, d.spacing, d.cells, centering, samples)
        .map_err(err)?;
    // One ratio per level: vtkOverlappingAMR stores no per-axis ratios.
    let pyramid = PyramidParams {
        factor: [d.factor; 3],
        levels: usize::try_from(d.levels).ok().filter(|n| *n > 0),
        per_axis: false,
    };
    SparseVolume::new(vol, &pyramid)
        .map(|v| Box::new(SamrSparseVolume(v)))
        .map_err(err)
}

fn new_sparse_volume_f32(
    d: &ffi::SparseVolumeDesc,
    samples: &[f32],
) -> Result<Box<SamrSparseVolume>, String> {
    guarded("new_sparse_volume", || {
        new_sparse_volume(d, Samples::from_f32(samples.to_vec()))
    })
}

fn new_sparse_volume_f64(
    d: &ffi::SparseVolumeDesc,
    samples: &[f64],
) -> Result<Box<SamrSparseVolume>, String> {
    guarded("new_sparse_volume", || {
        new_sparse_volume(d, Samples::from_f64(samples.to_vec()))
    })
}

impl SamrSparseVolume {
    fn cover(
        &self,
        o: &ffi::SparseOptions,
        mut progress: Pin<&mut ffi::ProgressHandle>,
    ) -> Result<Box<SamrSparseResult>, String> {
        use samr::sparse::{Method, OctreeParams, Relevance};
        guarded("sparse cover", || {
            let relevance = if o.labels.is_empty() {
                Relevance::Opacity {
                    tf: transfer_function(o.vmin, o.vmax, &o.table, o.unit_distance)?,
                    threshold: o.threshold,
                }
            } else {
                Relevance::Labels(o.labels.clone())
            };
            let method = if o.octree {
                Method::Octree(OctreeParams {
                    leaf: o.octree_leaf,
                    fill: o.octree_fill,
                })
            } else {
                Method::Amr(samr::regrid::ClusterParams {
                    efficiency: o.efficiency,
                    min_extent: o.min_extent,
                })
            };
            let s = self
                .0
                .hierarchy(&relevance, &method, &mut |f| progress.as_mut().report(f))
                .map_err(|e| e.to_string())?;
            Ok(Box::new(SamrSparseResult {
                hierarchy: Some(s.hierarchy),
                cover: s.cover,
            }))
        })
    }
}

impl SamrSparseResult {
    fn counts(&self) -> ffi::SparseCover {
        let c = &self.cover;
        ffi::SparseCover {
            bricks: c.bricks,
            levels: c.levels,
            patches: c.patches,
            volume_cells: c.volume_cells,
            covered_cells: c.covered_cells,
            relevant_cells: c.relevant_cells,
            enclosed_relevant: c.enclosed_relevant,
            hierarchy_bytes: c.hierarchy_bytes,
            volume_bytes: c.volume_bytes,
            pyramid_bytes: c.pyramid_bytes,
        }
    }

    fn take_hierarchy(&mut self) -> Result<Box<SamrHierarchy>, String> {
        guarded("take_hierarchy", || {
            let h = self
                .hierarchy
                .take()
                .ok_or_else(|| "the sparse hierarchy was already taken".to_string())?;
            let kd = KdTree::build(&h).map_err(|e| e.to_string())?;
            Ok(Box::new(SamrHierarchy::new(h, kd)))
        })
    }
}
