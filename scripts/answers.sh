#!/usr/bin/env bash
# Regenerates tests/answers/<scenario>.json, the answer file of every shipped scenario
# (its metrics and event counts; the tolerances in a file are kept), from a Release
# build of formation_sim. Review the diff before committing it.
# Environment: BUILD_DIR (default build).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${BUILD_DIR:-build}
[ -f "$build/CMakeCache.txt" ] || cmake -S . -B "$build" -G Ninja
cmake --build "$build" --parallel 2 --target formation_sim
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for file in scenarios/*.toml; do
  name=$(basename "$file" .toml)
  "$build/apps/formation_sim" --scenario "$file" --out "$out/$name" --write-answer "tests/answers/$name.json" >/dev/null
  echo "answers: tests/answers/$name.json"
done
git status --short tests/answers
