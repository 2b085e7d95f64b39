#!/usr/bin/env bash
# Runs every test: Rust unit/property tests, formatting and lints, a fuzzing smoke, C++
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
xvfb-run -a -s "-screen 0 1280x1024x24" ctest --test-dir build --output-on-failure
bash tools/test_install.sh
