"""The results of the design studies: what :func:`~islider_rs.tolerance`,
:func:`~islider_rs.sensitivity` and :func:`~islider_rs.optimize` return
(plain containers of xarray / pandas objects, no computation)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


@dataclass
class ToleranceResult:
    """A tolerance study.

    samples: xarray.Dataset, dim "sample": one variable per toleranced
    parameter [its unit] and per metric, ``status`` (0 ok, else the rule
    code), ``in_spec`` (bool) and ``failure`` (why a sample fails the
    yield: "" inside spec, a rule's name, "not_settled", or
    "<metric> below" / "<metric> above" for the first spec limit missed).
    summary: pandas.DataFrame, a row per metric (feasible samples, finite
    values): n, mean, std, p1, p50, p99 (numpy.percentile, linear).
    yield_fraction: share of all samples inside spec (infeasible draws
    count as outside). failures: {reason: count} of the samples outside.
    variance_share: pandas.DataFrame, a row per metric, a column per
    parameter: b_j² var(x_j) / var(y) of a linear least-squares fit on the
    feasible samples (squared standardised regression coefficients), and
    ``r2``, the share of the variance the linear fit explains.
    widths: the tolerance half-widths [unit of each parameter].
    """

    samples: Any
    summary: Any
    yield_fraction: float
    failures: dict[str, int]
    variance_share: Any
    widths: dict[str, float]
    spec: dict[str, tuple[float, float]]
    attrs: dict[str, Any] = field(default_factory=dict)

    def __repr__(self) -> str:
        n = self.samples.sizes["sample"]
        return (
            f"ToleranceResult({n} samples of {', '.join(self.widths)}, "
            f"yield {self.yield_fraction:.4%}, failures {self.failures})"
        )


@dataclass
class SensitivityResult:
    """A sensitivity study at one design.

    derivative: ∂metric/∂param [metric unit / param unit], central
    differences with step h; elasticity: derivative · p / m [-]; error:
    the estimated error of ``derivative``, |D_h − D_2h| / 3 (Richardson:
    the difference of the two step sizes' estimates). All xarray.DataArray,
    dims ("metric", "param"); NaN where ``note`` says why (a discrete
    metric, a perturbed design breaking a rule, a change of the revolution
    count, a kink, a NaN value). note: the same dims, "" where the
    derivative is given. value: the metrics at the design (dim "metric");
    step: h per parameter [its unit]; samples: the 1 + 4k designs run
    (dim "design") with ``offset`` (−2, −1, 0, 1, 2 steps) and ``param``.
    """

    derivative: Any
    elasticity: Any
    error: Any
    note: Any
    value: Any
    step: dict[str, float]
    samples: Any

    def __repr__(self) -> str:
        nm = self.derivative.sizes["metric"]
        return f"SensitivityResult(params={list(self.step)}, {nm} metrics)"


@dataclass
class OptimizeResult:
    """A multi-objective design study.

    front: xarray.Dataset, dim "design": the non-dominated feasible designs
    (parameters, every metric, ``stage`` where each was found). best: the
    chosen design, a dict of its parameters and metrics (and ``stage``).
    evaluations: every design evaluated (dim "design"), with ``feasible``,
    ``violation`` (the largest relative constraint violation, 0 feasible)
    and ``reason`` ("" feasible, else the first reason it is not).
    objectives, constraints, bounds: as given (objectives as "min"/"max").
    refine: what ``scipy.optimize.minimize`` (SLSQP) returned (None
    without refinement); global_search: what ``differential_evolution``
    returned (refine="global"), else None.
    """

    front: Any
    best: dict[str, float]
    evaluations: Any
    objectives: dict[str, str]
    constraints: dict[str, tuple[str, float]]
    bounds: dict[str, tuple[float, float]]
    refine: Any = None
    global_search: Any = None

    def __repr__(self) -> str:
        return (
            f"OptimizeResult({self.evaluations.sizes['design']} designs evaluated, "
            f"{self.front.sizes['design']} on the front, best "
            + ", ".join(f"{k}={self.best[k]:.6g}" for k in self.bounds)
            + ")"
        )
