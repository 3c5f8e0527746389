#!/usr/bin/env bash
# Times planegrip's detector against CAPE (Proenca and Gao) on the Kinect box frame at
# 640 x 480 and resampled to the paper's 224 x 171, both on one pinned core, in turn
# (docs/BENCHMARK.md, issue 17). CAPE is not part of planegrip: fetch pedropro/CAPE yourself
# and pass its checkout; it is built outside this repository (in WORK, default
# /tmp/planegrip-cape) with our driver bench/peers/cape_time.cpp. Needs libopencv-dev and
# libeigen3-dev (apt-get install libopencv-dev), and planegrip built (make build).
# Usage: scripts/bench-cape.sh CAPE_CHECKOUT [ROUNDS] [WORK]
set -euo pipefail
cape=${1:?usage: scripts/bench-cape.sh CAPE_CHECKOUT [ROUNDS] [WORK]}
rounds=${2:-5}
work=${3:-/tmp/planegrip-cape}
root=$(cd "$(dirname "$0")/.." && pwd)
bin=$root/build/bin/planegrip
data=$root/../shared/data/kinect-box
frame=$data/box_142255.814212_depth_mm.png
src=$cape/CAPE
[ -f "$src/CAPE.cpp" ] || { echo "bench-cape: $src/CAPE.cpp not found (a pedropro/CAPE checkout?)" >&2; exit 2; }
[ -x "$bin" ] || { echo "bench-cape: $bin not found: run make build first" >&2; exit 2; }
[ -f "$frame" ] || { echo "bench-cape: $frame not found" >&2; exit 2; }
pkg-config --exists opencv4 || { echo "bench-cape: OpenCV not found: apt-get install libopencv-dev" >&2; exit 2; }
mkdir -p "$work"
cat >"$work/CMakeLists.txt" <<CMAKE
cmake_minimum_required(VERSION 3.13)
project(cape_time CXX)
find_package(OpenCV REQUIRED)
find_package(Eigen3 REQUIRED)
set(CMAKE_BUILD_TYPE Release)
set(CMAKE_CXX_FLAGS "-O2")  # as CAPE's own CMakeLists.txt
add_executable(cape_time $root/bench/peers/cape_time.cpp $src/CAPE.cpp $src/PlaneSeg.cpp
               $src/CylinderSeg.cpp $src/Histogram.cpp)
target_include_directories(cape_time PRIVATE $src)
target_link_libraries(cape_time \${OpenCV_LIBS} Eigen3::Eigen)
CMAKE
cmake -S "$work" -B "$work/build" >/dev/null
cmake --build "$work/build" -j2 >/dev/null
cape_bin=$work/build/cape_time
# The 224 x 171 frame: nearest neighbour, the intrinsics scaled alike.
"$cape_bin" --resample "$frame" "$work/box_224x171.png" 224 171
cat >"$work/box_224x171.yaml" <<YAML
name: kinect_box_224x171
camera: {width_px: 224, height_px: 171, fx_px: 183.75, fy_px: 187.03125, cx_px: 112, cy_px: 85.5}
depth_scale_m: 0.001
noise: {constant_m: 0.0005, linear: 0.0, quadratic_per_m: 0.0015}
YAML
ours() {  # frame camera preset repeat
  taskset -c 1 "$bin" detect "$1" --camera "$2" --preset "$3" --repeat "$4" --out "$work/out" |
    grep -o "[0-9.]* ms" | head -1 | cut -d' ' -f1
}
theirs() {  # frame fx fy cx cy patch repeat (cylinder detection off: planes only, as ours)
  taskset -c 1 "$cape_bin" "$@" 0 | grep -o "median [0-9.]*" | cut -d' ' -f2
}
echo "median ms per frame, one core, in turn (planegrip: back-projection and detection;"
echo "CAPE: organizing by cell and process())"
printf "%-8s %-26s %-26s\n" round "640x480 ours/CAPE (ratio)" "224x171 ours/CAPE (ratio)"
for r in $(seq "$rounds"); do
  a=$(ours "$frame" "$root/config/sensors/kinect_box.yaml" kinect 500)
  b=$(theirs "$frame" 525 525 320 240 20 500)
  c=$(ours "$work/box_224x171.png" "$work/box_224x171.yaml" paper 2000)
  d=$(theirs "$work/box_224x171.png" 183.75 187.03125 112 85.5 8 2000)
  printf "%-8s %-26s %-26s\n" "$r" "$a / $b ($(awk "BEGIN {printf \"%.2f\", $a / $b}"))" \
    "$c / $d ($(awk "BEGIN {printf \"%.2f\", $c / $d}"))"
done
