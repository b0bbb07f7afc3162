"""The samples of the design studies: tolerance draws around a nominal
design (numpy's Generator, or a scrambled Sobol sequence of
``scipy.stats.qmc``) and space-filling samples of a box of bounds.

Only argument checking and sampling here: whether a drawn design is
feasible is for the core to say when it runs.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from .._errors import design_error, shown
from .._params import Params
from .._vocab import PARAMS, check_name
from ..sweeps.grid import MAX_DESIGNS
from ..units import is_quantity, to_si

DISTS = ("normal", "uniform")
METHODS = ("mc", "sobol")
SPACE_FILLING = ("sobol", "lhs")


def _number(where: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise TypeError(f"{where} must be a real number, not {type(value).__name__} {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{where}={v} must be finite")
    return v


def _choice(name: str, value: Any, choices: tuple[str, ...]) -> str:
    if not isinstance(value, str):
        raise TypeError(f"{name} must be a string, one of {choices}, not {value!r}")
    return check_name(name, value, choices)


def tolerance_widths(p: Params, tolerances: Any) -> dict[str, float]:
    """{parameter: half-width [its unit]} from ``tolerances``: a number is
    the half-width itself [the parameter's SI unit], a quantity ("0.05 mm",
    a pint Quantity) the half-width in its unit, a string "5%" that share
    of the nominal value."""
    if not isinstance(tolerances, Mapping):
        raise TypeError(
            "tolerances must be a mapping of parameter -> tolerance, "
            f"not {type(tolerances).__name__}"
        )
    if not tolerances:
        raise ValueError("tolerances must name at least one parameter, e.g. {'d': 0.1e-3}")
    out: dict[str, float] = {}
    for name, tol in tolerances.items():
        check_name("parameter", name, PARAMS, "tolerances")
        where = f"tolerances[{name!r}]"
        if isinstance(tol, str) and tol.strip().endswith("%"):
            text = tol.strip()
            try:
                share = float(text[:-1]) / 100.0
            except ValueError:
                raise ValueError(f"{where}={tol!r}: {text[:-1]!r} is not a number") from None
            width = share * abs(getattr(p, name))
        elif isinstance(tol, str) or is_quantity(tol):  # "0.05 mm", Q_(0.05, "mm")
            try:
                width = float(to_si(tol, PARAMS[name].unit, where, plausible=False))
            except ValueError as exc:
                raise ValueError(
                    f"{exc} (a tolerance is a number [{PARAMS[name].unit}], a quantity such "
                    "as '0.05 mm', or a share such as '5%')"
                ) from None
        else:
            width = _number(where, tol)
        if not (math.isfinite(width) and width >= 0.0):
            raise ValueError(f"{where}={tol!r} must be >= 0 and finite")
        out[name] = width
    return out


def tolerance_draws(
    p: Params,
    widths: Mapping[str, float],
    n: int,
    dist: str,
    seed: Any,
    method: str = "mc",
    sigmas: float = 3.0,
) -> dict[str, np.ndarray]:
    """n designs drawn around ``p``: {parameter: values (n,)}.

    dist="normal": each parameter normal with mean its nominal value and
    standard deviation width / sigmas (the tolerance is ±sigmas σ, ±3σ by
    default); dist="uniform": uniform on nominal ± width.

    method="mc": ``rng = numpy.random.default_rng(seed)``, then for each
    parameter in the order given ``rng.normal(nominal, width / sigmas, n)``
    or ``rng.uniform(nominal - width, nominal + width, n)`` — exactly, so a
    plain numpy loop with the same seed gives the same bits.
    method="sobol": one scrambled Sobol sequence (``scipy.stats.qmc.Sobol``,
    ``rng=default_rng(seed)``) of 2^m ≥ n points in the unit cube, its
    first n, mapped through the inverse CDFs (``scipy.stats.norm.ppf``).
    """
    n = check_count("n", n)
    dist = _choice("dist", dist, DISTS)
    method = _choice("method", method, METHODS)
    sigmas = _number("sigmas", sigmas)
    if sigmas <= 0.0:
        raise ValueError(
            f"sigmas={sigmas} must be > 0 (the tolerance is ±sigmas standard deviations)"
        )
    rng = np.random.default_rng(seed)
    nominal = {k: getattr(p, k) for k in widths}
    if method == "mc":
        out = {}
        for k, w in widths.items():
            if dist == "normal":
                out[k] = rng.normal(nominal[k], w / sigmas, n)
            else:
                out[k] = rng.uniform(nominal[k] - w, nominal[k] + w, n)
        return out
    from scipy.stats import norm, qmc

    m = max(0, math.ceil(math.log2(n)))
    u = qmc.Sobol(len(widths), scramble=True, rng=rng).random_base2(m)[:n]
    out = {}
    for j, (k, w) in enumerate(widths.items()):
        if dist == "normal":
            z = norm.ppf(np.clip(u[:, j], 2.0**-53, 1.0 - 2.0**-53))
            out[k] = nominal[k] + (w / sigmas) * z
        else:
            out[k] = nominal[k] + w * (2.0 * u[:, j] - 1.0)
    return out


def check_count(name: str, n: Any) -> int:
    """A count of designs: an int in 1..MAX_DESIGNS (a DesignError naming
    ``name`` otherwise, a TypeError for anything but an int)."""
    if isinstance(n, (bool, np.bool_)) or not isinstance(n, (int, np.integer)):
        raise TypeError(f"{name} must be an integer, not {type(n).__name__} {shown(n)}")
    if n < 1:
        raise design_error(name, "not_positive", f"{name}={shown(n)} must be >= 1")
    if n > MAX_DESIGNS:  # before anything is allocated for them
        raise design_error(
            name,
            "bad_option",
            f"{name}={shown(n)} is more designs than one study takes ({MAX_DESIGNS:.0e})",
        )
    return int(n)


def check_bounds(bounds: Any) -> dict[str, tuple[float, float]]:
    """{parameter: (lo, hi)} with lo < hi, both finite."""
    if not isinstance(bounds, Mapping):
        raise TypeError(f"bounds must be a mapping of parameter -> (lo, hi), not {bounds!r}")
    if not bounds:
        raise ValueError("bounds must name at least one parameter, e.g. {'d': (0.15, 0.17)}")
    out = {}
    for name, b in bounds.items():
        check_name("parameter", name, PARAMS, "bounds")
        where = f"bounds[{name!r}]"
        try:
            lo, hi = b
        except (TypeError, ValueError):
            raise TypeError(f"{where} must be a pair (lo, hi) [{PARAMS[name].unit}]") from None
        lo, hi = _number(f"{where} lo", lo), _number(f"{where} hi", hi)
        if not lo < hi:
            raise ValueError(f"{where}=({lo:g}, {hi:g}) must have lo < hi")
        out[name] = (lo, hi)
    return out


def space_filling(
    bounds: Mapping[str, tuple[float, float]], n: int, seed: Any, sampler: str = "sobol"
) -> dict[str, np.ndarray]:
    """n designs filling the box ``bounds``: a scrambled Sobol sequence
    (its first n of 2^m ≥ n points) or a Latin hypercube of
    ``scipy.stats.qmc``, scaled to the bounds (``qmc.scale``)."""
    from scipy.stats import qmc

    n = check_count("n", n)
    sampler = _choice("sampler", sampler, SPACE_FILLING)
    rng = np.random.default_rng(seed)
    k = len(bounds)
    if sampler == "sobol":
        u = qmc.Sobol(k, scramble=True, rng=rng).random_base2(max(0, math.ceil(math.log2(n))))[:n]
    else:
        u = qmc.LatinHypercube(k, rng=rng).random(n)
    lo = [b[0] for b in bounds.values()]
    hi = [b[1] for b in bounds.values()]
    x = qmc.scale(u, lo, hi)
    return {name: np.ascontiguousarray(x[:, j]) for j, name in enumerate(bounds)}
