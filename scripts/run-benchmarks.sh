#!/usr/bin/env bash
# Runs the benchmarks on one core and prints the machine they ran on (for docs/BENCHMARK.md).
set -euo pipefail
build=${1:-build}
echo "machine: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores, $(uname -sr)"
echo "compiler: $(c++ --version | head -1)"
for bench in plane_detection_bench planning_bench mission_bench; do
  # One core when taskset is there, else as the scheduler likes.
  runner=()
  command -v taskset >/dev/null && runner=(taskset -c 0)
  # Many short repetitions: the detection benchmarks also report the fastest ("_min"), the
  # least-disturbed figure on a shared machine; docs/BENCHMARK.md quotes it and the median.
  "${runner[@]}" "$build/bench/$bench" --benchmark_repetitions=20 \
    --benchmark_report_aggregates_only=true "${@:2}"
done
