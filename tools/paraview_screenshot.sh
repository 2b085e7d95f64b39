#!/usr/bin/env bash
# docs/images/paraview_contour.png: the ParaView 5.11 GUI under Xvfb with the SAMRVis plugin,
# ParaView's Contour beside SAMR Contour on the AMReX plotfile of ../shared/data
# (tools/paraview_screenshot.py). Needs the build (bash tools/build.sh) and Pillow.
set -euo pipefail
cd "$(dirname "$0")/.."
plugins=build/paraview/lib/paraview-5.11/plugins/SAMRVis
data=${1:-../shared/data/amrex_advection_amrcore_3d/plt00000}
display=:${SAMRVIS_SHOT_DISPLAY:-97}
# A settings folder of its own: no welcome dialog, nothing of the user's settings.
config=$(mktemp -d)
mkdir -p "$config/.config/ParaView"
printf '{"GeneralSettings": {"ShowWelcomeDialog": 0}}\n' \
  > "$config/.config/ParaView/ParaView-UserSettings.json"
printf '[General]\nGeneralSettings.ShowWelcomeDialog=false\n' > "$config/.config/ParaView/ParaView5.11.0.ini"
Xvfb "$display" -screen 0 1280x800x24 -nolisten tcp &
xvfb=$!
trap 'kill "$xvfb" 2>/dev/null || true; rm -rf "$config"' EXIT
sleep 2
DISPLAY=$display HOME=$config XDG_CONFIG_HOME=$config/.config SAMRVIS_SHOT_DATA=$(realpath "$data") \
  PYTHONPATH=build/paraview/python3-paraview/usr/lib/python3/dist-packages \
  paraview --plugin-search-paths="$plugins" --plugins=SAMRVis \
  --script=tools/paraview_screenshot.py &
gui=$!
sleep "${SAMRVIS_SHOT_WAIT:-25}"
/usr/bin/python3 - "$display" <<'PY'
import sys
from PIL import ImageGrab
shot = ImageGrab.grab(xdisplay=sys.argv[1])
bbox = shot.convert("L").point(lambda v: 255 if v else 0).getbbox()  # the window, not the black screen
shot.crop(bbox).save("docs/images/paraview_contour.png")
PY
kill "$gui"
wait "$gui" 2>/dev/null || true
echo "docs/images/paraview_contour.png"
