# Shared set-up for tools/run, tools/test and tools/bench (sourced, not executed).
# Installs the Debian packages the build needs when they are missing, then configures and builds
# wavecat into build/ (Release). Idempotent: a second call only re-runs the incremental build.
set -euo pipefail
WAVECAT_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
WAVECAT_BUILD="${WAVECAT_BUILD:-$WAVECAT_ROOT/build}"

wavecat_packages=(build-essential cmake pkg-config libeigen3-dev libceres-dev libnlopt-cxx-dev
  libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev nlohmann-json3-dev libtomlplusplus-dev
  python3 python3-matplotlib)

wavecat_install_packages() {
  local missing=()
  for p in "${wavecat_packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    echo "wavecat set-up: installing ${missing[*]}" >&2
    local sudo=""
    [ "$(id -u)" -ne 0 ] && sudo="sudo"
    $sudo apt-get update -qq >&2
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}" >&2
  fi
}

wavecat_build() {
  # Configure when there is no build system yet. A configure that failed (run before the packages
  # were installed, say) leaves a CMakeCache.txt without a Makefile; it is configured again, which
  # re-searches the packages it had not found.
  if [ ! -f "$WAVECAT_BUILD/CMakeCache.txt" ] || { [ ! -f "$WAVECAT_BUILD/Makefile" ] && [ ! -f "$WAVECAT_BUILD/build.ninja" ]; }; then
    cmake -S "$WAVECAT_ROOT" -B "$WAVECAT_BUILD" -DCMAKE_BUILD_TYPE=Release >&2
  fi
  cmake --build "$WAVECAT_BUILD" -j"$(nproc)" >&2
}
