"""tfc.study: plans, seeds, ids, resuming, failures, shards and the local backend."""
import re
import subprocess
import sys

import numpy as np
import pyarrow.parquet as pq
import pytest

import tfc
from tfc import study
from conftest import SCENARIOS

NXT = SCENARIOS / "ch5_nxt_lqr_hold.toml"


def write_study(folder, body, scenario=NXT):
    path = folder / "study.toml"
    path.write_text(f'[study]\nname = "s"\nscenario = "{scenario}"\n' + body)
    return path


GRID = """seed = 11
replicates = 3
seed_key = "seed"
[[axis]]
key = "simulation.t_end_s"
values = [10.0, 15.0]
[[axis]]
key = "follower.rate_limit_pct_per_s"
grid = [50.0, 150.0, 3]
"""


def test_a_plan_is_the_grid_times_the_replicates_with_spawned_seeds(tmp_path):
    s = study.load(write_study(tmp_path, GRID))
    runs = study.plan(s)
    assert s.size == len(runs) == 2 * 3 * 3
    assert [r.overrides["follower.rate_limit_pct_per_s"] for r in runs[:9:3]] == [50.0, 100.0, 150.0]
    seeds = [r.overrides["seed"] for r in runs[:3]]
    assert len(set(seeds)) == 3
    # Every point gets the same replicate seeds (common random numbers across the grid).
    assert [r.overrides["seed"] for r in runs[3:6]] == seeds
    assert len({r.id for r in runs}) == len(runs)
    assert study.plan(study.load(s.file)) == runs  # replayable: the same plan again
    other = study.load(write_study(tmp_path, GRID.replace("seed = 11", "seed = 12")))
    assert [r.overrides["seed"] for r in study.plan(other)[:3]] != seeds


def test_draws_and_a_latin_hypercube(tmp_path):
    s = study.load(write_study(tmp_path, """seed = 3
samples = 40
[[axis]]
key = "controller.kp"
lhs = [40.0, 80.0]
[[axis]]
key = "controller.kd"
uniform = [1.0, 2.0]
[[axis]]
key = "leader.power_pct"
choice = [20, 30]
"""))
    runs = study.plan(s)
    kp = np.array([r.overrides["controller.kp"] for r in runs])
    # One point in each of the 40 strata of [40, 80].
    assert sorted(np.floor((kp - 40) / 1.0).astype(int)) == list(range(40))
    kd = np.array([r.overrides["controller.kd"] for r in runs])
    assert kd.min() >= 1 and kd.max() < 2 and kd.std() > 0.2
    assert {r.overrides["leader.power_pct"] for r in runs} == {20, 30}


def test_bad_study_files_are_refused_naming_the_key(tmp_path):
    cases = {
        "[[axis]]\nkey = \"a\"\nvalues = []\n": "axis[0].values",
        "[[axis]]\nkey = \"a\"\ngrid = [0, 1]\n": "axis[0].grid",
        "[[axis]]\nkey = \"a\"\nuniform = [2, 1]\n": "axis[0].uniform",
        "[[axis]]\nkey = \"a\"\nvalues = [1]\nuniform = [0, 1]\n": "axis[0]",
        "replicates = 3\n": "study.replicates",
        "runs = 3\n": "study.runs",
    }
    for body, key in cases.items():
        with pytest.raises(study.StudyError, match=re.escape(f"key '{key}")) as caught:
            study.load(write_study(tmp_path, body))
        assert isinstance(caught.value, tfc.InputError) and str(tmp_path) in str(caught.value)
    with pytest.raises(study.StudyError, match="names no file"):
        study.load(write_study(tmp_path, "", scenario=tmp_path / "none.toml"))


def test_a_local_study_resumes_and_records_failures(tmp_path, capsys):
    body = GRID + '[[axis]]\nkey = "follower.period_s"\nvalues = [0.005, -1.0]\n'  # -1: refused by the scenario
    path = write_study(tmp_path, body)
    out = tmp_path / "out"
    table = pq.read_table(study.run(path, out=out, progress=False)).to_pandas()
    assert len(table) == 36 and list(table["run"]) == list(range(36))
    failed = table[table["status"] == "failed"]
    assert len(failed) == 18 and failed["error"].str.contains("ScenarioError").all()
    assert failed["error"].str.contains("follower.period_s").all()
    ok = table[table["status"] == "ok"]
    assert ok["metrics.final_error_m"].notna().all() and (ok["solver.steps"] > 0).all()
    assert "runs x" in capsys.readouterr().err  # the estimate, before the study starts
    # A second start finds every run done, and runs none again.
    journal = (out / "results.jsonl").read_text()
    study.run(path, out=out, progress=False)
    assert (out / "results.jsonl").read_text() == journal
    # A study stopped half-way: the runs not in the journal are run, the others kept.
    lines = journal.splitlines(keepends=True)
    (out / "results.jsonl").write_text("".join(lines[:10]) + lines[10][:5])  # and one line cut short
    again = pq.read_table(study.run(path, out=out, progress=False)).to_pandas()
    assert len(again) == 36
    same = ["run", "id", "status", "set.seed", "metrics.final_error_m"]
    assert again[same].equals(table[same])


def test_sharded_and_merged_is_the_one_shot_table(tmp_path):
    path = write_study(tmp_path, GRID)
    one = pq.read_table(study.run(path, out=tmp_path / "one", progress=False)).to_pandas()
    for k in range(3):
        study.run(path, out=tmp_path / "sharded", shard=(k, 3), progress=False)
    with pytest.raises(study.StudyError, match=r"shards \[0\] of 3"):
        (tmp_path / "sharded" / "shard-0-of-3.parquet").rename(tmp_path / "aside.parquet")
        study.merge(tmp_path / "sharded")
    (tmp_path / "aside.parquet").rename(tmp_path / "sharded" / "shard-0-of-3.parquet")
    merged = pq.read_table(study.merge(tmp_path / "sharded")).to_pandas()
    timing = ["wall_s", "solver.wall_time_s"]
    assert list(merged.columns) == list(one.columns)
    assert merged.drop(columns=timing).equals(one.drop(columns=timing))


def test_a_run_replays_from_its_id(tmp_path):
    path = write_study(tmp_path, GRID)
    table = pq.read_table(study.run(path, out=tmp_path / "out", progress=False)).to_pandas()
    row = table.iloc[7]
    again = study.replay(path, row["id"], tmp_path / "replay")
    assert again.metrics["final_error_m"] == row["metrics.final_error_m"]
    assert (tmp_path / "replay" / "summary.json").exists()


def test_the_command_line(tmp_path):
    path = write_study(tmp_path, GRID)
    done = subprocess.run([sys.executable, "-m", "tfc.study", str(path), "--out", str(tmp_path / "o"), "--quiet",
                           "--workers", "2"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert pq.read_table(tmp_path / "o" / "results.parquet").num_rows == 18
    bad = subprocess.run([sys.executable, "-m", "tfc.study", str(tmp_path / "none.toml")], capture_output=True, text=True)
    assert bad.returncode == 2 and "cannot read" in bad.stderr


def test_a_million_run_study_is_estimated_before_it_starts(tmp_path):
    path = write_study(tmp_path, """seed = 1
replicates = 1000
seed_key = "seed"
[[axis]]
key = "follower.rate_limit_pct_per_s"
grid = [50.0, 150.0, 1000]
""")
    done = subprocess.run([sys.executable, "-m", "tfc.study", str(path), "--out", str(tmp_path / "o"), "--estimate",
                           "--workers", "2"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    line = next(l for l in done.stderr.splitlines() if "measured" in l)
    runs, seconds = re.search(r"s: (\d+) runs x ([0-9.e-]+) s \(measured\)", line).groups()
    assert int(runs) == 10**6 and 0 < float(seconds) < 10
    assert "on 2 worker(s)" in line
    assert len((tmp_path / "o" / "results.jsonl").read_text().splitlines()) == 1  # the timed run, kept


def test_keys_every_run_sets_alike(tmp_path):
    s = study.load(write_study(tmp_path, GRID.replace("[[axis]]", "[study.set]\nsimulation.output_interval_s = 0.5\n\n[[axis]]", 1)))
    runs = study.plan(s)
    assert all(r.overrides["simulation.output_interval_s"] == 0.5 for r in runs)
    assert {r.id for r in runs}.isdisjoint({r.id for r in study.plan(study.load(write_study(tmp_path, GRID)))})
    with pytest.raises(study.StudyError, match=re.escape("key 'study.set.seed': is also varied")):
        study.load(write_study(tmp_path, GRID.replace("[[axis]]", "[study.set]\nseed = 3\n\n[[axis]]", 1)))
