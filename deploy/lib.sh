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
  # the Python package (python/) and its unit tests (tests/python/)
  pybind11-dev python3-dev python3-numpy python3-pytest
)
# Extra packages for the full test suite (benchmark peers, browser test, report figures, the
# TensorBoard event file reader, the ONNX checker of the export test).
WINGMAN_TEST_PACKAGES=(
  python3 python3-scikit-fmm python3-numpy python3-scipy python3-torch python3-protobuf protobuf-compiler
  python3-onnx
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

# ensure_node_modules: npm packages used by the browser test (playwright-core drives Debian's
# chromium), exactly as tests/browser/package-lock.json pins them (npm ci). Reinstalled when what
# is in node_modules does not match package.json (npm ls fails), e.g. after the pin changed.
ensure_node_modules() {
  # NodeSource's nodejs bundles npm (and conflicts with Debian's npm package); Debian's does not.
  if ! command -v npm >/dev/null 2>&1; then ensure_packages npm; fi
  local dir="$WINGMAN_ROOT/tests/browser"
  if ! (cd "$dir" && npm ls --depth=0 >/dev/null 2>&1); then
    log "installing npm packages for the browser test (npm ci, from tests/browser/package-lock.json)"
    (cd "$dir" && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
  fi
}

# configure_wingman: configures $BUILD_DIR once (Release, Ninja).
configure_wingman() {
  if [ ! -f "$BUILD_DIR/build.ninja" ]; then
    log "configuring $BUILD_DIR (Release)"
    cmake -S "$WINGMAN_ROOT" -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
  fi
}

# check_test_prerequisites [CTEST_ARGS...]: checks, before the build, what the tests ctest would
# run with these arguments rely on beyond the Debian packages, and says what is missing.
#   - the browser test (dashboard_browser): the node CMake found (WINGMAN_NODE) at least as new as
#     playwright-core's engines field asks, playwright-core loading in it, /usr/bin/chromium;
#     anything missing stops here with status 1, as the test would fail.
#   - the network-namespace tests (multihost_netns_*): root, `ip` (iproute2), `unshare`
#     (util-linux) and a new mount namespace in which / can be made a slave mount (what
#     `ip netns exec` does; not so in a chroot whose / is no mount point). Missing, the tests skip
#     (deploy/multihost/netns-test exits 77, ctest counts them as skipped): a warning only.
check_test_prerequisites() {
  local selected
  # The tests ctest would run; if it cannot tell (bad arguments), ctest itself will say so later.
  selected="$(cd "$BUILD_DIR" && ctest -N "$@" 2>/dev/null)" || return 0
  local problems=()
  if grep -q ' dashboard_browser$' <<<"$selected"; then
    local node dir="$WINGMAN_ROOT/tests/browser"
    node="$(sed -n 's/^WINGMAN_NODE:FILEPATH=//p' "$BUILD_DIR/CMakeCache.txt")"
    if [ -z "$node" ] || [ "$node" = WINGMAN_NODE-NOTFOUND ] || ! [ -x "$node" ]; then
      problems+=("node (Debian package nodejs) was not found when $BUILD_DIR was configured")
    elif [ ! -f "$dir/node_modules/playwright-core/package.json" ]; then
      problems+=("playwright-core is not installed in $dir/node_modules (cd $dir && npm ci)")
    else
      # playwright-core's engines field (">=18") against the node the test runs with.
      local verdict
      verdict="$(cd "$dir" && "$node" -e '
        const need = require("playwright-core/package.json").engines.node;
        const min = +need.replace(/^>=\s*/, "").split(".")[0];
        const have = process.versions.node;
        if (+have.split(".")[0] < min)
          console.log(`Node ${have} (${process.execPath}): playwright-core ${require("playwright-core/package.json").version} needs node ${need}`);
        else import("playwright-core").then(() => console.log("ok"), (e) => console.log(
          `playwright-core does not load in Node ${have} (${process.execPath}): ${e.message}`));
      ' 2>&1)" || true
      if [ "$verdict" != ok ]; then problems+=("${verdict:-$node did not run}"); fi
    fi
    if ! [ -x /usr/bin/chromium ]; then
      problems+=("/usr/bin/chromium is missing (Debian package chromium)")
    fi
  fi
  if [ "${#problems[@]}" -gt 0 ]; then
    log "the browser test (dashboard_browser) cannot run here:"
    printf '  - %s\n' "${problems[@]}" >&2
    log "install what is missing, or leave the test out: deploy/test -E dashboard_browser"
    exit 1
  fi
  if grep -q ' multihost_netns_' <<<"$selected"; then
    local why=""
    if [ "$(id -u)" -ne 0 ]; then
      why="they need root (CAP_NET_ADMIN)"
    elif ! command -v ip >/dev/null 2>&1; then
      why="\`ip\` is missing (Debian package iproute2)"
    elif ! command -v unshare >/dev/null 2>&1; then
      why="\`unshare\` is missing (Debian package util-linux)"
    elif ! unshare --mount sh -c 'mount --make-rslave /' >/dev/null 2>&1; then
      why="\`mount --make-rslave /\` fails in a new mount namespace (/ is no mount point here,"
      why+=" as in a plain chroot; \`ip netns exec\` needs it)"
    fi
    if [ -n "$why" ]; then
      log "warning: the network-namespace tests (multihost_netns_*) will be skipped: $why"
    fi
  fi
}

# build_wingman [TARGET...]: configure once (Release), then build incrementally.
build_wingman() {
  configure_wingman
  local jobs="${WINGMAN_JOBS:-$(nproc)}"
  if [ "$#" -gt 0 ]; then
    cmake --build "$BUILD_DIR" -j "$jobs" --target "$@"
  else
    cmake --build "$BUILD_DIR" -j "$jobs"
  fi
}
