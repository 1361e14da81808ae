#!/usr/bin/env bash
# Installs every build and test dependency of Flocke from Debian 12 packages.
# Idempotent: when everything is already installed it only checks and exits (about a second).
set -euo pipefail

packages=(
  build-essential cmake pkg-config git
  libeigen3-dev
  libmujoco-dev libqhull-dev  # Debian's mujoco CMake config names libqhull_r's headers
  libgl-dev libopengl-dev libglx-dev  # Debian's mujoco CMake config calls find_dependency(OpenGL)
  libboost-dev libboost-system-dev
  libprotobuf-dev protobuf-compiler
  libsqlite3-dev
  libgtest-dev libgmock-dev
  libbenchmark-dev
  libcli11-dev
  libspdlog-dev libfmt-dev
  nlohmann-json3-dev
  libtomlplusplus-dev
  libzstd-dev
  libssl-dev
  openssl  # the command that makes the TLS tests' certificate (tests/server/security_test.cpp)
  libfftw3-dev
  libgpiod-dev  # the HC-SR04 sonar's GPIO lines (client/hardware)
  clang libclang-rt-14-dev  # libFuzzer targets (tests/fuzz)
  python3-protobuf          # the wire spoken from Python (tests/proto)
  libjs-chart.js            # the dashboard's charts, compiled into flocke-server (server/web)
  chromium chromium-driver python3-selenium  # the dashboard's tests in a real browser (tests/web)
  pybind11-dev python3-pybind11 python3-dev  # `import flocke`, built by CMake (python/)
  python3-numpy python3-pandas python3-matplotlib python3-pytest  # its arrays, tests, examples/
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
sudo_cmd=""
if [ "$(id -u)" -ne 0 ]; then sudo_cmd="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$sudo_cmd apt-get update -qq
$sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}"
