#!/usr/bin/env bash
# Coverage-guided fuzzing of samr (issue 19): builds the libFuzzer targets of rust-core/fuzz
# (hierarchy: bytes → HierarchyBuilder::build → kd tree, slice, contour, height field,
# cell_to_vertex, render; sparse: bytes → UniformVolume → SparseVolume → covers) and runs each
# for SECONDS (default 30) on one core. Any panic, abort, > 2 GB RSS or > 10 s input is a
# crash: the input is kept in rust-core/fuzz/artifacts/TARGET/ and the script exits non-zero.
#
#   tools/fuzz.sh [SECONDS] [TARGET...]     (targets: hierarchy sparse)
#
# Stable Rust only: the sanitizer-coverage instrumentation is asked for with -C flags (what
# `cargo fuzz build --sanitizer none` passes), so neither nightly nor cargo-fuzz is needed;
# libfuzzer-sys compiles libFuzzer itself with the system's C++ compiler. The corpus grows in
# rust-core/fuzz/corpus/TARGET/ (ignored by git), so repeated runs go on where they stopped.
# Reproduce a crash: TARGET_DIR/HOST/release/TARGET ARTIFACT (the binary runs one
# input given as a file). Extra libFuzzer options: SAMR_FUZZ_ARGS="…", e.g. for a long run
# that goes on past crashes (still reported by the exit status):
#   SAMR_FUZZ_ARGS="-fork=1 -ignore_crashes=1 -ignore_ooms=1 -ignore_timeouts=1" \
#     tools/fuzz.sh 1200 hierarchy
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-30}
shift || true
targets=("$@")
((${#targets[@]})) || targets=(hierarchy sparse)
fuzz=rust-core/fuzz
# Its own target folder: the instrumented build must not replace the workspace's.
target_dir=${SAMR_FUZZ_TARGET_DIR:-${CARGO_TARGET_DIR:+$CARGO_TARGET_DIR-fuzz}}
target_dir=${target_dir:-$PWD/$fuzz/target}
export RUSTFLAGS="-Cpasses=sancov-module -Cllvm-args=-sanitizer-coverage-level=4
  -Cllvm-args=-sanitizer-coverage-inline-8bit-counters -Cllvm-args=-sanitizer-coverage-pc-table
  -Cllvm-args=-sanitizer-coverage-trace-compares --cfg fuzzing -Cdebug-assertions
  -Coverflow-checks"
RUSTFLAGS=$(echo $RUSTFLAGS)
# An explicit --target keeps the flags off build scripts and proc macros (as cargo fuzz does).
host=$(rustc -vV | sed -n 's/^host: //p')
cargo build --release --locked --manifest-path "$fuzz/Cargo.toml" --target-dir "$target_dir" \
  --target "$host" --bins
# One thread per fuzzer: the consumers parallelise with rayon.
export RAYON_NUM_THREADS=1
status=0
for t in "${targets[@]}"; do
  mkdir -p "$fuzz/corpus/$t" "$fuzz/artifacts/$t"
  echo "== fuzzing $t for ${seconds}s"
  before=$(find "$fuzz/artifacts/$t" -type f | wc -l)
  rc=0
  # shellcheck disable=SC2086
  "$target_dir/$host/release/$t" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 \
    -max_len=4096 -len_control=0 -print_final_stats=1 -artifact_prefix="$fuzz/artifacts/$t/" \
    ${SAMR_FUZZ_ARGS:-} "$fuzz/corpus/$t" >"$fuzz/artifacts/$t.log" 2>&1 || rc=$?
  grep -E '^(#[0-9]+[[:space:]]+(INITED|DONE)|stat::(number_of_executed_units|average_exec_per_sec|peak_rss_mb)|==[0-9]+==|SUMMARY|thread .* panicked|artifact_prefix)' \
    "$fuzz/artifacts/$t.log" || true
  # Fork mode with -ignore_crashes=1 (long runs) exits 0 after crashes: new artifacts count.
  if [ "$rc" -eq 0 ] && [ "$(find "$fuzz/artifacts/$t" -type f | wc -l)" -gt "$before" ]; then
    rc=1
  fi
  if [ "$rc" -ne 0 ]; then
    tail -n 40 "$fuzz/artifacts/$t.log" >&2
    echo "fuzz.sh: $t crashed (log $fuzz/artifacts/$t.log, input in $fuzz/artifacts/$t/)" >&2
    status=1
  fi
done
exit $status
