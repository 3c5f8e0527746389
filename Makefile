# The two commands of the README: `make demo` and `make test`. Both install what is missing,
# configure and build first.
BUILD_DIR ?= build
BUILD_TYPE ?= Release
JOBS ?= $(shell nproc)
DATA_DIR ?= ../shared/data
CMAKE_FLAGS ?=
MAKEFLAGS += --no-print-directory

.PHONY: all deps configure build test demo bench bench-pcl debug fresh-check fuzz firmware-check hil-check format mutate clean

all: build

deps:
	@scripts/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) $(CMAKE_FLAGS) >/dev/null

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

# Tests that read the shared real data find it at DATA_DIR (skipping, with a message, without it).
test: build
	@PLANEGRIP_DATA_DIR=$(abspath $(DATA_DIR)) ctest --test-dir $(BUILD_DIR) --output-on-failure -j $(JOBS)

demo: build
	@scripts/demo.sh $(BUILD_DIR)/bin/planegrip $(DATA_DIR) out/demo

bench: build
	@scripts/run-benchmarks.sh $(BUILD_DIR)

# Same benchmark with PCL's OrganizedMultiPlaneSegmentation timed beside ours (installs PCL, ~1.3 GB).
bench-pcl:
	@scripts/install-deps.sh libpcl-dev
	@$(MAKE) bench BUILD_DIR=build-pcl CMAKE_FLAGS=-DPLANEGRIP_WITH_PCL=ON

# Debug build with AddressSanitizer and UndefinedBehaviorSanitizer, then every test.
debug:
	@LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp UBSAN_OPTIONS=halt_on_error=1 \
	  $(MAKE) test BUILD_DIR=build-debug BUILD_TYPE=Debug CMAKE_FLAGS=-DPLANEGRIP_SANITIZE=ON

# make test and make demo on a bare Debian 12 root (mmdebstrap, chroot), as a new user runs them.
fresh-check:
	@scripts/fresh-check.sh

# Every libFuzzer target (the link's frame decoder and each file reader; clang, ASan, UBSan)
# for FUZZ_SECONDS each (default 60; CI runs 15).
FUZZ_SECONDS ?= 60
fuzz:
	@scripts/install-deps.sh --only clang libclang-rt-14-dev
	@scripts/run-fuzzer.sh $(FUZZ_SECONDS)

# The portable link and controller libraries cross-compiled for the LPC1768's Cortex-M3, with
# their code and RAM sizes (installs gcc-arm-none-eabi, about 800 MB; not in CI).
firmware-check:
	@scripts/install-deps.sh --only gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib libstdc++-arm-none-eabi-dev
	@scripts/firmware-check.sh

# Hardware in the loop, in emulation: the firmware in QEMU (MPS2 AN385), its drivers answered
# by the simulator; the spec host and a mission through it (docs/firmware.md; about 1 min).
hil-check: build
	@scripts/hil-check.sh $(BUILD_DIR)

# The mutation check (scripts/mutate.sh): each listed bug planted alone, caught by a test or
# not, in build-mutate/. By hand, on a checkout you are not editing; 18 to 34 minutes here.
mutate: deps
	@scripts/mutate.sh build-mutate

format:
	@git ls-files '*.hpp' '*.cpp' | xargs clang-format -i

clean:
	rm -rf $(BUILD_DIR) build-debug build-pcl build-fuzz build-firmware build-hil build-mutate out
