"""figures.interactive: a live control in JupyterLab, its default view once when run unattended."""
import ipywidgets

from locolab import figures


def test_interactive_is_live_by_default_and_static_when_unattended(monkeypatch):
    seen = []
    slider = ipywidgets.FloatSlider(value=2.5, min=0.0, max=5.0)
    monkeypatch.delenv(figures.STATIC_ENV, raising=False)
    w = figures.interactive(lambda x: seen.append(x), x=slider)
    assert isinstance(w, ipywidgets.interactive)
    monkeypatch.setenv(figures.STATIC_ENV, "1")
    seen.clear()
    assert figures.interactive(lambda x: seen.append(x), x=slider) is None
    assert seen == [2.5]
