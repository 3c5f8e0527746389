#!/usr/bin/env bash
# make demo: detect the planes in a real Kinect frame of a cardboard box and say where the
# outputs went. (The simulated mission replaces this once it exists.)
set -euo pipefail
bin=$1 data=$2 out=$3
frame="$data/kinect-box/box_142255.814212_depth_mm.png"
if [[ ! -f $frame ]]; then
  echo "demo: $frame not found; set DATA_DIR=<path to the shared data> (make demo DATA_DIR=...)" >&2
  exit 1
fi
"$bin" detect "$frame" --camera config/sensors/kinect_box.yaml \
  --preset kinect --repeat 20 --out "$out"
