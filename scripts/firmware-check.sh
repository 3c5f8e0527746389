#!/usr/bin/env bash
# make firmware-check: builds the controller's firmware (docs/firmware.md) for the paper's
# microcontroller (mbed LPC1768: Cortex-M3, 512 kB flash, 32 kB RAM) and for the Cortex-M3
# board QEMU emulates (MPS2 AN385, for make hil-check), and prints their sizes and the worst
# stack. Needs gcc-arm-none-eabi and libnewlib-arm-none-eabi (installed here on demand).
# Usage: scripts/firmware-check.sh [OUT_DIR]   (default build-firmware)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh --only gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib \
  libstdc++-arm-none-eabi-dev >/dev/null
out=${1:-build-firmware}
mkdir -p "$out"
flags=(-mcpu=cortex-m3 -mthumb -Os -g -std=c++17 -fno-exceptions -fno-rtti
       -fno-threadsafe-statics -fno-use-cxa-atexit -ffunction-sections -fdata-sections
       -fstack-usage -Wall -Wextra -Werror -Iinclude)
common=(src/link/frame.cpp src/link/messages.cpp src/controller/controller.cpp
        firmware/firmware.cpp firmware/startup.cpp)
for board in lpc1768 mps2_an385; do
  objs=()
  for src in "${common[@]}" "firmware/$board/board.cpp"; do
    obj="$out/$board/$(basename "${src%.cpp}").o"
    mkdir -p "$out/$board"
    arm-none-eabi-g++ "${flags[@]}" -c "$src" -o "$obj"
    objs+=("$obj")
  done
  arm-none-eabi-g++ "${flags[@]}" -nostartfiles -specs=nano.specs -specs=nosys.specs \
    -Wl,--gc-sections -Wl,-Map="$out/$board.map" -Lfirmware -T "firmware/$board/$board.ld" \
    "${objs[@]}" -o "$out/$board.elf"
  arm-none-eabi-objcopy -O binary "$out/$board.elf" "$out/$board.bin"
done
# The LPC1768's boot ROM runs an image only when its first eight vector words sum to zero:
# word 7 is written here (the mbed's drag-and-drop loader does the same).
python3 - "$out/lpc1768.bin" <<'PY'
import struct, sys
path = sys.argv[1]
data = bytearray(open(path, "rb").read())
words = list(struct.unpack_from("<7I", data, 0))
struct.pack_into("<I", data, 28, (-sum(words)) & 0xFFFFFFFF)
open(path, "wb").write(data)
PY
echo "firmware-check: text = flash, data + bss = RAM (the stack is above them):"
arm-none-eabi-size "$out/lpc1768.elf" "$out/mps2_an385.elf"
worst=$(cat "$out"/lpc1768/*.su | sort -t$'\t' -k2 -n | tail -1)
echo "firmware-check: the deepest single frame: $worst"
for board in lpc1768 mps2_an385; do
  if arm-none-eabi-nm -C "$out/$board.elf" | grep -qE " (malloc|_Znwj|__cxa_throw|printf)$"; then
    echo "firmware-check: $board links the heap, exceptions or printf"; exit 1
  fi
done
echo "firmware-check: $out/lpc1768.bin (flash it: docs/firmware.md), $out/mps2_an385.elf (make hil-check)"
