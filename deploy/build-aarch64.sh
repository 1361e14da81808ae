#!/usr/bin/env bash
# The Raspberry Pi 4 (64-bit) build of flocke-robot, cross-compiled on a Debian 12 host
# with the Debian multiarch arm64 libraries, and with --test the unit tests that need
# neither MuJoCo nor the server run under qemu-aarch64. Installs what it needs itself.
set -euo pipefail

usage() {
  cat <<'EOF'
Usage: deploy/build-aarch64.sh [--build-dir DIR] [--test] [--native-build DIR] [--jobs N]
                               [--no-install] [--install-only]

Cross-builds Flocke for aarch64-linux-gnu (Raspberry Pi 4, 64-bit Raspberry Pi OS / Debian
12) with deploy/aarch64-toolchain.cmake: Release, FLOCKE_WITH_MUJOCO=OFF (proto, core, the
body table, client/: flocke-robot, flocke, flocke-demo). Prints the size of flocke-robot,
as built and stripped (DIR/bin/flocke-robot.stripped is the stripped copy).

First it installs with apt-get (sudo when not root; only what is missing, so a second run
only checks): the arm64 architecture in dpkg, crossbuild-essential-arm64, qemu-user, the
host's protoc, header-only libraries and libgpiod-dev, and the arm64 libraries
(libprotobuf-dev libfmt-dev libssl-dev libgtest-dev libgmock-dev libgpiod-dev :arm64) at
the version of the host's package, with --no-remove so no amd64 package is ever removed.

  --build-dir DIR     the cross build's folder (default: build-aarch64 in the repository)
  --test              also build the tests without MuJoCo (FLOCKE_BUILD_TESTS=ON: proto
                      framing, core, client) and run them under qemu with ctest, then the
                      command-trace check (deploy/check-aarch64-commands.sh): the same brain
                      gives bit-identical motor commands natively and under qemu
  --native-build DIR  the host build whose flocke-command-trace the check compares with
                      (built there if needed, e.g. the README's build/); default: a native
                      no-MuJoCo build in DIR/native
  --jobs N            parallel build and test jobs (default: nproc)
  --no-install        do not run apt-get; fail if something is missing
  --install-only      only install the packages, then exit
  -h, --help          this text
EOF
}

die() { echo "build-aarch64: error: $*" >&2; exit 1; }
say() { echo "build-aarch64: $*"; }

repo=$(cd "$(dirname "$(readlink -f "$0")")/.." && pwd)
build_dir="$repo/build-aarch64" native_build="" run_tests=0 jobs=$(nproc) install=1
install_only=0
while [ $# -gt 0 ]; do
  case "$1" in
    --build-dir) [ $# -ge 2 ] || die "--build-dir needs a folder"; build_dir=$2; shift 2 ;;
    --native-build) [ $# -ge 2 ] || die "--native-build needs a folder"; native_build=$2; shift 2 ;;
    --test) run_tests=1; shift ;;
    --jobs) { [ $# -ge 2 ] && [[ $2 =~ ^[1-9][0-9]*$ ]]; } || die "--jobs needs a positive number"
            jobs=$2; shift 2 ;;
    --no-install) install=0; shift ;;
    --install-only) install_only=1; shift ;;
    -h|--help) usage; exit 0 ;;
    *) die "unknown option '$1' (see --help)" ;;
  esac
done
[ "$install" -eq 1 ] || [ "$install_only" -eq 0 ] || die "--no-install and --install-only exclude each other"
build_dir=$(realpath -m "$build_dir")
[ -z "$native_build" ] || native_build=$(realpath -m "$native_build")

# --- Packages ------------------------------------------------------------------------------
# The host's: the cross compiler, qemu, protoc (runs at build time), header-only libraries
# (arch-independent packages; Boost's headers are the same on every architecture, and
# flocke-robot links none of Boost's compiled libraries), and libgpiod-dev for the native
# build. The target's: every library that is linked, as :arm64 (all Multi-Arch: same).
host_packages=(
  cmake make pkgconf crossbuild-essential-arm64 qemu-user protobuf-compiler
  libeigen3-dev libcli11-dev nlohmann-json3-dev libboost-dev libgpiod-dev
)
arm64_packages=(libprotobuf-dev libfmt-dev libssl-dev libgtest-dev libgmock-dev libgpiod-dev)

installed() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"; }

install_packages() {
  local sudo_cmd="" missing=() p version
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || die "not root and no sudo: run as root to install packages"
    sudo_cmd="sudo"
  fi
  command -v apt-get >/dev/null || die "no apt-get: this script needs a Debian 12 host"
  export DEBIAN_FRONTEND=noninteractive
  local need_update=0
  if ! dpkg --print-foreign-architectures | grep -qx arm64; then
    say "adding the arm64 architecture to dpkg"
    $sudo_cmd dpkg --add-architecture arm64
    need_update=1
  fi
  for p in "${host_packages[@]}"; do installed "$p" || missing+=("$p"); done
  for p in "${arm64_packages[@]}"; do installed "$p:arm64" || missing+=("$p:arm64"); done
  if [ ${#missing[@]} -eq 0 ] && [ "$need_update" -eq 0 ]; then
    say "all $((${#host_packages[@]} + ${#arm64_packages[@]})) packages present"
    return
  fi
  say "installing ${missing[*]}"
  local start=$SECONDS
  $sudo_cmd apt-get update -qq || die "apt-get update failed"
  # A Multi-Arch: same library has one version on both architectures: ask for the arm64
  # package at the host's installed version where the archive still has it, so the host's
  # is not upgraded under the native build (else apt upgrades both to the candidate), and
  # --no-remove makes apt fail rather than remove anything.
  local request=()
  for p in "${missing[@]}"; do
    if [[ $p == *:arm64 ]] && version=$(dpkg-query -W -f='${Version}' "${p%:arm64}:amd64" 2>/dev/null) \
        && [ -n "$version" ] \
        && apt-cache madison "$p" | awk -F' [|] ' -v v="$version" '$2 == v { f = 1 } END { exit !f }'; then
      request+=("$p=$version")
    else
      request+=("$p")
    fi
  done
  $sudo_cmd apt-get install -y -qq --no-install-recommends --no-remove "${request[@]}" \
    || die "apt-get install failed for: ${request[*]}"
  say "packages installed in $((SECONDS - start)) s"
}

if [ "$install" -eq 1 ]; then
  install_packages
else
  for p in "${host_packages[@]}"; do installed "$p" || die "missing package $p (run without --no-install)"; done
  for p in "${arm64_packages[@]}"; do installed "$p:arm64" || die "missing package $p:arm64 (run without --no-install)"; done
fi
[ "$install_only" -eq 0 ] || exit 0

command -v aarch64-linux-gnu-g++ >/dev/null || die "no aarch64-linux-gnu-g++ (crossbuild-essential-arm64)"
command -v qemu-aarch64 >/dev/null || die "no qemu-aarch64 (qemu-user)"

# --- Configure and build -------------------------------------------------------------------
tests=OFF
[ "$run_tests" -eq 0 ] || tests=ON
start=$SECONDS
say "configuring $build_dir (aarch64, Release, FLOCKE_WITH_MUJOCO=OFF, FLOCKE_BUILD_TESTS=$tests)"
mkdir -p "$build_dir"
cmake -S "$repo" -B "$build_dir" -DCMAKE_TOOLCHAIN_FILE="$repo/deploy/aarch64-toolchain.cmake" \
  -DCMAKE_BUILD_TYPE=Release -DFLOCKE_WITH_MUJOCO=OFF -DFLOCKE_BUILD_TESTS=$tests \
  >"$build_dir/configure.log" 2>&1 \
  || { cat "$build_dir/configure.log" >&2; die "configure failed (log: $build_dir/configure.log)"; }
say "building with $jobs jobs"
cmake --build "$build_dir" -j "$jobs" || die "the aarch64 build failed"
build_seconds=$((SECONDS - start))

robot="$build_dir/bin/flocke-robot"
[ -x "$robot" ] || die "no $robot after the build"
file -b "$robot" 2>/dev/null | grep -q aarch64 || [ ! -x "$(command -v file)" ] \
  || die "$robot is not an aarch64 program: $(file -b "$robot")"
aarch64-linux-gnu-strip -o "$robot.stripped" "$robot"
mib() { awk -v b="$(stat -c %s "$1")" 'BEGIN { printf "%.1f", b / 1048576 }'; }
say "built in ${build_seconds} s: $robot"
echo "aarch64 flocke-robot: $(mib "$robot") MiB, stripped $(mib "$robot.stripped") MiB"
# It starts under qemu (the arm64 libraries it links are installed by multiarch).
qemu-aarch64 "$robot" --help >/dev/null \
  || die "$robot --help fails under qemu-aarch64"

[ "$run_tests" -eq 1 ] || exit 0

# --- Tests under qemu ----------------------------------------------------------------------
start=$SECONDS
say "running the unit tests under qemu-aarch64 (ctest -j $jobs)"
# A test that hangs under qemu fails after 15 minutes instead of holding CI to its limit.
ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" --timeout 900 \
  || die "unit tests failed under qemu"
say "unit tests under qemu took $((SECONDS - start)) s"

check_args=(--aarch64-build "$build_dir" --jobs "$jobs")
[ -z "$native_build" ] || check_args+=(--native-build "$native_build")
"$repo/deploy/check-aarch64-commands.sh" "${check_args[@]}" \
  || die "the native against qemu command-trace check failed (see above)"
