"""Provenance: data/MANIFEST.json holds, for every file that `regenerate` wrote under data/ or models/,
its sha256, size, the exact command, seed, config, locolab version and git commit.

On disk (format 2) an experiment's config, the same for each of its files, is stored once under
"experiment_configs" by the first 16 hex digits of its sha256, and each entry's config names it as
"@<digits>"; the entries sit one per line under "files". `load` gives every entry its config back in full,
and reads the older format (a plain map of paths to entries) too."""
from __future__ import annotations

import copy
import fcntl
import hashlib
import json
import os
import subprocess
from contextlib import contextmanager
from pathlib import Path

from . import __version__, paths

# Files under data/ and models/ that are sources, not regenerate outputs.
UNTRACKED_PREFIXES = ("models/mjcf/",)
UNTRACKED_NAMES = ("MANIFEST.json", "README.md", ".gitkeep")


def sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def git_commit() -> str:
    """HEAD's commit, with '-dirty' when the work tree differs from it; 'unknown' outside git."""
    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=paths.REPO, capture_output=True,
                              text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--", "lib"], cwd=paths.REPO,
                               capture_output=True, text=True, check=True).stdout.strip()
        return head + ("-dirty" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


@contextmanager
def _locked(manifest: Path):
    manifest.parent.mkdir(parents=True, exist_ok=True)
    with open(manifest.with_suffix(".lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)


FORMAT = 2


def _compact(value) -> str:
    return json.dumps(value, sort_keys=True, separators=(",", ":"), default=str)


def _write(manifest: Path, entries: dict) -> None:
    """Atomic rewrite, sorted, so that the same entries give the same bytes (format 2, module docstring)."""
    configs, files = {}, []
    for path, e in sorted(entries.items()):
        cfg = e.get("config")
        if isinstance(cfg, dict) and isinstance(cfg.get("experiment"), dict):
            text = _compact(cfg["experiment"])
            key = hashlib.sha256(text.encode()).hexdigest()[:16]
            configs[key] = text
            e = {**e, "config": {**cfg, "experiment": "@" + key}}
        files.append(f"  {json.dumps(path)}: {_compact(e)}")
    lines = (["{", f' "format": {FORMAT},', ' "experiment_configs": {',
              ",\n".join(f"  {json.dumps(k)}: {v}" for k, v in sorted(configs.items())), " },", ' "files": {',
              ",\n".join(files), " }", "}"])
    tmp = manifest.with_suffix(".tmp")
    with open(tmp, "w") as out:
        out.write("\n".join(line for line in lines if line) + "\n")
    os.replace(tmp, manifest)


def load(manifest: Path = paths.MANIFEST) -> dict:
    """Path -> entry, each with its full config; {} when there is no manifest."""
    manifest = Path(manifest)
    if not manifest.exists():
        return {}
    with open(manifest) as f:
        raw = json.load(f)
    if raw.get("format") != FORMAT:          # the older format: a plain map of paths to entries
        return raw
    configs = raw["experiment_configs"]
    out = {}
    for path, e in raw["files"].items():
        cfg = e.get("config")
        if isinstance(cfg, dict) and isinstance(cfg.get("experiment"), str) and cfg["experiment"].startswith("@"):
            key = cfg["experiment"][1:]
            if key not in configs:
                raise ValueError(f"{manifest}: files/{path}: config.experiment names {key!r}, which is not "
                                 "in experiment_configs")
            e = {**e, "config": {**cfg, "experiment": copy.deepcopy(configs[key])}}
        out[path] = e
    return out


def record(files, *, command: str, seed, config: dict, root: Path = paths.REPO) -> None:
    """Add or replace the entries of `files` (paths under `root`) in root/data/MANIFEST.json."""
    record_many([(files, seed, config)], command=command, root=root)


def record_many(groups, *, command: str, root: Path = paths.REPO) -> None:
    """`record` for many (files, seed, config) groups of one command, reading and writing the manifest once
    (the same entries as one `record` per group, in order)."""
    root = Path(root).resolve()
    manifest = root / "data" / "MANIFEST.json"
    commit = git_commit()
    with _locked(manifest):
        entries = load(manifest)
        for files, seed, config in groups:
            for f in files:
                f = Path(f)
                entries[f.resolve().relative_to(root).as_posix()] = {
                    "sha256": sha256(f), "size": f.stat().st_size, "command": command, "seed": seed,
                    "config": config, "locolab_version": __version__, "git_commit": commit,
                }
        _write(manifest, entries)


def forget(prefix: str, root: Path = paths.REPO) -> list[str]:
    """Drop every entry whose path starts with `prefix` (e.g. 'data/elm/'); returns the dropped paths."""
    root = Path(root).resolve()
    manifest = root / "data" / "MANIFEST.json"
    with _locked(manifest):
        entries = load(manifest)
        dropped = sorted(k for k in entries if k.startswith(prefix))
        for k in dropped:
            del entries[k]
        _write(manifest, entries)
    return dropped


def tracked_files(root: Path = paths.REPO, experiment: str | None = None) -> list[str]:
    """Every file under data/ and models/ that must have a manifest entry (relative paths); with
    `experiment`, only that experiment's (data/NAME/, models/NAME/)."""
    out = []
    for top in ("data", "models"):
        for p in sorted((root / top).rglob("*")):
            r = p.relative_to(root).as_posix()
            if p.is_file() and p.name not in UNTRACKED_NAMES and not r.startswith(UNTRACKED_PREFIXES) \
                    and not p.name.endswith((".lock", ".tmp")) and (not experiment or _belongs(r, experiment)):
                out.append(r)
    return out


def verify(root: Path = paths.REPO, experiment: str | None = None) -> list[str]:
    """Problems found: files without an entry, entries without a file, size or sha256 mismatches."""
    entries = load(root / "data" / "MANIFEST.json")
    problems = []
    files = tracked_files(root, experiment)
    for r in files:
        e = entries.get(r)
        if e is None:
            problems.append(f"{r}: no manifest entry")
            continue
        p = root / r
        if p.stat().st_size != e["size"]:
            problems.append(f"{r}: size {p.stat().st_size} != manifest {e['size']}")
        elif sha256(p) != e["sha256"]:
            problems.append(f"{r}: sha256 differs from the manifest")
    for r in entries:
        if experiment and not _belongs(r, experiment):
            continue
        if r not in files:
            problems.append(f"{r}: in the manifest but missing on disk")
    return problems


def _belongs(rel_path: str, experiment: str) -> bool:
    return rel_path.startswith((f"data/{experiment}/", f"models/{experiment}/"))
