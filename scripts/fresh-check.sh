#!/usr/bin/env bash
# make fresh-check: the README's two commands on a minimal Debian 12, as a new user runs them.
#
# Builds (once, then cached) a bare Debian 12 root with mmdebstrap from this machine's own apt
# sources, holding only apt, make, git and ca-certificates. Each run unpacks a fresh copy,
# clones the commit being checked into it with a copy of ../shared beside it, and runs there,
# under chroot with /proc and /dev (and /dev/pts) mounted (unmounted again however the run
# ends):
#   no-sudo   scripts/install-deps.sh as a user without root or sudo must refuse, listing
#             the packages to install;
#   test      make test (installs the packages, builds, runs every test);
#   demo      make demo, which must write out/demo/report.json;
#   debug, bench   with --all only: make debug and make bench.
# Prints one line per step (its status, time and log) and exits non-zero when a step fails.
#
# Usage: scripts/fresh-check.sh [--all] [COMMIT]   (default HEAD; uncommitted changes are not checked)
# Environment: PLANEGRIP_FRESH_CACHE (default ~/.cache/planegrip/fresh-check) holds the cached
# root and the run's working copy; logs go to out/fresh-check/ of this checkout.
set -euo pipefail

top=$(git -C "$(dirname "$0")/.." rev-parse --show-toplevel)
cd "$top"
all=false
if [[ ${1:-} == --all ]]; then
  all=true
  shift
fi
commit=$(git rev-parse --verify "${1:-HEAD}^{commit}")
shared=$(cd .. && pwd)/shared
cache=${PLANEGRIP_FRESH_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/planegrip/fresh-check}
logs=$top/out/fresh-check
suite=bookworm
include=make,git,ca-certificates

say() { echo "fresh-check: $*"; }
fail() {
  say "$*" >&2
  exit 1
}

# The check builds a root and mounts into it: without root (or without chroot and mount) it
# cannot run, and it says so rather than pass.
[[ $(id -u) -eq 0 ]] || fail "needs root (mmdebstrap, chroot and mounts); not run as uid $(id -u)"
command -v chroot >/dev/null || fail "no chroot on this machine; not run"
[[ -d $shared/data ]] || fail "$shared/data not found: the tests read the shared data beside the checkout"
if ! command -v mmdebstrap >/dev/null; then
  say "installing mmdebstrap"
  scripts/install-deps.sh --only mmdebstrap
fi

mkdir -p "$cache" "$logs"
rm -f "$logs"/*.log
# The bare root is cached per apt sources and package list, so only the project's steps repeat.
sources=$cache/sources.sources
cat /etc/apt/sources.list.d/*.sources >"$sources" 2>/dev/null ||
  fail "no deb822 apt sources in /etc/apt/sources.list.d/ to build the root from"
key=$( (
  cat "$sources"
  echo "$suite $include"
) | sha256sum | cut -c1-16)
tarball=$cache/root-$key.tar
root=$cache/root
mounts=()

cleanup() {
  local m
  for ((i = ${#mounts[@]} - 1; i >= 0; i--)); do
    m=${mounts[i]}
    umount "$m" 2>/dev/null || umount -l "$m" 2>/dev/null || say "could not unmount $m"
  done
  mounts=()
}
trap cleanup EXIT
trap 'cleanup; exit 130' INT
trap 'cleanup; exit 143' TERM

step_number=0
# step NAME COMMAND...: runs COMMAND with its output in NAME's log, prints one line, stops on failure.
step() {
  local name=$1 start status
  shift
  step_number=$((step_number + 1))
  local log
  log=$logs/$(printf '%02d' "$step_number")-$name.log
  start=$(date +%s)
  # A subshell with errexit of its own: under `if`, bash would ignore errexit inside functions.
  set +e
  (
    set -e
    "$@"
  ) >"$log" 2>&1
  if [[ $? -eq 0 ]]; then status=ok; else status=FAILED; fi
  set -e
  printf 'fresh-check: %-9s %-6s %5ss  %s\n' "$name" "$status" "$(($(date +%s) - start))" "$log"
  if [[ $status != ok ]]; then
    tail -n 15 "$log" | sed 's/^/  | /' >&2
    exit 1
  fi
}

build_root() {
  if [[ -f $tarball ]]; then
    echo "cached: $tarball"
    return
  fi
  rm -rf "$cache"/root-*.tar "$cache"/root-*.tar.part
  mmdebstrap --variant=apt --format=tar --include="$include" \
    --aptopt='Acquire::Check-Valid-Until "false"' "$suite" "$tarball.part" "$sources"
  mv "$tarball.part" "$tarball"
}

unpack_root() {
  rm -rf "$root"
  mkdir -p "$root"
  tar -C "$root" -xf "$tarball"
  # This machine's network, not a dependency of ours: name resolution and the CA bundle of the
  # local certificate authority that HTTPS passes through.
  cp /etc/resolv.conf "$root/etc/resolv.conf"
  cp /etc/ssl/certs/ca-certificates.crt "$root/etc/ssl/certs/ca-certificates.crt"
  # What a new user has: the commit, cloned, and ../shared beside it.
  mkdir -p "$root/work"
  git clone --quiet --no-local "$top" "$root/work/planegrip"
  git -C "$root/work/planegrip" checkout --quiet --detach "$commit"
  # -L: ../shared may itself be a symbolic link (a CI checkout's); the root gets the files.
  mkdir -p "$root/work/shared"
  cp -aL "$shared/." "$root/work/shared/"
  echo "commit $commit in $root/work/planegrip"
}

# /proc, /dev, and /dev/pts within it (the link's tests open pseudo-terminals).
mount_root() {
  mount -t proc proc "$root/proc" && mounts+=("$root/proc")
  mount --bind /dev "$root/dev" && mounts+=("$root/dev")
  mount --bind /dev/pts "$root/dev/pts" && mounts+=("$root/dev/pts")
  [[ ${#mounts[@]} -eq 3 ]]
}

# in_root [USERSPEC] -- COMMAND: a login-less shell in the root's checkout, with a clean environment.
in_root() {
  local user=()
  if [[ $1 != -- ]]; then
    user=(--userspec="$1")
    shift
  fi
  shift
  chroot "${user[@]}" "$root" /usr/bin/env -i HOME=/tmp PATH=/usr/sbin:/usr/bin:/sbin:/bin \
    LANG=C.UTF-8 bash -c "cd /work/planegrip && $*"
}

no_sudo_refuses() {
  local out status=0
  out=$(in_root 65534:65534 -- scripts/install-deps.sh 2>&1) || status=$?
  echo "$out"
  echo "exit status $status"
  [[ $status -ne 0 ]] && grep -q 'no sudo' <<<"$out" && grep -q 'libmujoco-dev' <<<"$out"
}

demo_writes_report() {
  in_root -- make demo
  test -s "$root/work/planegrip/out/demo/report.json"
  echo "written: out/demo/report.json"
}

say "checking $(git log -1 --format='%h %s' "$commit" | cut -c1-80)"
[[ -z $(git status --porcelain --untracked-files=no) ]] ||
  say "note: uncommitted changes are not part of the check"
step root build_root
step unpack unpack_root
mount_root || fail "cannot mount /proc and /dev in $root; this check needs root with mount; not run"
step no-sudo no_sudo_refuses
step test in_root -- make test
step demo demo_writes_report
if $all; then
  step debug in_root -- make debug
  step bench in_root -- make bench
fi
cleanup
rm -rf "$root"
say "passed"
