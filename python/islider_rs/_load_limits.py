"""Load limits (docs/metrics.md, "Loads"): the ratings of a design's
hardware — the bearings at O, A and D, the cylinder, the stops — and the
utilisation of each by the load metrics of a run with ``loads=True``. The
limits' table and the check are the core's; this module only shapes the
inputs and outputs, as :func:`islider_rs.check_motor` does."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _core
from ._limit_columns import metric_columns, shaped_result
from ._params import params_or_default
from ._vocab import LOAD_LIMITS


@dataclass(frozen=True)
class LoadLimits:
    """The ratings of the hardware [N] (None: not checked).

    bearing_O, bearing_A, bearing_D: the bearings' load ratings at O (the
    main bearing), A (the crank pin), D (the slider pin), against the peak
    bearing loads ``load_peak_*`` of the reported revolution. cylinder: the
    cylinder's axial force rating, against the larger of |cyl_force_max|
    and |cyl_force_min|. stop: a stop's force rating while the slider
    dwells, against the larger ``stop_force_peak_*`` (the impact impulses
    are ``hit_impulse_*``). Checked on construction by the core (DesignError
    naming the limit: each > 0).
    """

    bearing_O: float | None = None
    bearing_A: float | None = None
    bearing_D: float | None = None
    cylinder: float | None = None
    stop: float | None = None

    def __post_init__(self) -> None:
        _core.validate_load_limits(self.to_dict())
        for name in LOAD_LIMITS:
            v = getattr(self, name)
            if v is not None:
                object.__setattr__(self, name, float(v))

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


def check_loads(metrics: Any, limits: LoadLimits) -> Any:
    """Utilisation of a design's or a batch's hardware against ``limits``.

    ``metrics``: a :class:`Result`, a dict of metric values (``r.metrics``),
    a dict of metric arrays (``simulate_batch``) or an xarray.Dataset
    (``sweep``), run with ``loads=True``. Returns, for each limit given,
    ``utilisation_<limit>`` = demand / limit (≤ 1 passes; 1.28 is 28 %
    over, as in :func:`check_motor`) and ``ok`` (every
    utilisation ≤ 1; a load metric that is NaN — not computed — fails):
    floats for one design, arrays (or a Dataset) for a batch — the shape of
    :func:`check_motor`'s result.
    """
    if not isinstance(limits, LoadLimits):
        raise TypeError(f"limits must be LoadLimits, not {type(limits).__name__}")
    c = metric_columns(metrics)
    return shaped_result(_core.check_loads(c.cols, limits.to_dict(), c.n), c)


def min_cylinder_force(
    p: Any,
    drive: Any,
    t_end: float | None = None,
    *,
    rel_tol: float = 1e-9,
    points: int = 8,
    max_force: float = 1e7,
    threads: int | None = None,
    **run: Any,
) -> float:
    """The smallest cylinder force p·A [N] for which the staged model holds
    (``stage_model_holds`` = 1) with ``cylinder="pressure"``: the design
    ``p`` keeps its bore, and the supply pressure pc = p·A / (π bore²/4) is
    searched.

    Assumptions: the verdict flips once, from 0 (too little force) to 1, as
    p·A grows — at constant speed the free slide's motion does not depend
    on p·A, so the answer is then the free slide's largest axial force
    (``cyl_force_free_max``) if the stops hold; under a motor p·A also
    changes the motion, and the search finds a flip, the first one above 0.
    The search: p·A doubled from 1 N until the model holds (up to
    ``max_force``, else ValueError), then rounds of ``points`` designs
    spread over the bracket on the batch engine (each round narrows it
    ``points + 1`` times) until its width is ``rel_tol`` of the answer. The
    run options (``until``, ``dt``, ...) are those of :func:`simulate_batch`;
    ``loads`` and ``cylinder`` are set here. Returns the bracket's upper end:
    a force that holds, within ``rel_tol`` of one that does not.
    """
    from ._api import simulate_batch

    if not (0.0 < rel_tol < 1.0) or points < 1:
        raise ValueError("rel_tol must be in (0, 1) and points >= 1")
    design = params_or_default(p).to_dict()
    run = {**run, "cylinder": "pressure", "loads": True}

    def holds(forces: np.ndarray) -> np.ndarray:
        # the core's pc for each force (DesignError naming bore unless > 0)
        pc = _core.pressure_for_force(design, np.ascontiguousarray(forces, dtype=float))
        out = simulate_batch(p, {"pc": pc}, drive, t_end, threads=threads, invalid="raise", **run)
        h = np.asarray(out["stage_model_holds"])
        if np.isnan(h).any():
            raise ValueError("a run completed no revolution: give a longer t_end")
        return h == 1.0

    lo, hi = 0.0, 1.0
    while not holds(np.array([hi]))[0]:
        lo, hi = hi, 2.0 * hi
        if hi > max_force:
            raise ValueError(
                f"the staged model does not hold with p·A up to {max_force:g} N: "
                "a stop would have to pull whatever the cylinder's force"
            )
    while hi - lo > rel_tol * hi:
        trial = lo + (hi - lo) * np.arange(1, points + 1) / (points + 1)
        ok = holds(trial)
        first = int(np.argmax(ok)) if ok.any() else points
        hi = trial[first] if first < points else hi
        lo = trial[first - 1] if first > 0 else lo
    return float(hi)
