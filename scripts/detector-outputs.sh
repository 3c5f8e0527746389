#!/usr/bin/env bash
# The plane detector's outputs on every real frame in DATA_DIR, for checking that a change
# leaves them byte-identical (issue 17: the detector split into stages): planes.json without
# its runtime_ms, labels.png, for the Kinect frames (PNG and PCD) and every SegComp ABW image,
# the eval-segcomp table, and two missions' reports (less their
# timings). Writes them under OUT; compare two runs with `diff -r`.
# Usage: scripts/detector-outputs.sh BIN DATA_DIR OUT
set -euo pipefail
bin=$1 data=$2 out=$3
rm -rf "$out"
mkdir -p "$out"
run() {  # name, detect arguments...
  local name=$1
  shift
  "$bin" detect "$@" --out "$out/$name.tmp" >/dev/null
  python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); d.pop("runtime_ms",None); print(json.dumps(d, indent=1, sort_keys=True))' \
    "$out/$name.tmp/planes.json" >"$out/$name.planes.json"
  cp "$out/$name.tmp/labels.png" "$out/$name.labels.png"
  rm -rf "$out/$name.tmp"
}
for png in "$data"/kinect-box/box_*_depth_mm.png; do
  run "$(basename "$png" .png)" "$png" --camera config/sensors/kinect_box.yaml --preset kinect
done
run milk_png "$data"/kinect-box/milk_cartoon_all_small_clorox_depth_mm.png \
  --camera config/sensors/kinect_milk.yaml --preset kinect
for pcd in "$data"/kinect-box/*.pcd; do
  # The kinect preset, and the other two on the same frames: 5- and 7-px cells, the pixel stages.
  for preset in kinect paper segcomp-abw; do
    run "$(basename "$pcd" .pcd)_pcd_$preset" "$pcd" --preset "$preset"
  done
done
for range in "$data"/segcomp-abw/abw.test.*.range; do run "$(basename "$range" .range)" "$range"; done
"$bin" eval-segcomp "$data/segcomp-abw" >"$out/eval-segcomp.txt"
# The mission's simulated frames (the paper preset) and everything the detector decides there.
for scene in paper_box octagon_prism; do
  "$bin" mission --scene "config/scenes/$scene.yaml" --out "$out/$scene.tmp" >/dev/null 2>&1
  python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); print(json.dumps(d, indent=1, sort_keys=True))' \
    "$out/$scene.tmp/report.json" | grep -v -E '"(runtime|compute)_ms"' >"$out/$scene.report.json"
  rm -rf "$out/$scene.tmp"
done
echo "detector-outputs: $(ls "$out" | wc -l) files in $out"
