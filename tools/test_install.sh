#!/usr/bin/env bash
# The install as a C++ application and a Debian user meet it (run by tools/test.sh after the
# build): `cmake --install` into a scratch prefix; examples/ configured and built against that
# prefix alone (-Dsamrvis_DIR), run on the embedded Enzo data, its surface watertight and its
# picture not blank; the installed command without PYTHONPATH; `cpack -G DEB`, its
# dependencies and contents (unpacked with dpkg -x).
set -euo pipefail
cd "$(dirname "$0")/.."
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
enzo="$PWD/tests/data/enzo_moving7/moving7_0010.hierarchy"

cmake --install build --prefix "$scratch/prefix" >/dev/null
cmake -S examples -B "$scratch/example" -DCMAKE_BUILD_TYPE=Release \
  -Dsamrvis_DIR="$scratch/prefix/lib/cmake/samrvis" >/dev/null
cmake --build "$scratch/example" -j"$(nproc)" >/dev/null
(cd "$scratch" && xvfb-run -a -s "-screen 0 1280x1024x24" \
  "$scratch/example/samr_contour_render" "$enzo" Density 1e-24 surface.vtp picture.png)
/usr/bin/python3 tools/check_example_outputs.py "$scratch/surface.vtp" "$scratch/picture.png" 0 1 0 1 0 1
env -u PYTHONPATH "$scratch/prefix/bin/samrvis" info "$enzo" | grep -q "levels: 8"
echo "installed command: ok"

(cd build && cpack -G DEB >/dev/null)
deb=$(ls build/samrvis_*_amd64.deb)
depends=$(dpkg-deb -f "$deb" Depends)
for d in libvtk9.1 python3-vtk9; do
  grep -q "$d" <<<"$depends" || { echo "$deb: Depends lacks $d ($depends)"; exit 1; }
done
dpkg -x "$deb" "$scratch/root"
for f in usr/bin/samrvis usr/lib/python3/dist-packages/samrvis/__init__.py \
         usr/lib/python3/dist-packages/samrvis/cli.py usr/lib/python3/dist-packages/samrvis/vtkSAMR.so \
         usr/include/samrvis/vtkSAMRContour.h usr/lib/cmake/samrvis/samrvisConfig.cmake \
         usr/lib/cmake/samrvis/samrvis-targets.cmake; do
  test -e "$scratch/root/$f" || { echo "$deb: $f missing"; exit 1; }
done
ls "$scratch"/root/usr/lib/libvtkSAMR.so* >/dev/null
# The package's Python extension finds its library beside it (RUNPATH), as under /usr.
PYTHONPATH="$scratch/root/usr/lib/python3/dist-packages" /usr/bin/python3 -c \
  "import samrvis; samrvis.vtkSAMRContour(); print('import samrvis from the package: ok')"
echo "$(basename "$deb"): Depends: $depends; contents: ok"
