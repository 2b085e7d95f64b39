//! Hierarchies spread over processes (MPI through VTK's controller): every process knows all
//! levels and boxes, but holds the samples of its own patches only. Before an algorithm runs,
//! each process receives from the others the samples of their patches in its halo
//! ([`halo`]), exactly those, and builds a hierarchy in which the other processes' patches
//! are *remote* ([`Hierarchy::is_local`]): read as neighbours, never a source of output. The
//! algorithms then emit what the leaf cells of the local patches make, and since every
//! output they make in a leaf cell depends only on samples within the halo, the union over
//! the processes is the serial output.
//!
//! The transport is the caller's (the VTK classes use vtkMultiProcessController): this
//! module says what goes where and packs and unpacks it, as f64 so that f32 and f64 arrays
//! travel the same way (exactly: f32 widens without loss).
//!
//! ```text
//! let d = Distribution::new(builder.structure()?, owner, rank, ranks, width)?;
//! for each other rank s: send d.outgoing(&builder, s)?    (and receive m_s from s)
//! for each other rank s: d.incoming(s, &m_s)?
//! let h = d.finish(builder)?;
//! ```

mod halo;

use std::collections::BTreeMap;
use std::sync::Arc;

use crate::model::{self, Centering, Hierarchy, HierarchyBuilder, IndexBox, SampleBuf, Samples};
use crate::Error;

/// Halo width, in level-0 cells, that every algorithm of the crate needs ([`halo`]).
pub const HALO_WIDTH: i64 = 2;

/// What one process sends and receives for one distributed hierarchy.
#[derive(Debug)]
pub struct Distribution {
    structure: Arc<Hierarchy>,
    holder: Vec<u32>,
    owner: Vec<u32>,
    rank: u32,
    /// Per other process: (patch, cells) to send to it, and to receive from it.
    send: Vec<Vec<(usize, IndexBox)>>,
    recv: Vec<Vec<(usize, IndexBox)>>,
    /// Received samples of the remote patches: (patch, field) → values over the patch.
    received: BTreeMap<(usize, usize), Vec<f64>>,
}

/// Sizes of one process' exchange, in samples.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ExchangeCounts {
    pub cells_sent: u64,
    pub cells_received: u64,
    /// Cells of the local patches.
    pub local_cells: u64,
}

impl Distribution {
    /// The exchange of process `rank` among `ranks`, for the hierarchy `structure` (levels and
    /// boxes, [`HierarchyBuilder::structure`]) whose patch `p` has its samples on process
    /// `holder[p]` and is to be output by process `owner[p]` (the same, or [`balanced`]), with
    /// halos `width` level-0 cells wide (use [`HALO_WIDTH`]). A process receives the whole of
    /// the patches it owns and does not hold, and the cells of the others in its halo.
    pub fn new(
        structure: Arc<Hierarchy>,
        holder: Vec<u32>,
        owner: Vec<u32>,
        rank: u32,
        ranks: u32,
        width: i64,
    ) -> Result<Distribution, Error> {
        let bad = |m: String| Err(Error::InvalidArgument(m));
        if ranks == 0 || rank >= ranks {
            return bad(format!("process {rank} of {ranks}"));
        }
        let n = structure.num_patches();
        for (what, v) in [("holders", &holder), ("owners", &owner)] {
            if v.len() != n {
                return bad(format!("{} patch {what} for {n} patches", v.len()));
            }
            if let Some(p) = v.iter().position(|&o| o >= ranks) {
                return bad(format!("patch {p}: process {} of {ranks}", v[p]));
            }
        }
        if width < 0 {
            return bad(format!("halo width {width} < 0"));
        }
        let h = &structure;
        // What process `r` needs of patch `p`, which it does not hold.
        let need = |r: u32, p: usize, halo: &model::BoxTree| -> Vec<IndexBox> {
            if owner[p] == r {
                vec![h.patch(p).cells]
            } else {
                halo::pieces(h, p, halo)
            }
        };
        let mine = halo::region(h, |p| owner[p] == rank, width);
        let mut send = vec![Vec::new(); ranks as usize];
        let mut recv = vec![Vec::new(); ranks as usize];
        for s in 0..ranks {
            if s == rank {
                continue;
            }
            let theirs = halo::region(h, |p| owner[p] == s, width);
            for (p, &held) in holder.iter().enumerate() {
                if held == rank {
                    for b in need(s, p, &theirs) {
                        send[s as usize].push((p, b));
                    }
                } else if held == s {
                    for b in need(rank, p, &mine) {
                        recv[s as usize].push((p, b));
                    }
                }
            }
        }
        Ok(Distribution {
            structure,
            holder,
            owner,
            rank,
            send,
            recv,
            received: BTreeMap::new(),
        })
    }

    /// The samples to send to process `dest`: for each piece of the plan, each field of
    /// `b` in declaration order, the piece's samples, x fastest.
    pub fn outgoing(&self, b: &HierarchyBuilder, dest: u32) -> Result<Vec<f64>, Error> {
        let fields = b.declared_fields();
        let mut out = Vec::new();
        for &(p, piece) in self.send.get(dest as usize).map_or(&[][..], |v| v) {
            let patch = self.structure.patch(p);
            for (f, (name, _)) in fields.iter().enumerate() {
                let v = b
                    .samples_of(f, patch.level, patch.index_in_level, &piece)
                    .map_err(|why| {
                        Error::InvalidField(format!(
                            "field '{}' on level {} patch {} (held by this process): {why}",
                            name, patch.level, patch.index_in_level
                        ))
                    })?;
                out.extend_from_slice(&v);
            }
        }
        Ok(out)
    }

    /// Takes in what process `src` sent ([`Distribution::outgoing`] there) for the fields of
    /// `b` (declared in the same order on every process).
    pub fn incoming(&mut self, b: &HierarchyBuilder, src: u32, data: &[f64]) -> Result<(), Error> {
        let fields: Vec<Centering> = b.declared_fields().into_iter().map(|f| f.1).collect();
        let plan = self.recv.get(src as usize).map_or(&[][..], |v| v);
        let expect: u64 = plan
            .iter()
            .map(|(_, b)| {
                fields
                    .iter()
                    .map(|c| c.sample_box(b).num_cells())
                    .sum::<u64>()
            })
            .sum();
        if data.len() as u64 != expect {
            return Err(Error::InvalidArgument(format!(
                "process {src} sent {} samples, {expect} expected",
                data.len()
            )));
        }
        let mut at = 0usize;
        for &(p, piece) in plan {
            let cells = self.structure.patch(p).cells;
            for (f, &c) in fields.iter().enumerate() {
                let whole = c.sample_box(&cells);
                let dst = self
                    .received
                    .entry((p, f))
                    .or_insert_with(|| vec![0.0; whole.num_cells() as usize]);
                for q in c.sample_box(&piece).cells() {
                    dst[whole.linear_index(q)] = data[at];
                    at += 1;
                }
            }
        }
        Ok(())
    }

    /// The hierarchy of this process: `b` (the local patches' samples set) with the samples
    /// received for the others, which become remote (zeros where nothing was received, read
    /// from one shared buffer).
    pub fn finish(mut self, mut b: HierarchyBuilder) -> Result<Arc<Hierarchy>, Error> {
        let fields = b.declared_fields();
        let h = self.structure.clone();
        // The others' patches outside this process' halo: one buffer of zeros shared by all
        // (nothing this process outputs reads them), not an array each.
        let zeros = h.shared_zeros();
        for p in 0..h.num_patches() {
            let patch = h.patch(p);
            let held = self.holder[p] == self.rank;
            if self.owner[p] != self.rank {
                let copied = (0..fields.len()).any(|f| self.received.contains_key(&(p, f)));
                b.set_remote(patch.level, patch.index_in_level, held || copied);
            }
            if held {
                continue;
            }
            for (f, (_, c)) in fields.iter().enumerate() {
                let n = c.sample_box(&patch.cells).num_cells() as usize;
                let v = match self.received.remove(&(p, f)) {
                    Some(v) => Samples::from_f64(v),
                    None => Samples::F64(SampleBuf::shared(zeros.clone(), n)),
                };
                b.set_samples(f, patch.level, patch.index_in_level, patch.cells, v)?;
            }
        }
        b.build()
    }

    /// Sizes of the exchange ([`ExchangeCounts`]).
    pub fn counts(&self) -> ExchangeCounts {
        let cells = |v: &Vec<Vec<(usize, IndexBox)>>| {
            v.iter().flatten().map(|(_, b)| b.num_cells()).sum::<u64>()
        };
        ExchangeCounts {
            cells_sent: cells(&self.send),
            cells_received: cells(&self.recv),
            local_cells: (0..self.owner.len())
                .filter(|&p| self.owner[p] == self.rank)
                .map(|p| self.structure.patch(p).cells.num_cells())
                .sum(),
        }
    }
}

/// An owner per patch that balances the cells over `ranks` processes and keeps each
/// process' patches together, so that halos (and the bytes moved) grow with the surface
/// between processes rather than with the data: the patches in the Z order of their centres
/// on the finest lattice, cut into `ranks` runs of about equal cell counts. Deterministic.
pub fn balanced(h: &Hierarchy, ranks: u32) -> Vec<u32> {
    let finest = h.finest_level();
    let to_finest = |p: usize| {
        let patch = h.patch(p);
        patch.cells.refine(h.ratio_between(patch.level, finest))
    };
    let domain = h.levels()[0]
        .patches
        .iter()
        .map(|&p| to_finest(p))
        .reduce(|a, b| a.union_bounds(&b))
        .unwrap_or_else(|| IndexBox::new([0; 3], [0; 3]));
    // Twice the centre, relative to the domain, shifted to fit the 21 bits per axis of the key.
    let span = (0..3)
        .map(|a| 2 * domain.extent(a) as u64)
        .max()
        .unwrap_or(1);
    let shift = (64 - span.leading_zeros()).saturating_sub(21);
    let key = |p: usize| -> u64 {
        let b = to_finest(p);
        morton(
            [0, 1, 2].map(|a| ((b.lo[a] + b.hi[a] + 1 - 2 * domain.lo[a]).max(0) as u64) >> shift),
        )
    };
    let mut order: Vec<(u64, usize)> = (0..h.num_patches()).map(|p| (key(p), p)).collect();
    order.sort_unstable();
    let total: u64 = h
        .patches()
        .iter()
        .map(|p| p.cells.num_cells())
        .sum::<u64>()
        .max(1);
    let mut owner = vec![0u32; h.num_patches()];
    let mut before = 0u64;
    for (_, p) in order {
        let cells = h.patch(p).cells.num_cells();
        // The run holding the patch's middle cell.
        let mid = before + cells / 2;
        owner[p] = ((mid as u128 * ranks as u128 / total as u128) as u32).min(ranks - 1);
        before += cells;
    }
    owner
}

/// Interleaves the low 21 bits of each coordinate (x lowest).
fn morton(c: [u64; 3]) -> u64 {
    let spread = |v: u64| {
        let mut x = v & 0x1f_ffff;
        x = (x | x << 32) & 0x1f00000000ffff;
        x = (x | x << 16) & 0x1f0000ff0000ff;
        x = (x | x << 8) & 0x100f00f00f00f00f;
        x = (x | x << 4) & 0x10c30c30c30c30c3;
        (x | x << 2) & 0x1249249249249249
    };
    spread(c[0]) | spread(c[1]) << 1 | spread(c[2]) << 2
}
