#!/usr/bin/env bash
# Installs every Debian (bookworm) package tfc needs to build, test, plot and
# benchmark. Idempotent; run as root (or with sudo available).
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev          # Eigen 3.4
  libsundials-dev        # SUNDIALS 6 (CVODE)
  catch2                 # Catch2 v2
  libgnuplot-iostream-dev libboost-iostreams-dev libboost-dev gnuplot-nox
  graphviz               # dot: the block diagrams of docs/ (scripts/figures.sh)
  libtomlplusplus-dev    # toml++ (scenario files)
  libcli11-dev           # CLI11 (command line)
  nlohmann-json3-dev     # JSON output
  libhdf5-dev            # HDF5 output (serial)
  libbenchmark-dev       # Google Benchmark (benchmarks/)
  libslicot-dev          # SLICOT: the Riccati test and benchmark baseline (never linked by the library)
  ccache                 # compiler cache (used when present)
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && { echo "install-deps: all ${#packages[@]} packages present"; exit 0; }

SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends -o Dpkg::Use-Pty=0 "${missing[@]}" >/dev/null
echo "install-deps: installed ${missing[*]}"
