"""tfc.run: one scenario, run in this process by the C++ engine (the GIL released), its
table handed to numpy without a copy."""
from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Mapping

import tomli_w

from tfc import _core


def toml_value(value: Any) -> str:
    """A Python value as the TOML text of --set (numbers, booleans, strings, lists, tables)."""
    if hasattr(value, "tolist"):  # numpy scalars and arrays
        value = value.tolist()
    return tomli_w.dumps({"v": value})[len("v = "):].strip()


def overrides_of(assignments: Mapping[str, Any] | None) -> list[str]:
    """{"controller.lambda": 5} as ["controller.lambda=5"]."""
    return [f"{key}={toml_value(value)}" for key, value in (assignments or {}).items()]


def scenario_source(scenario: str | os.PathLike | Mapping[str, Any]) -> tuple[str, bool]:
    """(text or path, is a path): a path (str or PathLike), a TOML text, or a dict."""
    if isinstance(scenario, Mapping):
        return tomli_w.dumps(_plain(scenario)), False
    if isinstance(scenario, os.PathLike):
        return os.fspath(scenario), True
    if isinstance(scenario, str):
        # A TOML text has a line break or an '=': a string is a path unless it has one of
        # them and names no file.
        if "\n" in scenario or ("=" in scenario and not os.path.isfile(scenario)):
            return scenario, False
        return scenario, True
    raise TypeError(f"scenario: a path, a TOML text or a dict, not {type(scenario).__name__}")


def _plain(value: Any) -> Any:
    """numpy values inside a dict as plain Python ones (tomli_w writes those)."""
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if hasattr(value, "tolist"):
        return value.tolist()
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


class Run:
    """A run's results: ``table`` (column name -> read-only numpy array, sharing the C++
    buffer), ``summary`` (summary.json as a dict), ``out`` (the folder written, or None)."""

    def __init__(self, summary: dict, names: list[str], columns: list, out: str):
        self.summary = summary
        self.table = dict(zip(names, columns))
        self.out = Path(out) if out else None

    @property
    def columns(self) -> list[str]:
        return list(self.table)

    @property
    def metrics(self) -> dict:
        return self.summary.get("metrics", {})

    def to_pandas(self):
        """The table as a pandas DataFrame (pandas copies the columns)."""
        import pandas

        return pandas.DataFrame(self.table)

    def __repr__(self) -> str:
        rows = len(next(iter(self.table.values()))) if self.table else 0
        return f"<tfc.Run {self.summary.get('scenario')!r}: {len(self.table)} columns x {rows} rows>"


def run(scenario: str | os.PathLike | Mapping[str, Any], set: Mapping[str, Any] | None = None,
        out: str | os.PathLike | None = None, plot: bool = False) -> Run:
    """Runs a scenario as ``formation_sim --scenario`` does.

    ``scenario``: a file's path, a TOML text or a dict of the file's tables. ``set``: keys
    to override, as ``--set key=value``. ``out``: a folder to write the run's files to (as
    ``--out``; none by default: nothing is written); ``plot``: its figures too.
    """
    source, is_file = scenario_source(scenario)
    summary, names, columns, written = _core._run(source, is_file, overrides_of(set),
                                                  os.fspath(out) if out is not None else "", plot)
    return Run(json.loads(summary), names, columns, written)
