#!/usr/bin/env bash
# The suite's own mutation check, run by hand (make mutate; not in CI: about half a minute a
# mutation). It plants each listed bug in the source, one at a time, rebuilds the test it
# names and the program, runs that test, and says whether the suite caught it. Honest by
# construction:
#   - every mutation's text must be in its file exactly once, or the run fails at once,
#     naming it (a stale list is an error, not a silent pass);
#   - the unmutated build and every listed test must be green first;
#   - "caught" is a failing test, or a compile error in the mutated file itself; a build
#     that fails anywhere else is an error of the run, not a catch;
#   - mutations that cannot be caught because they change no behaviour are listed as
#     equivalent, with why, and not counted.
# The source is restored after each mutation, however the run ends. Run it on a checkout
# you are not editing (it writes to the source files while it runs).
# Usage: scripts/mutate.sh [BUILD_DIR [PATTERN]]   (default build-mutate, configured here)
# PATTERN runs only the mutations whose description matches it (grep -E).
# Prints caught / total; exits 1 on any survivor, a missing text or a red suite.
set -uo pipefail
cd "$(dirname "$0")/.."
build=${1:-build-mutate}
pattern=${2:-}
export PLANEGRIP_DATA_DIR=${PLANEGRIP_DATA_DIR:-$(cd .. && pwd)/shared/data}

# file @ exact text @ replacement @ test target @ gtest filter @ what the bug is
# (\n in a text is a newline; a replacement may be empty)
mutations=(
  # mission: the grip controller, the mission, trials' records
  'src/mission/grip_controller.cpp@push - baseline > motion_.config.contact_force_n@push - baseline > 2.0 * motion_.config.contact_force_n@mission_test@GripController.*@mission: contact at twice the force'
  'src/mission/grip_controller.cpp@return std::abs(f.z()) > config_.friction_coefficient@return std::abs(f.z()) > 2.0 * config_.friction_coefficient@mission_test@GripController.*@mission: the friction limit twice the belief'
  'src/mission/grip_controller.cpp@lasting(load < config_.drop_fraction * out_.lift_load_n@lasting(load < 3.0 * config_.drop_fraction * out_.lift_load_n@mission_test@GripController.*@mission: the drop at 75 % of the lifted load'
  'src/mission/grip_controller.cpp@size_t starting = window;@size_t starting = 0;@mission_test@GripController.*@mission: the contact window from the first cycle'
  'src/mission/grip_controller.cpp@&slipping_s_[side]@&slipping_s_[0]@mission_test@GripController.*@mission: one slip timer for both hands'
  'src/mission/grip_controller.cpp@for (int side = 0; side < 2; ++side) load += Force(side, state).z();@for (int side = 0; side < 2; ++side) load += std::abs(Force(side, state).z());@mission_test@GripController.*@mission: the lift load sums sizes, not signs'
  'src/mission/grip_controller.cpp@lasting(push < config_.lost_push_fraction@lasting(push < 0.8 * config_.lost_push_fraction@mission_test@GripController.*@mission: a lost push at 80 % of its threshold'
  'src/mission/mission.cpp@if (stop == RobotStop::kNone && !camera_fault_.empty()) {@if (false) {@mission_test@RunMission.ACamera*@mission: a lost camera not a named end'
  'src/mission/grip_controller.cpp@if (rise < config_.min_rise_fraction * motion_.lift_m) {@if (rise < 0.5 * config_.min_rise_fraction * motion_.lift_m) {@mission_test@GripController.*@mission: a lift proven by half the rise it needs'
  'src/mission/grip_controller.cpp@if (saturated >= config_.saturated_fraction) {@if (false) {@mission_test@GripController.*@mission: too heavy never told from not lifted'
  'src/mission/mission.cpp@Fail(MissionState::kTooHeavy, message);@Fail(MissionState::kObjectSlipped, message);@mission_test@RunMission.ABoxTooHeavyForTheArms*@mission: too heavy reported as slipped'
  'src/planning/grip_planner.cpp@(views - mid).dot(t) <= 0.0;@(views - mid).dot(t) >= 0.0;@mission_test@RunMission.ALowFriction*@planning: the shallower centre estimate taken'
  'src/mission/trials.cpp@r.false_carry = report.state == MissionState::kCarried && !truth.carried;@r.false_carry = false;@mission_test@MakeTrialRecord.*@trials: false carries never counted'
  'src/mission/grip_controller.cpp@return NeededSqueeze() > 1.05 * SensedSqueeze(robot_->ReadArms());@return false;@mission_test@GripController.*@s17 mission: the measured weight never squeezed for'
  'src/mission/grip_controller.cpp@factor = std::max(factor, config_.resqueeze_factor);@factor = factor;@mission_test@GripController.*@s17 mission: a slip answered by no harder squeeze'
  'src/mission/grip_controller.cpp@if (out_.resqueezes >= config_.max_resqueezes) {@if (false) {@mission_test@GripController.*@s17 mission: squeezing harder without end'
  'src/trials/series.cpp@if (stop || !result.failure.empty() || next >= runs.size()) return;@if (!result.failure.empty() || next >= runs.size()) return;@trials_test@RunPool.*@s18 trials: a signal does not stop the pool'
  'src/trials/series.cpp@for (auto at = finished.find(result.kept); at != finished.end();@for (auto at = finished.begin(); at != finished.end();@trials_test@RunPool.*@s18 trials: runs kept in the order they end, not the order of the runs'
  'include/planegrip/mission/grip_controller.hpp@double lift_friction_margin = 1.2;@double lift_friction_margin = 1.0;@mission_test@GripController.ALiftNear*:RunMission.ABoxTooHeavyForItsBelief*@s18 mission: a lift at the limit of friction taken for proven'
  'src/sim/grip_physics.cpp@  if (object.shape != ObjectShape::kBox) {@  if (false) {@sim_test@GripPhysics.APrismAtRest*@s18 sim: a prism on the mesh's few floor contacts (it sinks and creeps)'
  'include/planegrip/perception/plane_detector.hpp@double split_rms_sigmas = 0.7;@double split_rms_sigmas = 1.0;@mission_test@RunMission.ADecagonSide*@s18 perception: a decagon side merged with its neighbour at 0.96 sigma left whole'
  'src/mission/grip_controller.cpp@if (predicted > limit) {@if (false) {@mission_test@GripController.*@s17 mission: a harder squeeze past the effort limit'
  'src/mission/mission.cpp@if (report_.grip.status == planning::GripStatus::kOk || k >= further.max_views) break;@if (report_.grip.status == planning::GripStatus::kOk || report_.grip.status == planning::GripStatus::kNoFeasiblePose || k >= further.max_views) break;@mission_test@RunMission.ABoxTurned40Deg*:RunMission.ANarrowBoxWhose*@s17 mission: an unreachable pair ends the looking'
  'src/mission/trials.cpp@r.measured_mass_kg = m.measured_mass_kg;@r.measured_mass_kg = 0.0;@mission_test@MakeTrialRecord.*@s17 trials: the measured mass not recorded'
  'src/sim/grip_physics.cpp@const bool upright = o.tilt_rad <= config_.max_tilt_rad;@const bool upright = o.tilt_rad <= 1.2 * config_.max_tilt_rad;@sim_test@HeldJudge.*@s17 judge: the tilt limit 20 % higher'
  'src/perception/detector/regions.cpp@best_pooled > frame.config.split_gain * whole.mean_square) {@best_pooled > 0.1 * whole.mean_square) {@perception_test@PlaneDetector.FacesMeetingInACrease*@s17 detector: creases never cut'
  # link: framing, messages, the host
  'src/link/frame.cpp@if (Crc32(raw_, n - 4) != GetU32(raw_ + n - 4)) {@if (Crc32(raw_, n - 4) != GetU32(raw_ + n - 4) && raw_[0] != 0x10) {@link_test@*@link: setpoints accepted with a bad CRC'
  'src/link/frame.cpp@static_cast<size_t>(expected) != n - 6@static_cast<size_t>(expected) < n - 6@link_test@*@link: the decoder takes a body shorter than its type'\''s'
  'src/link/messages.cpp@if (n != kMoveLength) return false;@if (n < kMoveLength) return false;@link_test@*@link: a MOVE body too long decoded'
  'src/hw/link_robot.cpp@ack.seq == pending_seq_ && ack.type == pending_type_@ack.type == pending_type_@hw_test@LinkRobot.*@link: the host takes an ACK for another seq'
  'src/hw/link_robot.cpp@ack.seq == pending_seq_ && ack.type == pending_type_@ack.seq == pending_seq_@hw_test@LinkRobot.*@link: the host takes an ACK of another type'
  'src/hw/link_robot.cpp@(h.version != link::kProtocolVersion || h.hello_seq == pending_seq_)@true@hw_test@LinkRobot.*@link: any HELLO_ACK taken'
  'src/hw/link_robot.cpp@pending_seq_ = ++command_seq_;@pending_seq_ = seq_++;@hw_test@LinkRobot.*@link: commands share the setpoints'\'' counter'
  'src/hw/link_robot.cpp@if (step_ms == 0 || step_ms >@if (step_ms >@hw_test@LinkRobot.*@link: a clock that stands still believed'
  'src/hw/link_robot.cpp@if (std::abs(e) > config_.plausible_effort_nm) {@if (std::abs(e) > 2.0 * config_.plausible_effort_nm) {@hw_test@LinkRobot.*@link: efforts believed to twice their bound'
  'src/hw/link_robot.cpp@    if (*broken) return image;\n@@hw_test@SocketCamera.*@link: a failed camera waited for again'
  'src/hw/link_robot.cpp@now - last_setpoint_ >= period - period / 5@now - last_setpoint_ >= period@hw_test@LinkRobot.Setpoints*@link: the heartbeat skips a cycle'
  'src/hw/link_robot.cpp@        last_telemetry_ = Clock::now();\n        telemetry_arrived_@        telemetry_arrived_@link_cli_test@MissionOverTheLink.CarriesThePaperBoxThroughTheProtocol@link: telemetry never refreshes the heartbeat'
  # controller
  'src/controller/controller.cpp@now_ms - last_frame_ms_ > config_.watchdog_ms@now_ms - last_frame_ms_ > 2 * config_.watchdog_ms@controller_test@*@controller: the watchdog twice as slow'
  'src/controller/controller.cpp@now_ms - last_frame_ms_ > config_.watchdog_ms@static_cast<int64_t>(now_ms) - static_cast<int64_t>(last_frame_ms_) > config_.watchdog_ms@controller_test@*@controller: the watchdog breaks at the clock'\''s wrap'
  'src/controller/controller.cpp@if (acked_any_ && frame.seq == acked_seq_ && frame.type == acked_type_) {@if (acked_any_ && frame.seq == acked_seq_) {@controller_test@*@controller: a resend by its seq alone'
  'src/controller/controller.cpp@    acked_any_ = false;\n    link::HelloAck reply;@    link::HelloAck reply;@controller_test@*@controller: HELLO keeps the last connection'\''s command'
  'src/controller/controller.cpp@within(move.distance_um, config_.max_move_distance_um) && @@controller_test@*@controller: a MOVE of any distance'
  'src/controller/controller.cpp@ && move.speed_mm_s > 0 &&@ &&@controller_test@*@controller: a MOVE at speed 0'
  'src/controller/controller.cpp@wanted_forward_ = static_cast<int16_t>(v < -max_v ? -max_v : v > max_v ? max_v : v);@wanted_forward_ = static_cast<int16_t>(v);@controller_test@*@controller: setpoint speed unclamped'
  'src/controller/controller.cpp@static_cast<int32_t>(accel * dt_ms / 1000)@static_cast<int32_t>(accel * dt_ms / 100)@controller_test@*@controller: ten times the acceleration limit'
  'src/controller/controller.cpp@  if (moving_) move_done_ = move_id_;@@controller_test@*@controller: a stopped move never reported done'
  'src/controller/controller.cpp@  if (!have_targets_) {@  if (true) {@controller_test@*@controller: a stop lets a gripped object fall (joints held where they are)'
  'src/controller/controller.cpp@  if (dt_ms > 100) dt_ms = 100;\n@@controller_test@*@controller: after a stall the tracks jump to speed'
  # console
  'apps/planegrip/console.cpp@if (a.size() != b.size()) return false;@if (a.size() > b.size()) return false;@console_test@Console.ATokenOneCharacter*@console: a token'\''s prefix accepted'
  'apps/planegrip/console.cpp@        if (status_ == "running") return Reply(409, {{"error", "a mission is running"}});\n@@console_test@Console.ThePreviewIsRefused*@console: the preview while a mission runs'
  'src/net/http.cpp@if (content_length > limits.max_body_bytes) {@if (content_length >= limits.max_body_bytes) {@console_test@Console.ACommandBodyOfExactly*@console: the body limit off by one'
  'apps/planegrip/console.cpp@    *status = 401;\n    return "a command needs@    *status = 0;\n    return "";\n    return "a command needs@console_test@Console.ACommandFromAnotherOrigin*@console: a command with the cookie only'
  'apps/planegrip/console.cpp@if (content_type.substr(0, content_type.find('\'';'\'')) != "application/json") {@if (false) {@console_test@Console.ACommandFromAnotherOrigin*@console: a text/plain command taken'
  'apps/planegrip/console.cpp@if (origin != nullptr && (host == nullptr@if (false && origin != nullptr && (host == nullptr@console_test@Console.ACommandFromAnotherOrigin*@console: a foreign Origin taken'
  'apps/planegrip/console.cpp@*site != "same-origin" && *site != "none"@*site == "cross-site"@console_test@Console.ACommandFromAnotherOrigin*@console: Sec-Fetch-Site same-site taken'
  'apps/planegrip/console.cpp@if (host == nullptr || !HostAllowed(*host)) {@if (host == nullptr) {@console_test@Console.AForeignHost*@console: any Host served'
  'apps/planegrip/console.cpp@    if (!running) status_ = "stopped";\n@@console_test@Console.AnEmergencyStopWhileIdle*@console: E-STOP while idle not latched'
  'apps/planegrip/console.cpp@if (std::regex_match(name, m, kRun)) runs_ = std::max(runs_, std::stoi(m[1]));@@console_test@Console.ARestartNever*@console: a restart reuses run-1'
  'apps/planegrip/console.cpp@const bool reset = run != runs_;@const bool reset = false;@console_test@Console.EventsArePolled*@console: a polling page never told of a new run'
  'apps/planegrip/console.cpp@if (path != "/api/estop" && !HoldsControl(request) && control_) {@if (false) {@console_test@Console.TheControlLock*@console: no control lock'
  'src/net/http_server.cpp@const bool urgent = urgent_ && urgent_(request);@const bool urgent = false;@net_test@HttpServer.AnUrgent*@net: E-STOP waits behind slow requests'
  'src/net/http_server.cpp@if (connections_.size() >= max_connections_ && !MakeRoom()) {@if (connections_.size() >= max_connections_) {@net_test@HttpServer.AtTheConnectionLimit*@net: a full server refuses the new connection'
  'src/net/http_server.cpp@        if (now > c->deadline) late.push_back(id);@        if (false) late.push_back(id);@net_test@HttpServer.AHalfSent*@net: a half-sent request held for ever'
  'src/sim/emulator.cpp@    if (MoveActive()) robot_->CutLastMoveShort(OdometryDuringMove());\n    move_end_s_ = 0.0;@    move_end_s_ = 0.0;@sim_test@Emulator.*@emulator: a stopped move ends at its planned end'
  # trials
  'src/trials/series.cpp@std::to_string(series.slip_scale), std::to_string(first.slip_scale)@std::to_string(series.slip_scale), std::to_string(series.slip_scale)@app_test@PlanegripTrials.MergeRefuses*@trials: merge compares a slip scale with itself'
  'src/io/trial_io.cpp@if (r.false_carry && (!carried || r.success)) {@if (r.false_carry && (!carried || r.reached_grip_pose)) {@mission_test@RunsCsv.*@trials: false_carry checked against the wrong field'
  'apps/planegrip/commands.cpp@if (io::DropTornLastRow(runs_csv)) {@if (false) {@app_test@PlanegripTrials.ATornLastRow*@trials: a torn last row kept'
  'apps/planegrip/commands.cpp@if (flock(fd_, LOCK_EX | LOCK_NB) != 0) {@if (false) {@app_test@PlanegripTrials.ASecondTrials*@trials: no lock on --out'
  # perception, mapping, planning
  'src/perception/detector/regions.cpp@return d <= frame.config.merge_distance_sigmas * frame.Sigma(cell.depth);@return d <= 1.2 * frame.config.merge_distance_sigmas * frame.Sigma(cell.depth);@perception_test@MergeTolerance.*:PlaneDetector.*@detector: region-merge distance 20 % wider'
  'src/perception/detector/regions.cpp@if (a.normal.dot(b.normal) < cos_tolerance) return false;@if (a.normal.dot(b.normal) > cos_tolerance) return false;@perception_test@MergeTolerance.*:PlaneDetector.*@detector: region-merge angle test inverted'
  'src/perception/detector/regions.cpp@const double limit = frame.config.merge_distance_sigmas * frame.Sigma(cell.depth);@const double limit = 1.2 * frame.config.merge_distance_sigmas * frame.Sigma(cell.depth);@perception_test@MergeTolerance.*:PlaneDetector.*@detector: growing distance 20 % wider'
  'src/perception/detector/cells.cpp@V2d w = 3.0 * load(kSigma, i)@V2d w = 3.6 * load(kSigma, i)@perception_test@MergeTolerance.*:PlaneDetector.*@detector: cell angle widening 20 % wider'
  'src/perception/detector/finish.cpp@const double limit = frame.config.merge_distance_sigmas *@const double limit = 1.2 * frame.config.merge_distance_sigmas *@perception_test@MergeTolerance.*:PlaneDetector.*@detector: final plane-merge distance 20 % wider'
  'src/perception/detector/finish.cpp@fa.plane.normal.dot(fb.plane.normal) < cos_tolerance) continue;@fa.plane.normal.dot(fb.plane.normal) < std::cos(1.2 * frame.config.normal_tolerance_rad)) continue;@perception_test@MergeTolerance.*:PlaneDetector.*@detector: final plane-merge angle 20 % wider'
  'src/perception/object_estimator.cpp@ClipToHalfPlane(poly, n, n.dot(q) + margin)@ClipToHalfPlane(poly, n, n.dot(q) - margin)@perception_test@BoundFootprint.*@perception: the footprint bound clipped inside its margin'
  'src/mapping/plane_registration.cpp@if (lambda * config.max_std_m * config.max_std_m < 1.0) {@if (lambda * config.max_std_m < 1.0) {@mapping_test@*@mapping: a direction fixed by the wrong information test'
  'src/mapping/plane_map.cpp@> config_.offset_tolerance_m ||\n          std::abs(p.plane.SignedDistance(q.centroid_W)) > config_.offset_tolerance_m)@> 1.2 * config_.offset_tolerance_m ||\n          std::abs(p.plane.SignedDistance(q.centroid_W)) > 1.2 * config_.offset_tolerance_m)@mapping_test@*@mapping: fusion offset tolerance 20 % wider'
  'src/mapping/plane_map.cpp@const double cos_tolerance = std::cos(config_.normal_tolerance_rad);@const double cos_tolerance = std::cos(1.2 * config_.normal_tolerance_rad);@mapping_test@*@mapping: fusion angle tolerance 20 % wider'
  'src/planning/observation_planner.cpp@std::sin(theta_h + phi) / std::sin(theta_h)@std::sin(theta_h - phi) / std::sin(theta_h)@planning_test@*@planning: Eq. (5) with the wrong sign'
  'src/planning/observation_planner.cpp@robot_dir.x() >= 0.0 ? 1.0 : -1.0;@robot_dir.x() >= 0.0 ? -1.0 : 1.0;@planning_test@PlanFurtherView.*@planning: the further view turns away from the robot'
  'src/planning/grip_planner.cpp@config.squeeze_weight_m_per_n * friction.squeeze_n +@config.margin_weight_m_per_rad * friction.squeeze_n +@planning_test@PlanGrip.*@planning: the squeeze weighted by the margin'\''s weight'
  # sim, kinematics, core, sensor, io, the program
  'src/sim/grip_physics.cpp@o.force_n[side] > 0.0 ? 0@o.force_n[side] >= 0.0 ? 0@sim_test@HeldJudge.*@judge: a hand losing contact never detected'
  'src/sim/grip_physics.cpp@Num(object.friction)@Num(1.2 * object.friction)@sim_test@GripPhysics.*@physics: the object'\''s friction 20 % higher'
  'src/sim/grip_physics.cpp@o.along > 0.0 && o.along < 1.0@o.along > 0.0 || o.along < 1.0@sim_test@HeldJudge.*@judge: between the hands with || for &&'
  'src/sim/grip_physics.cpp@const bool clear = o.clearance_m >= config_.clearance_m;@const bool clear = o.clearance_m >= 0.9 * config_.clearance_m;@sim_test@HeldJudge.*@judge: the clearance 10 % lower'
  'src/kinematics/robot_model.cpp@within = within && limited == q[j];@within = true;@kinematics_test@ClampToLimits.*@kinematics: clamping never reported'
  'src/core/polygon.cpp@twice_area += a.x() * b.y() - b.x() * a.y();@twice_area += a.x() * b.y() + b.x() * a.y();@core_test@*@core: polygon area with a wrong sign'
  'src/sensor/organized_cloud.cpp@xs[i] = (static_cast<float>(u) - cx) * inv_fx * z;@xs[i] = (static_cast<float>(u) + 0.5f - cx) * inv_fx * z;@sensor_test@*@sensor: back-projection half a pixel off'
  'src/io/yaml_section.hpp@      if (!std::isfinite(value)) {@      if (std::isnan(value)) {@io_test@*@io: an infinite YAML number accepted'
  'src/io/pcd_reader.cpp@if (!std::isfinite(cloud.x[i]) || !std::isfinite(cloud.y[i]) || !std::isfinite(cloud.z[i])) {@if (!std::isfinite(cloud.z[i])) {@io_test@ReadOrganizedPcd.*@io: a PCD point checked by z alone'
  'apps/planegrip/main.cpp@return code == 0 ? 0 : 2;@return code;@app_test@*@app: usage errors exit with the parser'\''s code'
)

# Changes that do not change behaviour, so no test can catch them: listed, not run.
# file @ text @ why
equivalent=(
  'apps/planegrip/console.cpp@estop_ = false; (in /api/reset)@/api/start clears estop_ before any mission reads it, and nothing else reads it while idle: removing it changes nothing a request can see'
)

say() { printf '%-60s %s\n' "$1" "$2"; }
count_in() {
  python3 -c 'import sys; print(open(sys.argv[1]).read().count(sys.argv[2]))' "$1" "$2"
}

# 1. Every text where it should be, once.
missing=0
for m in "${mutations[@]}"; do
  IFS='@' read -r file from to target filter what <<<"$m"
  from=$(printf '%b' "$from")
  n=$(count_in "$file" "$from" 2>/dev/null || echo 0)
  if [[ $n != 1 ]]; then
    say "$what" "STALE: its text is in $file $n times, not once"
    missing=$((missing + 1))
  fi
done
if [[ $missing -gt 0 ]]; then
  echo "mutate: $missing mutations do not find their text; mend the list first"
  exit 1
fi

# 2. The unmutated build and every listed test, green.
if [[ ! -f $build/CMakeCache.txt ]]; then
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null || exit 1
fi
if ! cmake --build "$build" -j "$(nproc)" >/tmp/mutate-build.log 2>&1; then
  echo "mutate: the unmutated build fails (/tmp/mutate-build.log)"
  exit 1
fi
declare -A checked
for m in "${mutations[@]}"; do
  IFS='@' read -r file from to target filter what <<<"$m"
  [[ -n $pattern ]] && ! grep -qE -- "$pattern" <<<"$what" && continue
  [[ -n ${checked["$target@$filter"]:-} ]] && continue
  checked["$target@$filter"]=1
  if ! "$build/tests/$target" --gtest_filter="$filter" >/tmp/mutate-green.log 2>&1; then
    echo "mutate: $target --gtest_filter=$filter fails unmutated (/tmp/mutate-green.log)"
    exit 1
  fi
done
echo "mutate: the unmutated build and its tests are green"

# 3. Each mutation, planted alone.
restore=""
trap '[[ -n $restore ]] && cp "$restore.orig" "$restore" && rm -f "$restore.orig"' EXIT
caught=0
total=0
errors=0
for m in "${mutations[@]}"; do
  IFS='@' read -r file from to target filter what <<<"$m"
  [[ -n $pattern ]] && ! grep -qE -- "$pattern" <<<"$what" && continue
  from=$(printf '%b' "$from") to=$(printf '%b' "$to")
  total=$((total + 1))
  cp "$file" "$file.orig"
  restore=$file
  python3 - "$file" "$from" "$to" <<'PY'
import sys
path, old, new = sys.argv[1:4]
text = open(path).read()
open(path, "w").write(text.replace(old, new, 1))
PY
  if ! cmake --build "$build" --target "$target" planegrip -j "$(nproc)" >/tmp/mutate-build.log 2>&1; then
    if grep -qE "$(basename "$file"):[0-9]+:[0-9]+: error" /tmp/mutate-build.log; then
      say "$what" "caught by the compiler"
      caught=$((caught + 1))
    else
      say "$what" "ERROR: the build failed elsewhere (/tmp/mutate-build.log)"
      errors=$((errors + 1))
    fi
  else
    log=$("$build/tests/$target" --gtest_filter="$filter" 2>&1)
    status=$?
    failed=$(sed -n 's/^\[  FAILED  \] \([A-Za-z0-9_]*\.[A-Za-z0-9_]*\).*/\1/p' <<<"$log" | sort -u | head -3 | tr '\n' ' ')
    if [[ $status -ne 0 ]]; then
      say "$what" "caught: ${failed:-the test crashed (exit $status)}"
      caught=$((caught + 1))
    else
      say "$what" "NOT CAUGHT"
    fi
  fi
  cp "$file.orig" "$file" && rm -f "$file.orig"
  restore=""
done
cmake --build "$build" -j "$(nproc)" >/dev/null 2>&1
echo "equivalent (not run):"
for e in "${equivalent[@]}"; do
  IFS='@' read -r file text why <<<"$e"
  printf '  %s: %s\n    %s\n' "$file" "$text" "$why"
done
echo "mutate: ${caught} of ${total} mutations caught$([[ $errors -gt 0 ]] && echo ", $errors build errors")"
[[ $caught -eq $total ]]
