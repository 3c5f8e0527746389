#!/usr/bin/env bash
# make firmware-check: cross-compiles the portable link and controller libraries for the
# paper's microcontroller (mbed LPC1768: Cortex-M3, 512 kB flash, 64 kB RAM) with a stub
# firmware around them, and prints their code and RAM sizes.
set -euo pipefail
cd "$(dirname "$0")/.."
out=build-firmware
mkdir -p "$out"
flags=(-mcpu=cortex-m3 -mthumb -Os -std=c++17 -fno-exceptions -fno-rtti -fno-threadsafe-statics
       -ffunction-sections -fdata-sections -Wall -Wextra -Iinclude)
for src in src/link/frame.cpp src/link/messages.cpp src/controller/controller.cpp \
           firmware/controller_main.cpp; do
  arm-none-eabi-g++ "${flags[@]}" -c "$src" -o "$out/$(basename "${src%.cpp}").o"
done
arm-none-eabi-g++ "${flags[@]}" -specs=nano.specs -specs=nosys.specs -Wl,--gc-sections \
  "$out"/*.o -o "$out/controller.elf"
echo "firmware-check: the link and controller libraries for a Cortex-M3 (-Os):"
arm-none-eabi-size "$out"/frame.o "$out"/messages.o "$out"/controller.o
echo "firmware-check: linked with a stub firmware (text = flash, data + bss = RAM):"
arm-none-eabi-size "$out/controller.elf"
