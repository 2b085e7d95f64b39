//! Collecting triangles per work unit and welding them into one [`IsoMesh`].
//!
//! Each work unit welds its own points by [`Key`] (exact integer identity, no tolerance);
//! the driver then appends the units in their fixed order, mapping keys to global point ids.
//! Points are numbered in order of first appearance in that fixed order, and normals are
//! summed in it, so the output is bit-identical for any number of threads.

use super::lattice::Key;
use super::IsoMesh;
use crate::model::IndexBox;
use crate::weld::{WeldHasher, WeldMap};
use glam::DVec3;
use hashbrown::HashTable;
use std::hash::BuildHasher;

#[inline]
fn key_hash(k: &Key) -> u64 {
    std::hash::BuildHasherDefault::<WeldHasher>::default().hash_one(k)
}

/// Initial capacity of a unit's weld, in points.
const POINTS_PER_UNIT: usize = 64;

/// The triangles of one isovalue from one work unit, points welded within the unit.
#[derive(Default)]
pub(super) struct LocalMesh {
    /// Ids into `keys`, hashed by their key.
    map: HashTable<u32>,
    keys: Vec<Key>,
    pos: Vec<[f64; 3]>,
    /// Sum of the field-derived unit normals (gradient or face normal) of incident triangles.
    nrm: Vec<DVec3>,
    tris: Vec<[u32; 3]>,
    level: Vec<u32>,
}

/// A unit's weld of the vertices of one lattice box (the unit's cell corners on its level):
/// a slot per vertex, found by index instead of by hashing. Slots are stamped with the unit
/// they belong to, so one table serves the units of a thread without clearing. A key of the
/// box must always be added through it ([`LocalMesh::lattice_point`]), never through
/// [`LocalMesh::point`], so that it gets one id.
pub(super) struct LatticeWeld {
    slots: Vec<(u32, u32)>,
    stamp: u32,
    vertices: IndexBox,
}

impl Default for LatticeWeld {
    fn default() -> Self {
        LatticeWeld {
            slots: Vec::new(),
            stamp: 0,
            vertices: IndexBox::new([0; 3], [-1; 3]), // empty until the first unit
        }
    }
}

impl LatticeWeld {
    /// Starts a unit whose vertices are the points of `vertices`.
    pub fn start(&mut self, vertices: IndexBox) {
        self.stamp = self.stamp.wrapping_add(1);
        if self.stamp == 0 {
            self.slots.fill((0, 0));
            self.stamp = 1;
        }
        let len = vertices.num_cells() as usize;
        if self.slots.len() < len {
            self.slots.resize(len, (0, 0));
        }
        self.vertices = vertices;
    }

    /// The slot of vertex `v` of the box.
    #[inline]
    pub fn slot(&self, v: [i64; 3]) -> usize {
        self.vertices.linear_index(v)
    }
}

impl LocalMesh {
    /// The unit-local id of the point with key `k` (added at `p` if new).
    pub fn point(&mut self, k: Key, p: [f64; 3]) -> u32 {
        if self.map.capacity() == 0 {
            self.map.reserve(POINTS_PER_UNIT, |_| 0); // empty: nothing to rehash
        }
        let h = key_hash(&k);
        let keys = &self.keys;
        if let Some(&i) = self.map.find(h, |&i| keys[i as usize] == k) {
            return i;
        }
        let i = self.push(k, p);
        let keys = &self.keys;
        self.map
            .insert_unique(h, i, |&i| key_hash(&keys[i as usize]));
        i
    }

    /// The unit-local id of the point with key `k` in `slot` of the lattice weld `w` (added
    /// at `p` if new).
    #[inline]
    pub fn lattice_point(&mut self, w: &mut LatticeWeld, slot: usize, k: Key, p: [f64; 3]) -> u32 {
        let e = &mut w.slots[slot];
        if e.0 == w.stamp {
            return e.1;
        }
        let i = self.push(k, p);
        *e = (w.stamp, i);
        i
    }

    /// Adds a new point, its id the next.
    fn push(&mut self, k: Key, p: [f64; 3]) -> u32 {
        let next = self.keys.len() as u32;
        if next == 0 {
            // Start with room for a small surface rather than grow (and rehash) from nothing;
            // units without one allocate nothing. Not more: every unit's buffers live until
            // the weld, and reserving hundreds of points each cost more in page faults than
            // the growth it saved.
            self.keys.reserve(POINTS_PER_UNIT);
            self.pos.reserve(POINTS_PER_UNIT);
            self.nrm.reserve(POINTS_PER_UNIT);
            self.tris.reserve(2 * POINTS_PER_UNIT);
            self.level.reserve(2 * POINTS_PER_UNIT);
        }
        self.keys.push(k);
        self.pos.push(p);
        self.nrm.push(DVec3::ZERO);
        next
    }

    /// Adds a triangle (already oriented) with the unit normal `n` of the field there. A
    /// triangle two of whose points weld (an edge crossing exactly at a sample equal to the
    /// isovalue) is dropped: it has no area, and dropping it removes one use of its remaining
    /// edge in each direction, which keeps the mesh's edge balance.
    pub fn triangle(&mut self, pts: [(Key, [f64; 3]); 3], n: DVec3, level: usize) {
        let ids = pts.map(|(k, p)| self.point(k, p));
        self.triangle_of(ids, n, level);
    }

    /// [`Self::triangle`] of points already added ([`Self::point`]).
    pub fn triangle_of(&mut self, ids: [u32; 3], n: DVec3, level: usize) {
        if ids[0] == ids[1] || ids[1] == ids[2] || ids[0] == ids[2] {
            return;
        }
        for &i in &ids {
            self.nrm[i as usize] += n;
        }
        self.tris.push(ids);
        self.level.push(level as u32);
    }
}

/// The global weld of one isovalue.
#[derive(Default)]
pub(super) struct GlobalMesh {
    map: WeldMap<Key, u32>,
    pos: Vec<[f64; 3]>,
    nrm: Vec<DVec3>,
    tris: Vec<[u32; 3]>,
    level: Vec<u32>,
}

impl GlobalMesh {
    /// Appends a unit's mesh. `inside` tells the keys that lie strictly inside the unit's
    /// box: every cell touching such a point is the unit's, so no other unit has it, and it
    /// takes the next id without a lookup in the global weld (the same ids as with one).
    pub fn append(&mut self, m: LocalMesh, inside: impl Fn(&Key) -> bool) {
        let mut remap = Vec::with_capacity(m.keys.len());
        for (i, k) in m.keys.iter().enumerate() {
            let next = self.pos.len() as u32;
            let g = if inside(k) {
                next
            } else {
                *self.map.entry(*k).or_insert(next)
            };
            if g == next {
                self.pos.push(m.pos[i]);
                self.nrm.push(DVec3::ZERO);
            }
            self.nrm[g as usize] += m.nrm[i];
            remap.push(g);
        }
        self.tris
            .extend(m.tris.iter().map(|t| t.map(|i| remap[i as usize])));
        self.level.extend(m.level);
    }

    pub fn num_points(&self) -> usize {
        self.pos.len()
    }

    pub fn num_triangles(&self) -> usize {
        self.tris.len()
    }

    /// Moves the weld into `out` (after the points already there), with isovalue `iso`.
    /// Normals: the normalised sum of the field normals; where that sum cancels, the
    /// normalised sum of the incident triangles' area vectors.
    pub fn finish_into(self, iso: f64, out: &mut IsoMesh) {
        let base = out.points.len() as u32;
        let first = out.normals.len();
        out.normals
            .extend(self.nrm.iter().map(|&n| unit(n).unwrap_or([0.0; 3])));
        // The area vectors only where the field normals cancel (rare): summed over the
        // incident triangles in triangle order, as for every point.
        let cancelled: Vec<bool> = out.normals[first..]
            .iter()
            .map(|n| *n == [0.0; 3])
            .collect();
        if cancelled.contains(&true) {
            let mut geo = vec![DVec3::ZERO; self.pos.len()];
            for t in &self.tris {
                if !t.iter().any(|&i| cancelled[i as usize]) {
                    continue;
                }
                let [a, b, c] = t.map(|i| DVec3::from(self.pos[i as usize]));
                let n = (b - a).cross(c - a);
                for &i in t {
                    geo[i as usize] += n;
                }
            }
            for (i, g) in geo.iter().enumerate() {
                if cancelled[i] {
                    out.normals[first + i] = unit(*g).unwrap_or([0.0; 3]);
                }
            }
        }
        out.points.extend_from_slice(&self.pos);
        out.values.extend(std::iter::repeat_n(iso, self.pos.len()));
        out.triangles
            .extend(self.tris.iter().map(|t| t.map(|i| i + base)));
        out.level.extend(self.level);
    }
}

/// `v` normalised (divided by its length, not multiplied by the reciprocal), if it has a
/// finite non-zero length.
fn unit(v: DVec3) -> Option<[f32; 3]> {
    let l = v.length();
    (l > 0.0 && l.is_finite()).then(|| (v / l).to_array().map(|x| x as f32))
}
