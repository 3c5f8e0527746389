#!/usr/bin/env bash
# make fuzz: builds every libFuzzer target in fuzz/ (clang, ASan and UBSan; PLANEGRIP_FUZZ=ON
# in build-fuzz/), writes the seed corpus with fuzz/make_corpus, and runs each target for
# SECONDS (default 60; .ci/run gives 15). Each target keeps its corpus in
# build-fuzz/corpus/<target> between runs. A crash, sanitizer report, leak, timeout or a
# reader error that is not an InputError naming the file fails the run: the target's log and
# the crashing input are in build-fuzz/.
# Usage: scripts/run-fuzzer.sh [SECONDS [TARGET...]]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
targets=("$@")
if ((${#targets[@]} == 0)); then
  targets=(frame_decoder http_request png pcd segcomp_range segcomp_truth scene sensor urdf planes_json runs_csv)
fi
out=build-fuzz
started=$(date +%s)
mkdir -p "$out"
cmake -S . -B "$out" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPLANEGRIP_FUZZ=ON -DPLANEGRIP_BUILD_TESTS=OFF \
  -DPLANEGRIP_BUILD_BENCHMARKS=OFF >"$out/configure.log" 2>&1 ||
  { tail -20 "$out/configure.log"; exit 1; }
cmake --build "$out" -j "$(nproc)" --target make_corpus "${targets[@]/%/_fuzz}" \
  >"$out/build.log" 2>&1 || { tail -30 "$out/build.log"; exit 1; }
echo "fuzz: built ${#targets[@]} targets in $(($(date +%s) - started)) s"
rm -rf "$out/seeds"
"$out/bin/make_corpus" . "$out/seeds" >/dev/null
failed=0
export LSAN_OPTIONS=suppressions=$PWD/fuzz/lsan.supp
for t in "${targets[@]}"; do
  mkdir -p "$out/corpus/$t" "$out/artifacts/$t"
  status=0
  # -rss_limit_mb and -timeout: a reader that needs 2 GB or 10 s for one file is a finding.
  "$out/bin/${t}_fuzz" -max_total_time="$seconds" -max_len=65536 -timeout=10 \
    -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$out/artifacts/$t/" \
    "$out/corpus/$t" "$out/seeds/$t" >"$out/$t.log" 2>&1 || status=$?
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$out/$t.log")
  if ((status != 0)); then
    echo "fuzz: $t FAILED (exit $status) after ${runs:-?} runs; see $out/$t.log:"
    grep -E 'ERROR|SUMMARY|reader_fuzz|Test unit written' "$out/$t.log" | head -8 || true
    failed=1
  else
    printf 'fuzz: %-14s clean, %s runs in %s s\n' "$t" "${runs:-?}" "$seconds"
  fi
done
((failed == 0)) || exit 1
echo "fuzz: all ${#targets[@]} targets clean in $(($(date +%s) - started)) s"
