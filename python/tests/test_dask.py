"""The dask backend on a real LocalCluster of worker processes: a 50-run study."""
import pyarrow.parquet as pq

from tfc import study
from conftest import seeds_study


def test_a_50_run_study_on_a_dask_local_cluster(tmp_path):
    path = seeds_study(tmp_path / "study.toml", "dask50", "ch5_nxt_pid_hold.toml", 5, 25)
    dask = pq.read_table(study.run(path, "dask", dask_local=2, out=tmp_path / "dask", progress=False)).to_pandas()
    assert len(dask) == 50 and (dask["status"] == "ok").all()
    local = pq.read_table(study.run(path, out=tmp_path / "local", progress=False)).to_pandas()
    timing = ["wall_s", "solver.wall_time_s"]
    assert dask.drop(columns=timing).equals(local.drop(columns=timing))
