#!/usr/bin/env bash
# Shared helpers for deploy/run, deploy/test and deploy/bench.
# Installs what is missing (idempotently), configures and builds into build/.
set -euo pipefail

WINGMAN_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD_DIR="${WINGMAN_BUILD_DIR:-$WINGMAN_ROOT/build}"

# Debian packages the build and the tests need. Keep this list the single source of truth.
WINGMAN_BUILD_PACKAGES=(
  build-essential cmake ninja-build pkg-config git ccache
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools
  libeigen3-dev libceres-dev liboctomap-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev libspdlog-dev libfmt-dev nlohmann-json3-dev libyaml-cpp-dev libcpp-httplib-dev
  libjs-chart.js libjs-three
)
# Extra packages for the full test suite (benchmark peers, browser test, report figures, the
# TensorBoard event file reader).
WINGMAN_TEST_PACKAGES=(
  python3 python3-scikit-fmm python3-numpy python3-torch python3-protobuf protobuf-compiler
  chromium nodejs gnuplot-nox prometheus openssl iproute2 clang libclang-rt-14-dev
)

log() { printf '\033[1m[wingman]\033[0m %s\n' "$*" >&2; }

# ensure_packages PKG...: installs the packages that are not installed; apt-get update only if needed.
ensure_packages() {
  local missing=()
  local p
  for p in "$@"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
      missing+=("$p")
    fi
  done
  if [ "${#missing[@]}" -eq 0 ]; then
    return 0
  fi
  log "installing missing Debian packages: ${missing[*]}"
  local sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
}

# ensure_node_modules: npm packages used by the browser test (playwright-core drives Debian's chromium).
ensure_node_modules() {
  # NodeSource's nodejs bundles npm (and conflicts with Debian's npm package); Debian's does not.
  if ! command -v npm >/dev/null 2>&1; then ensure_packages npm; fi
  local dir="$WINGMAN_ROOT/tests/browser"
  if [ -f "$dir/package.json" ] && [ ! -d "$dir/node_modules/playwright-core" ]; then
    log "installing npm packages for the browser test"
    (cd "$dir" && npm install --no-audit --no-fund --silent >/dev/null)
  fi
}

# build_wingman [TARGET...]: configure once (Release), then build incrementally.
build_wingman() {
  if [ ! -f "$BUILD_DIR/build.ninja" ]; then
    log "configuring $BUILD_DIR (Release)"
    cmake -S "$WINGMAN_ROOT" -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
  fi
  local jobs="${WINGMAN_JOBS:-$(nproc)}"
  if [ "$#" -gt 0 ]; then
    cmake --build "$BUILD_DIR" -j "$jobs" --target "$@"
  else
    cmake --build "$BUILD_DIR" -j "$jobs"
  fi
}
