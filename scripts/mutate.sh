#!/usr/bin/env bash
# A mutation check, run by hand (not in CI; about a minute a mutation): plants each listed
# bug in the source, rebuilds the tests it names, runs them, and prints whether a test caught
# it. The source is restored after each mutation, however the run ends.
# Usage: scripts/mutate.sh [BUILD_DIR [PATTERN]]   (default build; configure it first: make build)
# PATTERN, when given, runs only the mutations whose description contains it (grep -E).
# Exits 1 when a mutation is not caught or not planted.
set -uo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
pattern=${2:-}
export PLANEGRIP_DATA_DIR=${PLANEGRIP_DATA_DIR:-$(cd .. && pwd)/shared/data}

# file @ exact text @ replacement @ test target @ gtest filter @ what the bug is
mutations=(
  'src/sim/grip_physics.cpp@o.force_n[side] > 0.0 ? 0@o.force_n[side] >= 0.0 ? 0@sim_test@HeldJudge.*@judge: a hand losing contact never detected'
  'src/sim/grip_physics.cpp@Num(object.friction)@Num(1.2 * object.friction)@sim_test@GripPhysics.*@physics: the object'\''s friction 20 % higher'
  'src/sim/grip_physics.cpp@o.along > 0.0 && o.along < 1.0@o.along > 0.0 || o.along < 1.0@sim_test@HeldJudge.*@judge: between the hands with || for &&'
  'src/sim/grip_physics.cpp@const bool clear = o.clearance_m >= config_.clearance_m;@const bool clear = o.clearance_m >= 0.9 * config_.clearance_m;@sim_test@HeldJudge.*@judge: the clearance 10 % lower'
  'src/planning/observation_planner.cpp@std::sin(theta_h + phi) / std::sin(theta_h)@std::sin(theta_h - phi) / std::sin(theta_h)@planning_test@*@planning: Eq. (5) with the wrong sign'
  'src/mission/grip_controller.cpp@push - baseline > motion_.config.contact_force_n@push - baseline > 2.0 * motion_.config.contact_force_n@mission_test@GripController.*@mission: contact at twice the force'
  'src/mission/grip_controller.cpp@return std::abs(f.z()) > config_.friction_coefficient@return std::abs(f.z()) > 2.0 * config_.friction_coefficient@mission_test@GripController.*@mission: the friction limit twice the belief'
  'src/link/frame.cpp@if (Crc32(raw_, n - 4) != GetU32(raw_ + n - 4)) {@if (Crc32(raw_, n - 4) != GetU32(raw_ + n - 4) && raw_[0] != 0x10) {@link_test@*@link: setpoints accepted with a bad CRC'
  'src/controller/controller.cpp@now_ms - last_frame_ms_ > config_.watchdog_ms@now_ms - last_frame_ms_ > 2 * config_.watchdog_ms@controller_test@*@controller: the watchdog twice as slow'
  'src/kinematics/robot_model.cpp@within = within && limited == q[j];@within = true;@kinematics_test@ClampToLimits.*@kinematics: clamping never reported'
  'src/perception/plane_detector.cpp@return d <= config_.merge_distance_sigmas * Sigma(cell.depth);@return d <= 1.2 * config_.merge_distance_sigmas * Sigma(cell.depth);@perception_test@MergeTolerance.*:PlaneDetector.*@detector: region-merge distance 20 % wider'
  'src/perception/plane_detector.cpp@if (a.normal.dot(b.normal) < cos_tolerance_) return false;@if (a.normal.dot(b.normal) > cos_tolerance_) return false;@perception_test@MergeTolerance.*:PlaneDetector.*@detector: region-merge angle test inverted'
  'src/perception/plane_detector.cpp@const double limit = config_.merge_distance_sigmas * Sigma(cell.depth);@const double limit = 1.2 * config_.merge_distance_sigmas * Sigma(cell.depth);@perception_test@MergeTolerance.*:PlaneDetector.*@detector: growing distance 20 % wider'
  'src/perception/plane_detector.cpp@V2d w = 3.0 * load(kSigma, i)@V2d w = 3.6 * load(kSigma, i)@perception_test@MergeTolerance.*:PlaneDetector.*@detector: cell angle widening 20 % wider'
  'src/perception/plane_detector.cpp@config_.merge_distance_sigmas * std::min(Sigma(depth), std::max(fa.rms_m, fb.rms_m));@1.2 * config_.merge_distance_sigmas * std::min(Sigma(depth), std::max(fa.rms_m, fb.rms_m));@perception_test@MergeTolerance.*:PlaneDetector.*@detector: final plane-merge distance 20 % wider'
  'src/perception/plane_detector.cpp@fa.plane.normal.dot(fb.plane.normal) < cos_tolerance_) continue;@fa.plane.normal.dot(fb.plane.normal) < std::cos(1.2 * config_.normal_tolerance_rad)) continue;@perception_test@MergeTolerance.*:PlaneDetector.*@detector: final plane-merge angle 20 % wider'
  'src/mapping/plane_map.cpp@> config_.offset_tolerance_m ||\n          std::abs(p.plane.SignedDistance(q.centroid_W)) > config_.offset_tolerance_m)@> 1.2 * config_.offset_tolerance_m ||\n          std::abs(p.plane.SignedDistance(q.centroid_W)) > 1.2 * config_.offset_tolerance_m)@mapping_test@*@mapping: fusion offset tolerance 20 % wider'
  'src/mapping/plane_map.cpp@const double cos_tolerance = std::cos(config_.normal_tolerance_rad);@const double cos_tolerance = std::cos(1.2 * config_.normal_tolerance_rad);@mapping_test@*@mapping: fusion angle tolerance 20 % wider'
  'src/core/polygon.cpp@twice_area += a.x() * b.y() - b.x() * a.y();@twice_area += a.x() * b.y() + b.x() * a.y();@core_test@*@core: polygon area with a wrong sign'
  'src/sensor/organized_cloud.cpp@xs[i] = (static_cast<float>(u) - cx) * inv_fx * z;@xs[i] = (static_cast<float>(u) + 0.5f - cx) * inv_fx * z;@sensor_test@*@sensor: back-projection half a pixel off'
  'src/io/yaml_section.hpp@      if (!std::isfinite(value)) {@      if (std::isnan(value)) {@io_test@*@io: an infinite YAML number accepted'
  'src/hw/link_robot.cpp@        last_telemetry_ = Clock::now();\n        telemetry_arrived_@        telemetry_arrived_@link_cli_test@MissionOverTheLink.CarriesThePaperBoxThroughTheProtocol@hw: telemetry never refreshes the link'\''s heartbeat'
  'apps/planegrip/main.cpp@return code == 0 ? 0 : 2;@return code;@app_test@*@app: usage errors exit with the parser'\''s code'
)

restore=""
trap '[[ -n $restore ]] && cp "$restore.orig" "$restore" && rm -f "$restore.orig"' EXIT
caught=0
total=0
for m in "${mutations[@]}"; do
  IFS='@' read -r file from to target filter what <<<"$m"
  [[ -n $pattern ]] && ! grep -qE -- "$pattern" <<<"$what" && continue
  from=$(printf '%b' "$from") to=$(printf '%b' "$to")
  total=$((total + 1))
  if ! python3 -c 'import sys; sys.exit(sys.argv[2] not in open(sys.argv[1]).read())' "$file" "$from"; then
    printf '%-55s NOT PLANTED (text not found in %s)\n' "$what" "$file"
    continue
  fi
  cp "$file" "$file.orig"
  restore=$file
  python3 - "$file" "$from" "$to" <<'PY'
import sys
path, old, new = sys.argv[1:4]
text = open(path).read()
open(path, "w").write(text.replace(old, new, 1))
PY
  if ! cmake --build "$build" --target "$target" planegrip -j "$(nproc)" >/tmp/mutate-build.log 2>&1; then
    printf '%-55s caught by the build\n' "$what"
    caught=$((caught + 1))
  else
    failed=$("$build/tests/$target" --gtest_filter="$filter" 2>&1 | sed -n 's/^\[  FAILED  \] \([A-Za-z0-9_]*\.[A-Za-z0-9_]*\).*/\1/p' | sort -u | head -3 | tr '\n' ' ')
    if [[ -n $failed ]]; then
      printf '%-55s caught: %s\n' "$what" "$failed"
      caught=$((caught + 1))
    else
      printf '%-55s NOT CAUGHT\n' "$what"
    fi
  fi
  cp "$file.orig" "$file" && rm -f "$file.orig"
  restore=""
done
cmake --build "$build" -j "$(nproc)" >/dev/null 2>&1
echo "mutate: ${caught} of ${total} mutations caught"
[[ $caught -eq $total ]]
