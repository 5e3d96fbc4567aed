"""Saving figures: every figure goes to figures/NAME.png and figures/NAME.pdf, byte-stable; and the
notebooks' interactive controls."""
from __future__ import annotations

import os
from pathlib import Path

from . import paths

PDF_META = {"CreationDate": None, "ModDate": None, "Producer": "locolab", "Creator": "locolab"}
PNG_META = {"Software": "locolab"}


def save(fig, name: str, folder: Path | None = None, dpi: int = 150) -> list[Path]:
    """Save `fig` as NAME.png and NAME.pdf in figures/ (or `folder`). Returns both paths."""
    folder = Path(folder or paths.FIGURES)
    folder.mkdir(parents=True, exist_ok=True)
    png, pdf = folder / f"{name}.png", folder / f"{name}.pdf"
    fig.savefig(png, dpi=dpi, bbox_inches="tight", metadata=PNG_META)
    fig.savefig(pdf, bbox_inches="tight", metadata=PDF_META)
    return [png, pdf]


STATIC_ENV = "LOCOLAB_STATIC_WIDGETS"


def static_widgets() -> bool:
    """True when notebooks run unattended (nbbuild, `make test`): nbclient can block for good on a cell that
    opens an ipywidgets control (jupyter/nbclient#312), so controls then draw their default view once."""
    return os.environ.get(STATIC_ENV) == "1"


def interactive(show, **controls):
    """ipywidgets.interactive(show, **controls) for exploring in JupyterLab; when static_widgets(), calls
    show(**defaults) once instead and returns None."""
    if static_widgets():
        show(**{k: c.value for k, c in controls.items()})
        return None
    import ipywidgets
    return ipywidgets.interactive(show, **controls)
