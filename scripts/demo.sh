#!/usr/bin/env bash
# Installs the dependencies, builds tfc and runs the main demo.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
export CCACHE_BASEDIR="$PWD"  # the compiler cache, when installed, serves every clone
cmake -S . -B build -G Ninja -DTFC_BUILD_TESTS=OFF -DTFC_BUILD_BENCHMARKS=OFF
cmake --build build --parallel 2 --target lqr_designs formation_sim
./build/apps/lqr_designs
./build/apps/formation_sim --list
./build/apps/formation_sim --scenario scenarios/ch3_heading_smc.toml --out out/ch3_heading_smc --plot
