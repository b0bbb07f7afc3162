"""sensitivity(): ∂metric/∂parameter and the elasticity of every metric with
respect to chosen parameters at one design, by central differences at two
step sizes in one batch call; where a metric is not differentiable there
(a count, a rule boundary, a change of revolution, a kink) it says so
instead of giving a number."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from .._api import METRIC_NAMES
from .._drives import drive_or_default
from .._options import RunOptions
from .._params import FIELDS, Params
from .._vocab import METRICS, PARAMS, RULES, check_name
from ..store.layouts import FlatLayout
from ..sweeps.run import run_options
from .batch import Runner, warn_diagnosis
from .results import SensitivityResult
from .spec import study_attrs

if TYPE_CHECKING:  # typing.Unpack is Python >= 3.11; the annotations are never evaluated
    from typing_extensions import Unpack

    from .._drives import Drive
    from .._options import RunOptionsKw

OFFSETS = (-2, -1, 1, 2)  # in steps h, beside the design itself (0)
KINK = 0.1  # one-sided slopes differing by more than this share: a kink
_EPS = np.finfo(float).eps


def _steps(p: Params, names: Sequence[str], rel_step: float, steps: Mapping[str, Any] | None):
    if isinstance(rel_step, bool) or not isinstance(rel_step, (int, float)):
        raise TypeError(f"rel_step must be a real number, not {rel_step!r}")
    if not (0.0 < rel_step < 0.1):
        raise ValueError(f"rel_step={rel_step} must be > 0 and < 0.1 (a share of each value)")
    given = dict(steps or {})
    for k in given:
        check_name("parameter", k, names, "steps")
    out = {}
    for k in names:
        if k in given:
            h = given[k]
            if (
                isinstance(h, bool)
                or not isinstance(h, (int, float))
                or not (h > 0 and math.isfinite(h))
            ):
                raise ValueError(f"steps[{k!r}]={h!r} must be a finite step > 0 [{PARAMS[k].unit}]")
            out[k] = float(h)
        else:
            v = abs(getattr(p, k))
            if v == 0.0:
                raise ValueError(
                    f"{k}=0 has no relative step: give steps={{{k!r}: h}} [{PARAMS[k].unit}]"
                )
            out[k] = rel_step * v
    return out


def _note(
    m: str,
    k: str,
    vals: np.ndarray,
    status: np.ndarray,
    revs: np.ndarray,
    settled,
    h: float,
    settled_run: bool,
) -> str:
    """Why d m / d k is not given at this design ("" if it is). vals,
    status, revs, settled: at offsets (-2, -1, 0, 1, 2)."""
    labels = ("-2h", "-h", "", "+h", "+2h")
    if METRICS[m].accuracy == "discrete":
        return "discrete metric (a count, flag or threshold): not differentiable"
    bad = np.flatnonzero(status != 0)
    if bad.size:
        i = int(bad[0])
        rule = RULES[int(status[i])].name if int(status[i]) in RULES else f"status {status[i]}"
        return f"on a rule boundary: {k}{labels[i]} breaks {rule}"
    if settled_run and not np.all(settled == 1.0):
        i = int(np.flatnonzero(settled != 1.0)[0])
        return f"not settled at {k}{labels[i] or ' (the design)'}"
    if not settled_run and np.unique(revs).size > 1:
        lo, hi = int(revs.min()), int(revs.max())
        return f"the revolution count changes within {k} ± 2h ({lo}..{hi}): a jump"
    if not np.all(np.isfinite(vals)):
        i = int(np.flatnonzero(~np.isfinite(vals))[0])
        return f"no value (NaN) at {k}{labels[i] or ' (the design)'}"
    fwd = (vals[3] - vals[2]) / h
    bwd = (vals[2] - vals[1]) / h
    noise = 64 * _EPS * float(np.max(np.abs(vals))) / h
    if abs(fwd - bwd) > KINK * (abs(fwd) + abs(bwd)) + noise:
        return f"a kink at the design: one-sided slopes {bwd:.4g} and {fwd:.4g}"
    return ""


def sensitivity(
    p: Params,
    names: Sequence[str] | None = None,
    drive: Drive | None = None,
    rel_step: float = 1e-4,
    *,
    steps: Mapping[str, float] | None = None,
    options: RunOptions | None = None,
    threads: int | None = None,
    progress: bool = False,
    **run: Unpack[RunOptionsKw],
) -> SensitivityResult:
    """Derivatives of every metric with respect to ``names`` at design ``p``.

    names: Params fields (default: every field whose value is not 0). Each
    is stepped by h = rel_step · |value| (or ``steps[name]`` [its unit]),
    the others kept; the design and the four points p ± h, p ± 2h of every
    parameter run in one :func:`simulate_batch` call (1 + 4k designs).

    derivative = (m(p + h) − m(p − h)) / 2h [metric unit / parameter unit];
    error = max(|D_h − D_2h| / 3, rounding) with D_2h the same from ±2h (the
    truncation error of D_h, Richardson's estimate); elasticity =
    derivative · p / m(p) [-]. NaN with a ``note`` where the metric is not
    differentiable there: a discrete metric (``isl.METRICS[m].accuracy ==
    "discrete"``: revolutions, settled, t_speed_2pct), a perturbed design that
    breaks a rule (the design is on a rule boundary), a run not settled
    (until="settled") or a change of the revolution count (until="t_end"),
    a NaN, or a kink (the one-sided slopes differ by more than 10 %). If
    no design of the stencil gives a result (none settled, none completed
    a revolution), a warning says why and the fix (e.g. "raise t_end").

    drive (default DcMotor), the run options (``options`` or keywords
    t_end [s], dt [s], tol, cylinder, until, ...), threads: as
    :func:`simulate_batch`. With ``tol`` each design picks its own step,
    which makes the metrics step-wise in the parameters: prefer a fixed dt.
    The design itself must be feasible (DesignError otherwise).
    """
    import xarray as xr

    if not isinstance(p, Params):
        raise TypeError(f"p must be islider_rs.Params, not {type(p).__name__}")
    drive = drive_or_default(drive)
    opts = run_options(options, **run)
    p.check(opts.mechanism)
    if names is None:
        names = [k for k in FIELDS if getattr(p, k) != 0.0]
    if isinstance(names, str):
        names = [names]
    names = [check_name("parameter", k, PARAMS, "names") for k in names]
    if not names:
        raise ValueError("names must list at least one parameter")
    if len(set(names)) != len(names):
        raise ValueError(f"names={names} lists a parameter twice")
    h = _steps(p, names, rel_step, steps)

    nominal = np.array([getattr(p, k) for k in names])
    rows = [nominal.copy()]
    which = [""]
    offset = [0]
    for j, k in enumerate(names):
        for o in OFFSETS:
            x = nominal.copy()
            x[j] += o * h[k]
            rows.append(x)
            which.append(k)
            offset.append(o)
    x = np.array(rows)
    columns = {k: np.ascontiguousarray(x[:, j]) for j, k in enumerate(names)}
    res = Runner(p, drive, opts, threads, None, progress).run(columns, desc="sensitivity")
    warn_diagnosis("sensitivity", res, opts, "designs of the stencil")
    attrs = study_attrs(
        "islider_rs sensitivities to " + ", ".join(names), p, drive, opts, study="sensitivity"
    )
    samples = FlatLayout("design", columns).dataset(res, attrs)
    samples["param"] = ("design", np.array(which, dtype=str))
    samples["offset"] = ("design", np.array(offset), {"long_name": "offset in steps h"})

    nm = len(METRIC_NAMES)
    deriv = np.full((nm, len(names)), np.nan)
    err = np.full_like(deriv, np.nan)
    note = np.full(deriv.shape, "", dtype=object)
    value = np.array([res[m][0] for m in METRIC_NAMES])
    settled_run = opts.until == "settled"
    for j, k in enumerate(names):
        idx = [1 + 4 * j, 2 + 4 * j, 0, 3 + 4 * j, 4 + 4 * j]  # offsets -2, -1, 0, 1, 2
        status = res["status"][idx]
        revs = res["revolutions"][idx]
        settled = res["settled"][idx]
        hk = h[k]
        for i, m in enumerate(METRIC_NAMES):
            vals = res[m][idx]
            why = _note(m, k, vals, status, revs, settled, hk, settled_run)
            if why:
                note[i, j] = why
                continue
            d1 = (vals[3] - vals[1]) / (2 * hk)
            d2 = (vals[4] - vals[0]) / (4 * hk)
            deriv[i, j] = d1
            err[i, j] = max(abs(d1 - d2) / 3.0, 64 * _EPS * float(np.max(np.abs(vals))) / hk)
    with np.errstate(divide="ignore", invalid="ignore"):
        elast = deriv * nominal[None, :] / value[:, None]
    elast[~np.isfinite(elast)] = np.nan

    coords = {
        "metric": list(METRIC_NAMES),
        "param": names,
        "metric_unit": ("metric", [METRICS[m].unit for m in METRIC_NAMES]),
        "param_unit": ("param", [PARAMS[k].unit for k in names]),
    }
    dims = ("metric", "param")

    def da(values, long_name, units=""):
        return xr.DataArray(
            values, dims=dims, coords=coords, attrs={"long_name": long_name, "units": units}
        )

    return SensitivityResult(
        derivative=da(deriv, "d metric / d parameter", "metric unit / parameter unit"),
        elasticity=da(elast, "elasticity (d m / d p) p / m", "1"),
        error=da(err, "estimated error of the derivative", "metric unit / parameter unit"),
        note=da(note.astype(str), "why the derivative is not given"),
        value=xr.DataArray(value, dims=("metric",), coords={"metric": list(METRIC_NAMES)}),
        step=h,
        samples=samples,
    )
