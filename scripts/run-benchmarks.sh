#!/usr/bin/env bash
# Runs the benchmarks on one core and prints the machine they ran on (for docs/BENCHMARK.md).
set -euo pipefail
build=${1:-build}
echo "machine: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores, $(uname -sr)"
echo "compiler: $(c++ --version | head -1)"
# One core when taskset is there, else as the scheduler likes.
runner=()
command -v taskset >/dev/null && runner=(taskset -c 0)
# Many short repetitions for the detection and planning benchmarks: the detection ones also
# report the fastest ("_min"), the least-disturbed figure on a shared machine;
# docs/BENCHMARK.md quotes it and the median. The mission benchmark simulates whole missions
# (ten per repetition, about a second each), so three repetitions.
for spec in plane_detection_bench:20 planning_bench:20 mission_bench:3; do
  "${runner[@]}" "$build/bench/${spec%%:*}" --benchmark_repetitions="${spec##*:}" \
    --benchmark_report_aggregates_only=true "${@:2}"
done
# The console: the mission's computation alone and with 20 event watchers (whole missions, on
# both cores: the watchers are the server's threads).
"$build/bench/console_load_bench" 10
# The emergency stop over the link with 300 idle and 200 streaming connections open.
"$build/bench/console_estop_bench" 20
