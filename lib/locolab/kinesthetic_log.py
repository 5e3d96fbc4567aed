"""Reading and writing the recording experiment's logs (data/recording/), with their schemas checked.

reference recordings: data/recording/reference/{obstacle}-{approach}.parquet
    time_s, joint_00 .. joint_15 (rad), 20 Hz, from the master's encoders.
trials: data/recording/trials/{obstacle}-{approach}-t{k}.parquet (k = 1..5)
    time_s, cmd_00..15, fb_00..15 (rad), acc_00_x .. acc_15_z (m/s^2; gyros are not logged: size budget).
summary: data/recording/trials.parquet
    obstacle, approach, trial, success, seed and the trial's variation values.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from . import logs, paths
from .errors import DataMissing, LogError

N_JOINTS = 16
OBSTACLES = ("beam", "ledge")
APPROACHES = ("flop", "roll", "head_to_tail", "tail_to_head", "pinch")
JOINT_COLS = [f"joint_{k:02d}" for k in range(N_JOINTS)]
CMD_COLS = [f"cmd_{k:02d}" for k in range(N_JOINTS)]
FB_COLS = [f"fb_{k:02d}" for k in range(N_JOINTS)]
ACC_COLS = [f"acc_{k:02d}_{a}" for k in range(N_JOINTS) for a in "xyz"]
GYRO_COLS = [f"gyro_{k:02d}_{a}" for k in range(N_JOINTS) for a in "xyz"]
TRIAL_COLS = ["time_s"] + CMD_COLS + FB_COLS + ACC_COLS
SUMMARY_COLS = ["obstacle", "approach", "trial", "success", "seed"]


def data_dir(root: Path | None = None) -> Path:
    return (Path(root) if root is not None else paths.REPO) / "data" / "recording"


def reference_path(obstacle: str, approach: str, root: Path | None = None) -> Path:
    _check_names(obstacle, approach)
    return data_dir(root) / "reference" / f"{obstacle}-{approach}.parquet"


def trial_path(obstacle: str, approach: str, trial: int, root: Path | None = None) -> Path:
    _check_names(obstacle, approach)
    return data_dir(root) / "trials" / f"{obstacle}-{approach}-t{trial}.parquet"


def summary_path(root: Path | None = None) -> Path:
    return data_dir(root) / "trials.parquet"


def _check_names(obstacle, approach):
    if obstacle not in OBSTACLES:
        raise ValueError(f"unknown obstacle {obstacle!r} (known: {', '.join(OBSTACLES)})")
    if approach not in APPROACHES:
        raise ValueError(f"unknown approach {approach!r} (known: {', '.join(APPROACHES)})")


def _check_exact(path, field: str, found: list, want: list, what: str) -> None:
    """The columns `found` (of one kind) must be exactly `want`; else LogError naming the missing or extra ones."""
    if sorted(found) != sorted(want):
        extra = sorted(set(found) - set(want))
        missing = [c for c in want if c not in found]
        which = f"missing {missing}" if missing else f"unexpected {extra}"
        raise LogError(path, field, f"expected {what}, found {len(found)} ({which})")


def check_joint_count(df: pd.DataFrame, path, prefix: str) -> None:
    """Exactly N_JOINTS columns named prefix_00 .. prefix_15, no more, no fewer."""
    found = [c for c in df.columns if c.startswith(prefix + "_") and c[len(prefix) + 1:].isdigit()]
    want = [f"{prefix}_{k:02d}" for k in range(N_JOINTS)]
    _check_exact(path, prefix, found, want, f"{N_JOINTS} joints {want[0]}..{want[-1]}")


def check_accelerometers(df: pd.DataFrame, path) -> None:
    """Exactly the columns acc_00_x .. acc_15_z, one x, y, z triple per module, no more, no fewer."""
    found = [c for c in df.columns if c.startswith("acc_")]
    _check_exact(path, "acc", found, ACC_COLS,
                 f"{N_JOINTS} modules {ACC_COLS[0]}..{ACC_COLS[-1]} ({len(ACC_COLS)} columns)")


def read_reference(path: Path) -> pd.DataFrame:
    path = Path(path)
    if not path.exists():
        raise LogError(path, None, "file does not exist (run `python -m locolab regenerate recording`)")
    df = logs.read_table(path, finite=False)
    check_joint_count(df, path, "joint")
    logs.check_frame(df, path, ["time_s"] + JOINT_COLS, finite=True, increasing="time_s")
    return df


def load_reference(obstacle: str, approach: str, root: Path | None = None):
    """(t_s[n], theta_rad[n, 16]) of a reference recording; LogError (file + field) if malformed."""
    df = read_reference(reference_path(obstacle, approach, root))
    return df["time_s"].to_numpy(dtype=np.float64), df[JOINT_COLS].to_numpy(dtype=np.float64)


def load_trial(obstacle: str, approach: str, trial: int, root: Path | None = None) -> pd.DataFrame:
    path = trial_path(obstacle, approach, trial, root)
    if not path.exists():
        raise LogError(path, None, "file does not exist (run `python -m locolab regenerate recording`)")
    df = logs.read_table(path, finite=False)
    check_joint_count(df, path, "cmd")
    check_joint_count(df, path, "fb")
    check_accelerometers(df, path)
    logs.check_frame(df, path, TRIAL_COLS, finite=True, increasing="time_s")
    return df


def load_summary(root: Path | None = None) -> pd.DataFrame:
    path = summary_path(root)
    if not path.exists():
        raise DataMissing(f"{path} is missing: run `python -m locolab regenerate recording`")
    df = logs.read_table(path, SUMMARY_COLS, finite=True)
    return df


def write_reference(df: pd.DataFrame, path: Path, metadata: dict | None = None) -> Path:
    logs.check_frame(df, path, ["time_s"] + JOINT_COLS, finite=True, increasing="time_s")
    return logs.write_table(df[["time_s"] + JOINT_COLS], path, metadata)


def write_trial(df: pd.DataFrame, path: Path, metadata: dict | None = None) -> Path:
    logs.check_frame(df, path, TRIAL_COLS, finite=True, increasing="time_s")
    return logs.write_table(df, path, metadata)
