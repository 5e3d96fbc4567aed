"""One registry of experiments, tables and benchmarks. Each paper's plugin module registers its own.

An experiment is a batch of independent tasks (trials, seeds, sweep points). `tasks(quick)` lists
them as JSON-able dicts, each with a unique filename-safe 'id' and an int 'seed'; `run(task, out)`
runs one in its own process and returns a JSON-able summary whose 'files' lists the paths it wrote;
`finalize(summaries, out)`, if given, runs once afterwards (also after a partial `--only` run, so
it should read what is on disk) and returns the paths it wrote.
"""
from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from typing import Callable

# Plugin modules, one per paper section; each registers its experiments, tables and benchmarks.
PLUGINS = (
    "locolab.exp_recording",
    "locolab.exp_reduction",
    "locolab.exp_reduced_trials",
    "locolab.exp_ledge_heights",
    "locolab.exp_gaps",
    "locolab.exp_start_offsets",
    "locolab.exp_robust_lift",
    "locolab.exp_recovery",
    "locolab.exp_rl",
    "locolab.exp_rl_friction",
    "locolab.exp_rl_joints",
    "locolab.exp_rl_obstacles",
    "locolab.exp_rl_slopes",
    "locolab.exp_rl_cpg",
    "locolab.exp_rl_lag",
    "locolab.exp_rl_aim",
    "locolab.exp_rl_start",
    "locolab.exp_rl_ensemble",
    "locolab.exp_rl_unseen",
    "locolab.exp_rl_mirror",
    "locolab.exp_rl_confirm",
    "locolab.exp_elm",
    "locolab.exp_elm_stop",
    "locolab.exp_elm_body",
    "locolab.exp_elm_cut",
    "locolab.exp_elm_ridge",
    "locolab.exp_elm_cutlen",
    "locolab.exp_elm_knee",
    "locolab.exp_elm_walk",
    "locolab.status",
)


@dataclass
class Experiment:
    name: str
    description: str
    tasks: Callable[[bool], list]
    run: Callable
    finalize: Callable | None = None
    config: dict = field(default_factory=dict)
    notebook: str = ""


@dataclass
class Table:
    name: str
    build: Callable            # () -> pandas.DataFrame from committed data; raises DataMissing
    description: str = ""
    experiment: str = ""


@dataclass
class Bench:
    name: str
    run: Callable              # () -> list[BenchResult]
    description: str = ""


@dataclass
class BenchResult:
    name: str                  # e.g. "recording"
    figure: float              # the measured ratio or value
    target: str                # e.g. ">= 50x real time"
    ok: bool
    text: str = ""             # the figure as printed, e.g. "143x real time"
    details: dict = field(default_factory=dict)


EXPERIMENTS: dict[str, Experiment] = {}
TABLES: dict[str, Table] = {}
BENCHES: dict[str, Bench] = {}
_loaded = False


def experiment(exp: Experiment) -> Experiment:
    EXPERIMENTS[exp.name] = exp
    return exp


def table(name: str, description: str = "", experiment: str = ""):
    def deco(fn):
        TABLES[name] = Table(name, fn, description, experiment)
        return fn
    return deco


def bench(name: str, description: str = ""):
    def deco(fn):
        BENCHES[name] = Bench(name, fn, description)
        return fn
    return deco


def load_plugins() -> None:
    """Import every plugin module (a plugin not yet written is skipped; any other error propagates)."""
    global _loaded
    if _loaded:
        return
    for mod in PLUGINS:
        try:
            importlib.import_module(mod)
        except ModuleNotFoundError as exc:
            if exc.name != mod:
                raise
    _loaded = True
