"""Build a notebook from its percent-format source and execute it in place.

    python -m locolab.nbbuild notebooks/src/01-recording.py [...]   # writes notebooks/01-recording.ipynb
    python -m locolab.nbbuild --execute-only notebooks/*.ipynb --out DIR  # run committed notebooks into DIR

Source format: `# %%` starts a code cell, `# %% [markdown]` a markdown cell (lines start with '# '),
`# %% tags=["parameters"]` a tagged code cell.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import sys
from pathlib import Path

import nbformat

from . import figures, paths

_HEADER = re.compile(r"^# %%(?P<md> \[markdown\])?(?:\s+tags=(?P<tags>\[.*\]))?\s*$")
TIMEOUT_S = 600      # s per cell; a cell still running then is taken for a hung kernel connection


def parse(source: str) -> nbformat.NotebookNode:
    """Percent-format text -> notebook (nbformat v4)."""
    nb = nbformat.v4.new_notebook()
    nb.metadata = {"kernelspec": {"name": "python3", "display_name": "Python 3", "language": "python"},
                   "language_info": {"name": "python"}}
    cells, cur = [], None
    for line in source.splitlines():
        m = _HEADER.match(line)
        if m:
            if cur is not None:
                cells.append(cur)
            cur = {"md": bool(m.group("md")), "tags": json.loads(m.group("tags")) if m.group("tags") else [],
                   "lines": []}
            continue
        if cur is None:
            if line.strip():
                raise ValueError(f"text before the first '# %%' cell: {line!r}")
            continue
        cur["lines"].append(line)
    if cur is not None:
        cells.append(cur)
    for c in cells:
        lines = c["lines"]
        while lines and not lines[-1].strip():
            lines.pop()
        while lines and not lines[0].strip():
            lines.pop(0)
        if c["md"]:
            text = "\n".join(l[2:] if l.startswith("# ") else l.lstrip("#") for l in lines)
            cell = nbformat.v4.new_markdown_cell(text)
        else:
            cell = nbformat.v4.new_code_cell("\n".join(lines))
        if c["tags"]:
            cell.metadata["tags"] = c["tags"]
        nb.cells.append(cell)
    for i, cell in enumerate(nb.cells):
        cell["id"] = f"cell-{i:03d}"
    return nb


def execute(nb: nbformat.NotebookNode, cwd: Path) -> nbformat.NotebookNode:
    from nbclient import NotebookClient
    env_backup = dict(os.environ)
    os.environ.setdefault("PYDEVD_DISABLE_FILE_VALIDATION", "1")
    os.environ[figures.STATIC_ENV] = "1"      # the kernel inherits it: widgets draw their default view
    try:
        NotebookClient(nb, timeout=TIMEOUT_S, kernel_name="python3",
                       resources={"metadata": {"path": str(cwd)}}).execute()
    finally:
        os.environ.clear()
        os.environ.update(env_backup)
    for cell in nb.cells:  # keep committed notebooks free of run-specific metadata
        cell.metadata.pop("execution", None)
    return nb


def build(src: Path, execute_it: bool = True, attempts: int = 2) -> Path:
    """Parse and (by default) execute one source. A cell that times out (TIMEOUT_S) is taken for a hung
    kernel connection - seen now and then with an idle kernel - and the notebook is run again from the
    start in a new kernel, up to `attempts` times in all."""
    from nbclient.exceptions import CellTimeoutError
    src = Path(src)
    out = paths.NOTEBOOKS / (src.stem + ".ipynb")
    for attempt in range(1, attempts + 1):
        nb = parse(src.read_text())
        if not execute_it:
            break
        try:
            execute(nb, paths.NOTEBOOKS)
            break
        except CellTimeoutError:
            if attempt == attempts:
                raise
            print(f"  {src.name}: a cell timed out after {TIMEOUT_S} s; running the notebook again", flush=True)
    nbformat.write(nb, out)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m locolab.nbbuild", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("files", nargs="+", type=Path)
    ap.add_argument("--no-execute", action="store_true", help="write the notebook without running it")
    ap.add_argument("--execute-only", action="store_true", help="run existing .ipynb files, write copies to --out")
    ap.add_argument("--out", type=Path, default=paths.SCRATCH / "executed")
    args = ap.parse_args(argv)
    for f in args.files:
        if args.execute_only:
            nb = nbformat.read(f, as_version=4)
            print(f"executing {f} ...", flush=True)
            execute(nb, paths.NOTEBOOKS)
            args.out.mkdir(parents=True, exist_ok=True)
            nbformat.write(nb, args.out / f.name)
        else:
            print(f"building {f} ...", flush=True)
            print(f"  wrote {build(f, not args.no_execute)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
