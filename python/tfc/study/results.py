"""A run's row, the journal that makes a study resumable, and the Parquet table.

Each finished run is appended to OUT/journal.jsonl (one JSON line, flushed) as it
arrives: a study stopped at any moment keeps every finished run, and the next start skips
them. The table OUT/results.parquet (or a shard's) is written from the journal at the end,
in row groups, ordered by the runs' places in the plan: one file however many runs.
"""
from __future__ import annotations

import json
import os
import time
from pathlib import Path
from typing import Any, Iterable

import pyarrow as pa
import pyarrow.parquet as pq

from tfc import runs
from tfc.study.plan import RunSpec

#: The columns every row starts with.
FIXED = ["run", "id", "status", "error", "wall_s"]
#: The solver's counts kept beside the metrics.
SOLVER = ("steps", "switches", "wall_time_s")
ROW_GROUP = 10000


def flatten(value: Any, prefix: str, into: dict[str, Any]) -> None:
    """Numbers and booleans of a summary, nested keys joined by dots, list items by index."""
    if isinstance(value, dict):
        for k, v in value.items():
            flatten(v, f"{prefix}.{k}" if prefix else str(k), into)
    elif isinstance(value, list):
        for i, v in enumerate(value):
            flatten(v, f"{prefix}.{i}", into)
    elif isinstance(value, (bool, int, float)) or value is None:
        into[prefix] = value


def metrics_of(summary: dict, wanted: list[str] | None) -> dict[str, Any]:
    row: dict[str, Any] = {}
    flatten(summary.get("metrics", {}), "metrics", row)
    solver = summary.get("solver", {})
    for k in SOLVER:
        if k in solver:
            row[f"solver.{k}"] = solver[k]
    if wanted is not None:
        row = {k: v for k, v in row.items() if any(k == w or k.startswith(w + ".") for w in wanted)}
    return row


def run_one(scenario: str, spec: RunSpec, wanted: list[str] | None, out: str | None) -> dict[str, Any]:
    """One run as a row: its keys, status, error and metrics. A failure is a row too."""
    start = time.perf_counter()
    row: dict[str, Any] = {"run": spec.index, "id": spec.id, "status": "ok", "error": None}
    try:
        result = runs.run(scenario, set=spec.overrides, out=out)
        row.update(metrics_of(result.summary, wanted))
    except Exception as e:  # recorded, never dropped: the row says what failed
        row["status"] = "failed"
        row["error"] = f"{type(e).__name__}: {e}"
    row["wall_s"] = time.perf_counter() - start
    row.update({f"set.{k}": v for k, v in spec.overrides.items()})
    return row


def run_batch(scenario: str, specs: list[RunSpec], wanted: list[str] | None, outputs: str | None) -> list[dict]:
    """Runs one after another (a Dask task, or a Slurm shard's share): their rows."""
    return [run_one(scenario, s, wanted, os.path.join(outputs, s.id) if outputs else None) for s in specs]


class Journal:
    """OUT/<name>.jsonl: the rows of the runs finished so far, one JSON line each."""

    def __init__(self, path: Path):
        self.path = path
        self.done: dict[str, str] = {}  # id -> status
        if path.exists():
            with path.open() as f:
                for line in f:
                    if line.endswith("\n"):  # a line cut short by a stop is dropped (re-run)
                        row = json.loads(line)
                        self.done[row["id"]] = row["status"]
        self._file = path.open("a")
        if path.stat().st_size:
            self._trim_cut_line()

    def _trim_cut_line(self) -> None:
        with self.path.open("rb") as f:
            data = f.read()
        if not data.endswith(b"\n"):
            self._file.close()
            with self.path.open("wb") as f:
                f.write(data[: data.rfind(b"\n") + 1])
            self._file = self.path.open("a")

    def add(self, row: dict) -> None:
        self._file.write(json.dumps(row, separators=(",", ":")) + "\n")
        self._file.flush()
        self.done[row["id"]] = row["status"]

    def close(self) -> None:
        self._file.close()


def journal_rows(paths: Iterable[Path]) -> list[dict]:
    rows = {}
    for path in paths:
        with path.open() as f:
            for line in f:
                if line.endswith("\n"):
                    row = json.loads(line)
                    rows[row["id"]] = row  # a run retried: its last row
    return sorted(rows.values(), key=lambda r: r["run"])


def column_order(study_keys: list[str], rows: list[dict]) -> list[str]:
    """The fixed columns, the varied keys (set.KEY), then every metric seen, sorted."""
    seen = set()
    for row in rows:
        seen.update(row)
    keys = [f"set.{k}" for k in study_keys]
    return FIXED + keys + sorted(seen - set(FIXED) - set(keys))


def write_table(rows: list[dict], columns: list[str], path: Path) -> None:
    """The rows as one Parquet file, ROW_GROUP rows a group, written whole or not at all."""
    types = {c: column_type(c, rows) for c in columns}
    schema = pa.schema([(c, types[c]) for c in columns])
    partial = path.with_name(path.name + ".partial")
    with pq.ParquetWriter(partial, schema) as writer:
        for start in range(0, len(rows), ROW_GROUP):
            chunk = rows[start:start + ROW_GROUP]
            arrays = [pa.array([cell(r.get(c), types[c]) for r in chunk], type=types[c]) for c in columns]
            writer.write_table(pa.Table.from_arrays(arrays, schema=schema), row_group_size=ROW_GROUP)
    os.replace(partial, path)


def column_type(column: str, rows: list[dict]) -> pa.DataType:
    """One type per column over all rows (a metric null in some runs, an int in others)."""
    values = [r[column] for r in rows if r.get(column) is not None]
    if column in ("id", "status", "error"):
        return pa.string()
    if values and all(isinstance(v, bool) for v in values):
        return pa.bool_()
    if values and all(isinstance(v, int) and not isinstance(v, bool) for v in values):
        return pa.int64()
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
        return pa.float64()
    return pa.string()


def cell(value: Any, type_: pa.DataType) -> Any:
    """A value as its column holds it: a list or table set by an axis as JSON text."""
    if value is None or type_ != pa.string() or isinstance(value, str):
        return value
    return json.dumps(value)


def read_table(path: Path) -> pa.Table:
    return pq.read_table(path)


def merged_rows(tables: list[pa.Table]) -> list[dict]:
    rows = {}
    for t in tables:
        for row in t.to_pylist():
            rows[row["id"]] = row
    return sorted(rows.values(), key=lambda r: r["run"])
