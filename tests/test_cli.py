"""The command line: one-line errors with exit code 2, and the list/table/verify commands."""
import subprocess
import sys

import pytest

from locolab import cli, paths, registry


def _one_line_error(capsys, argv):
    rc = cli.main(argv)
    err = capsys.readouterr().err.strip()
    assert rc == 2
    assert len(err.splitlines()) == 1 and err.startswith("locolab: error: ")
    return err


def test_unknown_experiment_exits_2_in_a_real_process():
    p = subprocess.run([sys.executable, "-m", "locolab", "regenerate", "no-such-experiment"],
                       capture_output=True, text=True, cwd=paths.REPO)
    lines = p.stderr.strip().splitlines()
    assert p.returncode == 2
    assert len(lines) == 1 and "unknown experiment 'no-such-experiment'" in lines[0]


@pytest.fixture
def toy():
    from test_runner import _finalize, _run, _tasks
    registry.load_plugins()
    registry.experiment(registry.Experiment("toy", "test", _tasks, _run, _finalize))
    yield
    registry.EXPERIMENTS.pop("toy")


@pytest.mark.parametrize("workers", ["0", "-3", "many"])
def test_bad_workers(capsys, toy, workers):
    assert "--workers must be a positive integer" in _one_line_error(capsys, ["regenerate", "toy", "--quick", "--workers", workers])


def test_unreachable_scheduler(capsys, toy):
    err = _one_line_error(capsys, ["regenerate", "toy", "--quick", "--scheduler", "tcp://127.0.0.1:9"])
    assert "cannot reach the Dask scheduler at tcp://127.0.0.1:9" in err


def test_unknown_table_and_format(capsys):
    assert "unknown table 'nope'" in _one_line_error(capsys, ["table", "nope"])
    assert "--format must be csv or markdown" in _one_line_error(capsys, ["table", "nope", "--format", "xml"])


def test_unknown_subcommand(capsys):
    assert "invalid choice" in _one_line_error(capsys, ["frobnicate"])


def test_list_shows_every_experiment(capsys):
    registry.load_plugins()
    assert cli.main(["list"]) == 0
    out = capsys.readouterr().out
    for name in registry.EXPERIMENTS:
        assert name in out
    assert "MISMATCH" not in out


def test_verify_passes_on_committed_data(capsys):
    assert cli.main(["verify"]) == 0


def test_verify_one_experiment_counts_its_files_and_refuses_unknown_names(capsys):
    from locolab import manifest
    assert cli.main(["verify", "elm"]) == 0
    n = sum(manifest._belongs(f, "elm") for f in manifest.tracked_files())
    assert 0 < n < len(manifest.tracked_files())
    assert f"{n} tracked file(s) of elm, 0 problem(s)" in capsys.readouterr().out
    assert "unknown experiment 'nosuch' (known: elm" in _one_line_error(capsys, ["verify", "nosuch"])
