#!/usr/bin/env bash
# Regenerates every figure of docs/: the block diagrams from the programs that build them
# (Graphviz), and the scenarios' (formation_sim --plot on each scenarios/*.toml, the PNGs
# copied to docs/figures/<scenario>_<figure>.png).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DTFC_BUILD_EXAMPLES=ON > /dev/null
cmake --build build --parallel 2 --target formation_sim
mkdir -p docs/figures
# The block diagrams, drawn from the diagrams themselves (Graphviz).
cmake --build build --parallel 2 --target mimo_lqr
./build/examples/mimo_lqr --dot | sed -n '/^digraph/,$p' | dot -Tpng -o docs/figures/mimo_lqr_diagram.png
# The formations' parts, drawn from the formations themselves (formation_sim --dot).
for name in ch4_dropout ch6_safe_area; do
  ./build/apps/formation_sim --scenario "scenarios/$name.toml" --dot | dot -Tpng -o "docs/figures/${name}_formation.png"
done
for file in scenarios/*.toml; do
  name=$(basename "$file" .toml)
  ./build/apps/formation_sim --scenario "$file" --out "out/$name" --plot
  for png in "out/$name"/*.png; do cp "$png" "docs/figures/${name}_$(basename "$png")"; done
done
