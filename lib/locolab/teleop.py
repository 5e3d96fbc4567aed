"""Interactive kinesthetic input: `python -m locolab teleop --obstacle beam|ledge [--out DIR] [--max-s S]`.

Two MuJoCo passive viewers open: the master (servos at zero current, backdriven) and the slave in
the obstacle world. Drag master modules with the mouse (double-click a module to select it, then
Ctrl + right-drag to pull it, Ctrl + left-drag to twist it: MuJoCo's perturbation); the master's
encoders are sampled at 20 Hz and sent to the slave, which follows live. Close either window to stop.
The session is saved in the experiment's log formats: DIR/{obstacle}-teleop.parquet (time_s,
joint_00..15, the reference format) and DIR/{obstacle}-teleop-slave.parquet (the trial format).
Without a display it says so in one line and exits with code 2.
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

from . import paths


def has_display() -> bool:
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")) or sys.platform == "darwin"


def parse(argv: list[str]):
    from .errors import UsageError

    class P(argparse.ArgumentParser):
        def error(self, message):
            raise UsageError(f"teleop: {message}")
    p = P(prog="python -m locolab teleop", description=__doc__.splitlines()[0])
    p.add_argument("--obstacle", required=True, choices=("beam", "ledge"))
    p.add_argument("--out", default=str(paths.SCRATCH / "teleop"), help="folder for the session logs")
    p.add_argument("--max-s", type=float, default=600.0, help="stop after this many seconds")
    return p.parse_args(argv)


def main(argv: list[str]) -> int:
    from .errors import UsageError
    try:
        args = parse(list(argv))
    except UsageError as exc:
        print(f"locolab: error: {exc}", file=sys.stderr)
        return 2
    if not has_display():
        print("locolab teleop: no display (DISPLAY is not set): the interactive viewer needs one; "
              "the scripted operator needs none (python -m locolab regenerate recording)", file=sys.stderr)
        return 2
    if not display_opens():
        where = os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
        print(f"locolab teleop: cannot open the display {where!r} (GLFW could not initialise): the interactive "
              "viewer needs a working one; the scripted operator needs none (python -m locolab regenerate recording)",
              file=sys.stderr)
        return 2
    return run(args.obstacle, Path(args.out), args.max_s)


def display_opens() -> bool:
    """Whether GLFW, which MuJoCo's viewer uses, can initialise on this display (its own error is silenced)."""
    import glfw
    previous, glfw.ERROR_REPORTING = glfw.ERROR_REPORTING, "ignore"
    try:
        return bool(glfw.init())
    finally:
        glfw.ERROR_REPORTING = previous


def run(obstacle: str, out: Path, max_s: float) -> int:
    import locolab  # noqa: F401
    import mujoco
    import mujoco.viewer

    from . import kinesthetic, kinesthetic_log as kl, replay
    master = kinesthetic.Master()
    slave = replay.Slave(obstacle)
    times, rows = [], []
    steps = slave.steps_per_tick
    with mujoco.viewer.launch_passive(master.model, master.data) as vm, \
            mujoco.viewer.launch_passive(slave.model, slave.data) as vs:
        t_wall0 = time.perf_counter()
        i = 0
        while vm.is_running() and vs.is_running() and i / replay.RATE_HZ < max_s:
            enc = master.encoders()
            times.append(i / replay.RATE_HZ)
            rows.append(enc)
            slave.step_tick(enc, log=True)
            for _ in range(steps):
                mujoco.mj_step(master.model, master.data)   # the viewer applies the mouse perturbation
            vm.sync()
            vs.sync()
            i += 1
            lag = t_wall0 + i / replay.RATE_HZ - time.perf_counter()
            if lag > 0:
                time.sleep(lag)
    if not rows:
        return 0
    ref = kinesthetic._frame(times, rows)
    out.mkdir(parents=True, exist_ok=True)
    p1 = kl.write_reference(ref, out / f"{obstacle}-teleop.parquet", {"obstacle": obstacle, "mode": "teleop"})
    p2 = kl.write_trial(slave.log_frame(), out / f"{obstacle}-teleop-slave.parquet", {"obstacle": obstacle})
    ok, info = slave.judge()
    print(f"saved {p1} and {p2}; slave {'over the ' + obstacle if ok else 'not over the ' + obstacle}")
    return 0
