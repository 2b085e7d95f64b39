//! GPU raycasting of SAMR hierarchies (thesis 5.5.1–5.5.2) through wgpu compute shaders —
//! the same frames as the CPU raycaster [`super::render`] (fixed integration), in f32.
//!
//! Design (simple and faithful rather than fast):
//! * **Data.** Every patch with a block in the frame's kd cut (leaf blocks, and refined
//!   blocks the LOD cut renders with their own cells, 5.5.4) is uploaded once per search
//!   depth into one storage buffer of f32 samples: for cell data the patch's cells (nearest
//!   neighbour, 5.5.1), for vertex data its vertex box from the CPU path's canonical vertex
//!   tables (5.3, the dependent dangling node values of [`super::RenderCache`]), sampled
//!   trilinearly. Per block a small record holds its world box, its level's step
//!   Δ_l = Δ_0·h_l/h_0 (5.5.2), its patch's lattice origin, extent and offset, and which
//!   upload that is. The upload is kept while hierarchy, field, level cut and
//!   search depth stay the same, so interactive frames only upload the camera and the block
//!   records.
//! * **Order.** Each ray walks the kd tree of the frame's cut front to back on the GPU, as the
//!   CPU path's ray walk does (5.5.3: at a split the half holding the ray's start first, halves
//!   the ray does not reach in its interval skipped), with a stack of (node, t_min, t_max)
//!   entries. (A per-frame front-to-back block list from [`KdTree::visibility_order`] walked
//!   in full by every pixel costs the blocks of the frame per ray, not the blocks the ray
//!   hits: 19–37 s for a 512² frame of 5734 kd nodes on lavapipe.)
//! * **Rays.** One invocation per pixel generates the ray of [`super::Camera`], clips it to
//!   the domain, and per block hit: slab intersection with the block box clipped to the kd
//!   region's interval, joined with the next block's when both read one upload (the CPU
//!   path's rule); per joined segment ⌈len/Δ_l⌉ midpoint steps of Δ_l (the last one takes
//!   the rest),
//!   opacity 1 − e^{−κΔ} = 1 − (1 − α_0)^{Δ/u}
//!   (eq. 5.2), front-to-back compositing (eq. 3.12, 3.13) and early ray termination (3.4.3).
//!   The transfer function is classified exactly per sample (RGBA interpolated, κ from α),
//!   which the CPU tables approximate to 10⁻⁶.
//! * **Empty-space skipping.** The value ranges of every upload's 8³ macro-cells are
//!   computed from the uploaded f32 samples with the upload; per frame (the transfer
//!   function may change) one flag per macro-cell is uploaded, from a prefix table over the
//!   transfer function's transparent entry intervals ([`super::skip`]), and a step whose cell
//!   lies in an empty macro-cell is left out with the following steps before the ray leaves
//!   it ([`RenderParams::empty_space_skipping`]). The other steps keep their positions.
//! * **Deterministic.** A pixel depends on its ray only; no atomics, no reductions.
//!
//! Differences from the CPU path: f32 arithmetic throughout (the CPU accumulates in f64 by
//! default), so pixels agree to ~10⁻³ rather than bit for bit; only
//! [`Integration::Fixed`] is supported (adaptive integration is an error); [`RenderStats`]
//! only counts `lod_blocks`. Opacity α_0 is capped at
//! 1 − 2⁻²⁴ (f32), not 1 − 10⁻¹². GPU failures (no adapter, validation, out of memory)
//! are reported as [`Error::InvalidArgument`] with a message starting "GPU" or "no GPU".
//!
//! Speed: on lavapipe (Mesa's Vulkan on the CPU) a frame is about 10× slower than the
//! multi-threaded CPU raycaster, whose per-level step tables and scalar f64 loops suit a CPU
//! better than 8-wide SIMD lanes that diverge along the kd walk; the GPU path is meant for
//! machines with a GPU.

use std::collections::HashMap;
use std::sync::mpsc;
use std::sync::{Arc, Weak};

use glam::DVec3;
use wgpu::util::DeviceExt;

use super::checks::{level_steps, validate};
use super::pixel::stop_parameter;
use super::sample::VertexCache;
use super::skip::{OpacityPrefix, PatchSkip};
use super::{traverse, Camera, Image, Integration, RenderParams, RenderStats};
use super::{Classification, TransferFunction};
use crate::decompose::KdTree;
use crate::model::ranges::MacroRanges;
use crate::model::{Centering, Hierarchy};
use crate::Error;

/// The shader's `Params` uniform (gpu.wgsl), field for field under the same names. In WGSL
/// a `vec3<f32>` is 16-byte aligned and 12 bytes long, and each one here is followed by the
/// scalar that WGSL packs into the rest of its 16 bytes, so `#[repr(C)]` gives the WGSL
/// offsets with no padding (checked in the tests below).
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
struct Params {
    eye: [f32; 3],
    perspective: u32,
    fwd: [f32; 3],
    half_h: f32,
    right: [f32; 3],
    aspect: f32,
    up: [f32; 3],
    stop_alpha: f32,
    dom_lo: [f32; 3],
    root: u32,
    dom_hi: [f32; 3],
    width: u32,
    bg: [f32; 4],
    height: u32,
    tf_n: u32,
    vmin: f32,
    vmax: f32,
    inv_unit: f32,
    step0: f32,
    /// Bit 0: vertex data, bit 1: pre-classification, bit 2: no opacity correction, bit 3:
    /// stop points given.
    flags: u32,
    max_alpha: f32,
}
/// Words of one shader `Block` record.
const BLOCK_WORDS: usize = 20;
/// Pixels per workgroup edge (the shader's `@workgroup_size(8, 8, 1)`).
const WG: u32 = 8;
/// Absent node or block (the shader's `NONE`).
const NONE: u32 = u32::MAX;
/// Entries of the shader's kd walk stack (`STACK`).
const STACK: usize = 128;

fn gpu_err(what: &str, e: impl std::fmt::Display) -> Error {
    Error::InvalidArgument(format!("GPU {what}: {e}"))
}

/// A wgpu device with the raycasting pipeline and the blocks uploaded for the last frame.
pub struct GpuRenderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    pipeline: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
    info: wgpu::AdapterInfo,
    vertices: VertexCache,
    scene: Option<Scene>,
}

/// The uploaded samples of one (hierarchy, field, cut, depth).
struct Scene {
    hierarchy: Weak<Hierarchy>,
    field: String,
    max_level: usize,
    descend: Vec<bool>,
    /// Per block record: the block, the sample offset of its patch's samples and the
    /// number of those samples' upload (blocks of one number are joined along a ray).
    blocks: Vec<(crate::decompose::Block, u32, u32)>,
    samples: wgpu::Buffer,
    /// Per upload (by number), the value ranges of its macro-cells, from the f32 samples the
    /// shader reads.
    ranges: Vec<MacroRanges>,
    /// The kd nodes of the cut as the shader walks them ([`traverse::WalkTree`]), and the
    /// root's id (or [`NONE`]).
    nodes: wgpu::Buffer,
    root: u32,
}

impl GpuRenderer {
    /// Opens the first adapter wgpu offers (Vulkan; `WGPU_BACKEND` etc. are honoured) and
    /// compiles the shader. Fails with a clear message when there is no adapter.
    pub fn new() -> Result<Self, Error> {
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: None,
            apply_limit_buckets: false,
        }))
        .map_err(|e| {
            Error::InvalidArgument(format!(
                "no GPU adapter found ({e}); install a Vulkan driver (on Debian without a GPU: \
                 libvulkan1 and mesa-vulkan-drivers for lavapipe)"
            ))
        })?;
        let info = adapter.get_info();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("samr raycaster"),
            required_features: wgpu::Features::empty(),
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .map_err(|e| gpu_err("device request failed", e))?;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("gpu.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("gpu.wgsl").into()),
        });
        let entry = |binding: u32, ty: wgpu::BufferBindingType| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let ro = wgpu::BufferBindingType::Storage { read_only: true };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("raycast bindings"),
            entries: &[
                entry(0, wgpu::BufferBindingType::Uniform),
                entry(1, ro),
                entry(2, ro),
                entry(3, ro),
                entry(4, ro),
                entry(5, wgpu::BufferBindingType::Storage { read_only: false }),
                entry(6, ro),
                entry(7, ro),
            ],
        });
        let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("raycast"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("raycast"),
            layout: Some(&pl),
            module: &module,
            entry_point: Some("main"),
            compilation_options: Default::default(),
            cache: None,
        });
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(gpu_err("shader or pipeline creation failed", e));
        }
        Ok(GpuRenderer {
            device,
            queue,
            pipeline,
            layout,
            info,
            vertices: VertexCache::default(),
            scene: None,
        })
    }

    /// Name, backend and device type of the adapter (lavapipe reports type Cpu).
    pub fn adapter_info(&self) -> String {
        let i = &self.info;
        format!("{} ({:?}, {:?})", i.name, i.backend, i.device_type)
    }

    /// Renders `field` of `kd`'s hierarchy as [`super::render`] does with fixed integration.
    pub fn render(
        &mut self,
        kd: &KdTree,
        field: &str,
        camera: &Camera,
        tf: &TransferFunction,
        params: &RenderParams,
    ) -> Result<Image, Error> {
        self.render_with_stops(kd, field, camera, tf, params, None)
    }

    /// [`GpuRenderer::render`] with opaque geometry: per pixel (rows top to bottom) the
    /// world point where a surface stops the ray, non-finite where none, as
    /// [`super::render_with_stops`] takes them. The stop's ray parameter is computed here in
    /// f64 with the CPU path's formula and uploaded per pixel, so both paths end each ray at
    /// the same depth.
    pub fn render_with_stops(
        &mut self,
        kd: &KdTree,
        field: &str,
        camera: &Camera,
        tf: &TransferFunction,
        params: &RenderParams,
        stops: Option<&[[f64; 3]]>,
    ) -> Result<Image, Error> {
        let frame = camera.frame()?;
        let h = kd.hierarchy();
        let fld = h.field(field)?;
        let p = validate(params)?;
        if p.integration != Integration::Fixed {
            return Err(Error::InvalidArgument(
                "the GPU raycaster supports fixed integration only".into(),
            ));
        }
        let max_level = p.max_level.min(h.finest_level());
        // Steps per level exactly as the CPU path computes them (5.5.2).
        let steps = level_steps(h, p.step, max_level)?;
        let (dlo, dhi) = h.domain_bounds();
        let (dlo, dhi) = (DVec3::from(dlo), DVec3::from(dhi));
        let limits = self.device.limits();
        let max_binding = limits
            .max_storage_buffer_binding_size
            .min(limits.max_buffer_size);
        let out_bytes = (frame.width * frame.height * 16) as u64;
        if out_bytes > max_binding {
            return Err(Error::InvalidArgument(format!(
                "image {}×{} needs {out_bytes} bytes, more than the GPU's storage binding limit \
                 {max_binding}",
                frame.width, frame.height
            )));
        }

        let cut = traverse::lod_cut(kd, &frame, max_level, p.lod_pixels);
        let oom = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let uploaded = self.upload(kd, field, &cut, max_level, max_binding);
        let failed = pollster::block_on(scope.pop()).or(pollster::block_on(oom.pop()));
        if let Some(e) = failed {
            self.scene = None;
            return Err(gpu_err("upload failed", e));
        }
        uploaded?;
        let Some(scene) = self.scene.as_ref() else {
            return Err(gpu_err("upload", "no scene"));
        };

        // Empty macro-cells per upload for this frame's transfer function: the flags of the
        // uploads that have any, and each one's offset (NONE: nothing to skip).
        let (empty, empty_at) = if p.empty_space_skipping {
            empty_flags(&scene.ranges, tf)
        } else {
            (Vec::new(), vec![NONE; scene.ranges.len()])
        };
        let empty = if empty.is_empty() { vec![0u32] } else { empty };
        // Block records (the steps may change from frame to frame).
        let origin = DVec3::from(h.origin());
        let mut recs: Vec<u32> = Vec::with_capacity(scene.blocks.len().max(1) * BLOCK_WORDS);
        for (b, off, upload) in &scene.blocks {
            let (lo, hi) = h.box_bounds(b.level, &b.cells);
            let lo = DVec3::from(lo) - origin;
            let hi = DVec3::from(hi) - origin;
            let inv = DVec3::from(h.level(b.level).spacing).recip();
            // The lattice is the patch's: its samples are uploaded whole.
            let pc = h.patch(b.patch).cells;
            let org = pc.lo.map(|x| x as f64);
            let last = [0, 1, 2].map(|a| (pc.hi[a] - pc.lo[a]) as u32);
            let f = |x: f64| (x as f32).to_bits();
            recs.extend([f(lo.x), f(lo.y), f(lo.z), f(steps[b.level])]);
            recs.extend([f(hi.x), f(hi.y), f(hi.z), *off]);
            recs.extend([f(inv.x), f(inv.y), f(inv.z), b.level as u32]);
            recs.extend([f(org[0]), f(org[1]), f(org[2]), *upload]);
            let skip = empty_at.get(*upload as usize).copied().unwrap_or(NONE);
            recs.extend([last[0], last[1], last[2], skip]);
        }
        if recs.is_empty() {
            recs.resize(BLOCK_WORDS, 0);
        }
        let root = scene.root;

        // Ray ends at opaque geometry (render_frame's rule), or one unused entry.
        let stop_t: Vec<f32> = match stops {
            Some(s) => {
                if s.len() != frame.width * frame.height {
                    return Err(Error::InvalidArgument(format!(
                        "{} stop points for a {}×{} image",
                        s.len(),
                        frame.width,
                        frame.height
                    )));
                }
                (0..frame.height)
                    .flat_map(|y| (0..frame.width).map(move |x| (x, y)))
                    .map(|(x, y)| {
                        let (o, d) = frame.ray(x, y);
                        stop_parameter(o, d, s[y * frame.width + x]) as f32
                    })
                    .collect()
            }
            None => vec![f32::INFINITY],
        };

        // Transfer function: the user's RGBA table as f32, classified exactly per sample
        // (3.4.1; the CPU path's resampled tables agree with it to 10⁻⁶). On lavapipe the
        // logarithm and exponential per sample cost less than reading per-level step tables
        // (1.7 s against 3.1 s for a 512² frame): storage reads are the expensive part there.
        let (vmin, vmax) = tf.range();
        let tfw: Vec<f32> = tf
            .table()
            .iter()
            .flat_map(|e| e.map(|x| x as f32))
            .collect();

        let bg = p.background;
        let eye = frame.eye - origin;
        let (lo, hi) = (dlo - origin, dhi - origin);
        let f = |x: f64| x as f32;
        let v3 = |v: DVec3| [f(v.x), f(v.y), f(v.z)];
        let flags = u32::from(fld.centering == Centering::Vertex)
            | (u32::from(p.classification == Classification::Pre) << 1)
            | (u32::from(!p.opacity_correction) << 2)
            | (u32::from(stops.is_some()) << 3);
        let params = Params {
            eye: v3(eye),
            perspective: u32::from(frame.perspective),
            fwd: v3(frame.fwd),
            half_h: f(frame.half_h),
            right: v3(frame.right),
            aspect: f(frame.aspect),
            up: v3(frame.up),
            stop_alpha: f(p.early_termination),
            dom_lo: v3(lo),
            root,
            dom_hi: v3(hi),
            width: frame.width as u32,
            bg: [bg[0] * bg[3], bg[1] * bg[3], bg[2] * bg[3], bg[3]].map(f),
            height: frame.height as u32,
            tf_n: tf.table().len() as u32,
            vmin: f(vmin),
            vmax: f(vmax),
            inv_unit: f(1.0 / tf.unit_distance()),
            step0: f(steps[0]),
            flags,
            max_alpha: 1.0f32 - f32::EPSILON / 2.0,
        };

        let dev = &self.device;
        let oom = dev.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let scope = dev.push_error_scope(wgpu::ErrorFilter::Validation);
        let init = |label, contents: &[u8], usage| {
            dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage,
            })
        };
        let storage = wgpu::BufferUsages::STORAGE;
        let params_buf = init(
            "params",
            bytemuck::bytes_of(&params),
            wgpu::BufferUsages::UNIFORM,
        );
        let blocks_buf = init("blocks", bytemuck::cast_slice(&recs), storage);
        let tf_buf = init("transfer function", bytemuck::cast_slice(&tfw), storage);
        let stop_buf = init("stops", bytemuck::cast_slice(&stop_t), storage);
        let empty_buf = init("empty macro-cells", bytemuck::cast_slice(&empty), storage);
        let out_buf = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("image"),
            size: out_bytes,
            usage: storage | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let read_buf = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: out_bytes,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        fn bind(i: u32, b: &wgpu::Buffer) -> wgpu::BindGroupEntry<'_> {
            wgpu::BindGroupEntry {
                binding: i,
                resource: b.as_entire_binding(),
            }
        }
        let group = dev.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("raycast"),
            layout: &self.layout,
            entries: &[
                bind(0, &params_buf),
                bind(1, &blocks_buf),
                bind(2, &scene.nodes),
                bind(3, &scene.samples),
                bind(4, &tf_buf),
                bind(5, &out_buf),
                bind(6, &stop_buf),
                bind(7, &empty_buf),
            ],
        });
        let mut enc = dev.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("raycast"),
        });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("raycast"),
                timestamp_writes: None,
            });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &group, &[]);
            pass.dispatch_workgroups(
                (frame.width as u32).div_ceil(WG),
                (frame.height as u32).div_ceil(WG),
                1,
            );
        }
        enc.copy_buffer_to_buffer(&out_buf, 0, &read_buf, 0, out_bytes);
        self.queue.submit([enc.finish()]);
        let failed = pollster::block_on(scope.pop()).or(pollster::block_on(oom.pop()));
        if let Some(e) = failed {
            return Err(gpu_err("dispatch failed", e));
        }
        let (tx, rx) = mpsc::channel();
        read_buf.map_async(wgpu::MapMode::Read, .., move |r| {
            let _ = tx.send(r);
        });
        dev.poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| gpu_err("wait failed", e))?;
        rx.recv()
            .map_err(|e| gpu_err("readback", e))?
            .map_err(|e| gpu_err("readback", e))?;
        let rgba: Vec<f32> = {
            let view = read_buf
                .get_mapped_range(..)
                .map_err(|e| gpu_err("readback", e))?;
            view.chunks_exact(4)
                .map(|b| f32::from_ne_bytes([b[0], b[1], b[2], b[3]]))
                .collect()
        };
        read_buf.unmap();
        Ok(Image {
            width: frame.width,
            height: frame.height,
            rgba,
            stats: RenderStats {
                lod_blocks: cut.lod_blocks,
                ..Default::default()
            },
        })
    }

    /// Uploads the samples of the blocks `cut` renders unless the last frame's are the same.
    fn upload(
        &mut self,
        kd: &KdTree,
        field: &str,
        cut: &traverse::Cut,
        max_level: usize,
        max_binding: u64,
    ) -> Result<(), Error> {
        let h = kd.hierarchy();
        if let Some(s) = &self.scene {
            if Weak::ptr_eq(&s.hierarchy, &Arc::downgrade(h))
                && s.field == field
                && s.max_level == max_level
                && s.descend == cut.descend
            {
                return Ok(());
            }
        }
        self.scene = None;
        let fld = h.field(field)?;
        let vertex = fld.centering == Centering::Vertex;
        let needed = traverse::rendered_patches(kd, cut, max_level);
        let table = if vertex {
            self.vertices.fill(kd, field, &needed)?;
            Some(self.vertices.table(fld, max_level, &needed))
        } else {
            None
        };
        let tree = traverse::WalkTree::new(kd, cut);
        let mut node_block = vec![NONE; tree.len()];
        let mut blocks = Vec::new();
        let mut samples: Vec<f32> = Vec::new();
        let mut ranges: Vec<MacroRanges> = Vec::new();
        // Per (patch, search depth) the offset and number of its upload: the patch's whole
        // cell or vertex box, shared by its blocks, so that a ray marches consecutive
        // blocks of one patch as one segment, as the CPU path does. Cell data has no
        // depth-dependent values.
        let mut uploads: HashMap<(usize, usize), (u32, u32)> = HashMap::new();
        let max_floats = (max_binding / 4).min(u64::from(u32::MAX)) as usize;
        // The blocks the walk reaches, and its depth: it pops one entry and pushes at most
        // two, so it needs depth + 1 entries.
        let mut deepest = 0;
        let mut stack: Vec<(u32, usize)> = tree.root().map(|r| (r, 0)).into_iter().collect();
        while let Some((id, dep)) = stack.pop() {
            deepest = deepest.max(dep);
            let (b, depth) = match tree.item(id) {
                traverse::WalkItem::Split { lower, upper, .. } => {
                    stack.extend(lower.into_iter().chain(upper).map(|c| (c, dep + 1)));
                    continue;
                }
                traverse::WalkItem::Block { block, coarse } => {
                    (*block, if coarse { block.level } else { max_level })
                }
            };
            node_block[id as usize] = blocks.len() as u32;
            let key = (b.patch, if vertex { depth } else { 0 });
            if let Some(&(off, number)) = uploads.get(&key) {
                blocks.push((b, off, number));
                continue;
            }
            let data = &fld.data[b.patch];
            if samples.len() + data.len() > max_floats {
                return Err(Error::InvalidArgument(format!(
                    "the rendered patches need more than {max_floats} samples, the GPU's \
                     storage binding limit"
                )));
            }
            let at = (samples.len() as u32, uploads.len() as u32);
            uploads.insert(key, at);
            blocks.push((b, at.0, at.1));
            let start = samples.len();
            match table.as_ref().map(|t| t.values(b.patch, depth)) {
                Some(v) => samples
                    .extend((0..data.len()).map(|i| v.get(i).copied().unwrap_or(f64::NAN) as f32)),
                None => samples.extend((0..data.len()).map(|i| data.get(i) as f32)),
            }
            // The ranges of what the shader reads: the f32 samples just converted.
            let own = &samples[start..];
            let cells = h.patch(b.patch).cells.shape();
            ranges.push(MacroRanges::new(cells, fld.centering, own.len(), |i| {
                f64::from(own[i])
            }));
        }
        if deepest + 1 > STACK {
            return Err(Error::InvalidArgument(format!(
                "the kd tree is {deepest} nodes deep; the GPU raycaster walks at most {}",
                STACK - 1
            )));
        }
        if samples.is_empty() {
            samples.push(0.0);
        }
        // The walk tree for the shader's front-to-back walk (5.5.3), planes relative to the
        // hierarchy origin.
        let origin = h.origin();
        let opt = |c: Option<u32>| c.unwrap_or(NONE);
        let mut words: Vec<u32> = Vec::with_capacity(4 * tree.len().max(1));
        for id in 0..tree.len() as u32 {
            words.extend(match tree.item(id) {
                traverse::WalkItem::Split {
                    axis,
                    x,
                    lower,
                    upper,
                } => [
                    1 | ((axis as u32) << 2),
                    opt(lower),
                    opt(upper),
                    ((x - origin[axis]) as f32).to_bits(),
                ],
                traverse::WalkItem::Block { .. } => [0, node_block[id as usize], 0, 0],
            });
        }
        if words.is_empty() {
            words.resize(4, 0);
        }
        let node_buf = self
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("kd nodes"),
                contents: bytemuck::cast_slice(&words),
                usage: wgpu::BufferUsages::STORAGE,
            });
        let buf = self
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("samples"),
                contents: bytemuck::cast_slice(&samples),
                usage: wgpu::BufferUsages::STORAGE,
            });
        self.scene = Some(Scene {
            hierarchy: Arc::downgrade(h),
            field: field.to_string(),
            max_level,
            descend: cut.descend.clone(),
            blocks,
            samples: buf,
            ranges,
            nodes: node_buf,
            root: tree.root().unwrap_or(NONE),
        });
        Ok(())
    }
}

/// Per upload, one flag per macro-cell (1: no sample in it can be visible under `tf`), for
/// the uploads with an empty macro-cell, concatenated; and each upload's offset in them
/// ([`NONE`] where none is empty). Transparency as the shader classifies: an interval
/// between two table entries is transparent when both entries' opacity is 0 (the shader
/// interpolates the RGBA entries linearly, and κ = −ln(1 − 0)/u = 0).
fn empty_flags(ranges: &[MacroRanges], tf: &TransferFunction) -> (Vec<u32>, Vec<u32>) {
    let t = tf.table();
    let visible: Vec<bool> = if t.len() < 2 {
        vec![t.first().is_none_or(|e| e[3] != 0.0)]
    } else {
        t.windows(2)
            .map(|w| w[0][3] != 0.0 || w[1][3] != 0.0)
            .collect()
    };
    let (vmin, vmax) = tf.range();
    // Values outside the range take the first or last entry exactly (fraction 0).
    let end = |e: Option<&[f64; 4]>| e.is_none_or(|e| e[3] != 0.0);
    let op = OpacityPrefix::new(vmin, vmax, &visible, (end(t.first()), end(t.last())));
    let mut flags = Vec::new();
    let at = ranges
        .iter()
        .map(|r| {
            let s = PatchSkip::new(r, &op);
            if !s.empty.iter().any(|&e| e) {
                return NONE;
            }
            let off = flags.len() as u32;
            flags.extend(s.empty.iter().map(|&e| u32::from(e)));
            off
        })
        .collect();
    (flags, at)
}

#[cfg(test)]
mod tests {
    use super::Params;
    use std::mem::{align_of, offset_of, size_of};

    /// `Params` has the layout of gpu.wgsl's `struct Params`: WGSL offsets (vec3 and vec4
    /// at multiples of 16, each scalar after a vec3 in its last 4 bytes), 144 bytes in all,
    /// a multiple of 16 as a uniform buffer needs.
    #[test]
    fn params_match_the_wgsl_layout() {
        assert_eq!(size_of::<Params>(), 144);
        assert_eq!(size_of::<Params>() % 16, 0);
        assert_eq!(align_of::<Params>(), 4);
        let offsets = [
            (offset_of!(Params, eye), 0),
            (offset_of!(Params, perspective), 12),
            (offset_of!(Params, fwd), 16),
            (offset_of!(Params, half_h), 28),
            (offset_of!(Params, right), 32),
            (offset_of!(Params, aspect), 44),
            (offset_of!(Params, up), 48),
            (offset_of!(Params, stop_alpha), 60),
            (offset_of!(Params, dom_lo), 64),
            (offset_of!(Params, root), 76),
            (offset_of!(Params, dom_hi), 80),
            (offset_of!(Params, width), 92),
            (offset_of!(Params, bg), 96),
            (offset_of!(Params, height), 112),
            (offset_of!(Params, tf_n), 116),
            (offset_of!(Params, vmin), 120),
            (offset_of!(Params, vmax), 124),
            (offset_of!(Params, inv_unit), 128),
            (offset_of!(Params, step0), 132),
            (offset_of!(Params, flags), 136),
            (offset_of!(Params, max_alpha), 140),
        ];
        for (i, (got, want)) in offsets.into_iter().enumerate() {
            assert_eq!(got, want, "field {i}");
        }
    }

    /// Every field of the Rust struct is a member of the WGSL struct, in the same order.
    #[test]
    fn params_fields_are_named_as_in_the_shader() {
        let wgsl = include_str!("gpu.wgsl");
        let start = wgsl
            .find("struct Params {")
            .expect("gpu.wgsl declares Params");
        let body = &wgsl[start..start + wgsl[start..].find('}').unwrap()];
        let names: Vec<&str> = body
            .lines()
            .skip(1)
            .filter_map(|l| l.trim().split_once(':').map(|(n, _)| n.trim()))
            .filter(|n| !n.starts_with("//"))
            .collect();
        assert_eq!(
            names,
            [
                "eye",
                "perspective",
                "fwd",
                "half_h",
                "right",
                "aspect",
                "up",
                "stop_alpha",
                "dom_lo",
                "root",
                "dom_hi",
                "width",
                "bg",
                "height",
                "tf_n",
                "vmin",
                "vmax",
                "inv_unit",
                "step0",
                "flags",
                "max_alpha",
            ]
        );
    }
}
