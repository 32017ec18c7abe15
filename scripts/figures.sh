#!/usr/bin/env bash
# Regenerates every figure of docs/: the block diagrams from the programs that build them
# (Graphviz), and the scenarios' (formation_sim --plot on each scenarios/*.toml, the PNGs
# copied to docs/figures/<scenario>_<figure>.png).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DTFC_BUILD_EXAMPLES=ON > /dev/null
cmake --build build --parallel 2 --target formation_sim
mkdir -p docs/figures out
# The block diagrams, drawn from the diagrams themselves (Graphviz).
cmake --build build --parallel 2 --target mimo_lqr
./build/examples/mimo_lqr --dot | sed -n '/^digraph/,$p' | dot -Tpng -o docs/figures/mimo_lqr_diagram.png
# The Kalman filter's consistency over 100 runs (examples/kalman_consistency.cpp): the
# averaged NEES and NIS against time, with their 95 % chi-square bands.
cmake --build build --parallel 2 --target kalman_consistency
./build/examples/kalman_consistency --csv out/kalman_consistency.csv
gnuplot <<'PLOT'
set terminal pngcairo size 900,640 font ",10"
set output "docs/figures/estimation_nees_nis.png"
set datafile separator ","
set multiplot layout 2,1 margins 0.1,0.97,0.09,0.94 spacing 0,0.08
set title "Kalman filter on a cart, 100 runs: NEES (2 states) and NIS (1 reading), 95 % bands"
set ylabel "average NEES"
set logscale y
set key top right
plot "out/kalman_consistency.csv" using 1:4 with lines dt 2 lc "black" title "95 % band", \
     "" using 1:5 with lines dt 2 lc "black" notitle, \
     "" using 1:2 with lines lw 1.5 lc rgb "#1f77b4" title "filter told Q", \
     "" using 1:3 with lines lw 1.5 lc rgb "#d62728" title "filter told Q / 100"
unset title
set key top left
set ylabel "average NIS"
set xlabel "t [s]"
plot "out/kalman_consistency.csv" using 1:8 with lines dt 2 lc "black" title "95 % band", \
     "" using 1:9 with lines dt 2 lc "black" notitle, \
     "" using 1:6 with lines lw 1.5 lc rgb "#1f77b4" title "filter told Q", \
     "" using 1:7 with lines lw 1.5 lc rgb "#d62728" title "filter told Q / 100"
unset multiplot
PLOT
# The formations' parts, drawn from the formations themselves (formation_sim --dot).
for name in ch4_dropout ch6_safe_area; do
  ./build/apps/formation_sim --scenario "scenarios/$name.toml" --dot | dot -Tpng -o "docs/figures/${name}_formation.png"
done
for file in scenarios/*.toml; do
  name=$(basename "$file" .toml)
  ./build/apps/formation_sim --scenario "$file" --out "out/$name" --plot
  for png in "out/$name"/*.png; do cp "$png" "docs/figures/${name}_$(basename "$png")"; done
done
