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
  python3-dev python3-venv  # the Python package (python/) and its .venv
  slurm-wlm munge        # the Slurm backend's test cluster (scripts/slurm-local.sh)
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
else
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends -o Dpkg::Use-Pty=0 "${missing[@]}" >/dev/null
  echo "install-deps: installed ${missing[*]}"
fi

# The Python environment (TFC_VENV, default .venv in the checkout) from Debian's python3,
# with the pinned packages of python/requirements.txt; made again when that file changes.
# Only a folder this script made (it holds the stamp) is ever replaced.
cd "$(dirname "$0")/.."
requirements=$PWD/python/requirements.txt
venv=${TFC_VENV:-.venv}
stamp=$venv/tfc-requirements.txt
if ! cmp -s "$requirements" "$stamp" 2>/dev/null; then
  if [ -e "$venv" ] && [ ! -e "$stamp" ]; then
    echo "install-deps: $venv exists and was not made by tfc: remove it, or name another folder with TFC_VENV" >&2
    exit 1
  fi
  rm -rf "$venv"
  /usr/bin/python3 -m venv "$venv"
  "$venv/bin/python" -m pip install -q --disable-pip-version-check -r "$requirements"
  cp "$requirements" "$stamp"
  echo "install-deps: $venv made from python/requirements.txt"
else
  echo "install-deps: $venv up to date"
fi
