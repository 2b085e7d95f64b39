//! Point location with a small cache of the blocks found last (thesis 5.2): queries that
//! follow each other mostly fall into the same few blocks, and a leaf block found with the
//! search depth answers for every finest-lattice cell inside it.

use super::kdtree::{Block, KdTree};
use crate::model::IndexBox;

/// Point location at one maximal search depth with a small cache of the blocks found so far.
///
/// The canonical rule locates the 8 cells around each corner of a cell, and those mostly lie
/// in a few blocks (the cell's own and its neighbours); a located leaf block answers for every
/// finest cell inside it, so checking the cache first replaces most kd descents by a few
/// comparisons. The cache only saves work: results are the same with or without it, so they
/// do not depend on how a batch is split among threads. It lives per call or per batch chunk,
/// never globally.
pub struct Locator<'a> {
    kd: &'a KdTree,
    max_level: usize,
    /// A ring of blocks with their half-open finest-lattice boxes (a fixed array: one is made
    /// per single-point call, which must not allocate). Unused slots have empty boxes.
    cache: [Cached; CACHE],
    next: usize,
    /// The slot that answered last.
    last: usize,
}

#[derive(Clone, Copy)]
struct Cached {
    block: Block,
    lo: [i64; 3],
    hi: [i64; 3],
}

impl Cached {
    #[inline]
    fn holds(&self, c: [i64; 3]) -> bool {
        (0..3).all(|a| self.lo[a] <= c[a] && c[a] < self.hi[a])
    }
}

const CACHE: usize = 20;

impl<'a> Locator<'a> {
    pub fn new(kd: &'a KdTree, max_level: usize) -> Self {
        let empty = Cached {
            block: Block {
                level: 0,
                cells: IndexBox::new([0; 3], [-1; 3]),
                patch: 0,
            },
            lo: [0; 3],
            hi: [0; 3],
        };
        Locator {
            kd,
            max_level,
            cache: [empty; CACHE],
            next: 0,
            last: 0,
        }
    }

    pub fn kd(&self) -> &'a KdTree {
        self.kd
    }

    /// [`KdTree::locate_cell`] of finest-lattice cell `c`. A block found with depth
    /// `max_level` is a leaf or the tree is cut there, so it is the answer for every finest
    /// cell inside it.
    pub fn locate(&mut self, c: [i64; 3]) -> Option<Block> {
        // The last hit first: consecutive queries mostly fall into the same block.
        if self.cache[self.last].holds(c) {
            return Some(self.cache[self.last].block);
        }
        if let Some(i) = self.cache.iter().position(|e| e.holds(c)) {
            self.last = i;
            return Some(self.cache[i].block);
        }
        let b = self.kd.locate_cell(c, self.max_level)?;
        let s = self.kd.scale(b.level);
        self.cache[self.next] = Cached {
            block: b,
            lo: [0, 1, 2].map(|a| b.cells.lo[a] * s[a]),
            hi: [0, 1, 2].map(|a| (b.cells.hi[a] + 1) * s[a]),
        };
        self.last = self.next;
        self.next = (self.next + 1) % CACHE;
        Some(b)
    }
}
