"""Notebook sources: percent format -> cells with tags; every notebook follows the conventions."""
import json

import nbformat
import pytest

from locolab import nbbuild, paths

NOTEBOOKS = ["01-recording", "02-reduction", "03-reduced-trials", "04-failure-detection",
             "05-rl-tracking", "06-elm-gait"]


def test_parse_cells_and_tags():
    nb = nbbuild.parse('# %% [markdown]\n# # Title\n# text\n\n# %% tags=["parameters"]\nREGENERATE = False\n\n# %%\nx = 1\n')
    kinds = [c.cell_type for c in nb.cells]
    assert kinds == ["markdown", "code", "code"]
    assert nb.cells[0].source == "# Title\ntext"
    assert nb.cells[1].metadata["tags"] == ["parameters"] and nb.cells[1].source == "REGENERATE = False"
    nbformat.validate(nb)


def test_text_before_first_cell_is_refused():
    with pytest.raises(ValueError, match="before the first"):
        nbbuild.parse("x = 1\n# %%\n")


@pytest.mark.parametrize("name", NOTEBOOKS)
def test_notebook_conventions(name):
    path = paths.NOTEBOOKS / f"{name}.ipynb"
    nb = nbformat.read(path, as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code, f"{path}: no code cell"
    first = code[0]
    assert "parameters" in first.metadata.get("tags", []), f"{path}: first code cell not tagged 'parameters'"
    assert "REGENERATE = False" in first.source
    src = paths.NOTEBOOKS / "src" / f"{name}.py"
    assert [c.source for c in nbbuild.parse(src.read_text()).cells] == [c.source for c in nb.cells], \
        f"{path} is out of date with {src}: run python -m locolab.nbbuild {src.relative_to(paths.REPO)}"
    assert all(c.get("execution_count") for c in code), f"{path}: committed without executing every cell"


def test_a_timed_out_build_is_run_again_once(tmp_path, monkeypatch):
    from nbclient.exceptions import CellTimeoutError
    src = tmp_path / "99-x.py"
    src.write_text('# %% tags=["parameters"]\nREGENERATE = False\n')
    calls = []

    def flaky(nb, cwd):
        calls.append(1)
        if len(calls) == 1:
            raise CellTimeoutError("hung")
        return nb
    monkeypatch.setattr(nbbuild, "execute", flaky)
    monkeypatch.setattr(nbbuild.paths, "NOTEBOOKS", tmp_path)
    assert nbbuild.build(src).exists() and len(calls) == 2
    calls.clear()
    monkeypatch.setattr(nbbuild, "execute", lambda nb, cwd: (_ for _ in ()).throw(CellTimeoutError("hung")))
    with pytest.raises(CellTimeoutError):
        nbbuild.build(src)
