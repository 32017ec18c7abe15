#!/usr/bin/env bash
# Installs the dependencies, builds tfc and runs the test suite (benchmarks excluded;
# run them with `ctest --test-dir build -L benchmark`, their smoke run with `-L smoke`).
# Prints one line per stage with its wall time.
# Environment: BUILD_DIR (default build); TFC_SANITIZE (e.g. address,undefined) builds
# at -O1 with the sanitizers, without benchmarks, examples, the numerics-only tests and the
# long scenario runs (tests/CMakeLists.txt);
# TFC_NUMERICS_FROM (with TFC_SANITIZE): a Release build folder whose Riccati and geometry
# libraries the sanitizer build links instead of compiling them (.ci/run);
# CI=true turns warnings into errors; TFC_VENV: the Python environment (default .venv, made
# by scripts/install-deps.sh), whose python builds and tests the Python package.
set -euo pipefail
cd "$(dirname "$0")/.."
stage() {  # stage NAME COMMAND...: runs the command, then prints the stage's time
  local name=$1 start=$SECONDS
  shift
  "$@"
  echo "== stage: $name: $((SECONDS - start)) s"
}
stage install-deps bash scripts/install-deps.sh
build=${BUILD_DIR:-build}
# Sources reach ccache relative to the checkout, so that another clone hits the cache.
export CCACHE_BASEDIR="$PWD"
# The examples are built and run once, by the installed package's consumer
# (install_and_consume), as a user builds them, not a second time in the build tree.
args=(-DTFC_BUILD_TESTS=ON -DTFC_BUILD_BENCHMARKS=ON -DTFC_BUILD_EXAMPLES=OFF
      -DTFC_WERROR="$([ "${CI:-}" = true ] && echo ON || echo OFF)"
      -DTFC_BUILD_PYTHON=ON -DPython_EXECUTABLE="$PWD/${TFC_VENV:-.venv}/bin/python")
exclude='benchmark|smoke'
label=""
if [ -n "${TFC_SANITIZE:-}" ]; then
  # Sanitizers want frame pointers and little inlining; -O1 keeps the tests quick (-O0
  # saved 4 % of the build and cost five times the test time, docs/development.md).
  # No Python module: an instrumented one would not load into an uninstrumented python.
  args+=(-DTFC_SANITIZE="$TFC_SANITIZE" -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG=-O1
         -DTFC_BUILD_BENCHMARKS=OFF -DTFC_LONG_TESTS=OFF -DTFC_BUILD_PYTHON=OFF)
  exclude='benchmark|smoke|long|packaging'
  label="sanitizer "
  # Linking another build's numerics, it has none of its own to install.
  [ -n "${TFC_NUMERICS_FROM:-}" ] && args+=(-DTFC_NUMERICS_FROM="$TFC_NUMERICS_FROM" -DTFC_INSTALL=OFF)
fi
stage "${label}configure" cmake -S . -B "$build" -G Ninja "${args[@]}"
stage "${label}build" cmake --build "$build" --parallel 2
stage "${label}tests" ctest --test-dir "$build" --output-on-failure --parallel 2 -LE "$exclude"
