#!/usr/bin/env bash
# The demo: runs samrvis on the embedded Enzo dataset (tests/data/enzo_moving7) and writes
# the kd block decomposition (.vtp) and a picture of it (.png) to out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/build.sh
mkdir -p out
data=tests/data/enzo_moving7/moving7_0010.hierarchy
run() { xvfb-run -a -s "-screen 0 1280x1024x24" build/bin/samrvis "$@"; }
run info "$data"
run blocks "$data" -o out/blocks.vtp --png out/blocks.png
ls -l out
