#!/usr/bin/env bash
# Writes the hostile-input suite: bad files, bad values and bad arguments for every command
# of planegrip, each with what the program must answer. Run by tests/hostile/hostile_test.cpp
# (ctest: HostileInput.*), which runs every case and checks it.
#   tests/hostile/make_cases.sh SOURCE_DIR OUT_DIR PLANEGRIP
# (PLANEGRIP, the program, makes one valid depth image for the cases that need one.)
# OUT_DIR/cases.tsv gets one case a line: kind, expected exit (2: bad input, 1: a status),
# a text the output must hold (the file, key or option named), and the arguments, to be run
# by /bin/sh as `planegrip ARGUMENTS` in OUT_DIR. Inputs go in OUT_DIR/in/.
set -euo pipefail
src=$(cd "$1" && pwd)
out=$2
planegrip=$3
mkdir -p "$out/in"
cd "$out"
# A valid 224 x 171 depth image: the first view of the paper's mission.
"$planegrip" mission --scene "$src/config/scenes/paper_box.yaml" --out in/made >/dev/null
cp in/made/view_O_depth.png in/depth.png
cases=cases.tsv
: >"$cases"
scene=$src/config/scenes/paper_box.yaml
urdf=$src/config/robot/planegrip_quadruped.urdf
sensor=$src/config/sensors/pico_flex.yaml
add() { printf '%s\t%s\t%s\t%s\n' "$1" "$2" "$3" "$4" >>"$cases"; }  # kind exit text args

# --- files that are not what they claim to be, for every reader ------------------------------
mkdir -p in/dir.yaml in/dir.urdf in/dir.png
mkfifo in/fifo.yaml in/fifo.urdf in/fifo.png in/fifo.json
: >in/empty.yaml
: >in/empty.urdf
: >in/empty.png
: >in/empty.pcd
: >in/empty.range
: >in/empty.json
head -c 3000 /dev/urandom >in/noise.yaml
head -c 3000 /dev/urandom >in/noise.urdf
head -c 3000 /dev/urandom >in/noise.png
head -c 3000 /dev/urandom >in/noise.pcd
head -c 3000 /dev/urandom >in/noise.range
head -c 3000 /dev/urandom >in/noise.json
head -c 200 "$scene" >in/truncated.yaml
head -c 2000 "$urdf" >in/truncated.urdf
printf '\x89PNG\r\n\x1a\n\0\0\0\rIHDR' >in/truncated.png
printf 'VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 640\nHEIGHT 480\nPOINTS 307200\nDATA binary\n\1\2\3' >in/truncated.pcd
printf '\x59\xa6\x6a\x95\0\0\2\0\0\0\2\0\0\0\0\x10' >in/truncated.range
printf '{"planes": [{"normal": [0, 0' >in/truncated.json
cp "$urdf" in/robot_as_scene.yaml
cp "$scene" in/scene_as_urdf.urdf
cp "$scene" in/scene_as_depth.png
cp "$scene" in/scene_as_cloud.pcd
cp "$scene" in/scene_as_range.range
# 2 MiB of YAML: over the 1 MiB limit.
{ echo "name: big"; for _ in $(seq 1 40000); do echo "# padding padding padding padding padding"; done; } >in/huge.yaml
cp in/huge.yaml in/huge_sensor.yaml
for f in missing.yaml dir.yaml fifo.yaml empty.yaml noise.yaml truncated.yaml robot_as_scene.yaml huge.yaml; do
  add scene-file 2 "$f" "plan-views --scene in/$f"
  add scene-file 2 "$f" "plan-grip --scene in/$f --faces all --from 0,0,0"
  add scene-file 2 "$f" "mission --scene in/$f --out out/m"
  add scene-file 2 "$f" "trials --scene in/$f --runs 2 --out out/t"
  add scene-file 2 "$f" "emulator --scene in/$f --pty out/pty"
done
for f in missing.urdf dir.urdf fifo.urdf empty.urdf noise.urdf truncated.urdf scene_as_urdf.urdf; do
  add urdf-file 2 "$f" "plan-views --scene $scene --robot in/$f"
  add urdf-file 2 "$f" "plan-grip --scene $scene --faces all --from 0,0,0 --robot in/$f"
  add urdf-file 2 "$f" "mission --scene $scene --robot in/$f --out out/m"
  add urdf-file 2 "$f" "trials --scene $scene --robot in/$f --runs 2 --out out/t"
done
for f in missing.yaml dir.yaml fifo.yaml empty.yaml noise.yaml truncated.yaml huge_sensor.yaml robot_as_scene.yaml; do
  add sensor-file 2 "$f" "plan-views --scene $scene --camera in/$f"
done
for f in missing.png dir.png fifo.png empty.png noise.png truncated.png scene_as_depth.png \
  empty.pcd noise.pcd truncated.pcd scene_as_cloud.pcd empty.range noise.range truncated.range \
  scene_as_range.range; do
  add depth-file 2 "$f" "detect in/$f --intrinsics 200,200,112,85 --out out/d"
done
for f in missing.json fifo.json empty.json noise.json truncated.json; do
  add planes-file 2 "$f" "plan-grip --planes in/$f --pose 0,0,0"
done

# --- scenes with one bad value -------------------------------------------------------------
# A scene with `key: value` of the object (or of the top) replaced.
n=0
bad_scene() {  # text-to-find replacement expected-text
  n=$((n + 1))
  local f=in/scene_$n.yaml
  local text
  text=$(cat "$scene")
  if [[ $1 == APPEND ]]; then
    printf '%s\n%s\n' "$text" "$2" >"$f"
  else
    printf '%s\n' "${text/"$1"/"$2"}" >"$f"
    if cmp -s "$f" "$scene"; then echo "make_cases: '$1' not in the scene" >&2; exit 1; fi
  fi
  for cmd in "plan-views --scene $f" "plan-grip --scene $f --faces all --from 0,0,0" \
    "mission --scene $f --out out/m" "trials --scene $f --runs 2 --out out/t"; do
    add scene-value 2 "$3" "$cmd"
  done
}
bad_scene "yaw_deg: 0" "yaw_deg: .nan" "object.yaw_deg"
bad_scene "yaw_deg: 0" "yaw_deg: .inf" "object.yaw_deg"
bad_scene "yaw_deg: 0" "yaw_deg: 1e9" "object.yaw_deg"
bad_scene "yaw_deg: 0" "yaw_deg: north" "object.yaw_deg"
bad_scene "size_m: [0.205, 0.270, 0.150]" "size_m: [1e300, 0.270, 0.150]" "object.size_m"
bad_scene "size_m: [0.205, 0.270, 0.150]" "size_m: [0, 0.270, 0.150]" "object.size_m"
bad_scene "size_m: [0.205, 0.270, 0.150]" "size_m: [-0.2, 0.270, 0.150]" "object.size_m"
bad_scene "size_m: [0.205, 0.270, 0.150]" "size_m: [.nan, 0.270, 0.150]" "object.size_m"
bad_scene "size_m: [0.205, 0.270, 0.150]" "size_m: [0.205, 0.270]" "object.size_m"
bad_scene "size_m: [0.205, 0.270, 0.150]" "size_m: big" "object.size_m"
bad_scene "position_m: [0.5725, 0.0]" "position_m: [1e6, 0.0]" "object.position_m"
bad_scene "position_m: [0.5725, 0.0]" "position_m: [.nan, 0.0]" "object.position_m"
bad_scene "position_m: [0.5725, 0.0]" "position_m: [0.5725]" "object.position_m"
bad_scene "position_m: [0.5725, 0.0]" "position_m: [0.1, 0.0]" "robot's start"
bad_scene "mass_kg: 0.4" "mass_kg: 0" "object.mass_kg"
bad_scene "mass_kg: 0.4" "mass_kg: -1" "object.mass_kg"
bad_scene "mass_kg: 0.4" "mass_kg: 1e-30" "object.mass_kg"
bad_scene "mass_kg: 0.4" "mass_kg: 1e9" "object.mass_kg"
bad_scene "mass_kg: 0.4" "mass_kg: .nan" "object.mass_kg"
bad_scene "friction: 0.6" "friction: 0" "object.friction"
bad_scene "friction: 0.6" "friction: 100" "object.friction"
bad_scene "friction: 0.6" "friction: -.inf" "object.friction"
bad_scene "shape: box" "shape: cylinder" "object.shape"
bad_scene "friction: 0.6" "friction: 0.6
  colour: red" "colour"
bad_scene "start: {x_m: 0, y_m: 0, yaw_deg: 0}" "start: {x_m: .nan, y_m: 0, yaw_deg: 0}" "robot.start.x_m"
bad_scene "start: {x_m: 0, y_m: 0, yaw_deg: 0}" "start: {x_m: 0, y_m: 1e9, yaw_deg: 0}" "robot.start.y_m"
bad_scene "start: {x_m: 0, y_m: 0, yaw_deg: 0}" "start: {x_m: 0, y_m: 0, yaw_deg: .inf}" "robot.start.yaw_deg"
bad_scene "start: {x_m: 0, y_m: 0, yaw_deg: 0}" "start: {x_m: 0, y_m: 0, heading: 0}" "heading"
bad_scene "seed: 1" "seed: -1" "seed"
bad_scene "seed: 1" "seed: 1.5" "seed"
bad_scene "seed: 1" "seed: lucky" "seed"
bad_scene "  start: {x_m: 0, y_m: 0, yaw_deg: 0}" "  start: {x_m: 0, y_m: 0, yaw_deg: 0}
  description: no_such_robot.urdf" "no_such_robot.urdf"
bad_scene APPEND "sensor: no_such_sensor.yaml" "no_such_sensor.yaml"
bad_scene APPEND "slip: {distance_scale_sigma: -1}" "distance_scale_sigma"
bad_scene APPEND "slip: {distance_scale_sigma: .nan}" "slip.distance_scale_sigma"
bad_scene APPEND "noise: {depth_sigma_m: -0.01}" "noise"
bad_scene APPEND "physics: {timestep_s: 0}" "timestep_s"
bad_scene APPEND "physics: {servo_stiffness_nm_per_rad: .inf}" "physics.servo_stiffness_nm_per_rad"
bad_scene APPEND "mission: {bogus: 1}" "bogus"
bad_scene APPEND "mission: {pregrip_views: -1}" "max_views"
bad_scene APPEND "mission: {believed_friction: 0}" "friction"
bad_scene APPEND "mission: {friction_safety: .inf}" "mission.friction_safety"
bad_scene APPEND "mission: {believed_mass_kg: -1}" "believed_mass_kg"
bad_scene APPEND "mission: {pregrip_views: many}" "mission.pregrip_views"
bad_scene APPEND "mission: {pregrip_repeat_above_m: .nan}" "mission.pregrip_repeat_above_m"
bad_scene APPEND "mission: {pregrip_repeat_above_deg: -2}" "repeat_above_deg"
poly() {  # vertices expected-text
  n=$((n + 1))
  local f=in/scene_$n.yaml
  printf 'name: poly\nobject:\n  shape: polyhedron\n  vertices_m: %s\n  position_m: [0.6, 0.0]\n' "$1" >"$f"
  for cmd in "plan-views --scene $f" "plan-grip --scene $f --faces all --from 0,0,0" \
    "mission --scene $f --out out/m" "trials --scene $f --runs 2 --out out/t"; do
    add scene-solid 2 "$2" "$cmd"
  done
}
poly "[[0,0,0],[0.1,0,0],[0,0.1,0]]" "object.vertices_m"
poly "[[0,0,0],[0.1,0,0],[0,0.1,0],[0.1,0.1,0]]" "spans no solid"
poly "[[0,0,0],[0,0,0.05],[0,0,0.1],[0,0,0.15]]" "spans no solid"
poly "[[0,0,0],[0.1,0,0],[0,0.1,0],[0.1,0,0]]" "repeats point"
poly "[[0,0,0],[0.1,0,0],[0,0.1,0],[0,0,1e-9]]" "spans no solid"
poly "[[0,0,0],[0.1,0,0],[0,0.1,0],[0,0,-0.1]]" "object.vertices_m"
poly "[[0,0,0],[0.1,0,0],[0,0.1,0],[0,0]]" "object.vertices_m"
poly "[[0,0,0],[0.1,0,0],[0,0.1,0],[0,0,1e9]]" "object.vertices_m"
poly "[[0,0,0],[0.1,0,0],[0,0.1,0],[0,0,.nan]]" "object.vertices_m"
many=$(awk 'BEGIN { printf "["; for (i = 0; i < 1000; i++) printf "%s[%.4f,%.4f,%.4f]", (i ? "," : ""), 0.1 * cos(i), 0.1 * sin(i), 0.0001 * i; printf "]" }')
poly "$many" "4 to 200 points"
prism() {  # prism-mapping expected-text
  n=$((n + 1))
  local f=in/scene_$n.yaml
  printf 'name: prism\nobject:\n  shape: prism\n  prism: %s\n  position_m: [0.6, 0.0]\n' "$1" >"$f"
  add scene-prism 2 "$2" "plan-views --scene $f"
  add scene-prism 2 "$2" "mission --scene $f --out out/m"
}
prism "{sides: 2, circumradius_m: 0.1, height_m: 0.1}" "object.prism.sides"
prism "{sides: 100000, circumradius_m: 0.1, height_m: 0.1}" "object.prism.sides"
prism "{sides: 6, circumradius_m: 0, height_m: 0.1}" "object.prism.circumradius_m"
prism "{sides: 6, circumradius_m: 0.1, height_m: -1}" "object.prism.height_m"
prism "{sides: 6, circumradius_m: .inf, height_m: 0.1}" "object.prism.circumradius_m"

# --- robots that are not trees or not physical -------------------------------------------------
u=0
bad_urdf() {  # sed-expression expected-text [physics-only]
  u=$((u + 1))
  local f=in/robot_$u.urdf
  sed -e "$1" "$urdf" >"$f"
  if cmp -s "$f" "$urdf"; then echo "make_cases: '$1' changed nothing in the URDF" >&2; exit 1; fi
  # plan-grip models no physics: a robot only the simulator refuses is its to plan for.
  [[ ${3:-} == physics-only ]] ||
    add urdf-value 2 "$2" "plan-grip --scene $scene --faces all --from 0,0,0 --robot $f"
  add urdf-value 2 "$2" "mission --scene $scene --robot $f --out out/m"
  add urdf-value 2 "$2" "trials --scene $scene --robot $f --runs 2 --out out/t"
}
bad_urdf '0,/lower="-1.5708" upper="1.5708"/s//lower="1.5708" upper="-1.5708"/' "must be below upper"
bad_urdf '0,/effort="20"/s//effort="-20"/' "effort and velocity"
bad_urdf 's|</robot>|<joint name="again" type="fixed"><parent link="left_track"/><child link="body"/></joint></robot>|' "two parents"
bad_urdf 's|</robot>|<link name="a"/><link name="b"/><joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint><joint name="ba" type="fixed"><parent link="b"/><child link="a"/></joint></robot>|' "its own ancestor"
bad_urdf 's|<collision><geometry><box size="0.390 0.420 0.170"/>|<collision><geometry><box size="0.390 -0.420 0.170"/>|' "collision box"
bad_urdf 's|<collision><origin xyz="0.05 0 0"/><geometry><box size="0.10 0.050 0.040"/>|<collision><origin xyz="0.05 0 0"/><geometry><box size="1e-9 1e-9 1e-9"/>|' "cannot model" physics-only
bad_urdf 's|depth_camera_optical|depth_cam|g' "depth_camera_optical"
bad_urdf 's|fr_hand_tip|fr_tip|g' "exactly two"
bad_urdf 's|name="base_link"|name="root"|g' "base_link"
bad_urdf '0,/lower="-1.5708"/s//lower="nan"/' "not a valid URDF"
bad_urdf 's|<robot name|<robot><robot name|' "not a valid URDF"

# --- sensor files with one bad value ------------------------------------------------------------
s=0
bad_sensor() {  # yaml expected-text
  s=$((s + 1))
  printf '%s\n' "$1" >"in/sensor_$s.yaml"
  add sensor-value 2 "$2" "plan-views --scene $scene --camera in/sensor_$s.yaml"
  # The same sensor named by a scene (relative to the scene's folder).
  printf '%s\nsensor: sensor_%s.yaml\n' "$(cat "$scene")" "$s" >"in/scene_with_sensor_$s.yaml"
  add sensor-value 2 "$2" "mission --scene in/scene_with_sensor_$s.yaml --out out/m"
}
bad_sensor "camera: {width_px: 0, height_px: 171, horizontal_fov_deg: 60, vertical_fov_deg: 45}" "width_px"
bad_sensor "camera: {width_px: 224, height_px: 1e9, horizontal_fov_deg: 60, vertical_fov_deg: 45}" "height_px"
bad_sensor "camera: {width_px: 224, height_px: 171, horizontal_fov_deg: 200, vertical_fov_deg: 45}" "horizontal_fov_deg"
bad_sensor "camera: {width_px: 224, height_px: 171, horizontal_fov_deg: .nan, vertical_fov_deg: 45}" "horizontal_fov_deg"
bad_sensor "camera: {width_px: 224, height_px: 171, fx_px: 200, fy_px: 200, cx_px: 1e9, cy_px: 85}" "principal point"
bad_sensor "camera: {width_px: 224, height_px: 171, fx_px: -200, fy_px: 200, cx_px: 112, cy_px: 85}" "camera.fx_px"
bad_sensor "camera: {width_px: 224, height_px: 171, horizontal_fov_deg: 60, vertical_fov_deg: 45}
depth_scale_m: 0" "depth_scale_m"
bad_sensor "camera: {width_px: 224, height_px: 171, horizontal_fov_deg: 60, vertical_fov_deg: 45}
noise: {linear: .inf}" "noise.linear"
bad_sensor "camera: {width_px: 224, height_px: 171, horizontal_fov_deg: 60, vertical_fov_deg: 45}
lens: fisheye" "lens"
bad_sensor "camera: [224, 171]" "camera"

# --- planes.json with one bad value ---------------------------------------------------------------
p=0
bad_planes() {  # json expected-text
  p=$((p + 1))
  printf '%s\n' "$1" >"in/planes_$p.json"
  add planes-value 2 "$2" "plan-grip --planes in/planes_$p.json --pose 0,0,0"
}
plane='{"normal": [0, 0, -1], "offset_m": 1, "centroid_m": [0, 0, 1], "area_m2": 0.01, "hull_m": [[0, 0, 1], [0.1, 0, 1], [0, 0.1, 1]]}'
bad_planes '{"planes": 3}' "planes"
bad_planes '[1, 2, 3]' "planes"
bad_planes "{\"planes\": [${plane/\[0, 0, -1\]/[0, 0, 0]}]}" "normal"
bad_planes "{\"planes\": [${plane/\[0, 0, -1\]/[0, \"x\", -1]}]}" "normal"
bad_planes "{\"planes\": [${plane/\"offset_m\": 1/\"offset_m\": 1e999}]}" "planes_"
bad_planes "{\"planes\": [${plane/\"area_m2\": 0.01/\"area_m2\": -1}]}" "area_m2"
bad_planes "{\"planes\": [${plane/\[0, 0, 1\], \"area_m2\"/[0, 0], \"area_m2\"}]}" "centroid_m"
bad_planes "{\"planes\": [${plane/\"hull_m\": \[\[0, 0, 1\], /\"hull_m\": [[0, 0], }]}" "hull_m"
sixty_five=$(for i in $(seq 1 65); do printf '%s%s' "$([[ $i == 1 ]] || echo ,)" "$plane"; done)
bad_planes "{\"planes\": [$sixty_five]}" "at most 64"

# --- runs.csv and series.json for trials merge ------------------------------------------------------
header="run,seed,terminal_state,success,false_carry,reached_grip_pose,width_error_mm,height_error_mm,observation_p_error_mm,observation_q_error_mm,grip_position_error_mm,lift_clearance_mm,squeeze_force_n,compute_ms,friction_margin_deg,centre_error_mm_front_O,centre_error_mm_front_P,centre_error_mm_front_Q,centre_error_mm_left_O,centre_error_mm_left_P,centre_error_mm_left_Q,centre_error_mm_right_O,centre_error_mm_right_P,centre_error_mm_right_Q,measured_mass_kg,lift_rise_mm,squeeze_line_offset_mm"
r=0
bad_rows() {  # row expected-text
  r=$((r + 1))
  mkdir -p "in/shard_$r"
  printf '%s\n%s\n' "$header" "$1" >"in/shard_$r/runs.csv"
  printf '{"link_faults": "", "over_link": false, "robot": "", "runs": 1, "scene": "%s", "scene_fnv1a": "0", "seed": 1, "shard": "0/1"}\n' "$scene" >"in/shard_$r/series.json"
  add runs-csv 2 "$2" "trials merge in/shard_$r --out out/merged"
}
good_row="0,1,carried,1,0,1,1,1,1,1,1,57,15,2,18.4,1,1,1,1,1,1,1,1,1,0.41,58.5,0.5"
bad_rows "${good_row/0,1,carried/-1,1,carried}" "run '-1'"
bad_rows "${good_row/carried,1/carried,yes}" "success 'yes'"
bad_rows "${good_row/carried/teleported}" "'teleported' is not a mission state"
bad_rows "${good_row/carried,1/no_contact,1}" "disagrees"
bad_rows "${good_row/,57,/,x57,}" "lift_clearance_mm"
bad_rows "${good_row/,18.4,/,wide,}" "friction_margin_deg"
bad_rows "${good_row/,0.41,/,heavy,}" "measured_mass_kg"
bad_rows "0,1,carried" "fields"
bad_rows "${good_row/0,1,carried/0,99999999999,carried}" "seed"
bad_rows "${good_row/0,1,carried/3,1,carried}" "not one of shard"
mkdir -p in/no_series
printf '%s\n%s\n' "$header" "$good_row" >in/no_series/runs.csv
add runs-csv 2 "series.json" "trials merge in/no_series --out out/merged"
add runs-csv 2 "series.json" "trials merge in/missing_dir --out out/merged"

# --- arguments -----------------------------------------------------------------------------------
add usage 2 "frobnicate" "frobnicate"
add usage 2 "--bogus" "--bogus"
add usage 2 "--bogus" "plan-views --scene $scene --bogus"
add usage 2 "scene" "plan-views"
add usage 2 "--out" "mission --scene $scene"
add usage 2 "--link" "mission --scene $scene --link /dev/null --out out/m"
add usage 2 "--faces" "plan-grip --scene $scene --from 0,0,0"
add usage 2 "--pose" "plan-grip --planes in/planes_1.json"
for pose in "1,2" "1,2,3,4" "x,0,0" "nan,0,0" "0,inf,0" "1e400,0,0" "0,0,1e9" ""; do
  add usage 2 "--from" "plan-grip --scene $scene --faces all --from '$pose'"
done
for faces in "bottom" "left,left" "" ","; do
  add usage 2 "--faces" "plan-grip --scene $scene --faces '$faces' --from 0,0,0"
done
for runs in 0 -1 1.5 x 99999999999; do
  add usage 2 "--runs" "trials --scene $scene --runs $runs --out out/t"
done
for seed in -1 x 4294967296 1e3; do
  add usage 2 "--seed" "trials --scene $scene --runs 1 --seed $seed --out out/t"
  add usage 2 "--seed" "mission --scene $scene --seed $seed --out out/m"
done
for k in nan inf -1 21 x; do
  add usage 2 "--slip-scale" "mission --scene $scene --slip-scale $k --out out/m"
  add usage 2 "--slip-scale" "trials --scene $scene --runs 1 --slip-scale $k --out out/t"
done
for shard in "2/2" "0/4/2" "0/4x" "-1/2" " 0/2" "0/0" "a/b" "1/1000001"; do
  add usage 2 "--shard" "trials --scene $scene --runs 2 --shard '$shard' --out out/t"
done
for faults in "drop=2" "drop=-1" "drop=nan" "bogus=1" "drop" "corrupt=0.1,corrupt=0.2x"; do
  add usage 2 "faults" "trials --scene $scene --runs 1 --over-link --link-faults '$faults' --out out/t"
done
add usage 2 "--over-link" "trials --scene $scene --runs 1 --link-faults drop=0.1 --out out/t"
for rate in nan inf -0.1 1.5 x; do
  add usage 2 "--drop-rate" "emulator --scene $scene --pty out/pty --drop-rate $rate"
  add usage 2 "--corrupt-rate" "emulator --scene $scene --pty out/pty --corrupt-rate $rate"
done
for latency in nan -1 1e9; do
  add usage 2 "--latency-ms" "emulator --scene $scene --pty out/pty --latency-ms $latency"
done
for v in nan inf 0 -1 2 x; do
  add usage 2 "--depth-scale" "detect in/depth.png --intrinsics 200,200,112,85 --depth-scale $v --out out/d"
done
for k in "1,2,3" "1,2,x,4" "0,200,112,85" "nan,200,112,85" "200,200,1e9,85" "200,200,112,-5" "200,200,112,85,1"; do
  add usage 2 "--intrinsics" "detect in/depth.png --intrinsics $k --out out/d"
done
add usage 2 "--camera" "detect in/depth.png --out out/d"
add usage 2 "depth.png: image is 224 x 171" "detect in/depth.png --camera $src/config/sensors/kinect_box.yaml --out out/d"
for t in nan 0.5 1.1 x; do
  add usage 2 "--tolerance" "eval-segcomp in --tolerance $t"
done
add usage 2 "no abw.test.N.range" "eval-segcomp in"
add usage 2 "missing_dir" "eval-segcomp in/missing_dir"
add usage 2 "fancy" "config dump --preset fancy"
add usage 2 "fancy" "detect in/depth.png --intrinsics 200,200,112,85 --preset fancy --out out/d"
add usage 2 "bad_detector.yaml" "detect in/depth.png --intrinsics 200,200,112,85 --detector in/bad_detector.yaml --out out/d"
for baud in 0 1234 -9600 x; do
  add usage 2 "baud" "mission --link /dev/null --baud $baud --out out/m"
done
add usage 2 "/dev/null" "mission --link /dev/null --out out/m"
add usage 2 "no_such_device" "mission --link in/no_such_device --out out/m"
add usage 2 "missing_dir" "trials --resume in/missing_dir"
add usage 2 "excludes" "trials --scene $scene --runs 1 --out out/t --resume in/x"
printf 'cell_size_px: 0\n' >in/bad_detector.yaml
# An output that cannot be written: a file where the directory must be.
: >in/a_file
add output 2 "a_file" "mission --scene $scene --out in/a_file/m"
add output 2 "a_file" "trials --scene $scene --runs 2 --out in/a_file/t"
add output 2 "a_file" "plan-views --scene $scene --json in/a_file/v.json"

# --- statuses, not errors: a plan that cannot be made exits 1 and says why -----------------------
add status 1 "wider than the hands' span" "plan-grip --scene $src/config/scenes/too_wide_box.yaml --faces all --from 0,0,0"
add status 1 "grip_unreachable" "mission --scene $src/config/scenes/too_wide_box.yaml --out out/too_wide"
add status 1 "no_grippable_pair" "mission --scene $src/config/scenes/triangle_prism.yaml --out out/triangle"
add status 1 "left out" "plan-grip --scene $scene --faces front,top --from 0,0,0"
printf 'make_cases: %s cases in %s\n' "$(wc -l <"$cases")" "$out/$cases" >&2
