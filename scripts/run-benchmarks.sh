#!/usr/bin/env bash
# Runs the benchmarks on one core and prints the machine they ran on (for docs/BENCHMARK.md).
set -euo pipefail
build=${1:-build}
echo "machine: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores, $(uname -sr)"
echo "compiler: $(c++ --version | head -1)"
taskset -c 0 "$build/bench/plane_detection_bench" --benchmark_repetitions=5 \
  --benchmark_report_aggregates_only=true "${@:2}" 2>/dev/null ||
  "$build/bench/plane_detection_bench" --benchmark_repetitions=5 \
    --benchmark_report_aggregates_only=true "${@:2}"
