"""Columnar logs: float32, zstd-compressed parquet, checked against a schema when loaded.

Writing the same frame twice gives byte-identical files (no timestamps are stored).
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import Iterable, Mapping

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from .errors import DataMissing, LogError


def write_table(df: pd.DataFrame, path: Path, metadata: Mapping | None = None) -> Path:
    """Write `df` as parquet; float64 columns are stored as float32. `metadata` is stored as JSON."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    out = df.copy()
    for col in out.columns:
        if out[col].dtype == np.float64:
            out[col] = out[col].astype(np.float32)
    table = pa.Table.from_pandas(out, preserve_index=False)
    meta = dict(table.schema.metadata or {})
    meta.pop(b"pandas", None)  # holds library versions; keep files stable across pandas releases
    if metadata is not None:
        meta[b"locolab"] = json.dumps(metadata, sort_keys=True).encode()
    table = table.replace_schema_metadata(meta)
    pq.write_table(table, path, compression="zstd", compression_level=9, use_dictionary=False,
                   write_statistics=False)
    return path


def read_metadata(path: Path) -> dict:
    """The JSON metadata stored by `write_table` ({} when none)."""
    try:
        meta = pq.read_schema(path).metadata or {}
    except (OSError, pa.ArrowInvalid) as exc:
        raise LogError(path, None, f"not a readable parquet file ({exc})") from None
    raw = meta.get(b"locolab")
    return json.loads(raw) if raw else {}


def read_table(path: Path, columns: Iterable[str] | None = None, *, finite: bool = True,
               increasing: str | None = None) -> pd.DataFrame:
    """Read a parquet log and check it.

    columns: names that must be present (missing ones are an error naming them).
    finite: every numeric value must be finite (no NaN or inf).
    increasing: name of a column that must be strictly increasing (e.g. time_s).
    """
    path = Path(path)
    if not path.exists():
        raise LogError(path, None, "file does not exist")
    try:
        df = pq.read_table(path).to_pandas()
    except (OSError, pa.ArrowInvalid) as exc:
        raise LogError(path, None, f"not a readable parquet file ({exc})") from None
    check_frame(df, path, columns, finite=finite, increasing=increasing)
    return df


def check_frame(df: pd.DataFrame, path, columns: Iterable[str] | None = None, *, finite: bool = True,
                increasing: str | None = None) -> None:
    """Raise LogError (naming `path` and the field) unless `df` passes the checks of `read_table`."""
    if columns is not None:
        missing = [c for c in columns if c not in df.columns]
        if missing:
            raise LogError(path, missing[0], f"missing column(s) {missing}")
    if len(df) == 0:
        raise LogError(path, None, "no rows")
    if finite:
        for col in df.columns:
            if pd.api.types.is_numeric_dtype(df[col]):
                bad = ~np.isfinite(df[col].to_numpy(dtype=np.float64))
                if bad.any():
                    raise LogError(path, col, f"{int(bad.sum())} non-finite value(s), first at row {int(np.argmax(bad))}")
    if increasing is not None:
        if increasing not in df.columns:
            raise LogError(path, increasing, "missing column")
        t = df[increasing].to_numpy(dtype=np.float64)
        d = np.diff(t)
        if (d <= 0).any():
            i = int(np.argmax(d <= 0)) + 1
            raise LogError(path, increasing, f"not strictly increasing at row {i} ({t[i - 1]} -> {t[i]})")


def experiment_files(name: str, root: Path | None = None) -> list[Path]:
    """The parquet files in data/<name>/ of the repository (or of root), sorted; DataMissing, naming the
    command that writes them, if there are none."""
    from . import paths
    folder = (paths.REPO if root is None else Path(root)) / "data" / name
    files = sorted(folder.glob("*.parquet"))
    if not files:
        raise DataMissing(f"{folder} has no replays: run `python -m locolab regenerate {name} --workers 2`")
    return files
