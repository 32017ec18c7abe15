"""tfc.run: the scenario runs as formation_sim runs it, in this process, its table in numpy."""
import json
import subprocess
import threading
import tomllib

import numpy as np
import pytest

import tfc
from conftest import SCENARIOS

HEADING = SCENARIOS / "ch3_heading_lqr.toml"
FORMATION = SCENARIOS / "ch4_formation_lqr.toml"


@pytest.mark.parametrize("scenario", [HEADING, FORMATION, SCENARIOS / "ch5_nxt_pid_step.toml"], ids=lambda p: p.stem)
def test_tables_are_formation_sims_own(scenario, formation_sim, tmp_path):
    """The same file through formation_sim and tfc.run: the same CSV byte for byte, and the
    in-memory table is that CSV's numbers (written as %.10g)."""
    subprocess.run([formation_sim, "--scenario", str(scenario), "--out", str(tmp_path / "cli")], check=True,
                   capture_output=True)
    run = tfc.run(scenario, out=tmp_path / "py")
    cli_csv = (tmp_path / "cli" / "timeseries.csv").read_text()
    assert (tmp_path / "py" / "timeseries.csv").read_text() == cli_csv
    header, *rows = cli_csv.splitlines()
    assert header.split(",") == run.columns
    assert len(rows) == len(run.table["t"]) > 100
    for r in (0, len(rows) // 2, len(rows) - 1):
        assert rows[r] == ",".join("%.10g" % run.table[c][r] for c in run.columns)
    cli_summary = json.loads((tmp_path / "cli" / "summary.json").read_text())
    assert run.summary["metrics"] == cli_summary["metrics"]
    assert run.out == tmp_path / "py"


def test_a_path_a_toml_text_and_a_dict_give_one_run():
    text = HEADING.read_text()
    by_path = tfc.run(HEADING)
    by_text = tfc.run(text)
    by_dict = tfc.run(tomllib.loads(text))
    by_str_path = tfc.run(str(HEADING))
    for other in (by_text, by_dict, by_str_path):
        assert other.columns == by_path.columns
        for c in by_path.columns:
            np.testing.assert_array_equal(other.table[c], by_path.table[c])
    assert by_path.out is None  # nothing written without out=


def test_set_overrides_keys_as_formation_sims_set():
    full = tfc.run(HEADING)
    short = tfc.run(HEADING, set={"simulation.t_end_s": 100.0, "simulation.output_interval_s": np.float64(0.5)})
    assert short.table["t"][-1] == pytest.approx(100.0)
    assert len(short.table["t"]) == 201 < len(full.table["t"])
    assert short.summary["parameters"]["simulation"]["t_end_s"] == 100.0


def test_the_table_is_numpy_without_a_copy():
    run = tfc.run(HEADING)
    t = run.table["t"]
    assert isinstance(t, np.ndarray) and t.dtype == np.float64
    assert not t.flags.owndata and not t.flags.writeable  # a view of the C++ buffer
    frame = run.to_pandas()
    assert list(frame.columns) == run.columns and len(frame) == len(t)
    del run  # the arrays keep the buffer alive
    assert t[-1] > 0 and np.all(np.diff(t) > 0)


def test_the_gil_is_released_during_a_run():
    """While a run is inside the engine, Python code in another thread goes on."""
    done = []
    worker = threading.Thread(target=lambda: done.append(tfc.run(FORMATION)))
    worker.start()
    spins = 0
    while worker.is_alive():
        spins += 1
    worker.join()
    assert done and spins > 10000


def test_errors_name_the_key_and_are_python_exceptions(tmp_path):
    with pytest.raises(tfc.ScenarioError, match="simulation.t_endx") as caught:
        tfc.run(HEADING, set={"simulation.t_endx": 10})
    assert isinstance(caught.value, tfc.InputError) and isinstance(caught.value, ValueError)
    with pytest.raises(tfc.ScenarioError, match="<string>:2"):
        tfc.run('name = "x"\nkind = = 3\n')
    with pytest.raises(tfc.ScenarioError, match="cannot read"):
        tfc.run(tmp_path / "missing.toml")
    with pytest.raises(tfc.InputError, match="output folder"):
        tfc.run(HEADING, plot=True)
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("a user's file")
    with pytest.raises(tfc.OutputError, match="not a tfc result"):
        tfc.run(HEADING, out=tmp_path / "mine")
    assert (tmp_path / "mine" / "notes.txt").read_text() == "a user's file"
    with pytest.raises(TypeError):
        tfc.run(42)


def test_set_reaches_into_arrays_by_index():
    """A part that is a number indexes an array: an array of tables, or of numbers."""
    obstacles = SCENARIOS / "ch6_obstacles.toml"
    run = tfc.run(obstacles, set={"simulation.t_end_s": 1.0, "obstacles.0.center_m.1": 14.5,
                                  "obstacles.1.radius_m": 3.5})
    given = run.summary["parameters"]["obstacles"]
    assert given[0]["center_m"] == [80, 14.5] and given[1]["radius_m"] == 3.5
    with pytest.raises(tfc.ScenarioError, match=r"'8' is not an index of 'obstacles' \(it has 8 entries, from 0\)"):
        tfc.run(obstacles, set={"obstacles.8.radius_m": 3.0})
    with pytest.raises(tfc.ScenarioError, match=r"'x' is not an index of 'obstacles.0.center_m'"):
        tfc.run(obstacles, set={"obstacles.0.center_m.x": 3.0})
    with pytest.raises(tfc.ScenarioError, match=r"'name' is not a table or an array"):
        tfc.run(obstacles, set={"name.part": 3.0})
