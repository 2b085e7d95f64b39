#!/usr/bin/env bash
# Runs every test: Rust unit/property tests, formatting and lints, a fuzzing smoke, Miri on
# the core's unsafe code (where installed), C++
# (ctest), Python (pytest with Debian's /usr/bin/python3) and CLI tests (both registered in
# ctest), then the install: a C++ application built against an installed prefix and the
# Debian package.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/build.sh
export CARGO_TARGET_DIR="$PWD/build/cargo"
cargo fmt --all -- --check
cargo clippy --release --locked --workspace --all-targets -- -D warnings
# The core alone, without and with the GPU feature (the workspace build unifies features).
cargo clippy --release --locked -p samr --all-targets -- -D warnings
cargo clippy --release --locked -p samr --all-targets --features gpu -- -D warnings
cargo test --release --locked --workspace
# GPU raycaster (feature `gpu`) against the CPU one; needs a Vulkan adapter (lavapipe).
cargo test --release --locked -p samr --features gpu --test gpu
# Coverage-guided fuzzing smoke (libFuzzer on stable Rust, rust-core/fuzz): the instrumented
# build (into build/cargo-fuzz) and SAMR_FUZZ_SECONDS (default 20) per target; a crash fails.
bash tools/fuzz.sh "${SAMR_FUZZ_SECONDS:-20}"
# The core's one unsafe type (model::field::SampleBuf: samples read in place, e.g. VTK's
# arrays) under Miri, where a nightly toolchain has it (`rustup component add miri rust-src
# --toolchain nightly`; Miri does not run on stable).
if cargo +nightly miri --version >/dev/null 2>&1; then
  CARGO_TARGET_DIR="$PWD/build/cargo-miri" cargo +nightly miri test --locked -p samr --lib model::field
else
  echo "test.sh: Miri is not installed for a nightly toolchain; the SampleBuf check under Miri is skipped"
fi
xvfb-run -a -s "-screen 0 1280x1024x24" ctest --test-dir build --output-on-failure
bash tools/test_install.sh
