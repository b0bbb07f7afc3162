"""Matplotlib plumbing shared by every figure of the package (the charts and
the reproduction): figures from the object API (no pyplot, no global
state, no windows, works headless), output paths, saving PNG + SVG with a
title and the creator in their metadata, and line colours."""

from __future__ import annotations

import os
from pathlib import Path

from .._core import __version__

PNG_DPI = 150


def new_figure(width: float = 7.6, height: float = 6.2):
    """(figure, axes): one plot, constrained layout."""
    fig, axes = new_figure_grid(1, 1, (width, height))
    return fig, axes[0, 0]


def new_figure_grid(nrows: int, ncols: int, size: tuple[float, float]):
    """(figure, 2-D array of axes): a grid of plots, constrained layout."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, layout="constrained")
    return fig, fig.subplots(nrows, ncols, squeeze=False)


def output_stem(out: str | os.PathLike | None, default: str) -> Path:
    """The path without extension that ``out`` (a stem, a .png/.svg path,
    or an existing directory to write ``default``'s name into; None:
    ``default``) names; its directory is created. Another file suffix
    (``c.xyz``) is a ValueError: the charts are .png and .svg."""
    stem = Path(default if out is None else os.fspath(out))
    if out is not None and stem.is_dir():
        stem = stem / Path(default).name
    elif stem.suffix.lower() in (".png", ".svg"):
        stem = stem.with_suffix("")
    elif out is not None and stem.suffix[1:].isalpha():
        raise ValueError(
            f"out={os.fspath(out)!r}: a chart is written as .png and .svg; give a path "
            "without a suffix, or ending in .png or .svg"
        )
    stem.parent.mkdir(parents=True, exist_ok=True)
    return stem


def figure_title(fig) -> str:
    """The figure's title in one line: its suptitle, else its first axes'."""
    text = fig.get_suptitle() if hasattr(fig, "get_suptitle") else ""  # matplotlib >= 3.8
    if not text and fig.axes:
        text = fig.axes[0].get_title()
    return " / ".join(line.strip() for line in text.splitlines() if line.strip())


def save(fig, stem: Path) -> list[str]:
    """Write ``stem``.png (150 dpi) and ``stem``.svg; returns their paths."""
    png = stem.with_name(stem.name + ".png")
    svg = stem.with_name(stem.name + ".svg")
    title = figure_title(fig)
    creator = f"islider_rs {__version__}"
    fig.savefig(png, dpi=PNG_DPI, metadata={"Title": title, "Software": creator})
    fig.savefig(svg, metadata={"Title": title, "Creator": creator})
    return [str(png), str(svg)]


def colours(n: int) -> list:
    """n distinct line colours: tab10 up to 10, else viridis samples."""
    from matplotlib import colormaps

    if n <= 10:
        return [colormaps["tab10"](i) for i in range(n)]
    return [colormaps["viridis"](i / max(1, n - 1)) for i in range(n)]


def legend_below(fig, handles, ncols: int = 1) -> None:
    """The figure's legend in one row block below the axes (in ``ncols``
    columns)."""
    fig.legend(
        handles=handles,
        loc="outside lower center",
        ncols=ncols,
        fontsize=8,
        frameon=False,
        handlelength=3.0,
        handleheight=1.6,
    )
