"""Studies: many runs of one scenario over axes of keys, on all cores, on Dask or on Slurm.

``python -m tfc.study STUDY.toml`` (or :func:`run`) runs the plan of a study file
(:mod:`tfc.study.plan`) and writes OUT/results.parquet: one row per run, its varied keys
(``set.KEY``), its status and error, and the summary's metrics. A stopped study starts again
where it was (OUT/journal.jsonl); a failed run is a row with its error.

Backends: ``local`` runs in this process on a thread per core (the engine releases the
GIL); ``dask`` sends batches of runs to a Dask cluster (``scheduler`` an address, or
``dask_local`` processes of a LocalCluster); ``slurm`` (:func:`submit_slurm`) writes and
submits an ``sbatch --array`` script whose tasks each run a shard, joined by :func:`merge`.
"""
from __future__ import annotations

import os
import shlex
import subprocess
import sys
import time
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait
from pathlib import Path
from typing import Iterable

from tfc.study.plan import RunSpec, Study, StudyError, load, plan
from tfc.study.results import (Journal, column_order, journal_rows, merged_rows, read_table, run_batch, run_one,
                               write_table)

__all__ = ["Study", "StudyError", "load", "plan", "run", "merge", "replay", "submit_slurm", "estimate"]


def output_folder(study: Study, out: str | os.PathLike | None) -> Path:
    folder = Path(out) if out is not None else Path("out") / study.name
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def shard_of(specs: list[RunSpec], shard: tuple[int, int] | None) -> list[RunSpec]:
    if shard is None:
        return specs
    k, count = shard
    if not (count >= 1 and 0 <= k < count):
        raise StudyError(f"shard {k}/{count}: needs 0 <= k < count")
    return specs[k::count]


def parse_shard(text: str) -> tuple[int, int]:
    try:
        k, count = (int(p) for p in text.split("/"))
    except ValueError:
        raise StudyError(f"--shard '{text}': expected K/COUNT, e.g. 3/20") from None
    return k, count


def hms(seconds: float) -> str:
    seconds = int(round(seconds))
    return f"{seconds // 3600}:{seconds % 3600 // 60:02d}:{seconds % 60:02d}"


def estimate(study: Study, runs: int, seconds_per_run: float, workers: int) -> str:
    """The line printed before a study starts: runs x measured seconds per run."""
    return (f"{study.name}: {runs} runs x {seconds_per_run:.3g} s (measured) = {hms(runs * seconds_per_run)} "
            f"of runs; about {hms(runs * seconds_per_run / max(workers, 1))} on {workers} worker(s)")


class Progress:
    """A bar of runs done and failed, with the time left (tqdm), or silence."""

    def __init__(self, total: int, done: int, show: bool, name: str, failed: int = 0):
        self.failed = failed
        self.bar = None
        if show:
            from tqdm import tqdm

            self.bar = tqdm(total=total, initial=done, desc=name, unit="run", file=sys.stderr, dynamic_ncols=True)

    def add(self, row: dict) -> None:
        self.failed += row["status"] != "ok"
        if self.bar is not None:
            self.bar.update(1)
            self.bar.set_postfix(failed=self.failed, refresh=False)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def run(study: str | os.PathLike | Study, backend: str = "local", *, workers: int | None = None,
        out: str | os.PathLike | None = None, scheduler: str | None = None, dask_local: int | None = None,
        shard: tuple[int, int] | None = None, retry_failed: bool = False, progress: bool = True,
        quiet: bool = False, estimate_only: bool = False) -> Path | None:
    """Runs the study's runs not yet done and writes its table; returns the table's path.

    Before the runs start, one run is timed and the study's time estimated from it (printed
    unless `quiet`; with `estimate_only`, the study stops there and returns None).
    ``shard=(k, count)`` runs every count-th run from the k-th and writes
    OUT/shard-k-of-count.parquet (:func:`merge` joins them).
    """
    if not isinstance(study, Study):
        study = load(study)
    if backend not in ("local", "dask"):
        raise StudyError(f"backend '{backend}': one of local, dask (slurm: submit_slurm)")
    specs = shard_of(plan(study), shard)
    folder = output_folder(study, out)
    stem = "results" if shard is None else f"shard-{shard[0]}-of-{shard[1]}"
    journal = Journal(folder / f"{stem}.jsonl")
    todo = [s for s in specs if s.id not in journal.done or (retry_failed and journal.done[s.id] != "ok")]
    outputs = str(folder / "runs") if study.keep_outputs else None
    scenario = str(study.scenario)
    wanted = study.metrics
    client = cluster = None
    try:
        if backend == "dask":
            client, cluster = dask_client(scheduler, dask_local)
            workers = len(client.scheduler_info().get("workers", {})) or 1
        workers = workers or os.cpu_count() or 1
        failed = 0
        if todo:
            # The first run measures the study before it starts.
            first = run_batch(scenario, todo[:1], wanted, outputs)[0]
            journal.add(first)
            failed = first["status"] != "ok"
            if not quiet or estimate_only:
                print(estimate(study, len(todo), first["wall_s"], workers), file=sys.stderr, flush=True)
        bar = Progress(len(specs), len(specs) - len(todo) + bool(todo), progress and not quiet and not estimate_only,
                       study.name, failed)
        if todo:
            rest = [] if estimate_only else todo[1:]
            rows = (local_rows(scenario, rest, wanted, outputs, workers) if backend == "local"
                    else dask_rows(client, scenario, rest, wanted, outputs, workers))
            for row in rows:
                journal.add(row)
                bar.add(row)
        bar.close()
    finally:
        journal.close()
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    if estimate_only:
        return None
    ids = {s.id for s in specs}
    rows = [r for r in journal_rows([journal.path]) if r["id"] in ids]
    table = folder / f"{stem}.parquet"
    write_table(rows, column_order(study.keys, rows), table)
    return table


def local_rows(scenario: str, specs: list[RunSpec], wanted, outputs, workers: int) -> Iterable[dict]:
    """The runs on `workers` threads in this process, a bounded number in flight."""
    if not specs:
        return
    with ThreadPoolExecutor(max_workers=workers) as pool:
        pending = set()
        queue = iter(specs)
        for spec in queue:
            pending.add(pool.submit(run_one, scenario, spec, wanted,
                                    os.path.join(outputs, spec.id) if outputs else None))
            if len(pending) >= 4 * workers:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                yield from (f.result() for f in done)
        for f in pending:
            yield f.result()


def dask_client(scheduler: str | None, dask_local: int | None):
    from distributed import Client, LocalCluster

    if (scheduler is None) == (dask_local is None):
        raise StudyError("dask: give a scheduler address (--scheduler tcp://HOST:PORT) or --dask-local N, one of them")
    if scheduler is not None:
        return Client(scheduler), None
    cluster = LocalCluster(n_workers=dask_local, threads_per_worker=1, processes=True, dashboard_address=None)
    return Client(cluster), cluster


def dask_rows(client, scenario: str, specs: list[RunSpec], wanted, outputs, workers: int) -> Iterable[dict]:
    """Batches of runs as Dask tasks: a few per worker in flight, each a list of rows."""
    from distributed import as_completed

    if not specs:
        return
    size = max(1, min(50, len(specs) // (8 * workers)))
    batches = [specs[i:i + size] for i in range(0, len(specs), size)]
    in_flight = as_completed()
    queue = iter(batches)
    for batch in queue:
        in_flight.add(client.submit(run_batch, scenario, batch, wanted, outputs, pure=False))
        if in_flight.count() >= 3 * workers:
            break
    for future in in_flight:
        yield from future.result()
        nxt = next(queue, None)
        if nxt is not None:
            in_flight.add(client.submit(run_batch, scenario, nxt, wanted, outputs, pure=False))


def merge(out: str | os.PathLike, count: int | None = None) -> Path:
    """Joins OUT/shard-*-of-COUNT.parquet into OUT/results.parquet (every shard must be there)."""
    folder = Path(out)
    shards = sorted(folder.glob("shard-*-of-*.parquet"))
    counts = {int(p.stem.rsplit("-", 1)[1]) for p in shards}
    if count is None:
        if len(counts) != 1:
            raise StudyError(f"{folder}: shards of {sorted(counts) or 'no'} counts: name the count (--count)")
        count = counts.pop()
    have = {int(p.stem.split("-")[1]) for p in shards if p.stem.endswith(f"-of-{count}")}
    missing = sorted(set(range(count)) - have)
    if missing:
        raise StudyError(f"{folder}: shards {missing} of {count} have no table yet (their task has not finished)")
    tables = [read_table(folder / f"shard-{k}-of-{count}.parquet") for k in range(count)]
    keys = [c[len("set."):] for c in tables[0].column_names if c.startswith("set.")]
    rows = merged_rows(tables)
    table = folder / "results.parquet"
    write_table(rows, column_order(keys, rows), table)
    return table


def replay(study: str | os.PathLike | Study, run_id: str, out: str | os.PathLike, plot: bool = False):
    """Runs one run of the study again, from its id, into `out` (tfc.Run)."""
    from tfc import runs

    if not isinstance(study, Study):
        study = load(study)
    for spec in plan(study):
        if spec.id == run_id:
            return runs.run(study.scenario, set=spec.overrides, out=out, plot=plot)
    raise StudyError(f"{study.file}: no run has the id '{run_id}'")


def submit_slurm(study: str | os.PathLike | Study, tasks: int, out: str | os.PathLike | None = None,
                 wait_for: bool = False, sbatch: str = "sbatch", extra: list[str] | None = None) -> str:
    """Writes OUT/slurm/array.sh (an ``sbatch --array=0-(tasks-1)`` script, each task a
    shard of the study) and submits it; returns the job id. With `wait_for`, returns when
    the array has ended (sbatch --wait) and merges the shards."""
    if not isinstance(study, Study):
        study = load(study)
    if tasks < 1:
        raise StudyError(f"slurm: tasks = {tasks}: needs at least one")
    folder = output_folder(study, out).resolve()
    (folder / "slurm").mkdir(exist_ok=True)
    python_path = os.pathsep.join(p for p in sys.path if p)
    command = [sys.executable, "-m", "tfc.study", str(study.file.resolve()), "--shard", "${SLURM_ARRAY_TASK_ID}/" + str(tasks),
               "--out", str(folder), "--quiet"]
    # Every path quoted for the shell; only the task id is expanded.
    line = " ".join(shlex.quote(c) if "${" not in c else '"' + c + '"' for c in command)
    script = folder / "slurm" / "array.sh"
    script.write_text("\n".join([
        "#!/bin/bash",
        f"#SBATCH --job-name={shlex.quote('tfc-' + study.name)}",
        f"#SBATCH --array=0-{tasks - 1}",
        f"#SBATCH --output={shlex.quote(str(folder / 'slurm' / 'task-%a.log'))}",
        "set -euo pipefail",
        f"export PYTHONPATH={shlex.quote(python_path)}",
        f"cd {shlex.quote(os.getcwd())}",
        f"exec {line}",
        ""]))
    args = [sbatch, "--parsable"] + (["--wait"] if wait_for else []) + (extra or []) + [str(script)]
    done = subprocess.run(args, capture_output=True, text=True)
    if done.returncode != 0:
        raise StudyError(f"slurm: {' '.join(args)} failed ({done.returncode}): {done.stderr.strip()}")
    job = done.stdout.strip().split(";")[0]
    if wait_for:
        merge(folder, tasks)
    return job
