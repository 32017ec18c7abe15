"""python -m tfc.study STUDY.toml [options] | merge OUT | replay STUDY.toml ID --out DIR"""
from __future__ import annotations

import argparse
import sys

import tfc
from tfc import study


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] == "merge":
        p = argparse.ArgumentParser(prog="python -m tfc.study merge", description="join a Slurm study's shards")
        p.add_argument("out", help="the study's output folder")
        p.add_argument("--count", type=int, help="the number of shards (default: the one count present)")
        a = p.parse_args(argv[1:])
        return report(lambda: study.merge(a.out, a.count))
    if argv and argv[0] == "replay":
        p = argparse.ArgumentParser(prog="python -m tfc.study replay", description="run one run of a study again")
        p.add_argument("study")
        p.add_argument("id")
        p.add_argument("--out", required=True)
        p.add_argument("--plot", action="store_true")
        a = p.parse_args(argv[1:])
        return report(lambda: study.replay(a.study, a.id, a.out, a.plot).out)
    p = argparse.ArgumentParser(prog="python -m tfc.study", description=study.__doc__.splitlines()[0])
    p.add_argument("study", help="the study file (TOML)")
    p.add_argument("--backend", choices=["local", "dask", "slurm"], default="local")
    p.add_argument("--out", help="output folder (default out/<study name>)")
    p.add_argument("--workers", type=int, help="local: threads (default: every core)")
    p.add_argument("--scheduler", help="dask: the scheduler's address, tcp://HOST:PORT")
    p.add_argument("--dask-local", type=int, metavar="N", help="dask: a LocalCluster of N worker processes")
    p.add_argument("--tasks", type=int, help="slurm: the array's tasks (shards)")
    p.add_argument("--wait", action="store_true", help="slurm: wait for the array, then merge")
    p.add_argument("--shard", help="run shard K/COUNT only (a Slurm task's part)")
    p.add_argument("--retry-failed", action="store_true", help="run the failed runs again")
    p.add_argument("--quiet", action="store_true", help="no estimate, no progress bar")
    p.add_argument("--estimate", action="store_true", help="time one run, print the study's estimate, and stop")
    a = p.parse_args(argv)
    if a.backend == "slurm":
        if not a.tasks:
            p.error("--backend slurm needs --tasks N")
        return report(lambda: "submitted job " + study.submit_slurm(a.study, a.tasks, a.out, a.wait))
    shard = study.parse_shard(a.shard) if a.shard else None
    return report(lambda: study.run(a.study, a.backend, workers=a.workers, out=a.out, scheduler=a.scheduler,
                                    dask_local=a.dask_local, shard=shard, retry_failed=a.retry_failed,
                                    quiet=a.quiet, estimate_only=a.estimate) or "estimated; no run beyond the first")


def report(action) -> int:
    try:
        print(action())
    except tfc.InputError as e:
        print(f"tfc.study: {e}", file=sys.stderr)
        return 2
    except tfc.Error as e:
        print(f"tfc.study: {e}", file=sys.stderr)
        return 3
    return 0


if __name__ == "__main__":
    sys.exit(main())
