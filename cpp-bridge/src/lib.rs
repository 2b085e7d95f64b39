//! cxx bridge from the `samr` crate to C++: type conversions only, no algorithm.
//!
//! Every entry point returns `Result` (cxx turns `Err` into a C++ `rust::Error`) and runs
//! inside `catch_unwind`, because a panic unwinding into C++ aborts the process.
#![deny(unsafe_op_in_unsafe_fn)]

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::Arc;

use samr::decompose::{KdTree, NodeKind};
use samr::model::{Centering, Hierarchy, HierarchyBuilder, IndexBox, Samples};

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
        /// Validates and freezes the hierarchy; the builder is left empty.
        fn build(self: &mut Builder) -> Result<Box<SamrHierarchy>>;

        /// Human-readable summary: levels, patches, ratios, fields, kd leaf blocks per patch.
        fn summary(self: &SamrHierarchy) -> Result<String>;
        /// The kd-tree blocks up to `max_level` (< 0: all levels); `leaves_only` drops refined
        /// blocks (a refined block at `max_level` counts as a leaf of the cut tree).
        fn kd_blocks(self: &SamrHierarchy, max_level: i32, leaves_only: bool) -> Result<BlockList>;
    }
}

pub struct Builder(Option<HierarchyBuilder>);

pub struct SamrHierarchy {
    hierarchy: Arc<Hierarchy>,
    kd: KdTree,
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

    #[allow(clippy::too_many_arguments)]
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
            Samples::F32(values.to_vec()),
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
            Samples::F64(values.to_vec()),
        )
    }

    fn build(&mut self) -> Result<Box<SamrHierarchy>, String> {
        guarded("build", || {
            let b = self
                .0
                .take()
                .ok_or_else(|| "builder was already used by build()".to_string())?;
            let hierarchy = b.build().map_err(|e| e.to_string())?;
            let kd = KdTree::build(&hierarchy).map_err(|e| e.to_string())?;
            Ok(Box::new(SamrHierarchy { hierarchy, kd }))
        })
    }
}

impl SamrHierarchy {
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
                if leaves_only && refined && block.level < max_level {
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
}
