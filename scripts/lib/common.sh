# Shared by scripts/demo, scripts/test and scripts/eval: install what is missing, build.
# Source it; it defines ROOT, BUILD and the functions below.
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BUILD="${SONARFLEET_BUILD_DIR:-$ROOT/build}"

# The recorded real data (../shared/data), as cmake/sonarfleet.cmake finds it (the same script): the
# environment variable SONARFLEET_SHARED_DATA_DIR, else beside the checkout, else beside the
# repository this one was cloned from.
sf_shared_data_dir() { "$ROOT/scripts/lib/shared_data_dir.sh" "$ROOT"; }
SHARED_DATA="$(sf_shared_data_dir)"

# Debian 12 packages the project builds, tests and runs with.
SONARFLEET_DEBS=(
  cmake g++ make ninja-build pkg-config git
  liblcm-dev liblcm-bin liblcm-java libglib2.0-dev
  libeigen3-dev libopencv-dev liboctomap-dev libyaml-cpp-dev zlib1g-dev libssl-dev libsqlite3-dev
  googletest libgtest-dev libgmock-dev libbenchmark-dev
  default-jdk-headless libjchart2d-java iproute2 util-linux procps
  default-jre xvfb imagemagick x11-utils python3  # lcm-spy and the fleet view (GUI), their Xvfb test
)

log() { echo "[sonarfleet] $*" >&2; }

ensure_debs() {
  local missing=() p
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  log "installing Debian packages: ${missing[*]}"
  local sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
}

# Configures once (Release, Ninja), then builds incrementally with two jobs; the compiler's
# output goes to build/build.log and its errors to the terminal when it fails.
build_project() {
  mkdir -p "$BUILD"
  if [ ! -f "$BUILD/CMakeCache.txt" ]; then
    log "configuring $BUILD"
    cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release >"$BUILD/configure.log" 2>&1 ||
      { cat "$BUILD/configure.log" >&2; return 1; }
  fi
  log "building (log: $BUILD/build.log)"
  if ! cmake --build "$BUILD" -j"${SONARFLEET_JOBS:-2}" >"$BUILD/build.log" 2>&1; then
    grep -E -A5 "error|Error" "$BUILD/build.log" | head -80 >&2
    log "build failed: see $BUILD/build.log"
    return 1
  fi
}

prepare() {
  ensure_debs "${SONARFLEET_DEBS[@]}"
  build_project
}
