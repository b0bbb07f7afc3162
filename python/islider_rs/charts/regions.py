"""Filled contours on a grid and its infeasible regions: contour levels,
filled colours that reach half-way to the infeasible points, cells for a
grid too coarse to contour, contour labels kept inside the axes, hatching
per rule (the same hatch for a rule on every map) with the regions
labelled, and light markers at the designs of a sweep."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from .labels import rule_labels

# one hatch per rule code (DesignError.rule), so a rule looks the same on every map
# (-1: not run yet, -2: no complete revolution)
_RULE_HATCHES = {
    4: "//",
    5: "\\\\",
    6: "x",
    7: "..",
    8: "--",
    9: "|",
    2: "*",
    1: "O",
    -1: "++",
    -2: "oo",
}
_HATCHES = ("xx", "//", "\\\\", "..")


def levels(z: np.ndarray, n: int = 12) -> np.ndarray:
    """About ``n`` round contour levels spanning the finite values of z."""
    from matplotlib.ticker import MaxNLocator

    finite = z[np.isfinite(z)]
    lo, hi = float(finite.min()), float(finite.max())
    if hi - lo <= 1e-12 * max(1.0, abs(hi)):
        pad = max(abs(hi) * 1e-3, 1e-9)
        return np.array([lo - pad, hi + pad])
    return np.asarray(MaxNLocator(nbins=n).tick_values(lo, hi))


def extend(z: np.ndarray) -> np.ma.MaskedArray:
    """z with one ring of NaN points next to finite ones set to the mean of
    their finite neighbours, masked elsewhere: the filled contours then
    reach half-way to the infeasible points, where the hatching starts, and
    a single row or column of results still shows."""
    f = np.isfinite(z)
    vals = np.pad(np.where(f, z, 0.0), 1)
    cnt = np.pad(f.astype(float), 1)
    total = np.zeros(z.shape)
    n = np.zeros(z.shape)
    ny, nx = z.shape
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            total += vals[1 + dy : 1 + dy + ny, 1 + dx : 1 + dx + nx]
            n += cnt[1 + dy : 1 + dy + ny, 1 + dx : 1 + dx + nx]
    out = np.array(z, dtype=float)
    ring = ~f & (n > 0)
    out[ring] = total[ring] / n[ring]
    return np.ma.masked_invalid(out)


#: Points per axis from which a sweep map is contoured (fewer: cells).
CONTOUR_MIN_POINTS = 8
#: Designs above which a map does not mark each one (unless asked).
POINTS_MAX = 200


def dense_enough(z: np.ndarray) -> bool:
    """Whether a grid has enough points per axis to draw contours honestly."""
    return min(z.shape) >= CONTOUR_MIN_POINTS


def mark_points(ax, xx, yy, z, show: bool | None = None) -> bool:
    """Light open markers at the designs of a sweep (where the numbers are);
    ``show`` None: only up to :data:`POINTS_MAX` designs."""
    ok = np.isfinite(z)
    if show is None:
        show = int(ok.sum()) <= POINTS_MAX
    if not show or not ok.any():
        return False
    ax.plot(
        xx[ok],
        yy[ok],
        ls="none",
        marker="o",
        ms=2.5,
        mfc="none",
        mec="white",
        mew=0.6,
        alpha=0.7,
    )
    return True


def cells(ax, xx, yy, z, levels_: np.ndarray, cmap: str = "viridis", annotate=None):
    """One cell per design (pcolormesh, centred on the grid points) coloured
    by the same levels as a contour map; ``annotate(iy, ix)``, if given,
    returns each cell's text. Returns the mappable (for the colour bar)."""
    from matplotlib.colors import BoundaryNorm

    norm = BoundaryNorm(levels_, ncolors=256)
    mesh = ax.pcolormesh(xx, yy, np.ma.masked_invalid(z), shading="nearest", cmap=cmap, norm=norm)
    if annotate is not None:
        ny, nx = z.shape
        for iy in range(ny):
            for ix in range(nx):
                if not np.isfinite(z[iy, ix]):
                    continue
                rgba = mesh.cmap(mesh.norm(z[iy, ix]))
                light = 0.299 * rgba[0] + 0.587 * rgba[1] + 0.114 * rgba[2] > 0.55
                ax.text(
                    xx[iy, ix],
                    yy[iy, ix],
                    annotate(iy, ix),
                    ha="center",
                    va="center",
                    fontsize=7.5 if nx * ny > 40 else 8.5,
                    color="black" if light else "white",
                )
    return mesh


def drop_clipped_labels(fig, ax, texts) -> int:
    """Remove the contour labels that do not lie wholly inside ``ax`` (after
    the figure's layout); returns how many were removed."""
    if not texts:
        return 0
    fig.draw_without_rendering()
    box = ax.get_window_extent()
    gone = 0
    for t in list(texts):
        b = t.get_window_extent()
        if b.x0 < box.x0 or b.x1 > box.x1 or b.y0 < box.y0 or b.y1 > box.y1:
            t.remove()
            gone += 1
    return gone


def _label_region(ax, xx, yy, mask, iy, ix, text: str, rotation: float) -> None:
    """Write ``text`` in a hatched region: at the centre of its bounding box
    (half a grid step beyond its points, clipped to the axes) if that lies
    in it, else at its most central point; kept inside the axes."""
    ny, nx = mask.shape
    fx, fy = ix / max(1, nx - 1), iy / max(1, ny - 1)  # axes fractions of the points
    hx, hy = 0.5 / max(1, nx - 1), 0.5 / max(1, ny - 1)
    bx = 0.5 * (max(0.0, fx.min() - hx) + min(1.0, fx.max() + hx))
    by = 0.5 * (max(0.0, fy.min() - hy) + min(1.0, fy.max() + hy))
    style = {
        "rotation": rotation,
        "fontsize": 9,
        "clip_on": True,
        "bbox": {"boxstyle": "round", "fc": "white", "ec": "0.5", "alpha": 0.9},
    }
    if mask[int(round(by * (ny - 1))), int(round(bx * (nx - 1)))]:
        ax.text(bx, by, text, ha="center", va="center", transform=ax.transAxes, **style)
        return
    j = np.argmin((fy - fy.mean()) ** 2 + (fx - fx.mean()) ** 2)
    ax.text(
        xx[iy[j], ix[j]],
        yy[iy[j], ix[j]],
        text,
        ha="left" if fx[j] < 0.15 else "right" if fx[j] > 0.85 else "center",
        va="bottom" if fy[j] < 0.15 else "top" if fy[j] > 0.85 else "center",
        **style,
    )


def shade(
    ax, xx, yy, codes: np.ndarray, extra: Mapping[int, tuple[str, str]] | None = None
) -> list:
    """Hatch each region where ``codes`` == a non-zero code; returns legend
    handles. A code > 0 is a rule (labelled from the rule table), a code < 0
    is labelled by ``extra`` {code: (short, long)}. Large regions also get
    their short label written inside."""
    from matplotlib.patches import Patch

    handles = []
    present = [int(c) for c in np.unique(codes) if c != 0]
    if present:  # grey under all of them: no white seams where two rules meet
        ax.contourf(xx, yy, (codes != 0).astype(float), levels=[0.5, 1.5], colors=["0.88"])
    for i, code in enumerate(present):
        mask = (codes == code).astype(float)
        hatch = _RULE_HATCHES.get(code, _HATCHES[i % len(_HATCHES)])
        short, long = extra[code] if extra and code in extra else rule_labels(code)
        # the boundary half-way between grid points; the colours reach it (extend)
        ax.contourf(
            xx, yy, mask, levels=[0.5, 1.5], colors=["0.88"], hatches=[hatch], extend="neither"
        )
        handles.append(
            Patch(facecolor="0.88", edgecolor="0.35", hatch=hatch, label=f"{short}: {long}")
        )
        iy, ix = np.nonzero(mask)
        wide = (ix.max() - ix.min() + 1) / mask.shape[1]
        tall = (iy.max() - iy.min() + 1) / mask.shape[0]
        along = wide < 0.25 and tall > wide  # a tall strip: write along it
        if mask.mean() > 0.02 and (
            (not along and wide >= 0.3 and tall >= 0.07) or (along and tall >= 0.3 and wide >= 0.05)
        ):
            _label_region(ax, xx, yy, mask, iy, ix, short, rotation=90 if along else 0)
    return handles


def cell_edges(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The lower and upper edge of the cell of each value of ``v`` (in
    ``v``'s order): half-way to the neighbouring values, half a step beyond
    the outer ones."""
    v = np.asarray(v, dtype=float)
    order = np.argsort(v)
    s = v[order]
    if s.size < 2:
        lo, hi = s - 0.5, s + 0.5
    else:
        mid = 0.5 * (s[1:] + s[:-1])
        lo = np.concatenate([[s[0] - (mid[0] - s[0])], mid])
        hi = np.concatenate([mid, [s[-1] + (s[-1] - mid[-1])]])
    out_lo, out_hi = np.empty_like(v), np.empty_like(v)
    out_lo[order], out_hi[order] = lo, hi
    return out_lo, out_hi


def hatch_cells(ax, xv, yv, mask: np.ndarray, hatch: str, colour: str, label: str, gid: str):
    """Hatch, without a fill (the colours and numbers under it stay
    readable), the cell of each design where ``mask`` (shape (len(yv),
    len(xv))) is True: one collection of rectangles with ``gid``, under
    the cells' numbers (zorder 2.5; text is 3). Returns
    its legend handle, or None when no design is marked."""
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Patch, Rectangle

    iy, ix = np.nonzero(mask)
    if iy.size == 0:
        return None
    (x0, x1), (y0, y1) = cell_edges(xv), cell_edges(yv)
    rects = [
        Rectangle((x0[i], y0[j]), x1[i] - x0[i], y1[j] - y0[j]) for j, i in zip(iy, ix, strict=True)
    ]
    coll = PatchCollection(
        rects, facecolor="none", edgecolor=colour, linewidth=0.0, hatch=hatch, zorder=2.5
    )
    coll.set_gid(gid)
    ax.add_collection(coll)
    return Patch(facecolor="none", edgecolor=colour, hatch=hatch, label=label)
