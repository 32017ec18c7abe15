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
