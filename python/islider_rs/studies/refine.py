"""The refinement of a chosen design with ``scipy.optimize``: SLSQP with
its value, constraints and gradients from one batch call of the point and
its central-difference neighbours, and differential evolution
(vectorised: each generation one batch call) on the penalised
scalarisation. Every design they run joins the study's log."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

# central-difference step of the refinement, as a share of each bound's
# range: the metrics of a fixed t_end are smooth to rounding; those of the
# settled motion carry the settling tolerance (1e-9 by default) as noise
GRAD_STEP = {"t_end": 1e-6, "settled": 1e-4}
CONSTRAINT_MARGIN = 1e-9  # SLSQP's constraints, relative to each bound
_INFEASIBLE = 1e3  # the penalised objective of an infeasible design starts here


def _penalised(scalar, a: Mapping[str, np.ndarray]) -> np.ndarray:
    v = scalar.value(a["f"])
    miss = np.max(np.maximum(-scalar.eps_margins(a["f"]), 0.0), axis=1, initial=0.0)
    viol = np.maximum(np.where(np.isfinite(a["violation"]), a["violation"], 1e3), miss)
    return np.where(a["feasible"] & (miss == 0), v, _INFEASIBLE + np.minimum(viol, 1e3))


def global_search(runner, log, scalar, box, maxiter, popsize, seed):
    """differential_evolution on the penalised scalarisation, each
    generation one batch call; its first population the sample's best."""
    from scipy.optimize import differential_evolution

    names = list(box)
    k = len(names)
    size = max(5, popsize * k)
    scores = _penalised(scalar, log._cat()["res"])
    init = log.x[np.argsort(scores, kind="stable")[:size]]
    if init.shape[0] < 5:
        init = None

    def func(x: np.ndarray) -> np.ndarray:  # x: (k, S)
        cols = {nm: np.ascontiguousarray(x[j]) for j, nm in enumerate(names)}
        a = log.add(cols, runner.call(cols), "de")
        return _penalised(scalar, a)

    res = differential_evolution(
        func,
        list(box.values()),
        maxiter=maxiter,
        popsize=popsize,
        init=init if init is not None else "sobol",
        rng=np.random.default_rng(seed),
        polish=False,
        vectorized=True,
        updating="deferred",
        tol=1e-8,
    )
    return np.asarray(res.x, dtype=float), res


def local_search(runner, log, scalar, box, x0):
    """SLSQP on the scalarisation from x0, in coordinates scaled to the
    box; the value, the constraints and their gradients from one batch call
    of the point and its 2k central-difference neighbours."""
    from scipy.optimize import minimize

    names = list(box)
    lo = np.array([b[0] for b in box.values()])
    hi = np.array([b[1] for b in box.values()])
    span = hi - lo
    k = len(names)
    cache: dict[bytes, tuple] = {}

    def evaluate(u: np.ndarray):
        u = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
        key = u.tobytes()
        if key in cache:
            return cache[key]
        h = GRAD_STEP[runner.options.until]
        pts = [u]
        for j in range(k):  # central, one-sided at a bound: every point in the box
            for s in (1.0, -1.0):
                q = u.copy()
                q[j] = min(1.0, max(0.0, u[j] + s * h))
                pts.append(q)
        x = np.clip(lo + np.array(pts) * span, lo, hi)
        cols = {nm: np.ascontiguousarray(x[:, j]) for j, nm in enumerate(names)}
        a = log.add(cols, runner.call(cols), "local")
        val = scalar.value(a["f"])
        cons = np.column_stack([a["g"], scalar.eps_margins(a["f"])])
        bad_val = np.isnan(val)
        val = np.where(bad_val, _INFEASIBLE, val)
        cons = np.where(np.isnan(cons), -1.0, cons)
        grad_v = np.zeros(k)
        grad_c = np.zeros((cons.shape[1], k))
        for j in range(k):
            ip, im = 1 + 2 * j, 2 + 2 * j
            du = pts[ip][j] - pts[im][j]
            grad_v[j] = (val[ip] - val[im]) / du
            grad_c[:, j] = (cons[ip] - cons[im]) / du
        out = (float(val[0]), grad_v, cons[0], grad_c)
        cache[key] = out
        return out

    x0_u = (np.asarray(x0, dtype=float) - lo) / span
    constraints = []
    if evaluate(x0_u)[2].size:
        # a hair inside each bound, so that the design SLSQP ends at meets it
        constraints.append(
            {
                "type": "ineq",
                "fun": lambda u: evaluate(u)[2] - CONSTRAINT_MARGIN,
                "jac": lambda u: evaluate(u)[3],
            }
        )
    res = minimize(
        lambda u: evaluate(u)[0],
        x0_u,
        jac=lambda u: evaluate(u)[1],
        method="SLSQP",
        bounds=[(0.0, 1.0)] * k,
        constraints=constraints,
        options={"ftol": 1e-15, "maxiter": 200},
    )
    # the design SLSQP ends at, once more on its own (it joins the log)
    u = np.clip(res.x, 0.0, 1.0)
    x = np.clip(lo + u * span, lo, hi)
    cols = {nm: x[j : j + 1] for j, nm in enumerate(names)}
    log.add(cols, runner.call(cols), "local")
    return res
