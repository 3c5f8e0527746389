#!/usr/bin/env bash
# make demo: the autonomous mission in simulation on the paper's scene (self-contained), then
# plane detection on a real Kinect frame of a cardboard box when ../shared/data is there.
set -euo pipefail
bin=$1 data=$2 out=$3
"$bin" mission --scene config/scenes/paper_box.yaml --out "$out"
frame="$data/kinect-box/box_142255.814212_depth_mm.png"
if [[ -f $frame ]]; then
  echo
  "$bin" detect "$frame" --camera config/sensors/kinect_box.yaml --preset kinect --repeat 20 \
    --out "$out/kinect"
else
  echo "demo: $frame not found; skipping the real-data detection (set DATA_DIR=...)"
fi
