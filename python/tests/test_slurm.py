"""The slurm backend on a real one-node Slurm cluster started here (scripts/slurm-local.sh):
a 20-task array, its shards merged, against the same study run locally. Never skipped:
a daemon that cannot start fails the test with its log."""
import os
import subprocess
import sys

import pyarrow.parquet as pq
import pytest

from tfc import study
from conftest import ROOT, seeds_study


@pytest.fixture(scope="module")
def slurm(tmp_path_factory):
    folder = tmp_path_factory.mktemp("slurm")
    script = ROOT / "scripts" / "slurm-local.sh"
    started = subprocess.run(["bash", str(script), "start", str(folder)], capture_output=True, text=True)
    if started.returncode != 0:
        subprocess.run(["bash", str(script), "stop", str(folder)])
        pytest.fail(f"the Slurm cluster did not start: {started.stderr}")
    previous = os.environ.get("SLURM_CONF")
    os.environ["SLURM_CONF"] = str(folder / "slurm.conf")
    yield folder
    subprocess.run(["bash", str(script), "stop", str(folder)])
    if previous is None:
        del os.environ["SLURM_CONF"]
    else:
        os.environ["SLURM_CONF"] = previous


def test_a_20_task_array_gives_the_one_shot_table(slurm, tmp_path):
    # The script quotes every path it names.
    path = seeds_study(tmp_path / "study with spaces.toml", "slurm20", "ch5_nxt_lqr_step.toml", 9, 20)
    out = tmp_path / "out dir"
    done = subprocess.run([sys.executable, "-m", "tfc.study", str(path), "--backend", "slurm", "--tasks", "20",
                           "--wait", "--out", str(out)], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr + "".join(p.read_text() for p in (out / "slurm").glob("task-*.log"))
    assert done.stdout.startswith("submitted job ")
    assert len(list(out.glob("shard-*-of-20.parquet"))) == 20
    merged = pq.read_table(out / "results.parquet").to_pandas()
    local = pq.read_table(study.run(path, out=tmp_path / "local", progress=False)).to_pandas()
    assert len(merged) == 40 and (merged["status"] == "ok").all()
    timing = ["wall_s", "solver.wall_time_s"]
    assert merged.drop(columns=timing).equals(local.drop(columns=timing))
