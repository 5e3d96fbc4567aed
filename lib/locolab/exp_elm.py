"""Plugin for the ELM gait paper (Degrave et al. 2015): experiment "elm", table "elm", bench "elm".

Every task is one (configuration, seed): train the ELM + buffer + RLS controller on the simulated
quadruped, run it 30 s, cut the power for CUT_S, and check that the gait returns (locolab.gait_eval).
The seed draws W_hidden and w_bias, the input noise and the controller-period jitter.

Files (data/elm/):
  runs/<task id>.parquet    per task: the episode log (every controller step for seed 0 of the "trot" and
                            "walk" experiments, a compact decimated log otherwise), its evaluation as metadata
  poses/<task id>.parquet   trunk and joint poses at ~30 Hz (seed 0 of "trot" and "walk"; for the clip)
  summary.parquet           one row per task (written by finalize from the files above)
"""
from __future__ import annotations

from pathlib import Path

import json

import numpy as np
import pandas as pd

from . import logs, paper, registry
from .errors import DataMissing
from .registry import BenchResult, Experiment

CUT_S = 1.0
FREQ_HZ = 1.7
PERIOD_STEPS = int(round(1 / FREQ_HZ / 0.0082))     # one gait period in controller steps (72)

# The sweeps, in the paper's order (Sec. V), then the stability map.
SWEEPS = {
    "trot": dict(gait="trot", grid=[(50, 5, 10.0)], seeds=range(10), full=True),
    "walk": dict(gait="walk", grid=[(50, 12, 30.0)], seeds=range(5), full=True),
    "minB": dict(gait="trot", grid=[(12, b, 10.0) for b in (0, 4, 8, 12, 16, 20, 24)], seeds=range(5)),
    "minH": dict(gait="trot", grid=[(h, 0, 10.0) for h in (16, 32, 64, 96, 128, 160, 192, 256)], seeds=range(5)),
    "minT": dict(gait="trot", grid=[(250, 0, t) for t in (0.59, 1.18, 2.36, 4.72, 10.0)], seeds=range(5)),
    "map": dict(gait="trot", grid=[(h, b, 10.0) for h in (12, 25, 50, 100) for b in (0, 2, 5, 10)], seeds=range(10)),
    # beyond the paper: memoryless controllers (B = 0) with exactly the N of the map's buffered cells
    # (N = 151: H 25 B 5, H 50 B 2; 276: H 25 B 10; 301: H 50 B 5, H 100 B 2; 551: H 50 B 10; 601: H 100 B 5;
    # 1101: H 100 B 10), so that "N alone decides" is tested at equal N (elm_figures.equal_n_table)
    "equalN": dict(gait="trot", grid=[(h, 0, 10.0) for h in (150, 275, 300, 550, 600, 1100)], seeds=range(10)),
    # beyond the paper: how often the trot controller works, on 30 seeds never used in any tuning (the robot's
    # gains were chosen on seeds 100-119), with the paper's 10 s stages and with 20 s stages
    "heldout": dict(gait="trot", grid=[(50, 5, 10.0), (50, 5, 20.0)], seeds=range(300, 330)),
    # beyond the paper: does the failure rate depend on the training details the paper leaves open? The
    # trot controller with one detail changed at a time (SENSITIVITY), on 40 seeds of their own
    "sensitivity": dict(gait="trot", grid=[(50, 5, 10.0)], seeds=range(500, 540), variants=True),
}
# The sensitivity sweep's variants: EpisodeConfig fields changed from the paper's reading (elm.py)
SENSITIVITY = {
    "paper": {},                          # linear phase-2 schedule, 0.01 noise, +-15 % period jitter
    "cosine": {"mix": "cosine"},          # the teacher's share falls slowly, then fast, then slowly
    "early": {"mix": "early"},            # ... reaches zero at 60 % of phase 2 (controller alone, RLS on)
    "noise2-0.03": {"noise2_sd": 0.03},   # three times the input noise in phase 2
    "noise2-0": {"noise2_sd": 0.0},       # no input noise in phase 2
    "jitter-0": {"jitter": 0.0},          # a perfectly regular 8.2 ms period
    "jitter-0.05": {"jitter": 0.05},      # +-5 %
    "servo-6": {"servo_speed_rad_s": 6.0},  # the body: servos slew at most 6 rad/s (quadruped.Quadruped)
    "whid-0.5": {"w_scale": 0.5},        # W_hidden ~ N(0, 0.5^2): the paper's "could be further optimized"
    # the knee's dead zone (elm_figures.fixed_point_poses): a teacher whose stance knee command lies above the
    # spring's rest angle (-0.25 rad), so training visits the range where the cable is slack ...
    "teacher-knee-0.22": {"knee_stance_rad": -0.22},
    # ... or knee springs at rest at the knee's extension limit (-0.05 rad), softer (10 N m/rad, so that they
    # are not much stronger in stance than the MJCF's), so the cable stays taut for every command up to -0.05
    "knee-pretension": {"knee_spring": (-0.05, 10.0)},
}


def _task_id(exp, H, B, T, seed, variant=None) -> str:
    return f"{exp}{'-' + variant if variant else ''}-H{H}-B{B}-T{T:g}-s{seed}"


def tasks(quick: bool) -> list[dict]:
    out = []
    for exp, sw in SWEEPS.items():
        for H, B, T in sw["grid"]:
            for variant in (SENSITIVITY if sw.get("variants") else (None,)):
                for seed in sw["seeds"]:
                    # full logs (every controller step) and poses only for seed 0 of trot and walk (Fig. 4, clip)
                    t = dict(id=_task_id(exp, H, B, T, seed, variant), seed=int(seed), experiment=exp,
                             gait=sw["gait"], H=H, B=B, train_s=T, full=bool(sw.get("full", False)) and seed == 0)
                    if variant:
                        t["variant"] = variant
                    if quick:
                        t.update(run_s=6.0, recover_s=6.0)
                    out.append(t)
    if quick:   # one task per experiment, shortened
        seen, q = set(), []
        for t in out:
            if t["experiment"] not in seen:
                seen.add(t["experiment"])
                q.append(t)
        out = q
    return out


def compact_log(log: pd.DataFrame, every: int = 4) -> pd.DataFrame:
    """The decimated log kept for sweep tasks: MSE moving average over one gait period, right hind leg
    encoders, trunk x and up axis, every `every`-th controller step (4; a task's "compact_every")."""
    from .gait_eval import moving_average
    mse = log["mse"].to_numpy()
    ma = np.full(len(mse), np.nan)
    tr = np.isfinite(mse)
    ma[tr] = moving_average(mse[tr], PERIOD_STEPS)
    out = pd.DataFrame({"time_s": log["time_s"], "phase": log["phase"], "mse_ma": ma,
                        "enc_RH_hip": log["enc_RH_hip"], "enc_RH_knee": log["enc_RH_knee"],
                        "trunk_x_m": log["trunk_x_m"], "trunk_up": log["trunk_up"]})
    return out.iloc[::every].reset_index(drop=True)


def run(task: dict, out, body: dict | None = None) -> dict:
    """One episode; `body`: further EpisodeConfig fields of the robot (exp_elm_body.body_config)."""
    from .elm import EpisodeConfig, run_episode
    from .gait_eval import evaluate
    cfg = EpisodeConfig(gait=task["gait"], H=task["H"], B=task["B"], train1_s=task["train_s"],
                        train2_s=task["train_s"], run_s=task.get("run_s", 30.0), cut_s=task.get("cut_s", CUT_S),
                        recover_s=task.get("recover_s", 10.0), seed=task["seed"],
                        qpos_every=4 if task["full"] else 0, stop_mse=task.get("stop_mse"),
                        **SENSITIVITY[task.get("variant", "paper")], **(body or {}))
    log, qlog, info = run_episode(cfg)
    ev = evaluate(log, FREQ_HZ)
    meta = {"task": task, "config": cfg.to_dict(), "N": info["N"], "t_phases": info["t_phases"],
            "eval": {k: (None if isinstance(v, float) and not np.isfinite(v) else v) for k, v in ev.items()}}
    files = []
    path = out.data / "runs" / f"{task['id']}.parquet"
    kept = log if task["full"] else compact_log(log, task.get("compact_every", 4))
    logs.write_table(kept, path, metadata=meta)
    files.append(path)
    if qlog is not None:
        p = out.data / "poses" / f"{task['id']}.parquet"
        logs.write_table(qlog, p, metadata={"task": task})
        files.append(p)
    return {"files": files, "kind": ev["kind"], "N": info["N"], "steps": info["steps"]}


EVAL_COLS = ["run_amp_ratio", "run_freq_hz", "run_shape_corr", "run_speed_m_s", "rec_amp_ratio",
             "rec_shape_corr", "rec_speed_m_s", "teacher_speed_m_s", "train_mse_last_period"]
SUMMARY_COLS = ["id", "experiment", "gait", "H", "B", "N", "train_s", "seed", "kind", "stable", *EVAL_COLS,
                "variant",      # variant: the sensitivity sweep's (SENSITIVITY), "paper" for every other run
                "run_upright", "rec_upright"]   # gait_eval's upright rule in the run and recovery windows


def run_metadata(data_dir) -> list[dict]:
    """The metadata of every run file of data_dir/runs (task, config, N, t_phases, eval), by file name."""
    return [logs.read_metadata(p) for p in sorted((Path(data_dir) / "runs").glob("*.parquet"))]


def eval_values(ev: dict, columns) -> dict:
    """The evaluation's values of `columns` as floats, nan where it logged none."""
    return {c: np.nan if ev.get(c) is None else float(ev[c]) for c in columns}


def read_summary(data_dir, columns: list, experiment: str) -> pd.DataFrame:
    """data_dir/summary.parquet with `columns`; DataMissing naming the command that writes it."""
    p = Path(data_dir) / "summary.parquet"
    if not p.exists():
        raise DataMissing(f"{p} is missing: run `python -m locolab regenerate {experiment}`")
    return logs.read_table(p, columns, finite=False)


def runs_frame(data_dir, columns: list, evals, row) -> pd.DataFrame:
    """One row per run file of data_dir/runs, sorted by id: its id, seed, kind and stable, the evaluation's
    values of `evals` (nan where it logged none) and row(task, meta)'s own fields; `columns` in order."""
    rows = []
    for meta in run_metadata(data_dir):
        t, ev = meta["task"], meta["eval"]
        rows.append({"id": t["id"], "seed": t["seed"], "kind": ev["kind"], "stable": bool(ev["stable"]),
                     **eval_values(ev, evals), **row(t, meta)})
    return pd.DataFrame(rows, columns=columns).sort_values("id").reset_index(drop=True)


def summary_frame(data_dir) -> pd.DataFrame:
    def row(t, meta):
        ev = meta["eval"]
        return {"experiment": t["experiment"], "gait": t["gait"], "H": t["H"], "B": t["B"], "N": meta["N"],
                "train_s": float(t["train_s"]), "variant": t.get("variant", "paper"),
                "run_upright": bool(ev["run_upright"]), "rec_upright": bool(ev["rec_upright"])}
    return runs_frame(data_dir, SUMMARY_COLS, EVAL_COLS, row)


def finalize(summaries, out, frame=None) -> list:
    """Write out.data/summary.parquet from the run files; `frame`: the summary builder (summary_frame)."""
    df = (frame or summary_frame)(out.data)
    if df.empty:
        return []
    path = out.data / "summary.parquet"
    logs.write_table(df, path)
    return [path]


def _sweep_text(sw: dict) -> str:
    """A sweep in one line for the manifest (every data file's entry holds the experiment config)."""
    seeds = list(sw["seeds"])
    grid = " ".join(f"({H},{B},{T:g})" for H, B, T in sw["grid"])
    variants = ", variants " + " ".join(SENSITIVITY) if sw.get("variants") else ""
    return f"{sw['gait']}, (H,B,s per stage) {grid}, seeds {seeds[0]}-{seeds[-1]}{variants}"


registry.experiment(Experiment(
    "elm", "ELM + delay buffer + RLS gait learning on the compliant quadruped (Degrave et al. 2015)",
    tasks, run, finalize,
    config={"cut_s": CUT_S, "freq_hz": FREQ_HZ, "sweeps": {k: _sweep_text(v) for k, v in SWEEPS.items()},
            "sensitivity": {k: ", ".join(f"{f}={x}" for f, x in v.items()) or "the paper's reading"
                            for k, v in SENSITIVITY.items()}},
    notebook="06-elm-gait"))


# ------------------------------------------------------------------------------------------ loading
def load_summary(data_dir=None) -> pd.DataFrame:
    from . import paths
    return read_summary(data_dir or paths.DATA / "elm", SUMMARY_COLS, "elm")


def load_run(task_id: str, data_dir=None) -> tuple[pd.DataFrame, dict]:
    from . import paths
    data_dir = data_dir or paths.DATA / "elm"
    p = data_dir / "runs" / f"{task_id}.parquet"
    if not p.exists():
        raise DataMissing(f"{p} is missing: run `python -m locolab regenerate elm --only {task_id}`")
    df = logs.read_table(p, ["time_s", "phase"], increasing="time_s", finite=False)
    meta = logs.read_metadata(p)
    check_run_encoders(df, p, full=bool(meta.get("task", {}).get("full", False)))
    return df, meta


def check_run_encoders(df: pd.DataFrame, path, full: bool) -> None:
    """A run log's encoder columns: all 8 (a full log) or the right hind leg's two (a compact one), each
    finite; otherwise LogError naming the file and the field. (mse is NaN outside training by design.)"""
    from .errors import LogError
    from .quadruped import ENCODERS
    want = [f"enc_{e}" for e in ENCODERS] if full else ["enc_RH_hip", "enc_RH_knee"]
    found = [c for c in df.columns if c.startswith("enc_")]
    if sorted(found) != sorted(want):
        raise LogError(path, "enc_*", f"expected the {len(want)} encoder columns of a {'full' if full else 'compact'} "
                                      f"run log {want}, found {len(found)}: {found}")
    logs.check_frame(df[want], path, finite=True)


def load_poses(task_id: str, data_dir=None) -> pd.DataFrame:
    from . import paths
    data_dir = data_dir or paths.DATA / "elm"
    p = data_dir / "poses" / f"{task_id}.parquet"
    if not p.exists():
        raise DataMissing(f"{p} is missing: run `python -m locolab regenerate elm --only {task_id}`")
    return logs.read_table(p, ["time_s"], increasing="time_s")


def first_stable_per_seed(df: pd.DataFrame, param: str) -> pd.Series:
    """Per seed, the smallest grid value at which the seed is stable (a looser reading; nan if none)."""
    out = {}
    for seed, g in df.groupby("seed"):
        st = g[g["stable"]]
        out[seed] = float(st[param].min()) if len(st) else float("nan")
    return pd.Series(out, name=f"first_{param}")


def minimal_value(df: pd.DataFrame, param: str) -> tuple[float, int, int]:
    """Smallest grid value of `param` at which most seeds tried are stable -> (value, stable, seeds);
    (nan, 0, seeds) when no value qualifies."""
    g = df.groupby(param)["stable"].agg(["sum", "count"]).sort_index()
    for v, r in g.iterrows():
        if r["sum"] * 2 > r["count"]:
            return float(v), int(r["sum"]), int(r["count"])
    return float("nan"), 0, int(g["count"].max()) if len(g) else 0


def minimal_per_seed(df: pd.DataFrame, param: str) -> pd.Series:
    """Per seed, the paper's procedure ("reduce the parameter until the controller fails"): going down
    the grid from its largest value, the last value before the first failure (nan when the seed already
    fails at the largest value)."""
    out = {}
    for seed, g in df.groupby("seed"):
        g = g.sort_values(param)
        vals, st = g[param].to_numpy(), g["stable"].to_numpy()
        m = np.nan
        for i in range(len(vals) - 1, -1, -1):
            if st[i]:
                m = vals[i]
            else:
                break
        out[seed] = float(m)
    return pd.Series(out, name=f"min_{param}")


def elm_table_frame(summary: pd.DataFrame) -> pd.DataFrame:
    """One row per experiment (heldout: one per stage length; sensitivity: one per variant). trot, walk,
    heldout, sensitivity, map: `stable_seeds` of
    `seeds` runs are stable. minB, minH,
    minT: the minimal value, mean +- SD over the seeds for which the descending search (see
    `minimal_per_seed`) found one; `stable_seeds` counts those seeds."""
    P = paper.ELM
    rows = []

    def count(sel):
        return int(len(sel)), int(sel["stable"].sum())

    s = summary[summary["experiment"] == "trot"]
    n, k = count(s)
    rows.append(dict(experiment="trot", gait="trot", H=str(P["trot_H"]), B=str(P["trot_B"]), train_s_per_stage="10",
                     seeds=n, stable_seeds=k, paper_value=P["trot_result"]))
    s = summary[summary["experiment"] == "walk"]
    n, k = count(s)
    rows.append(dict(experiment="walk", gait="walk", H=str(P["walk_H"]), B=str(P["walk_B"]),
                     train_s_per_stage=f"{P['walk_train_s_per_stage']:g}", seeds=n, stable_seeds=k,
                     paper_value=P["walk_result"]))
    mean, spread = P["min_H_at_B0"]
    for exp, param, H, B, T, pv in (
            ("minB", "B", "12", None, "10", f"B = {P['min_B_at_H12']}"),
            ("minH", "H", None, "0", "10", f"H = {mean} +- {spread}"),
            ("minT", "train_s", "250", "0", None, f"{P['min_train_s_per_stage_at_H250_B0']} s per stage")):
        s = summary[summary["experiment"] == exp]
        per = minimal_per_seed(s, param)
        ok = per.dropna()
        val = f"{ok.mean():.3g} +- {ok.std(ddof=0):.2g}" if len(ok) else "none"
        row = dict(experiment=exp, gait="trot", H=H or val, B=B or val, train_s_per_stage=T or val,
                   seeds=int(len(per)), stable_seeds=int(len(ok)), paper_value=pv)
        rows.append(row)
    for H, B, T in SWEEPS["heldout"]["grid"]:
        s = summary[(summary["experiment"] == "heldout") & (summary["H"] == H) & (summary["B"] == B)
                    & (summary["train_s"] == T)]
        n, k = count(s)
        rows.append(dict(experiment="heldout", gait="trot", H=str(H), B=str(B), train_s_per_stage=f"{T:g}",
                         seeds=n, stable_seeds=k, paper_value=P["trot_result"]))
    for variant in SENSITIVITY:
        s = summary[(summary["experiment"] == "sensitivity") & (summary["variant"] == variant)]
        n, k = count(s)
        rows.append(dict(experiment=f"sensitivity/{variant}", gait="trot", H="50", B="5", train_s_per_stage="10",
                         seeds=n, stable_seeds=k, paper_value=P["trot_result"]))
    s = summary[summary["experiment"] == "map"]
    n, k = count(s)
    rows.append(dict(experiment="map", gait="trot", H="12-100", B="0-10", train_s_per_stage="10", seeds=n,
                     stable_seeds=k, paper_value="N = (B+1)H+1 alone decides"))
    s = summary[summary["experiment"] == "equalN"]
    n, k = count(s)
    hs = sorted({H for H, _, _ in SWEEPS["equalN"]["grid"]})
    rows.append(dict(experiment="equalN", gait="trot", H=f"{hs[0]}-{hs[-1]}", B="0", train_s_per_stage="10",
                     seeds=n, stable_seeds=k, paper_value="N = (B+1)H+1 alone decides"))
    return pd.DataFrame(rows, columns=["experiment", "gait", "H", "B", "train_s_per_stage", "seeds",
                                       "stable_seeds", "paper_value"])


@registry.table("elm", "ELM gait: one row per experiment, ours beside the paper's value", experiment="elm")
def elm_table() -> pd.DataFrame:
    return elm_table_frame(load_summary())


# ------------------------------------------------------------------------------------------- bench
def _time_steps(step, n_steps: int) -> tuple[float, float]:
    """(best, median) wall time of one call over n_steps calls. The best is the timeit convention on a
    shared machine (other processes only ever add time); the median is reported beside it."""
    import time
    times = []
    for _ in range(n_steps):
        t0 = time.perf_counter()
        step()
        times.append(time.perf_counter() - t0)
    return float(np.min(times)), float(np.median(times))


def controller_step_time(N_target: int, n_steps: int = 40, seed: int = 0, B: int = 0,
                         kernel: str = "packed") -> tuple[float, int, float]:
    """Wall time of one full controller step (hidden layer, buffer shift, RLS update) for an RLS input
    length N close to N_target (H = (N - 1) / (B + 1)). Returns (best s, N, median s)."""
    from .elm import ELMController
    rng = np.random.default_rng(seed)
    H = max(1, (N_target - 1) // (B + 1))
    c = ELMController(H, B, rng, kernel=kernel)
    c.mean, c.sd = np.zeros(8), np.ones(8)
    sens = rng.standard_normal((n_steps + 5, 8))
    ys = rng.standard_normal((n_steps + 5, 12))
    it = iter(range(n_steps + 5))

    def step():
        i = next(it)
        x = c.features(sens[i])
        c.rls.update(x, ys[i], check=False)
    for _ in range(3):
        step()
    best, med = _time_steps(step, n_steps)
    return best, c.N, med


def reservoirpy_agreement(N: int = 301, steps: int = 300, seed: int = 0) -> dict:
    """Same x, y sequence through ours and ReservoirPy's RLS node (alpha=1 -> P = I, no bias, no
    forgetting): max relative difference of W, and time per update of each."""
    import time
    import warnings
    from reservoirpy.nodes import RLS as RpyRLS
    from .rls import RLS
    rng = np.random.default_rng(seed)
    X = np.tanh(rng.standard_normal((steps, N)))
    X[:, -1] = 1.0
    Y = rng.standard_normal((steps, 12))
    ours = RLS(N, 12)
    node = RpyRLS(alpha=1.0, fit_bias=False, forgetting=1.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        node.initialize(X[:1], Y[:1])
    t_ours, t_rpy = [], []
    for i in range(steps):
        t0 = time.perf_counter()
        ours.update(X[i], Y[i], check=False)
        t1 = time.perf_counter()
        node._learning_step(X[i], Y[i])
        t2 = time.perf_counter()
        t_ours.append(t1 - t0)
        t_rpy.append(t2 - t1)
    W_rpy = np.asarray(node.Wout).T
    rel = float(np.max(np.abs(ours.W - W_rpy)) / np.max(np.abs(W_rpy)))
    relP = float(np.max(np.abs(ours.P - node.P)) / np.max(np.abs(node.P)))
    return {"N": N, "steps": steps, "rel_W": rel, "rel_P": relP,
            "ours_s": float(np.median(t_ours)), "reservoirpy_s": float(np.median(t_rpy))}


def largest_n_in_budget(budget_s: float = 0.0082, start: int = 2001, step: int = 250,
                        limit: int = 8001, kernel: str = "packed") -> tuple[int, dict]:
    """Largest N on a grid (start, start + step, ...) whose best step time is inside the budget."""
    times = {}
    best = 0
    n = start
    while n <= limit:
        t, N, med = controller_step_time(n, n_steps=20, kernel=kernel)
        times[N] = (t, med)
        if t > budget_s:
            break
        best = N
        n += step
    return best, times


@registry.bench("elm", "one ELM controller step (hidden layer, buffer, RLS) vs the 8.2 ms budget; ReservoirPy RLS")
def bench_elm() -> list[BenchResult]:
    budget = 0.0082
    res = []
    times = {}
    for n in (301, 1001, 2001):
        t, N, med = controller_step_time(n)
        times[N] = t
        res.append(BenchResult(f"elm step N={N}", t * 1e3, "< 8.2 ms", t < budget,
                               f"{t * 1e3:.3f} ms per step (best of 40; median {med * 1e3:.3f} ms)",
                               {"N": N, "best_s": t, "median_s": med}))
    t_walk, N_walk, med_walk = controller_step_time(651, B=12)
    res.append(BenchResult(f"elm step walk H=50 B=12 (N={N_walk})", t_walk * 1e3, "< 8.2 ms", t_walk < budget,
                           f"{t_walk * 1e3:.3f} ms per step (median {med_walk * 1e3:.3f} ms)"))
    slope = float(np.log(times[2001] / times[1001]) / np.log(2001 / 1001))
    res.append(BenchResult("elm scaling exponent N=1001->2001", slope, "about 2 (O(N^2), no N^3 step)",
                           slope < 2.6, f"time ~ N^{slope:.2f}"))
    agree = reservoirpy_agreement(301)
    res.append(BenchResult("elm vs ReservoirPy RLS: W relative difference", agree["rel_W"], "<= 1e-8",
                           agree["rel_W"] <= 1e-8, f"{agree['rel_W']:.2e} after {agree['steps']} updates (N=301)", agree))
    fast = reservoirpy_agreement(1001, steps=30)
    ratio = fast["reservoirpy_s"] / fast["ours_s"]
    res.append(BenchResult("elm vs ReservoirPy RLS: speed-up per update (N=1001)", ratio, "> 1 (ours faster)",
                           ratio > 1, f"{ratio:.1f}x faster ({fast['ours_s'] * 1e3:.2f} vs {fast['reservoirpy_s'] * 1e3:.2f} ms)",
                           fast))
    for kernel in ("packed", "panel"):
        best, tt = largest_n_in_budget(budget, kernel=kernel)
        res.append(BenchResult(f"elm largest N inside 8.2 ms ({kernel} kernel)", best, ">= 3000 (paper: about 651)",
                               best >= 3000,
                               f"N = {best} (best/median step ms: "
                               + ", ".join(f"{k}: {v[0] * 1e3:.2f}/{v[1] * 1e3:.2f}" for k, v in tt.items()) + ")",
                               {"times_s": {str(k): list(v) for k, v in tt.items()}}))
    return res
