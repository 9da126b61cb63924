#!/usr/bin/env bash
# hemoscale set-up: installs what is missing (Debian packages, Kokkos 3.4.1 with OpenMP),
# configures and builds, then runs the default scene (`run`) or the test suite (`test`).
# Idempotent: a second call installs nothing and rebuilds only what changed.
#
#   tools/setup.sh [run|test|build|deps] [--build-type Release|Debug|Asan] [--serial]
#
# Environment:
#   Kokkos_ROOT          use this Kokkos (3.4 <= version < 3.8) instead of building one
#   HEMOSCALE_DEPS_DIR   where the built Kokkos and the source cache live (default ~/.cache/hemoscale)
#   HEMOSCALE_BUILD_DIR  build folder (default <repo>/build, or build-asan for --build-type Asan)
#   HEMOSCALE_JOBS       parallel build jobs (default: number of cores)
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
action=${1:-run}
[ $# -gt 0 ] && shift
build_type=Release
serial=OFF
while [ $# -gt 0 ]; do
  case "$1" in
    --build-type) build_type=$2; shift 2 ;;
    --serial) serial=ON; shift ;;
    *) echo "setup.sh: unknown option '$1' (known: --build-type Release|Debug|Asan, --serial)" >&2; exit 2 ;;
  esac
done
case "$action" in run|test|build|deps) ;; *)
  echo "setup.sh: unknown action '$action' (known: run, test, build, deps)" >&2; exit 2 ;; esac

log() { printf '[setup] %s\n' "$*"; }
die() { printf '[setup] error: %s\n' "$*" >&2; exit 1; }

jobs=${HEMOSCALE_JOBS:-$(nproc 2>/dev/null || echo 2)}
deps_dir=${HEMOSCALE_DEPS_DIR:-${HOME:-/root}/.cache/hemoscale}

# --- 1. Debian packages -------------------------------------------------------------------------
pkgs=(build-essential g++ cmake make pkg-config ca-certificates
      libeigen3-dev libhdf5-openmpi-dev libopenmpi-dev openmpi-bin
      libgtest-dev libbenchmark-dev libyaml-cpp-dev libcli11-dev librandom123-dev
      python3 python3-numpy python3-matplotlib python3-h5py)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
as_root() { if [ "$(id -u)" -eq 0 ]; then "$@"; elif command -v sudo >/dev/null; then sudo "$@"; else
  die "need root to run: $* (run as root or install sudo)"; fi; }
if [ ${#missing[@]} -gt 0 ]; then
  log "installing Debian packages: ${missing[*]}"
  as_root env DEBIAN_FRONTEND=noninteractive apt-get update -qq
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
else
  log "Debian packages: all present"
fi

# --- 2. Kokkos with OpenMP ------------------------------------------------------------------------
kokkos_version=3.4.1
trilinos_tar=trilinos_13.2.0.orig.tar.gz
trilinos_sha=0ddb47784ba7b8a6b9a07a4822b33be508feb4ccd54301b2a5d10c9e54524b90
if [ -n "${Kokkos_ROOT:-}" ]; then
  log "using Kokkos from Kokkos_ROOT=$Kokkos_ROOT (CMake checks its version and backend)"
  kokkos_root=$Kokkos_ROOT
else
  kokkos_root=$deps_dir/kokkos-$kokkos_version-openmp
  if [ -f "$kokkos_root/.hemoscale-complete" ]; then
    log "Kokkos $kokkos_version (OpenMP) already at $kokkos_root"
  else
    src=$deps_dir/src
    mkdir -p "$src"
    if [ ! -f "$src/$trilinos_tar" ] || ! echo "$trilinos_sha  $src/$trilinos_tar" | sha256sum -c --status; then
      log "downloading the Trilinos 13.2.0 source package from Debian's archive (Kokkos $kokkos_version lives in it)"
      rm -f "$src/$trilinos_tar"
      apt_dir=$src/apt; rm -rf "$apt_dir"; mkdir -p "$apt_dir/sources.list.d" "$apt_dir/lists/partial"
      # deb-src entries built from this machine's own deb entries: no host is named here.
      for f in /etc/apt/sources.list.d/*.sources; do
        [ -f "$f" ] && sed 's/^Types:.*/Types: deb-src/' "$f" > "$apt_dir/sources.list.d/$(basename "$f")"
      done
      : > "$apt_dir/sources.list"
      [ -f /etc/apt/sources.list ] && grep -E '^\s*deb\s' /etc/apt/sources.list | sed 's/^\s*deb\s/deb-src /' > "$apt_dir/sources.list" || true
      aptopts=(-o "Dir::Etc::SourceList=$apt_dir/sources.list" -o "Dir::Etc::SourceParts=$apt_dir/sources.list.d"
               -o "Dir::State::Lists=$apt_dir/lists" -o "APT::Sandbox::User=root")
      apt-get "${aptopts[@]}" update -qq || die "apt-get update of the deb-src entries failed"
      (cd "$src" && apt-get "${aptopts[@]}" source --download-only -qq trilinos=13.2.0-4) \
        || die "could not download the trilinos 13.2.0-4 source package"
      echo "$trilinos_sha  $src/$trilinos_tar" | sha256sum -c --status \
        || die "checksum mismatch for $src/$trilinos_tar (expected sha256 $trilinos_sha); delete it and retry"
      log "checksum verified: sha256 $trilinos_sha"
    fi
    kdir=$src/kokkos-$kokkos_version
    if [ ! -f "$kdir/CMakeLists.txt" ]; then
      log "extracting packages/kokkos"
      rm -rf "$kdir" "$src/extract"; mkdir -p "$src/extract"
      tar xzf "$src/$trilinos_tar" -C "$src/extract" --wildcards '*/packages/kokkos/*'
      mv "$src/extract"/*/packages/kokkos "$kdir"; rm -rf "$src/extract"
    fi
    log "building Kokkos $kokkos_version (OpenMP + Serial) into $kokkos_root"
    rm -rf "$src/kokkos-build" "$kokkos_root"
    cmake -S "$kdir" -B "$src/kokkos-build" -DKokkos_ENABLE_OPENMP=ON -DKokkos_ENABLE_SERIAL=ON \
      -DCMAKE_CXX_STANDARD=17 -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX="$kokkos_root" \
      -DCMAKE_POSITION_INDEPENDENT_CODE=ON > "$src/kokkos-configure.log" 2>&1 \
      || die "Kokkos configure failed, see $src/kokkos-configure.log"
    cmake --build "$src/kokkos-build" -j "$jobs" --target install > "$src/kokkos-build.log" 2>&1 \
      || die "Kokkos build failed, see $src/kokkos-build.log"
    grep -q 'define KOKKOS_ENABLE_OPENMP' "$kokkos_root/include/KokkosCore_config.h" \
      || die "the Kokkos just built lacks OpenMP"
    touch "$kokkos_root/.hemoscale-complete"
    rm -rf "$src/kokkos-build"
  fi
fi
[ "$action" = deps ] && exit 0

# --- 3. Configure and build -------------------------------------------------------------------------
case "$build_type" in
  Release|Debug) bdir=${HEMOSCALE_BUILD_DIR:-$here/build}; cmake_bt=$build_type; asan=OFF ;;
  Asan) bdir=${HEMOSCALE_BUILD_DIR:-$here/build-asan}; cmake_bt=Debug; asan=ON ;;
  *) die "unknown build type '$build_type' (known: Release, Debug, Asan)" ;;
esac
log "configuring ($build_type) in $bdir"
cmake -S "$here" -B "$bdir" -DCMAKE_BUILD_TYPE="$cmake_bt" -DHEMOSCALE_SANITIZE="$asan" \
  -DHEMOSCALE_ALLOW_SERIAL="$serial" -DKokkos_ROOT="$kokkos_root" > "$bdir.configure.log" 2>&1 \
  || { cat "$bdir.configure.log" >&2; die "configure failed (log above, also in $bdir.configure.log)"; }
log "building with $jobs jobs"
cmake --build "$bdir" -j "$jobs" 2>&1 | grep -E 'error|warning|Error' >&2 || true
cmake --build "$bdir" -j "$jobs" > /dev/null || die "build failed (re-run: cmake --build $bdir)"
log "built $bdir/drivers/hemoscale"
[ "$action" = build ] && exit 0

export OMP_PROC_BIND=${OMP_PROC_BIND:-spread} OMP_PLACES=${OMP_PLACES:-threads}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
if [ "$action" = test ]; then
  log "running the test suite"
  # The sanitizer build runs the unit tests only (CI time); the Release build runs everything.
  default_args=""
  [ "$build_type" = Asan ] && default_args="-L unit"
  cd "$bdir" && ctest --output-on-failure -j "$jobs" ${HEMOSCALE_CTEST_ARGS:-$default_args}
else
  out=$here/out/default
  log "running the default scene inputs/default.yaml -> $out"
  "$bdir/drivers/hemoscale" run "$here/inputs/default.yaml" --out "$out"
  /usr/bin/python3 "$here/tools/plot_tube.py" "$out" || log "plotting failed (the results are still in $out)"
  log "done: open $out/scene.xmf in ParaView; the velocity profile is $out/profile.png"
fi
