#!/usr/bin/env bash
# Installs the dependencies, builds tfc and runs the test suite (benchmarks excluded;
# run them with `ctest --test-dir build -L benchmark`).
# Environment: BUILD_DIR (default build), TFC_SANITIZE (e.g. address,undefined),
# CI=true turns warnings into errors.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
build=${BUILD_DIR:-build}
args=(-DTFC_BUILD_TESTS=ON -DTFC_BUILD_BENCHMARKS=ON
      -DTFC_WERROR="$([ "${CI:-}" = true ] && echo ON || echo OFF)")
if [ -n "${TFC_SANITIZE:-}" ]; then
  # Sanitizers want frame pointers and little inlining; -O1 keeps the tests quick.
  args+=(-DTFC_SANITIZE="$TFC_SANITIZE" -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG=-O1)
fi
cmake -S . -B "$build" -G Ninja "${args[@]}"
cmake --build "$build" --parallel 2
ctest --test-dir "$build" --output-on-failure --parallel 2 -LE benchmark
