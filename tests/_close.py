"""Comparing a regenerated slice with the committed data across machines.

On the machine that wrote the committed data a regenerated file is byte-identical (the same command
writes the same file). Another CPU takes other SIMD code paths in numpy, torch and BLAS, which changes
the last bits of a float: the RL logs then agree to about 1e-6 until the first policy update, and an ELM
run agrees to float32 through its training, then drifts in its closed-loop run, where even its judged
outcome can change (notebook 06 counts how often)."""
import hashlib

import pandas as pd
import pytest

ATOL = 1e-4
RTOL = 1e-4


def assert_close(new: pd.DataFrame, committed: pd.DataFrame, atol: float = ATOL, rtol: float = RTOL):
    """The same columns, rows and non-float values; floats within atol + rtol * |committed|."""
    pd.testing.assert_frame_equal(new.reset_index(drop=True), committed.reset_index(drop=True),
                                  check_exact=False, atol=atol, rtol=rtol)


def sha(path) -> str:
    """sha256 of a file's bytes."""
    return hashlib.sha256(open(path, "rb").read()).hexdigest()


def need(path):
    """`path`, or skip the test where it is not regenerated yet."""
    if not path.exists():
        pytest.skip(f"{path} not regenerated yet")
    return path


def assert_training_slice(ours: pd.DataFrame, full: pd.DataFrame, eps_ours: pd.DataFrame, eps_full: pd.DataFrame,
                          upto: int = 4096, close_upto: int = 2048):
    """A PPO run's regenerated first `upto` steps (curve `ours`, episodes `eps_ours`) against the committed
    run's: the same logged values on the machine that wrote it; elsewhere within ATOL / RTOL up to the first
    policy update (`close_upto` steps)."""
    eps_full = eps_full[eps_full["step"] <= upto].reset_index(drop=True)
    assert len(ours) >= 1 and len(eps_ours) > 0
    if ours.equals(full.iloc[:len(ours)].reset_index(drop=True)) and eps_ours.equals(eps_full.iloc[:len(eps_ours)]):
        return
    assert_close(ours[ours["step"] <= close_upto], full.iloc[:len(ours)][full["step"].iloc[:len(ours)] <= close_upto])
    eps_ours, eps_full = eps_ours[eps_ours["step"] <= close_upto], eps_full[eps_full["step"] <= close_upto]
    assert len(eps_ours) == len(eps_full) > 0
    assert_close(eps_ours, eps_full)


def check_regenerated_rollouts(tmp_path, experiment: str, task: str, data_dir, columns, kinds: tuple = ("",)) -> None:
    """Regenerate rollout task `task` of `experiment` into tmp_path and compare data_dir/<task><kind>.parquet for
    each kind (with its list of columns where `columns` is a tuple of lists, one per kind): the same bytes on
    the machine that wrote it, elsewhere the same rollouts to rounding (assert_close)."""
    from pathlib import Path
    from locolab import logs, runner
    per_kind = columns if isinstance(columns, tuple) else (columns,) * len(kinds)
    committed = [need(Path(data_dir) / f"{task}{k}.parquet") for k in kinds]
    runner.regenerate(experiment, only=[task], root=tmp_path)
    for k, old, cols in zip(kinds, committed, per_kind):
        new = tmp_path / "data" / experiment / f"{task}{k}.parquet"
        if new.read_bytes() != old.read_bytes():
            assert_close(logs.read_table(new, cols), logs.read_table(old, cols))


def check_trained_slice(tmp_path, task: str, hp: dict, data_dir, seed: int) -> None:
    """Regenerate the first 4096 steps of committed PPO run `task` (ppo.yml with `hp`) of data_dir and compare
    its curve and episodes with the committed ones (assert_training_slice)."""
    from pathlib import Path
    from locolab import logs, rl_training
    data_dir = Path(data_dir)
    committed = need(data_dir / f"{task}-curve.parquet")
    rl_training.train("ppo", seed, task_id=task, data_dir=tmp_path / "data", models_dir=tmp_path / "models",
                      scratch=tmp_path / "scratch", tensorboard=False, stop_at=4096, hp_overrides=hp)
    assert_training_slice(logs.read_table(tmp_path / "data" / f"{task}-curve.parquet"), logs.read_table(committed),
                          logs.read_table(tmp_path / "data" / f"{task}-episodes.parquet"),
                          logs.read_table(data_dir / f"{task}-episodes.parquet"))


def check_elm_run(tmp_path, experiment: str, task_id: str, data_dir):
    """Regenerate one ELM run of `experiment` and compare it with the committed one of data_dir/runs: the
    same bytes on the machine that wrote it; elsewhere the same through normalisation and both training
    phases (the closed-loop run after them may drift). Returns (new, committed) paths."""
    from pathlib import Path
    from locolab import logs, runner
    committed = need(Path(data_dir) / "runs" / f"{task_id}.parquet")
    runner.regenerate(experiment, only=[task_id], root=tmp_path)
    new = tmp_path / "data" / experiment / "runs" / f"{task_id}.parquet"
    if new.read_bytes() != committed.read_bytes():
        ours, theirs = logs.read_table(new, finite=False), logs.read_table(committed, finite=False)
        train = theirs["phase"] <= 2
        assert train.sum() > 0
        assert_close(ours[train], theirs[train])
    return new, committed


def quick_regenerate(tmp_path, experiment: str):
    """`regenerate --quick` of an RL experiment into tmp_path: it warns that its quick model lies outside
    models/ and records nothing in the manifest. Returns (the runner's summaries, the quick outputs)."""
    from locolab import manifest, runner
    before = manifest.load()
    with pytest.warns(UserWarning, match="outside"):       # the quick model lies outside models/
        summaries = runner.regenerate(experiment, quick=True, root=tmp_path)
    assert manifest.load() == before                       # a quick run records nothing
    return summaries, runner.outputs_for(experiment, True, tmp_path)


def quick_outputs(tmp_path, experiment: str, committed):
    """`regenerate --quick` of `experiment` into tmp_path, checking that the committed file `committed` is left
    as it was; returns the quick run's outputs (runner.outputs_for)."""
    from locolab import runner
    before = committed.read_bytes()
    runner.regenerate(experiment, quick=True, root=tmp_path)
    assert committed.read_bytes() == before
    return runner.outputs_for(experiment, True, tmp_path)


def quick_validation(tmp_path, experiment: str, data_dir, task: str):
    """`regenerate --quick` of an experiment that writes rl-aim's validation files (quick_outputs): the quick
    run's validation rollouts of `task`, checked to be at rl-aim's first two aims; the committed ones at those
    aims; and the quick run's outputs."""
    from pathlib import Path
    from locolab import exp_rl_aim as ra
    committed = need(Path(data_dir) / f"{task}-validation.parquet")
    out = quick_outputs(tmp_path, experiment, committed)
    new = ra.read(out.data / f"{task}-validation.parquet", ra.VALIDATION_COLUMNS)
    old = ra.read(committed, ra.VALIDATION_COLUMNS)
    assert sorted(new.aim_m.unique()) == list(ra.AIMS_M[:2])
    return new, old[old.aim_m.isin(ra.AIMS_M[:2])].reset_index(drop=True), out


def elm_summary(mod):
    """ELM experiment module `mod`'s committed summary (mod.load_summary()), checked to hold one row per task."""
    need(mod.DATA / "summary.parquet")
    s = mod.load_summary()
    assert sorted(s["id"]) == sorted(t["id"] for t in mod.tasks(False))
    return s


def elm_metas(mod) -> list:
    """The metadata of every committed run of ELM experiment module `mod`, checked to be one per task."""
    from locolab import exp_elm
    need(mod.DATA / "summary.parquet")
    metas = exp_elm.run_metadata(mod.DATA)
    assert len(metas) == len(mod.tasks(False))
    return metas


def assert_phase_lengths(meta: dict, cut_s: float, train_s: float | None = None, run_s: float = 30.0) -> None:
    """A run's logged phase ends (t_phases: norm end, train1 end, train2 end, run end, cut end, end) hold
    training stages of train_s each (unchecked if None), a run of run_s and a power cut of cut_s (s)."""
    import pytest
    t = meta["t_phases"]
    if train_s is not None:
        assert t[1] - t[0] == pytest.approx(train_s) and t[2] - t[1] == pytest.approx(train_s)
    assert t[3] - t[2] == pytest.approx(run_s) and t[4] - t[3] == pytest.approx(cut_s)


def elm_seed_sets() -> dict:
    """Every ELM seed set by its use: tuning and explorations (never committed) and each experiment's own."""
    from locolab import (exp_elm, exp_elm_body, exp_elm_cut, exp_elm_cutlen, exp_elm_knee, exp_elm_ridge, exp_elm_stop,
                         exp_elm_walk)
    return {"body tuning": set(range(100, 120)), "elm-cut exploration": set(range(800, 920)),
            "elm-ridge exploration": set(range(1000, 1090)),
            "elm": set().union(*(sw["seeds"] for sw in exp_elm.SWEEPS.values())),
            "elm-stop": set(exp_elm_stop.SEEDS), "elm-body": set(exp_elm_body.SEEDS),
            "elm-cut": set(exp_elm_cut.SEEDS), "elm-cut late": set(exp_elm_cut.LATE_SEEDS),
            "elm-ridge": set(exp_elm_ridge.SEEDS), "elm-ridge confirm": set(exp_elm_ridge.CONFIRM_SEEDS),
            "elm-cutlen combined": set(exp_elm_cutlen.COMBINED_SEEDS), "elm-knee": set(exp_elm_knee.FRESH_SEEDS),
            "elm-walk": set(exp_elm_walk.FRESH_SEEDS)}


def elm_seeds_used_elsewhere(*own: str) -> set:
    """The seeds of every set of elm_seed_sets but the `own` ones."""
    sets = elm_seed_sets()
    assert set(own) <= set(sets), own
    return set().union(*(s for k, s in sets.items() if k not in own))
