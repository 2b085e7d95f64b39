//! A small multiplicative hasher for the integer keys of point welding, shared by the
//! consumers that weld their output points exactly (slices, height fields, isosurfaces).
//!
//! Welding hashes millions of small integer keys; SipHash's DoS resistance buys nothing for
//! keys derived from lattice indices, and the crate takes no hashing dependency. Lookups only:
//! no output ever depends on a map's iteration order.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// FxHash-style: rotate, xor, multiply by an odd constant per 64-bit word.
#[derive(Default, Clone, Copy)]
pub(crate) struct WeldHasher(u64);

const K: u64 = 0x517c_c1b7_2722_0a95;

impl Hasher for WeldHasher {
    #[inline]
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(b as u64);
        }
    }
    #[inline]
    fn write_u64(&mut self, x: u64) {
        self.0 = (self.0.rotate_left(5) ^ x).wrapping_mul(K);
    }
    #[inline]
    fn write_usize(&mut self, x: usize) {
        self.write_u64(x as u64);
    }
    #[inline]
    fn finish(&self) -> u64 {
        // Fold the high bits down: hashbrown takes the top bits for control bytes and the low
        // bits for the bucket, and the multiply leaves the low bits of small keys weak.
        self.0 ^ (self.0 >> 29)
    }
}

/// A `HashMap` with [`WeldHasher`].
pub(crate) type WeldMap<K, V> = HashMap<K, V, BuildHasherDefault<WeldHasher>>;
