#!/usr/bin/env bash
# Regenerates every figure of docs/ from the scenarios: runs formation_sim --plot on
# each scenarios/*.toml and copies the PNGs to docs/figures/<scenario>_<figure>.png.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja > /dev/null
cmake --build build --parallel 2 --target formation_sim
mkdir -p docs/figures
for file in scenarios/*.toml; do
  name=$(basename "$file" .toml)
  ./build/apps/formation_sim --scenario "$file" --out "out/$name" --plot
  for png in "out/$name"/*.png; do cp "$png" "docs/figures/${name}_$(basename "$png")"; done
done
