"""tolerance(): Monte Carlo (or scrambled Sobol) tolerance analysis of one
design through the batch engine — the spread of every metric, the yield
inside a specification, the rules broken by the draws the tolerances push
out of the feasible region, and each parameter's share of the variance."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from .._api import METRIC_NAMES
from .._drives import drive_or_default
from .._options import RunOptions
from .._params import Params
from .._vocab import METRICS, RULES, check_name
from ..store.layouts import FlatLayout
from ..sweeps.run import run_options
from ..units import to_si
from .batch import Runner, warn_diagnosis
from .results import ToleranceResult
from .sampling import tolerance_draws, tolerance_widths
from .spec import study_attrs, study_spec

if TYPE_CHECKING:  # typing.Unpack is Python >= 3.11; the annotations are never evaluated
    from typing_extensions import Unpack

    from .._drives import Drive
    from .._options import RunOptionsKw

PERCENTILES = (1.0, 50.0, 99.0)


def check_spec(spec: Any) -> dict[str, tuple[float, float]]:
    """{metric: (lo, hi)} [the metric's SI unit]; None for an open side
    (stored as ∓inf); a side may be a quantity ("29.95 ms", a pint
    Quantity), converted to the metric's unit."""
    if spec is None:
        return {}
    if not isinstance(spec, Mapping):
        raise TypeError(f"spec must be a mapping of metric -> (lo, hi), not {type(spec).__name__}")
    out = {}
    for name, limits in spec.items():
        name = check_name("metric", name, METRIC_NAMES, "spec")
        where = f"spec[{name!r}]"
        try:
            lo, hi = limits
        except (TypeError, ValueError):
            raise TypeError(f"{where} must be a pair (lo, hi) [{METRICS[name].unit}]") from None
        # a quantity ("29.95 ms", a pint Quantity) in the metric's unit
        unit = METRICS[name].unit
        lo = -math.inf if lo is None else to_si(lo, unit, f"{where} lo", plausible=False)
        hi = math.inf if hi is None else to_si(hi, unit, f"{where} hi", plausible=False)
        for side, v in (("lo", lo), ("hi", hi)):
            if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)):
                raise TypeError(f"{where} {side} must be a real number or None, not {v!r}")
            if math.isnan(v):
                raise ValueError(f"{where} {side} must not be NaN")
        if not lo <= hi:
            raise ValueError(f"{where}=({lo:g}, {hi:g}) must have lo <= hi")
        out[name] = (float(lo), float(hi))
    return out


def summarise(metrics: Mapping[str, np.ndarray], feasible: np.ndarray):
    """pandas.DataFrame, a row per metric: n, mean, std (ddof 1), p1, p50,
    p99 over the feasible samples' finite values (NaN where none)."""
    import pandas as pd

    rows = {}
    for m in METRIC_NAMES:
        v = metrics[m][feasible]
        v = v[np.isfinite(v)]
        if v.size:
            p = np.percentile(v, PERCENTILES)
            std = float(np.std(v, ddof=1)) if v.size > 1 else math.nan
            rows[m] = (v.size, float(np.mean(v)), std, *map(float, p))
        else:
            rows[m] = (0, *([math.nan] * 5))
    df = pd.DataFrame.from_dict(
        rows, orient="index", columns=["n", "mean", "std", "p1", "p50", "p99"]
    )
    df.index.name = "metric"
    return df


def variance_shares(columns: Mapping[str, np.ndarray], metrics: Mapping[str, np.ndarray], feasible):
    """pandas.DataFrame, a row per metric: each parameter's
    b_j² var(x_j) / var(y) from a least-squares linear fit y ≈ a + Σ b_j x_j
    (numpy.linalg.lstsq) on the feasible samples with a finite y, and r2
    (= Σ shares + the cross terms Σ_{j≠k} b_j b_k cov(x_j, x_k) / var(y):
    the shares add up to r2 only where the sample's parameters are
    uncorrelated, on average for independent draws)."""
    import pandas as pd

    names = list(columns)
    rows = {}
    for m in METRIC_NAMES:
        ok = feasible & np.isfinite(metrics[m])
        y = metrics[m][ok]
        nan_row = [math.nan] * (len(names) + 1)
        if y.size <= len(names) + 1:
            rows[m] = nan_row
            continue
        x = np.column_stack([columns[k][ok] for k in names])
        xc = x - x.mean(axis=0)
        yc = y - y.mean()
        var_y = float(yc @ yc)
        if var_y == 0.0:
            rows[m] = nan_row
            continue
        b, *_ = np.linalg.lstsq(xc, yc, rcond=None)
        res = yc - xc @ b
        shares = [float(b[j] ** 2 * (xc[:, j] @ xc[:, j]) / var_y) for j in range(len(names))]
        rows[m] = [*shares, 1.0 - float(res @ res) / var_y]
    df = pd.DataFrame.from_dict(rows, orient="index", columns=[*names, "r2"])
    df.index.name = "metric"
    return df


def judge(
    metrics: Mapping[str, np.ndarray],
    spec: Mapping[str, tuple[float, float]],
    settled_needed: bool,
) -> tuple[np.ndarray, np.ndarray]:
    """(in_spec, failure) per sample: failure is "" inside spec, else the
    broken rule's name, "not_settled", or "<metric> below|above"."""
    status = metrics["status"]
    n = status.size
    failure = np.full(n, "", dtype=object)
    for code in np.unique(status[status != 0]):
        failure[status == code] = RULES[int(code)].name if int(code) in RULES else f"status {code}"
    free = failure == ""
    if settled_needed:
        bad = free & (metrics["settled"] != 1.0)
        failure[bad] = "not_settled"
        free &= ~bad
    for m, (lo, hi) in spec.items():
        v = metrics[m]
        below = free & ~(v >= lo)  # NaN counts as below
        failure[below] = f"{m} below"
        free &= ~below
        above = free & (v > hi)
        failure[above] = f"{m} above"
        free &= ~above
    return free, failure.astype(str)


def tolerance(
    p: Params,
    tolerances: Mapping[str, Any],
    n: int = 1000,
    dist: str = "normal",
    drive: Drive | None = None,
    seed: Any = 0,
    spec: Mapping[str, Any] | None = None,
    *,
    method: str = "mc",
    sigmas: float = 3.0,
    options: RunOptions | None = None,
    threads: int | None = None,
    store: str | os.PathLike | None = None,
    progress: bool = True,
    chunk_size: int | None = None,
    **run: Unpack[RunOptionsKw],
) -> ToleranceResult:
    """Tolerance analysis of design ``p``: ``n`` designs drawn around it,
    run through the batch engine, summarised.

    tolerances: {parameter: half-width} — a number in the parameter's unit
    (``{"d": 0.1e-3}`` is ±0.1 mm) or a string share of the nominal value
    (``{"k": "5%"}``). dist: "normal" (the tolerance is ±``sigmas``
    standard deviations, ±3σ by default) or "uniform" (on nominal ± width).
    method: "mc" (numpy ``default_rng(seed)``, one draw per parameter in
    the order given: ``rng.normal(nominal, width / sigmas, n)`` or
    ``rng.uniform(nominal - width, nominal + width, n)``) or "sobol" (a
    scrambled Sobol sequence, ``scipy.stats.qmc``). The same seed gives the
    same bits. spec: {metric: (lo, hi)} [the metric's unit]; None for an
    open side. drive (default DcMotor), the run options (``options`` or
    keywords t_end [s], dt [s], tol, cylinder, impact, until, ...), threads,
    chunk_size: as :func:`islider_rs.sweep`.

    A draw that breaks a rule of the mechanism (the core's status code) is
    not an error: it counts as outside spec, under its rule's name in
    ``failures``. With until="settled", a draw that has not settled by the
    time limit counts as "not_settled", one that completes no revolution
    as "no_revolution". If no draw gives a result (none settled, none
    completed a revolution, all refused by a rule), a warning says why and
    the fix (e.g. "raise t_end"). The nominal design itself must be
    feasible (DesignError otherwise).

    store: a Zarr directory the samples and their metrics are written to
    chunk by chunk (a rerun of the same study resumes; Ctrl-C keeps what
    finished). progress: a tqdm bar with the rate and ETA.

    Returns a :class:`ToleranceResult` (``samples``, ``summary``,
    ``yield_fraction``, ``failures``, ``variance_share``).
    """
    if not isinstance(p, Params):
        raise TypeError(f"p must be islider_rs.Params, not {type(p).__name__}")
    drive = drive_or_default(drive)
    opts = run_options(options, **run)
    p.check(opts.mechanism)
    widths = tolerance_widths(p, tolerances)
    limits = check_spec(spec)
    columns = tolerance_draws(p, widths, n, dist, seed, method, sigmas)
    runner = Runner(p, drive, opts, threads, chunk_size, progress)
    attrs = study_attrs(
        "islider_rs tolerance study of " + ", ".join(widths),
        p,
        drive,
        opts,
        study="tolerance",
        dist=dist,
        method=method,
        sigmas=float(sigmas),
        **{f"tolerance_{k}": w for k, w in widths.items()},
    )
    st = None
    if store is not None:
        spec_ = study_spec("tolerance", p, drive, opts, columns)
        st = runner.open_store(store, "sample", columns, attrs, spec_)
    metrics = runner.run(columns, desc="tolerance", store=st)
    warn_diagnosis("tolerance", metrics, opts, "samples")
    in_spec, failure = judge(metrics, limits, opts.until == "settled")
    feasible = metrics["status"] == 0
    ds = FlatLayout("sample", columns).dataset(metrics, attrs)
    ds["in_spec"] = ("sample", in_spec, {"long_name": "inside the spec (and feasible)"})
    ds["failure"] = ("sample", failure, {"long_name": "why the sample fails the yield"})
    reasons, counts = np.unique(failure[failure != ""], return_counts=True)
    return ToleranceResult(
        samples=ds,
        summary=summarise(metrics, feasible),
        yield_fraction=float(np.count_nonzero(in_spec)) / in_spec.size,
        failures={str(r): int(c) for r, c in zip(reasons, counts, strict=True)},
        variance_share=variance_shares(columns, metrics, feasible),
        widths=widths,
        spec=limits,
        attrs=attrs,
    )
