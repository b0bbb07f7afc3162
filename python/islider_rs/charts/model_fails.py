"""The mark on the designs of a sweep whose staged model does not hold
(``stage_model_holds`` = 0, a sweep with ``loads=True``; docs/model.md
§10): red cross-hatching over their cells on a map, a red cross on their
points on a line chart, with one legend entry saying what it means."""

from __future__ import annotations

import numpy as np

from .regions import hatch_cells

#: The gid of the artist that marks them (maps and line charts).
GID = "stage_model_fails"
#: Their colour.
COLOUR = "#c0392b"


def label(reduced: bool) -> str:
    """The legend entry (``reduced``: a map's point stands for several designs)."""
    return (
        "staged model does not hold (stage_model_holds = 0): a stop would pull or\n"
        "the cylinder give way, so these values are not the real mechanism's"
        + ("\n(for at least one of the designs reduced into the point)" if reduced else "")
    )


def hatch_map(ax, sub, x: str, y: str, others, xs: np.ndarray, ys: np.ndarray):
    """Cross-hatch the map's cells (centred on the shown values ``xs``,
    ``ys``) where ``stage_model_holds`` is 0 (over ``others``: where any
    design is); returns the legend handle, or None (no column, none fails)."""
    if "stage_model_holds" not in sub.data_vars:
        return None
    holds = sub["stage_model_holds"]
    if others:
        holds = holds.min(dim=list(others), skipna=True)
    fails = np.asarray(holds.transpose(y, x).values) == 0.0
    return hatch_cells(ax, xs, ys, fails, "x", COLOUR, label(bool(others)), GID)


def cross_points(ax, xs: list[np.ndarray], ys: list[np.ndarray]):
    """A red cross at each (x, y) of the designs that fail (one array per
    line); returns the legend handle, or None when there are none."""
    if not xs or sum(v.size for v in xs) == 0:
        return None
    (crosses,) = ax.plot(
        np.concatenate(xs), np.concatenate(ys), ls="none", marker="x", ms=8, mew=1.6,
        color=COLOUR, zorder=4, label=label(False),
    )  # fmt: skip
    crosses.set_gid(GID)
    return crosses
