"""Paths the tests share: the checkout's scenarios and formation_sim (set by ctest)."""
import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "scenarios"


@pytest.fixture
def formation_sim() -> str:
    path = os.environ.get("TFC_FORMATION_SIM")
    if not path or not Path(path).is_file():
        pytest.fail("TFC_FORMATION_SIM names no formation_sim (ctest sets it; run the tests through ctest)")
    return path


def seeds_study(path: Path, name: str, scenario: str, seed: int, replicates: int) -> Path:
    """A study file: the NXT scenario over 20 s and 30 s, `replicates` seeds each."""
    path.write_text(f"""[study]
name = "{name}"
scenario = "{SCENARIOS / scenario}"
seed = {seed}
replicates = {replicates}
seed_key = "seed"
[[axis]]
key = "simulation.t_end_s"
values = [20.0, 30.0]
""")
    return path
