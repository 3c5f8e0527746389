#!/usr/bin/env bash
# Installs the Debian 12 packages planegrip builds, tests and benchmarks with, only those that
# are missing. Every make target runs it. `make fresh-check` proves the list on a bare root.
# Usage: scripts/install-deps.sh [extra-package ...]
#        scripts/install-deps.sh --only package ...    (just these, e.g. mmdebstrap)
set -euo pipefail

# libgl-dev and libqhull-dev: MuJoCo's CMake package calls find_dependency(OpenGL) and names
# /usr/include/libqhull_r/ as an include directory, though libmujoco-dev depends on neither.
packages=(
  build-essential cmake pkg-config
  libeigen3-dev libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libpng-dev libcairo2-dev
  liburdfdom-dev liborocos-kdl-dev libmujoco-dev libgl-dev libqhull-dev
  libgtest-dev libbenchmark-dev
)
# The console's browser test: Debian's chromium, and Node.js with npm for puppeteer-core (a
# machine that has its own Node.js and npm keeps them).
packages+=(chromium)
# The formatting check in make test (scripts/check-format.sh).
packages+=(clang-format)
command -v npm >/dev/null || packages+=(nodejs npm)
if [[ ${1:-} == --only ]]; then
  shift
  packages=()
fi
packages+=("$@")

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if ((${#missing[@]} == 0)); then
  exit 0
fi

sudo=()
if [[ $(id -u) -ne 0 ]]; then
  if command -v sudo >/dev/null; then sudo=(sudo); else
    {
      echo "planegrip: these Debian packages are missing, and installing them needs root or sudo"
      echo "(not root, and no sudo here). As root, run:"
      echo "  apt-get update && apt-get install -y --no-install-recommends ${missing[*]}"
      echo "then run make again."
    } >&2
    exit 1
  fi
fi
echo "planegrip: installing missing Debian packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo[@]}" apt-get update -qq
"${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
