#!/usr/bin/env bash
# Installs every Debian package riskplan needs to build, test, benchmark and plot.
# Idempotent: apt-get skips what is already installed. Run as root (or with sudo).
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libeigen3-dev libceres-dev libsuitesparse-dev   # optimiser (Ceres 2.1 + SuiteSparse)
  libyaml-cpp-dev                                  # scenario files
  libompl-dev libboost-serialization-dev libboost-filesystem-dev libboost-system-dev libode-dev  # BIT* sampling planner (OMPL links these)
  libgtest-dev libgmock-dev libbenchmark-dev       # tests and benchmarks
  libstb-dev                                       # PNG/PGM decoding for map_server maps
  nlohmann-json3-dev                               # metrics.json read/write
  libcli11-dev                                     # command-line parsing
  python3 python3-matplotlib python3-numpy         # figures and animations
  # The riskplan Python module and its tests: pybind11 is Debian's standard binding generator
  # (writing a CPython C-API layer ourselves would be more code and more bugs).
  pybind11-dev python3-dev python3-pytest
  clang libclang-rt-14-dev                         # fuzz targets (libFuzzer, .ci/run)
)

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages already installed"
  exit 0
fi
echo "install_deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
