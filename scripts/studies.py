"""Runs the studies of docs/studies.md and draws their figures (docs/figures/study_*.png).

    PYTHONPATH=build/python .venv/bin/python scripts/studies.py [--out out/studies]

Each study runs on the local backend into OUT/<name> (a second call resumes and skips what
is done); the figures are drawn by gnuplot from the Parquet tables, and the figures'
numbers are printed for the docs.
"""
from __future__ import annotations

import argparse
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

from tfc import study

ROOT = Path(__file__).resolve().parents[1]
STUDIES = ROOT / "scenarios" / "studies"
FIGURES = ROOT / "docs" / "figures"


def gnuplot(script: str) -> None:
    subprocess.run(["gnuplot"], input=script, text=True, check=True)


def nxt(out: Path, tmp: Path) -> None:
    bounds = {"lqr": 0.05, "pid": 0.10}
    columns = []
    for law, bound in bounds.items():
        table = pq.read_table(study.run(STUDIES / f"nxt_{law}_seeds.toml", out=out / f"nxt_{law}_seeds",
                                        quiet=True)).to_pandas()
        ok = table[table["status"] == "ok"]
        error = np.sort(ok["metrics.max_abs_error_moving_m"].to_numpy()) * 100
        share = np.arange(1, len(error) + 1) / len(error)
        np.savetxt(tmp / f"{law}.dat", np.column_stack([error, share]))
        print(f"nxt {law}: {len(ok)} of {len(table)} runs; max |error| while moving: median {np.median(error):.2f} cm, "
              f"95 % {np.percentile(error, 95):.2f} cm, max {error.max():.2f} cm; above {bound * 100:.0f} cm: "
              f"{np.mean(error > bound * 100) * 100:.1f} %")
        columns.append((law, bound))
    gnuplot(f"""set terminal pngcairo size 900,500 font ",11"
set output "{FIGURES / 'study_nxt_seeds.png'}"
set title "Chapter 5 followers over 1000 seeds each: largest |error| while the leader moves"
set xlabel "largest |distance error| while moving [cm]"; set ylabel "share of runs at or below"
set key top left; set grid; set yrange [0:1.02]; set xrange [0:12]
set arrow from 5,0 to 5,1.02 nohead dt 2 lc rgb "#1f77b4"; set label "5 cm (LQR)" at 5.1,0.1
set arrow from 10,0 to 10,1.02 nohead dt 2 lc rgb "#d62728"; set label "10 cm (PID)" at 10.1,0.5
plot "{tmp / 'lqr.dat'}" u 1:2 w l lw 2 lc rgb "#1f77b4" t "LQR", \\
     "{tmp / 'pid.dat'}" u 1:2 w l lw 2 lc rgb "#d62728" t "PID"
""")


def latency_loss(out: Path, tmp: Path) -> None:
    table = pq.read_table(study.run(STUDIES / "formation_latency_loss.toml", out=out / "formation_latency_loss",
                                    quiet=True)).to_pandas()
    ok = table[table["status"] == "ok"]
    latency = ok["set.network.latency_s"].to_numpy() * 1e3
    loss = ok["set.network.loss_probability"].to_numpy() * 100
    diverged = ok["metrics.network.diverged_links"].to_numpy()
    peak = ok["metrics.network.peak_link_error_m"].to_numpy()
    margin = ok["metrics.network.link_margins.delay_margin_s"].iloc[0] * 1e3
    period = 5.0  # ms: the broadcast's period in ch6_network_loss
    with open(tmp / "map.dat", "w") as f:
        for lat in np.unique(latency):
            for x, y, d, p in sorted(zip(latency, loss, diverged, peak)):
                if x == lat:
                    f.write(f"{x} {y} {np.log10(max(p, 1e-3))} {d}\n")
            f.write("\n")
    stable_latency = latency[(diverged == 0) & (loss == 0)]
    print(f"latency x loss: {len(ok)} of {len(table)} runs; diverged in {np.mean(diverged > 0) * 100:.1f} %; "
          f"loss-free runs hold up to {stable_latency.max():.1f} ms of latency; the margin {margin:.1f} ms less "
          f"the {period:.0f} ms period gives {margin - period:.1f} ms")
    step = np.diff(np.unique(latency))[0]
    gnuplot(f"""set terminal pngcairo size 900,600 font ",11"
set output "{FIGURES / 'study_formation_latency_loss.png'}"
set title "Chapter 4 LQR formation over its network: peak link error (log10 m), x = a link diverged"
set xlabel "latency [ms]"; set ylabel "messages lost, in bursts of 5 [%]"
set view map; set palette defined (0 "#fff7ec", 1 "#fc8d59", 2 "#7f0000"); set cblabel "log10 peak link error [m]"
set xrange [{latency.min() - step / 2}:{latency.max() + step / 2}]; set yrange [-1.5:58.5]
set arrow from {margin - period},-1.5 to {margin - period},58.5 nohead lw 2 lc rgb "#1f77b4" front
set label "delay margin {margin:.1f} ms\\nless the {period:.0f} ms period" at {margin - period - 13},4 front tc rgb "#1f77b4"
set key top left opaque
plot "{tmp / 'map.dat'}" u 1:2:3 w image notitle, "" u 1:($4 > 0 ? $2 : 1/0) w p pt 2 ps 1.2 lc rgb "black" t "diverged"
""")


def obstacle_fields(out: Path) -> None:
    table = pq.read_table(study.run(STUDIES / "obstacle_fields.toml", out=out / "obstacle_fields",
                                    quiet=True)).to_pandas()
    ok = table[table["status"] == "ok"]
    clearance = ok["metrics.obstacles.clearance_min_m"].to_numpy()
    infeasible = ok["metrics.obstacles.infeasible_max_s"].to_numpy()
    print(f"obstacle fields: {len(ok)} of {len(table)} runs ({len(table) - len(ok)} refused: "
          f"{sorted(set(table.loc[table['status'] != 'ok', 'error'].str.split(':').str[0]))}); "
          f"collisions (clearance < 0) in {np.mean(clearance < 0) * 100:.1f} %; clearance min {clearance.min():.6f} m, "
          f"median {np.median(clearance):.6f} m; infeasible in {np.mean(infeasible > 0) * 100:.1f} % of the fields, "
          f"at most {infeasible.max():.1f} s; re-formed in {ok['metrics.obstacles.reformed'].mean() * 100:.0f} %")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="out/studies")
    a = p.parse_args()
    out = Path(a.out)
    with tempfile.TemporaryDirectory(prefix="tfc-studies-") as tmp:
        nxt(out, Path(tmp))
        latency_loss(out, Path(tmp))
    obstacle_fields(out)


if __name__ == "__main__":
    main()
