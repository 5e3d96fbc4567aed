"""The one runner for every experiment: joblib across local cores, or dask.distributed when a
scheduler address is given. Each task runs in its own worker process."""
from __future__ import annotations

import os
import shlex
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from . import manifest, paths, registry
from .errors import UsageError


@dataclass(frozen=True)
class Outputs:
    """Where a task writes: `data` and `models` are committed folders (scratch ones for --quick);
    `scratch` is git-ignored (checkpoints, replay buffers)."""
    data: Path
    models: Path
    scratch: Path
    quick: bool


def outputs_for(name: str, quick: bool, root: Path | None = None) -> Outputs:
    """Committed folders under the repository; --quick ones under .scratch/quick/; or under `root`."""
    base = Path(root) if root is not None else paths.REPO
    if quick:
        base = base / ".scratch" / "quick"
    scratch = (Path(root) / ".scratch" if root is not None else paths.SCRATCH) / ("quick-work" if quick else "work") / name
    return Outputs(base / "data" / name, base / "models" / name, scratch, quick)


def _worker(task, run, out: Outputs):
    """Run one task with one thread (torch reads OMP_NUM_THREADS when it is imported)."""
    os.environ["OMP_NUM_THREADS"] = "1"
    if "torch" in sys.modules:
        sys.modules["torch"].set_num_threads(1)
    t0 = time.perf_counter()
    summary = run(task, out) or {}
    summary.setdefault("files", [])
    summary["wall_s"] = time.perf_counter() - t0
    summary["id"] = task["id"]
    return summary


def check_workers(workers) -> int:
    try:
        n = int(workers)
    except (TypeError, ValueError):
        raise UsageError(f"--workers must be a positive integer, got {workers!r}") from None
    if n < 1:
        raise UsageError(f"--workers must be a positive integer, got {workers!r}")
    return n


def map_tasks(fn, tasks: list, *, workers: int = 1, scheduler: str | None = None, desc: str = "tasks",
              args: tuple = ()) -> list:
    """Run fn(task, *args) for every task; results in task order. tqdm shows progress."""
    from tqdm.auto import tqdm
    workers = check_workers(workers)
    if scheduler:
        from distributed import Client
        try:
            client = Client(scheduler, timeout="5s", set_as_default=False)
        except (OSError, TimeoutError) as exc:
            raise UsageError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None
        try:
            futures = [client.submit(fn, t, *args, pure=False, key=f"{desc}-{t['id']}") for t in tasks]
            return [fut.result() for fut in tqdm(futures, desc=desc)]
        finally:
            client.close()
    if workers == 1 or len(tasks) <= 1:
        return [fn(t, *args) for t in tqdm(tasks, desc=desc)]
    from joblib import Parallel, delayed
    par = Parallel(n_jobs=workers, return_as="generator")
    return list(tqdm(par(delayed(fn)(t, *args) for t in tasks), total=len(tasks), desc=desc))


def regenerate(name: str, *, quick: bool = False, workers: int = 1, scheduler: str | None = None,
               only: list[str] | None = None, root: Path | None = None, command: str | None = None) -> list[dict]:
    """Run experiment `name` and record every file it wrote in the manifest (not for --quick).

    only: task ids to run (default all). root: write under root/data, root/models and record in
    root/data/MANIFEST.json instead of the repository's (tests regenerate slices this way).
    """
    registry.load_plugins()
    if name not in registry.EXPERIMENTS:
        known = ", ".join(sorted(registry.EXPERIMENTS)) or "none"
        raise UsageError(f"unknown experiment {name!r} (known: {known})")
    workers = check_workers(workers)
    exp = registry.EXPERIMENTS[name]
    tasks = exp.tasks(quick)
    if only:
        unknown = sorted(set(only) - {t["id"] for t in tasks})
        if unknown:
            raise UsageError(f"experiment {name!r} has no task(s) {unknown}")
        tasks = [t for t in tasks if t["id"] in only]
    out = outputs_for(name, quick, root)
    for d in (out.data, out.models, out.scratch):
        d.mkdir(parents=True, exist_ok=True)
    command = command or "python -m locolab " + " ".join(shlex.quote(a) for a in sys.argv[1:])
    summaries = map_tasks(_worker, tasks, workers=workers, scheduler=scheduler, desc=name,
                          args=(exp.run, out))
    mroot = Path(root) if root is not None else paths.REPO
    if not quick:
        manifest.record_many([(s["files"], task.get("seed"), {"experiment": exp.config, "task": task})
                              for task, s in zip(tasks, summaries)], command=command, root=mroot)
    if exp.finalize is not None:
        files = exp.finalize(summaries, out) or []
        if not quick:
            manifest.record(files, command=command, seed=None,
                            config={"experiment": exp.config, "finalize": True}, root=mroot)
    return summaries
