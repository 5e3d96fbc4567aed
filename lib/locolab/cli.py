"""Command line: python -m locolab {list,regenerate,table,bench,verify,teleop}."""
from __future__ import annotations

import argparse
import sys

from . import manifest, paths, registry
from .errors import LocolabError, UsageError


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit code 2
        raise UsageError(message)


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="python -m locolab", description=__doc__)
    sub = p.add_subparsers(dest="cmd", required=True, parser_class=_Parser)
    sub.add_parser("list", help="experiments, and whether their data is present and matches the manifest")
    r = sub.add_parser("regenerate", help="run the simulation or training that writes data/EXPERIMENT/")
    r.add_argument("experiment")
    r.add_argument("--quick", action="store_true", help="small run into .scratch/quick/, never over committed data")
    r.add_argument("--workers", default="1", help="local worker processes (joblib)")
    r.add_argument("--scheduler", default=None, help="address of a dask.distributed scheduler, e.g. tcp://host:8786")
    r.add_argument("--only", nargs="+", default=None, metavar="TASK", help="run only these task ids")
    t = sub.add_parser("table", help="print a reproduced table, ours beside the paper's")
    t.add_argument("name", nargs="?", help="table name; omit with --all")
    t.add_argument("--all", action="store_true", help="every table whose data is present")
    t.add_argument("--format", default="markdown", help="csv or markdown")
    b = sub.add_parser("bench", help="benchmarks, as ratios measured in one run")
    b.add_argument("names", nargs="*")
    v = sub.add_parser("verify", help="check committed data against data/MANIFEST.json")
    v.add_argument("experiment", nargs="?")
    sub.add_parser("teleop", help="drive the master snake with the mouse in the MuJoCo viewer", add_help=False)
    return p


def cmd_list() -> int:
    registry.load_plugins()
    entries = manifest.load()
    print(f"{'experiment':<12} {'files':>5}  {'status':<28} description")
    for name, exp in sorted(registry.EXPERIMENTS.items()):
        files = manifest.tracked_files(experiment=name)
        listed = [f for f in entries if manifest._belongs(f, name)]
        if not files and not listed:
            status = "no data"
        else:
            problems = manifest.verify(experiment=name)
            status = "ok, matches manifest" if not problems else f"MISMATCH ({len(problems)} problem(s))"
        print(f"{name:<12} {len(files):>5}  {status:<28} {exp.description}")
    return 0


def cmd_table(name, all_, fmt) -> int:
    from . import tables
    from .errors import DataMissing
    if fmt not in ("csv", "markdown"):
        raise UsageError(f"--format must be csv or markdown, got {fmt!r}")
    registry.load_plugins()
    if all_:
        for n in sorted(registry.TABLES):
            try:
                df = tables.build(n)
            except DataMissing as exc:
                print(f"## {n}: no data ({exc})\n")
                continue
            print(f"## {n}: {registry.TABLES[n].description}\n{tables.render(df, fmt)}\n")
        return 0
    if not name:
        raise UsageError("table: give a table name or --all")
    print(tables.render(tables.build(name), fmt))
    return 0


def cmd_verify(experiment) -> int:
    if experiment is not None:
        registry.load_plugins()
        if experiment not in registry.EXPERIMENTS:
            raise UsageError(f"unknown experiment {experiment!r} (known: {', '.join(sorted(registry.EXPERIMENTS))})")
    files = manifest.tracked_files(experiment=experiment)
    problems = manifest.verify(experiment=experiment)
    for p in problems:
        print(p)
    print(f"{len(files)} tracked file(s){' of ' + experiment if experiment else ''}, {len(problems)} problem(s)")
    return 1 if problems else 0


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        if argv[:1] == ["teleop"]:
            try:
                from . import teleop
            except ModuleNotFoundError as exc:
                if exc.name != "locolab.teleop":
                    raise
                raise UsageError("teleop is not available in this version of locolab") from None
            return teleop.main(argv[1:])
        args = _parser().parse_args(argv)
        if args.cmd == "list":
            return cmd_list()
        if args.cmd == "regenerate":
            from . import runner
            runner.regenerate(args.experiment, quick=args.quick, workers=args.workers,
                              scheduler=args.scheduler, only=args.only)
            return 0
        if args.cmd == "table":
            return cmd_table(args.name, args.all, args.format)
        if args.cmd == "bench":
            from . import bench
            return bench.main(args.names)
        if args.cmd == "verify":
            return cmd_verify(args.experiment)
    except LocolabError as exc:
        print(f"locolab: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("locolab: interrupted", file=sys.stderr)
        return 130
    return 0
