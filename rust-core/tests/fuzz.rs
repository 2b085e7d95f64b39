//! Structure-aware fuzzing of the crate's input-driven paths (issue 19), seeded: the
//! generators of `fuzz/src/cases.rs` (random, mostly malformed hierarchies through every
//! consumer; random uniform volumes and transfer functions through the sparse conversion),
//! drawing from `samr::synthetic::Rng`. The same generators draw from libFuzzer's bytes in
//! the coverage-guided targets of `rust-core/fuzz` (`tools/fuzz.sh`). Every case must return
//! `Ok` or `Err`; a panic fails the test with the seed that reproduces it
//! (`SAMR_FUZZ_SEED=…`).
//!
//! The case count is fixed (`SAMR_FUZZ_CASES`, default 400), so the run is deterministic.

use std::panic::{catch_unwind, AssertUnwindSafe};

use samr::synthetic::Rng;

#[path = "../fuzz/src/cases.rs"]
mod cases;

fn run(name: &str, case: fn(&mut Rng) -> bool) {
    let cases: u64 = std::env::var("SAMR_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(400);
    let seeds: Vec<u64> = match std::env::var("SAMR_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
    {
        Some(s) => vec![s],
        None => (1..=cases).collect(),
    };
    let mut failed = Vec::new();
    let mut reached = 0u64;
    for &seed in &seeds {
        match catch_unwind(AssertUnwindSafe(|| case(&mut Rng::new(seed)))) {
            Ok(r) => reached += u64::from(r),
            Err(_) => failed.push(seed),
        }
    }
    assert!(
        failed.is_empty(),
        "{name}: panics for SAMR_FUZZ_SEED in {failed:?}"
    );
    eprintln!(
        "{name}: {reached} of {} cases reached the algorithms",
        seeds.len()
    );
    // Cases that reached the consumers (a valid hierarchy or sparse volume), so that the
    // test fails if the generator stops producing any.
    assert!(
        reached * 10 >= (seeds.len() as u64).min(100) || seeds.len() == 1,
        "{name}: only {reached} cases were valid input"
    );
}

#[test]
fn random_hierarchies_through_every_consumer_never_panic() {
    run("hierarchies", cases::hierarchy_case);
}

#[test]
fn random_volumes_through_the_sparse_conversion_never_panic() {
    run("sparse volumes", cases::sparse_case);
}
