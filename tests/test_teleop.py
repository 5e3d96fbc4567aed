import subprocess
import sys
import os

from locolab import paths


def test_teleop_without_display_says_so_in_one_line():
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    r = subprocess.run([sys.executable, "-m", "locolab", "teleop", "--obstacle", "beam"], cwd=paths.REPO,
                       env=env, capture_output=True, text=True, timeout=60)
    assert r.returncode == 2
    lines = [l for l in (r.stdout + r.stderr).splitlines() if l.strip()]
    assert len(lines) == 1 and "display" in lines[0]


def test_teleop_bad_obstacle():
    from locolab import teleop
    assert teleop.main(["--obstacle", "wall"]) == 2


def test_teleop_with_a_display_that_does_not_open_says_so_in_one_line():
    env = {k: v for k, v in os.environ.items() if k != "WAYLAND_DISPLAY"}
    env["DISPLAY"] = ":987"        # no X server answers there
    r = subprocess.run([sys.executable, "-m", "locolab", "teleop", "--obstacle", "beam"], cwd=paths.REPO,
                       env=env, capture_output=True, text=True, timeout=60)
    assert r.returncode == 2
    lines = [l for l in (r.stdout + r.stderr).splitlines() if l.strip()]
    assert len(lines) == 1 and "cannot open the display ':987'" in lines[0]
