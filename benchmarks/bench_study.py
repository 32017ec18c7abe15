"""The study tool's cost beyond the simulation, and its throughput on 1 and 2 local workers
and on a Dask LocalCluster (docs/studies.md).

    PYTHONPATH=build/python .venv/bin/python benchmarks/bench_study.py [--runs 1000] [--json FILE]

- simulation: the median time of one run of the scenario (the NXT hold, 20 s of it)
  through tfc._core, as
  formation_sim would do it (reading the file, building, simulating, the summary);
- local 1, local 2: a study of RUNS runs (replicates of the scenario, each with its own
  seed) on 1 and on 2 threads; the overhead per run is the wall time per run on 1 thread
  beyond the simulation's median;
- dask: the same study on a LocalCluster of 2 worker processes, the cluster's start
  included.
Each study runs REPEATS times; the medians are reported. Without --smoke, the run fails if
the overhead exceeds 5 ms per run or 2 workers give less than 1.8 times one's throughput.
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

from tfc import _core, study

ROOT = Path(__file__).resolve().parents[1]


T_END = 20.0  # s of the NXT hold: runs of some 25 ms


def study_file(folder: Path, scenario: Path, runs: int) -> Path:
    path = folder / "bench.toml"
    path.write_text(f'[study]\nname = "bench"\nscenario = "{scenario}"\nseed = 1\n'
                    f'replicates = {runs}\nseed_key = "seed"\n[study.set]\nsimulation.t_end_s = {T_END}\n')
    return path


def timed_study(path: Path, out: Path, **options) -> float:
    start = time.perf_counter()
    study.run(path, out=out, progress=False, quiet=True, **options)
    return time.perf_counter() - start


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", default=str(ROOT / "scenarios" / "ch5_nxt_lqr_hold.toml"))
    p.add_argument("--runs", type=int, default=1000)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--smoke", action="store_true", help="20 runs, once, no verdict")
    p.add_argument("--json", help="write the figures here")
    a = p.parse_args()
    if a.smoke:
        a.runs, a.repeats = 20, 1
    scenario = Path(a.scenario)
    direct = []
    for _ in range(max(20, a.runs // 10)):
        start = time.perf_counter()
        _core._run(str(scenario), True, [f"simulation.t_end_s={T_END}"], "", False)
        direct.append(time.perf_counter() - start)
    simulation = statistics.median(direct)
    walls: dict[str, list[float]] = {"local 1": [], "local 2": [], "dask": []}
    with tempfile.TemporaryDirectory(prefix="bench-study-") as tmp:
        folder = Path(tmp)
        path = study_file(folder, scenario, a.runs)
        for r in range(a.repeats):
            walls["local 1"].append(timed_study(path, folder / f"l1-{r}", workers=1))
            walls["local 2"].append(timed_study(path, folder / f"l2-{r}", workers=2))
            walls["dask"].append(timed_study(path, folder / f"d-{r}", backend="dask", dask_local=2))
    median = {k: statistics.median(v) for k, v in walls.items()}
    per_run = median["local 1"] / a.runs
    overhead = per_run - simulation
    speedup = median["local 1"] / median["local 2"]
    figures = {
        "scenario": scenario.name, "runs": a.runs, "repeats": a.repeats,
        "simulation_median_s": simulation, "overhead_per_run_s": overhead, "speedup_2_workers": speedup,
        **{f"{k.replace(' ', '_')}_runs_per_s": a.runs / v for k, v in median.items()},
        **{f"{k.replace(' ', '_')}_wall_s": v for k, v in median.items()},
    }
    print(f"{scenario.name}: {a.runs} runs, median of {a.repeats}")
    print(f"  simulation (one run through tfc._core): {simulation * 1e3:.2f} ms")
    for k, v in median.items():
        print(f"  {k:8s}: {v:7.2f} s, {a.runs / v:7.1f} runs/s")
    print(f"  overhead per run beyond the simulation: {overhead * 1e3:.2f} ms (limit 5 ms)")
    print(f"  2 workers against 1: {speedup:.2f}x (at least 1.8x)")
    if a.json:
        Path(a.json).write_text(json.dumps(figures, indent=2) + "\n")
    if a.smoke:
        return 0
    return 0 if overhead <= 5e-3 and speedup >= 1.8 else 1


if __name__ == "__main__":
    sys.exit(main())
