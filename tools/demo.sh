#!/usr/bin/env bash
# The demo: runs samrvis on the embedded Enzo dataset (tests/data/enzo_moving7, 8 levels) and
# writes to out/: the kd block decomposition, a slice through the collapsing core, a height
# field over it and a crack-free isosurface, each as .vtp plus a .png picture with a colour
# legend, and a volume rendering (.png): the density, smooth (trilinear through the C0 vertex
# resampling) on a log colour scale (it spans 7 decades). Then a generated sparse volume (a
# 192³ vessel tree, .vti) as a sparse AMR hierarchy (.vthb) and rendered through it.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/build.sh
mkdir -p out
data=tests/data/enzo_moving7/moving7_0010.hierarchy
run() { xvfb-run -a -s "-screen 0 1280x1024x24" build/bin/samrvis "$@"; }
run info "$data"
run blocks "$data" -o out/blocks.vtp --png out/blocks.png
run slice "$data" --array Temperature --origin 0.75 0.75 0.75 --normal 0 0 1 \
  -o out/slice.vtp --png out/slice.png
run height "$data" --array Temperature --axis 2 --position 0.75 --scale 2e-5 \
  -o out/height.vtp --png out/height.png
run contour "$data" --array Density --iso 1e-24 --smooth -o out/contour.vtp --png out/contour.png
run render "$data" --array Density --log --smooth --zoom 1.5 --unit-distance 0.03 \
  --background 0.05 0.05 0.08 -o out/render.png
PYTHONPATH=build/lib/python3/dist-packages /usr/bin/python3 -m samrvis.volumes out/vessels.vti 192
run sparse out/vessels.vti -o out/vessels_sparse.vthb
run render out/vessels.vti --background 0.05 0.05 0.08 --zoom 1.2 --unit-distance 0.005 \
  --elevation 10 -o out/vessels.png
ls -l out
