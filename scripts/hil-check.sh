#!/usr/bin/env bash
# make hil-check: hardware in the loop, in emulation (docs/firmware.md). The controller's
# firmware, built for the Cortex-M3 board QEMU emulates (MPS2 AN385), boots in
# qemu-system-arm with its host UART and its plant UART on pseudo-terminals; `planegrip
# emulator --plant` answers the firmware's drivers with the simulated robot and serves the
# camera. Then:
#   1. `planegrip mission --link` carries the paper's box through the firmware;
#   2. the spec host (tests/link/spec_host.mjs) drives the firmware through a handshake,
#      setpoints, a move, STOP and the firmware's watchdog (the link cut: silent 400 ms).
# Not in CI (about a minute). Needs qemu-system-arm and the cross compiler (installed here).
# Usage: scripts/hil-check.sh BUILD_DIR
set -euo pipefail
cd "$(dirname "$0")/.."
build=$(cd "${1:-build}" && pwd)
scripts/install-deps.sh --only qemu-system-arm >/dev/null
scripts/firmware-check.sh build-firmware >/dev/null
out=$PWD/build-hil
rm -rf "$out"
mkdir -p "$out"
started=$(date +%s)
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; }
trap cleanup EXIT

# Boots the firmware in QEMU with the plant beside it, in $out/$1 (the host's link is
# $out/$1/robot); fresh for each check, so each begins with the robot at its start.
boot() {
  local dir=$out/$1
  mkdir -p "$dir"
qemu-system-arm -M mps2-an385 -display none -monitor none -kernel build-firmware/mps2_an385.elf \
  -serial pty -serial pty >"$dir/qemu.log" 2>&1 &
pids+=($!)
for _ in $(seq 100); do
  [[ $(grep -c "char device redirected" "$dir/qemu.log" || true) -ge 2 ]] && break
  sleep 0.1
done
host_pty=$(sed -n 's/.*redirected to \(\/dev\/pts\/[0-9]*\) (label serial0).*/\1/p' "$dir/qemu.log")
plant_pty=$(sed -n 's/.*redirected to \(\/dev\/pts\/[0-9]*\) (label serial1).*/\1/p' "$dir/qemu.log")
[[ -n $host_pty && -n $plant_pty ]] || { echo "hil-check: QEMU gave no serial ports:"; cat "$dir/qemu.log"; exit 1; }
ln -s "$host_pty" "$dir/robot"
# QEMU passes a pty's bytes only once it has seen the other end open (it looks each second):
# both ends are held open here for the whole run, so the first host is not met by silence.
exec 3<>"$host_pty" 4<>"$plant_pty"
sleep 1.5
"$build/bin/planegrip" emulator --scene config/scenes/paper_box.yaml --plant "$plant_pty" \
  --pty "$dir/robot" >"$dir/plant.log" 2>&1 &
plant_pid=$!
pids+=($plant_pid)
for _ in $(seq 200); do [[ -S $dir/robot.camera ]] && break; sleep 0.1; done
echo "hil-check: the firmware in QEMU (host link $host_pty, plant link $plant_pty)"

}

boot spec
SPEC_HOST_LINK=$out/spec/robot node tests/link/spec_host.mjs "$build/bin/planegrip" \
  config/scenes/paper_box.yaml "$out/spec-host" >"$out/spec-host.log" 2>&1 && spec=passed || spec=FAILED
echo "hil-check: the spec host against the firmware (a move, STOP, the watchdog after 400 ms silent): $spec"
exec 3>&- 4>&-
cleanup
pids=()

boot mission
status=0
"$build/bin/planegrip" mission --link "$out/mission/robot" --out "$out/mission/out" >"$out/mission.log" 2>&1 || status=$?
state=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['terminal_state'])" \
  "$out/mission/out/report.json" 2>/dev/null || echo none)
echo "hil-check: mission --link through the firmware: $state (exit $status)"

kill "$plant_pid" && wait "$plant_pid" 2>/dev/null || true
carried=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['physics']['carried'])" \
  "$out/mission/robot.truth.json" 2>/dev/null || echo unknown)
echo "hil-check: the physics judge: carried $carried; $(($(date +%s) - started)) s"
if [[ $state != carried || $spec != passed || $carried != True ]]; then
  echo "hil-check: FAILED; logs in $out/ (mission.log, spec-host.log, */plant.log, */qemu.log)"
  grep -E "FAIL|error" "$out/spec-host.log" | head -20 || true
  tail -5 "$out/mission.log"
  exit 1
fi
echo "hil-check: passed"
