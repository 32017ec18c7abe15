"""A study file and the runs it asks for: a base scenario, axes over any keys, seeds.

::

    [study]
    name = "nxt_seeds"
    scenario = "../scenarios/ch5_nxt_lqr_hold.toml"  # relative to the study file
    seed = 2026            # root seed: every run's draws and seeds are spawned from it
    samples = 100          # draws of the random and Latin hypercube axes
    replicates = 10        # runs of each point, each with a seed of its own ...
    seed_key = "seed"      # ... set at this key

    [study.set]            # keys every run sets alike (part of each run's id)
    simulation.t_end_s = 150.0

    [[axis]]               # one per key; list and grid axes multiply
    key = "controller.kp"
    values = [1.0, 2.0]    # or grid = [start, stop, count], uniform = [lo, hi],
                           # normal = [mean, sd], choice = [...], lhs = [lo, hi]

The runs are the grid's points x the samples x the replicates, in that order. Each run's
id is a hash of its resolved scenario (the base file's text and its overrides), so a run
is known again whatever its place in the plan.
"""
from __future__ import annotations

import hashlib
import itertools
import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from tfc import _core

GRID_KINDS = ("values", "grid")
DRAW_KINDS = ("uniform", "normal", "choice", "lhs")
STUDY_KEYS = {"name", "scenario", "seed", "samples", "replicates", "seed_key", "metrics", "keep_outputs",
              "description", "set"}


class StudyError(_core.InputError):
    """A study file that cannot be run, naming the file and the key."""


@dataclass(frozen=True)
class Axis:
    key: str
    kind: str
    spec: Any


@dataclass(frozen=True)
class RunSpec:
    index: int                 #: the run's place in the plan
    id: str                    #: a hash of its resolved scenario
    overrides: dict[str, Any]  #: key -> value, as tfc.run's set=


@dataclass
class Study:
    name: str
    file: Path
    scenario: Path
    seed: int
    samples: int
    replicates: int
    seed_key: str | None
    axes: list[Axis]
    metrics: list[str] | None = None  #: prefixes of the summary's fields kept; None: all metrics
    keep_outputs: bool = False
    description: str = ""
    fixed: dict[str, Any] = field(default_factory=dict)  #: [study.set]: key -> value, every run
    base_text: str = field(default="", repr=False)

    @property
    def size(self) -> int:
        grid = math.prod(len(grid_values(a)) for a in self.axes if a.kind in GRID_KINDS)
        return grid * self.samples * self.replicates

    @property
    def keys(self) -> list[str]:
        """The varied keys, as the results table's columns."""
        return [a.key for a in self.axes] + ([self.seed_key] if self.seed_key else [])


def fail(file: Path, key: str, what: str):
    raise StudyError(f"{file}: key '{key}': {what}")


def load(path: str | Path) -> Study:
    """Reads and checks a study file; every error names the file and the key."""
    file = Path(path)
    try:
        data = tomllib.loads(file.read_text())
    except FileNotFoundError:
        raise StudyError(f"{file}: cannot read: no such file") from None
    except tomllib.TOMLDecodeError as e:
        raise StudyError(f"{file}: {e}") from None
    unknown = set(data) - {"study", "axis"}
    if unknown:
        fail(file, sorted(unknown)[0], "unknown table (a study has [study] and [[axis]])")
    s = data.get("study")
    if not isinstance(s, dict):
        fail(file, "study", "missing: a study needs a [study] table")
    for key in s:
        if key not in STUDY_KEYS:
            fail(file, f"study.{key}", f"unknown key (one of: {', '.join(sorted(STUDY_KEYS))})")

    def integer(key: str, default: int | None, low: int) -> int:
        value = s.get(key, default)
        if value is None:
            fail(file, f"study.{key}", "missing")
        if not isinstance(value, int) or isinstance(value, bool) or value < low:
            fail(file, f"study.{key}", f"{value!r} is not an integer >= {low}")
        return value

    name = s.get("name")
    if not isinstance(name, str) or not name or "/" in name or name in (".", ".."):
        fail(file, "study.name", f"{name!r} is not a name (it names the output folder)")
    if not isinstance(s.get("scenario"), str):
        fail(file, "study.scenario", "missing: the path of the base scenario")
    scenario = (file.parent / s["scenario"]).resolve()
    if not scenario.is_file():
        fail(file, "study.scenario", f"'{s['scenario']}' names no file ({scenario})")
    seed_key = s.get("seed_key")
    if seed_key is not None and not isinstance(seed_key, str):
        fail(file, "study.seed_key", "is not a key")
    metrics = s.get("metrics")
    if metrics is not None and not (isinstance(metrics, list) and all(isinstance(m, str) for m in metrics)):
        fail(file, "study.metrics", "is not a list of summary keys")
    axes = []
    seen = set()
    for i, a in enumerate(data.get("axis", [])):
        where = f"axis[{i}]"
        if not isinstance(a.get("key"), str) or not a["key"]:
            fail(file, f"{where}.key", "missing: the scenario key the axis varies")
        kinds = [k for k in a if k != "key"]
        if len(kinds) != 1 or kinds[0] not in GRID_KINDS + DRAW_KINDS:
            fail(file, where, f"needs exactly one of: {', '.join(GRID_KINDS + DRAW_KINDS)} (has {kinds})")
        if a["key"] in seen or a["key"] == seed_key:
            fail(file, f"{where}.key", f"'{a['key']}' is varied twice")
        seen.add(a["key"])
        axis = Axis(a["key"], kinds[0], a[kinds[0]])
        check_axis(file, where, axis)
        axes.append(axis)
    fixed: dict[str, Any] = {}
    if not isinstance(s.get("set", {}), dict):
        fail(file, "study.set", "is not a table of keys and values")
    flatten_keys(s.get("set", {}), "", fixed)
    for key in fixed:
        if key in seen or key == seed_key:
            fail(file, f"study.set.{key}", "is also varied")
    draws = any(a.kind in DRAW_KINDS for a in axes)
    study = Study(name=name, file=file, scenario=scenario, seed=integer("seed", 0, 0),
                  samples=integer("samples", None if draws else 1, 1), replicates=integer("replicates", 1, 1),
                  seed_key=seed_key, axes=axes, metrics=metrics, keep_outputs=bool(s.get("keep_outputs", False)),
                  description=str(s.get("description", "")), fixed=fixed, base_text=scenario.read_text())
    if study.samples > 1 and not draws:
        fail(file, "study.samples", "is for random or Latin hypercube axes; this study has none")
    if study.replicates > 1 and not seed_key:
        fail(file, "study.replicates", "needs study.seed_key: replicates differ only in their seed")
    return study


def flatten_keys(table: dict, prefix: str, into: dict[str, Any]) -> None:
    """{"simulation": {"t_end_s": 150}} as {"simulation.t_end_s": 150}."""
    for k, v in table.items():
        if isinstance(v, dict):
            flatten_keys(v, f"{prefix}{k}.", into)
        else:
            into[prefix + k] = v


def check_axis(file: Path, where: str, a: Axis) -> None:
    spec = a.spec
    numbers = isinstance(spec, list) and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in spec)
    if a.kind in ("values", "choice"):
        if not isinstance(spec, list) or not spec:
            fail(file, f"{where}.{a.kind}", "needs a non-empty list")
    elif a.kind == "grid":
        if not numbers or len(spec) != 3 or spec[2] != int(spec[2]) or spec[2] < 1:
            fail(file, f"{where}.grid", "needs [start, stop, count] with count a whole number >= 1")
    elif not numbers or len(spec) != 2:
        fail(file, f"{where}.{a.kind}", f"needs two numbers ({'mean, sd' if a.kind == 'normal' else 'low, high'})")
    elif a.kind in ("uniform", "lhs") and not spec[0] < spec[1]:
        fail(file, f"{where}.{a.kind}", f"needs low < high, got {spec}")
    elif a.kind == "normal" and not spec[1] > 0:
        fail(file, f"{where}.normal", f"needs sd > 0, got {spec[1]}")


def grid_values(a: Axis) -> list:
    if a.kind == "values":
        return list(a.spec)
    start, stop, count = a.spec
    return np.linspace(start, stop, int(count)).tolist()


def plain(value: Any) -> Any:
    return value.item() if hasattr(value, "item") else value


def plan(study: Study) -> list[RunSpec]:
    """Every run of the study, in order; the same study gives the same runs and ids."""
    root = np.random.SeedSequence(study.seed)
    draw_seq, seed_seq = root.spawn(2)  # one stream for the axes' draws, one for the runs' seeds
    grid_axes = [a for a in study.axes if a.kind in GRID_KINDS]
    draw_axes = [a for a in study.axes if a.kind in DRAW_KINDS]
    draws = draw_table(draw_axes, study.samples, draw_seq)
    base_hash = hashlib.sha256(study.base_text.encode()).hexdigest()
    # What varies within a grid point, once: the draws of each sample and, for each
    # replicate, a seed spawned from the root by (sample, replicate). Every grid point gets
    # the same ones (common random numbers: points differ by their keys alone).
    inner = []
    for sample, replicate in itertools.product(range(study.samples), range(study.replicates)):
        values = {a.key: plain(draws[a.key][sample]) for a in draw_axes}
        if study.seed_key:
            child = np.random.SeedSequence(seed_seq.entropy, spawn_key=seed_seq.spawn_key + (sample, replicate))
            values[study.seed_key] = int(child.generate_state(1, np.uint32)[0])
        inner.append(values)
    grid_keys = [a.key for a in grid_axes]
    points = itertools.product(*([plain(v) for v in grid_values(a)] for a in grid_axes))
    runs = []
    index = 0
    for point in points:
        fixed = {**study.fixed, **dict(zip(grid_keys, point))}
        for values in inner:
            overrides = {**fixed, **values}
            runs.append(RunSpec(index, run_id(base_hash, overrides), overrides))
            index += 1
    return runs


def draw_table(axes: list[Axis], samples: int, seq: np.random.SeedSequence) -> dict[str, list]:
    """The random and Latin hypercube axes' values for each sample."""
    if not axes:
        return {}
    rng = np.random.default_rng(seq)
    lhs_axes = [a for a in axes if a.kind == "lhs"]
    table: dict[str, list] = {}
    if lhs_axes:
        from scipy.stats import qmc  # made for the job: stratified, one point per row and column

        unit = qmc.LatinHypercube(d=len(lhs_axes), seed=rng).random(samples)
        for j, a in enumerate(lhs_axes):
            low, high = a.spec
            table[a.key] = (low + (high - low) * unit[:, j]).tolist()
    for a in axes:
        if a.kind == "uniform":
            table[a.key] = rng.uniform(a.spec[0], a.spec[1], samples).tolist()
        elif a.kind == "normal":
            table[a.key] = rng.normal(a.spec[0], a.spec[1], samples).tolist()
        elif a.kind == "choice":
            table[a.key] = [a.spec[i] for i in rng.integers(0, len(a.spec), samples)]
    return table


_encode = json.JSONEncoder(sort_keys=True, separators=(",", ":")).encode


def run_id(base_hash: str, overrides: dict[str, Any]) -> str:
    """16 hex digits of the hash of the base scenario and its sorted overrides."""
    return hashlib.sha256((base_hash + _encode(overrides)).encode()).hexdigest()[:16]
