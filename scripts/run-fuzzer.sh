#!/usr/bin/env bash
# make fuzz: builds the frame decoder's libFuzzer target with clang (ASan and UBSan) and runs
# it for FUZZ_SECONDS (default 60). Not part of make test: it needs clang and takes a minute.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
out=build-fuzz
mkdir -p "$out/corpus"
clang++ -std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
  -Iinclude fuzz/frame_decoder_fuzz.cpp src/link/frame.cpp src/link/messages.cpp \
  -o "$out/frame_decoder_fuzz"
echo "fuzz: running the frame decoder for ${seconds} s"
# libFuzzer exits non-zero on a crash or a sanitizer report; its log is in $out/fuzz.log.
status=0
"$out/frame_decoder_fuzz" -max_total_time="$seconds" -max_len=2048 -print_final_stats=1 \
  "$out/corpus" >"$out/fuzz.log" 2>&1 || status=$?
grep -E '^(Done|stat::number|stat::average)|ERROR|SUMMARY|crash-' "$out/fuzz.log" || true
if ((status != 0)); then
  echo "fuzz: FAILED (exit $status); see $out/fuzz.log"
  exit 1
fi
echo "fuzz: clean (log: $out/fuzz.log)"
