#!/usr/bin/env bash
# fftune: set-up, build, test and demo in one script (README.md). On a fresh Debian machine it
# installs every missing Debian package it needs (apt-get; as root, or through sudo).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cd "$ROOT"
JOBS="${FFTUNE_JOBS:-$(nproc 2>/dev/null || echo 2)}"

# Debian packages the build, the tests and the demo need.
PACKAGES=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libgtest-dev libgmock-dev libbenchmark-dev
  nlohmann-json3-dev
)

log() { printf '[fftune] %s\n' "$*" >&2; }

ensure_packages() {
  local missing=()
  for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -eq 0 ]; then return 0; fi
  log "installing missing Debian packages: ${missing[*]}"
  local sudo=""
  if [ "$(id -u)" -ne 0 ]; then
    if command -v sudo >/dev/null 2>&1; then sudo="sudo"; else
      log "not root and no sudo: install these packages first: ${missing[*]}"; exit 1; fi
  fi
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
}

# build DIR BUILD_TYPE [extra cmake args...]
build() {
  local dir="$1" type="$2"; shift 2
  cmake -S "$ROOT" -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE="$type" "$@" >/dev/null
  cmake --build "$dir" -j "$JOBS"
}

cmd_build() {
  ensure_packages
  build build/release Release
}

cmd_test() {
  ensure_packages
  log "Release build and tests"
  build build/release Release
  ctest --test-dir build/release --output-on-failure -j "$JOBS"
  log "AddressSanitizer + UndefinedBehaviorSanitizer build and tests"
  build build/asan Debug -DFFTUNE_SANITIZE=ON -DFFTUNE_BUILD_BENCH=OFF
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build/asan --output-on-failure -j "$JOBS"
  log "all tests passed"
}

cmd_demo() {
  ensure_packages
  build build/release Release
  "$ROOT/build/release/server/fftune_demo"
}

usage() {
  cat <<USAGE
usage: ./fftune.sh COMMAND
  demo    install what is missing, build, and run the demo
  test    install what is missing, build (Release and ASan/UBSan) and run every test suite
  build   install what is missing and build Release into build/release
USAGE
}

case "${1:-}" in
  demo) cmd_demo ;;
  test) cmd_test ;;
  build) cmd_build ;;
  -h|--help|help|"") usage ;;
  *) usage; exit 2 ;;
esac
