//! Coverage-guided fuzzing of samr (issue 19): the generators of `cases` (shared with the
//! seeded property test `rust-core/tests/fuzz.rs`) draw their choices from the fuzzer's
//! bytes, so that libFuzzer's mutations steer levels, ratios, boxes, arrays and parameters.

pub mod cases;

/// The fuzzer's input as a `cases::Source`: each choice takes the fewest big-endian bytes
/// that can hold it; an exhausted input reads zeros (the first option of every choice), so
/// that every input, the empty one included, is a case.
pub struct Bytes<'a>(pub &'a [u8]);

impl cases::Source for Bytes<'_> {
    fn below(&mut self, n: u64) -> u64 {
        if n <= 1 {
            return 0;
        }
        let bytes = (64 - (n - 1).leading_zeros()).div_ceil(8) as usize;
        let (head, tail) = self.0.split_at(bytes.min(self.0.len()));
        self.0 = tail;
        let v = head.iter().fold(0u64, |v, &b| (v << 8) | u64::from(b));
        v % n
    }
    fn unit(&mut self) -> f64 {
        self.below(1 << 16) as f64 / (1u64 << 16) as f64
    }
}
