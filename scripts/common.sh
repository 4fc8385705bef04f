# Shared by scripts/demo and scripts/test: install what is missing, configure, build.
# Idempotent: a second run installs nothing and rebuilds incrementally.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
JOBS=2  # the machine and CI have 2 cores

DEBIAN_PACKAGES=(
  build-essential cmake pkg-config
  ninja-build  # the generator when present: a module compiles while the ones below it link
  clang        # scripts/test's compiler (its sanitizer build compiles in 0.6 of GCC's time) and libFuzzer
  libopencv-dev libeigen3-dev libceres-dev libsqlite3-dev libgeographiclib-dev libflann-dev
  libcli11-dev libgtest-dev libgmock-dev libgdal-dev libbenchmark-dev nlohmann-json3-dev
  libxml2-dev  # src/io: PDS4 XML labels
  libssl-dev   # src/core: SHA-256 (libcrypto) of every stored product
  lld  # faster links (CMakeLists.txt uses it when present)
  libcairo2-dev fonts-dejavu-core  # src/plot: figures as PNG and SVG
  chromium                         # tests/cli/report_test renders the report headless
  jq                               # scripts/hazard-scores reads eval JSON
  libpqxx-dev postgresql postgresql-15-postgis-3  # src/store's PostgreSQL back end; its tests start a PostGIS server
  slurm-wlm munge                  # rovernav batch's Slurm tests and bench start a single-node cluster
)

install_missing_packages() {
  local missing=()
  for package in "${DEBIAN_PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" || missing+=("$package")
  done
  if [ ${#missing[@]} -eq 0 ]; then
    echo "packages: all ${#DEBIAN_PACKAGES[@]} present"
    return
  fi
  echo "packages: installing ${missing[*]}"
  local sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

# configure_and_build BUILD_DIR BUILD_TYPE [extra cmake args...]
configure_and_build() {
  local build_dir="$1" build_type="$2"
  shift 2
  # ccache, when installed, makes rebuilds of unchanged sources (another branch, a fresh build dir)
  # near free; CCACHE_DISABLE=1 measures a cold build. pch_defines,time_macros: without them ccache
  # leaves every compile that uses scripts/test's precompiled headers uncached.
  local launcher=()
  if command -v ccache >/dev/null 2>&1; then
    launcher=("-DCMAKE_CXX_COMPILER_LAUNCHER=env;CCACHE_SLOPPINESS=pch_defines,time_macros;ccache")
  fi
  # Ninja when installed, except in a build folder that another generator configured already.
  local generator=()
  if [ ! -f "$build_dir/CMakeCache.txt" ] && command -v ninja >/dev/null 2>&1; then
    generator=(-G Ninja)
  fi
  cmake -S "$ROOT" -B "$build_dir" "${generator[@]}" -DCMAKE_BUILD_TYPE="$build_type" "${launcher[@]}" "$@" >"$build_dir.configure.log" 2>&1 ||
    { cat "$build_dir.configure.log"; return 1; }
  cmake --build "$build_dir" -j"$JOBS"
}
