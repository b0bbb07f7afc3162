"""optimize(): multi-objective design on the batch engine — a space-filling
sample of a box of parameters run in chunks, the non-dominated feasible
designs under metric constraints and a motor's limits, and refinement of
the chosen design with ``scipy.optimize`` (SLSQP with gradients from one
batch call of central differences; optionally first
``differential_evolution(vectorized=True)``, each generation one batch)."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from typing import Any

import numpy as np

from .._api import METRIC_NAMES
from .._drives import drive_or_default
from .._motor import MotorLimits, check_motor
from .._options import RunOptions
from .._params import Params, params_or_default
from .._vocab import METRICS, RULES, check_name
from ..sweeps.run import run_options
from .batch import Runner
from .pareto import non_dominated, normaliser
from .results import OptimizeResult
from .sampling import check_bounds, check_count, space_filling
from .store import SampleStore, design_dataset, study_attrs, study_spec

SENSES = ("min", "max", "target")
OPS = ("<=", ">=")
REFINE = ("local", "global", "none")
# central-difference step of the refinement, as a share of each bound's
# range: the metrics of a fixed t_end are smooth to rounding; those of the
# settled motion carry the settling tolerance (1e-9 by default) as noise
GRAD_STEP = {"t_end": 1e-6, "settled": 1e-4}
CONSTRAINT_MARGIN = 1e-9  # SLSQP's constraints, relative to each bound
_INFEASIBLE = 1e3  # the penalised objective of an infeasible design starts here


def check_objectives(objectives: Any) -> dict[str, tuple[str, float]]:
    """{metric: (sense, target)}: "min", "max", or ("target", value) —
    the squared distance to value, minimised."""
    if not isinstance(objectives, Mapping) or not objectives:
        raise TypeError(
            "objectives must be a non-empty mapping of metric -> 'min' | 'max' | ('target', value)"
        )
    out = {}
    for name, sense in objectives.items():
        check_name("metric", name, METRIC_NAMES, "objectives")
        target = math.nan
        if isinstance(sense, (tuple, list)) and len(sense) == 2 and sense[0] == "target":
            target = sense[1]
            if isinstance(target, bool) or not isinstance(target, (int, float)):
                raise TypeError(
                    f"objectives[{name!r}] target must be a number [{METRICS[name].unit}]"
                )
            sense, target = "target", float(target)
        elif not isinstance(sense, str):
            raise TypeError(
                f"objectives[{name!r}] must be 'min', 'max' or ('target', value), not {sense!r}"
            )
        else:
            sense = check_name(f"objectives[{name!r}]", sense, ("min", "max"))
        out[name] = (sense, target)
    return out


def check_constraints(constraints: Any) -> dict[str, tuple[str, float]]:
    """{metric: (op, bound)} with op "<=" or ">="."""
    if constraints is None:
        return {}
    if not isinstance(constraints, Mapping):
        raise TypeError(
            f"constraints must be a mapping of metric -> (op, bound), not {constraints!r}"
        )
    out = {}
    for name, c in constraints.items():
        check_name("metric", name, METRIC_NAMES, "constraints")
        try:
            op, bound = c
        except (TypeError, ValueError):
            raise TypeError(
                f"constraints[{name!r}] must be a pair (op, bound), e.g. ('<=', 60.0)"
            ) from None
        op = check_name(f"constraints[{name!r}] operator", op, OPS)
        if (
            isinstance(bound, bool)
            or not isinstance(bound, (int, float))
            or not math.isfinite(bound)
        ):
            raise TypeError(
                f"constraints[{name!r}] bound must be a finite number [{METRICS[name].unit}]"
            )
        out[name] = (op, float(bound))
    return out


class Problem:
    """The objectives, constraints and motor limits of a study, turned into
    minimised objective vectors and constraint margins of a batch result."""

    def __init__(self, objectives, constraints, motor, settled_needed, gr_default):
        self.objectives = objectives
        self.constraints = constraints
        self.motor = motor
        self.settled_needed = settled_needed
        self.gr_default = gr_default

    def f(self, res: Mapping[str, np.ndarray]) -> np.ndarray:
        """(n, k) objective values to minimise (max negated, target squared)."""
        cols = []
        for m, (sense, target) in self.objectives.items():
            v = res[m]
            cols.append(-v if sense == "max" else (v - target) ** 2 if sense == "target" else v)
        return np.column_stack(cols)

    def margins(self, res: Mapping[str, np.ndarray], columns) -> tuple[np.ndarray, list[str]]:
        """(n, c) constraint margins (≥ 0 satisfied, relative to the bound)
        and their names: metric constraints, then the motor's margins."""
        out, names = [], []
        for m, (op, bound) in self.constraints.items():
            scale = max(abs(bound), 1e-300)
            g = (bound - res[m]) / scale if op == "<=" else (res[m] - bound) / scale
            out.append(g)
            names.append(f"{m} {op} {bound:g}")
        if self.motor is not None:
            gr = columns.get("gr", self.gr_default)
            margins = check_motor({m: res[m] for m in METRIC_NAMES}, self.motor, gr=gr)
            for k, v in margins.items():
                if k.startswith("margin_"):
                    out.append(1.0 - np.asarray(v, dtype=float))
                    names.append(f"motor {k[len('margin_') :]}")
        n = len(res["status"])
        return (np.column_stack(out) if out else np.zeros((n, 0))), names

    def assess(self, res, columns) -> dict[str, np.ndarray]:
        """f, margins, feasible, violation (the largest relative constraint
        violation; inf for a broken rule or no value) and reason."""
        f = self.f(res)
        g, gnames = self.margins(res, columns)
        status = res["status"]
        n = status.size
        reason = np.full(n, "", dtype=object)
        for code in np.unique(status[status != 0]):
            reason[status == code] = (
                RULES[int(code)].name if int(code) in RULES else f"status {code}"
            )
        free = reason == ""
        if self.settled_needed:
            bad = free & (res["settled"] != 1.0)
            reason[bad] = "not_settled"
            free &= ~bad
        nan_f = free & ~np.all(np.isfinite(f), axis=1)
        reason[nan_f] = "no value of an objective"
        free &= ~nan_f
        g_ok = np.where(np.isnan(g), -np.inf, g)
        for j, name in enumerate(gnames):
            bad = free & (g_ok[:, j] < 0)
            reason[bad] = name
            free &= ~bad
        violation = np.where(
            status != 0, np.inf, np.max(np.maximum(-g_ok, 0.0), axis=1, initial=0.0)
        )
        return {
            "f": f,
            "g": g,
            "feasible": free,
            "violation": violation,
            "reason": reason.astype(str),
        }


def optimize(
    objectives: Mapping[str, Any],
    bounds: Mapping[str, tuple[float, float]],
    constraints: Mapping[str, tuple[str, float]] | None = None,
    motor: MotorLimits | None = None,
    drive: Any = None,
    n: int = 1024,
    seed: Any = 0,
    base: Params | None = None,
    *,
    weights: Mapping[str, float] | None = None,
    epsilon: Mapping[str, float] | None = None,
    refine: str = "local",
    sampler: str = "sobol",
    maxiter: int = 50,
    popsize: int = 16,
    options: RunOptions | None = None,
    threads: int | None = None,
    store: str | os.PathLike | None = None,
    progress: bool = True,
    chunk_size: int | None = None,
    **run: Any,
) -> OptimizeResult:
    """Multi-objective design over the box ``bounds``.

    objectives: {metric: "min" | "max" | ("target", value)} (a target is
    the squared distance to it, minimised). bounds: {Params field: (lo,
    hi)} [its unit]; the other fields come from ``base`` (default the
    paper's). constraints: {metric: ("<=" | ">=", bound)}. motor: a
    :class:`MotorLimits`; every margin of :func:`check_motor` must be ≤ 1.
    A design is feasible when it breaks no rule (status 0), has every
    objective, meets every constraint and, with until="settled", settled.

    1. A space-filling sample of ``n`` designs (``sampler`` "sobol", the
       first n of a scrambled Sobol sequence, or "lhs", a Latin hypercube;
       ``scipy.stats.qmc`` with ``seed``), run in chunks through the batch
       engine (``store``: a resumable Zarr store of it; a progress bar).
    2. Its non-dominated feasible designs.
    3. The choice: the front member minimising Σ w_i (f_i − ideal_i) /
       (nadir_i − ideal_i) (``weights``, default equal), or with
       ``epsilon`` = {objective: bound} the best of the first other
       objective among those as good as each bound (an ε-constraint).
    4. ``refine``: "local" — SLSQP (``scipy.optimize.minimize``) from the
       chosen design on that scalarisation, constraints as constraints,
       each gradient one batch call of central differences (step 1e-6 of
       each range, 1e-4 with until="settled"); "global" —
       first ``differential_evolution(vectorized=True, updating="deferred")``
       on it with infeasible designs penalised, started from the sample's
       best ``popsize`` · k designs, ``maxiter`` generations (each one batch
       call), then SLSQP; "none".
    The front is then recomputed over every design evaluated; ``best`` is
    the refined design if it is feasible and better, else the choice of 3.

    drive (default DcMotor), the run options (``options`` or keywords
    t_end [s], dt [s], tol, cylinder, impact, until, ...), threads,
    chunk_size: as :func:`islider_rs.sweep`. Returns an
    :class:`OptimizeResult` (``front``, ``best``, ``evaluations``).
    """
    objs = check_objectives(objectives)
    box = check_bounds(bounds)
    cons = check_constraints(constraints)
    if motor is not None and not isinstance(motor, MotorLimits):
        raise TypeError(f"motor must be islider_rs.MotorLimits, not {type(motor).__name__}")
    refine = check_name("refine", refine if refine is not None else "none", REFINE)
    n = check_count("n", n)
    maxiter = check_count("maxiter", maxiter)
    popsize = check_count("popsize", popsize)
    base = params_or_default(base)
    drive = drive_or_default(drive)
    opts = run_options(options, **run)
    w = _weights(objs, weights)
    eps = _epsilon(objs, epsilon)
    problem = Problem(objs, cons, motor, opts.until == "settled", base.gr)
    runner = Runner(base, drive, opts, threads, chunk_size, progress)

    # 1. the space-filling sample
    sample = space_filling(box, n, seed, sampler)
    st = None
    attrs = study_attrs(
        "islider_rs design study over " + ", ".join(box),
        base,
        drive,
        opts,
        study="optimize",
        objectives=", ".join(f"{m} {s}" for m, (s, _) in objs.items()),
    )
    if store is not None:
        spec = study_spec("optimize", base, drive, opts, sample)
        st = SampleStore(os.fspath(store), "design", sample, attrs, spec, runner.chunk_for(n))
    log = _Log(box, problem)
    log.add(sample, runner.run(sample, desc="optimize", store=st), "sample")

    # 2., 3. the front of the sample and the choice on it
    front = log.front()
    if not front.any():
        raise ValueError(
            f"none of the {n} designs is feasible ({log.reasons()}): widen the bounds, "
            "relax the constraints or take more samples"
        )
    ideal, scale = normaliser(log.f[front])
    scalar = _Scalar(objs, w, eps, ideal, scale)
    chosen = int(np.flatnonzero(front)[np.argmin(scalar.rank(log.f[front], log.feasible[front]))])

    # 4. refinement
    result = result_de = None
    if refine != "none":
        x0 = log.x[chosen]
        if refine == "global":
            x0, result_de = _global(runner, log, scalar, box, maxiter, popsize, seed)
        result = _local(runner, log, scalar, box, x0)
    front = log.front()
    fmask = front & log.feasible
    scores = scalar.rank(log.f, log.feasible)
    best_i = int(np.argmin(np.where(fmask, scores, np.inf)))
    ev = log.dataset()
    ev.attrs.update(attrs)
    front_ds = ev.isel(design=np.flatnonzero(fmask))
    best = {k: _py(ev[k].values[best_i]) for k in (*box, *METRIC_NAMES, "stage")}
    return OptimizeResult(
        front=front_ds,
        best=best,
        evaluations=ev,
        objectives={m: ("target" if s == "target" else s) for m, (s, _) in objs.items()},
        constraints=cons,
        bounds=box,
        refine=result,
        global_search=result_de,
    )


def _py(v):
    return v.item() if hasattr(v, "item") else v


def _weights(objs, weights) -> np.ndarray:
    if weights is None:
        return np.full(len(objs), 1.0 / len(objs))
    if not isinstance(weights, Mapping):
        raise TypeError(f"weights must be a mapping of objective -> weight, not {weights!r}")
    for k in weights:
        check_name("objective", k, objs, "weights")
    w = np.array([float(weights.get(k, 0.0)) for k in objs])
    if not (np.all(np.isfinite(w)) and np.all(w >= 0) and w.sum() > 0):
        raise ValueError(f"weights={dict(weights)} must be >= 0, finite, not all 0")
    return w / w.sum()


def _epsilon(objs, epsilon) -> dict[int, float]:
    """{objective index: bound on its minimised value}."""
    if epsilon is None:
        return {}
    if not isinstance(epsilon, Mapping):
        raise TypeError(f"epsilon must be a mapping of objective -> bound, not {epsilon!r}")
    names = list(objs)
    out = {}
    for k, v in epsilon.items():
        check_name("objective", k, names, "epsilon")
        sense, target = objs[k]
        v = float(v)
        out[names.index(k)] = (
            -v if sense == "max" else (v - target) ** 2 if sense == "target" else v
        )
    if len(out) == len(names):
        raise ValueError("epsilon bounds every objective: leave one to optimise")
    return out


class _Scalar:
    """One number to minimise per design: the weighted normalised sum, or
    with ε-bounds the first free objective (normalised), the bounds as
    constraints."""

    def __init__(self, objs, w, eps, ideal, scale):
        self.w = w
        self.eps = eps
        self.ideal = ideal
        self.scale = scale
        self.primary = next((i for i in range(len(objs)) if i not in eps), 0)

    def value(self, f: np.ndarray) -> np.ndarray:
        g = (f - self.ideal) / self.scale
        return g[:, self.primary] if self.eps else g @ self.w

    def eps_margins(self, f: np.ndarray) -> np.ndarray:
        """(n, e) ≥ 0 where each ε-bound holds (normalised)."""
        cols = [(b - f[:, i]) / self.scale[i] for i, b in self.eps.items()]
        return np.column_stack(cols) if cols else np.zeros((f.shape[0], 0))

    def rank(self, f: np.ndarray, feasible: np.ndarray) -> np.ndarray:
        """value, with designs missing an ε-bound after all that meet them
        (ordered by how far they miss)."""
        v = self.value(f)
        if self.eps:
            miss = np.max(np.maximum(-self.eps_margins(f), 0.0), axis=1)
            v = np.where(miss > 0, 1e6 + miss, v)
        return np.where(feasible, v, np.inf)


class _Log:
    """Every design evaluated, in order, with its assessment."""

    def __init__(self, box, problem: Problem):
        self.box = box
        self.problem = problem
        self.parts: list[tuple[dict, dict, str]] = []
        self._cache: dict | None = None

    def add(self, columns, res, stage: str) -> dict[str, np.ndarray]:
        a = self.problem.assess(res, columns)
        self.parts.append((columns, {**res, **a}, stage))
        self._cache = None
        return a

    def _cat(self):
        if self._cache is None:
            cols = {k: np.concatenate([c[k] for c, _, _ in self.parts]) for k in self.box}
            res = {
                k: np.concatenate([r[k] for _, r, _ in self.parts])
                for k in (*METRIC_NAMES, "status", "f", "g", "feasible", "violation", "reason")
            }
            stage = np.concatenate([np.full(len(r["status"]), s) for _, r, s in self.parts])
            self._cache = {"cols": cols, "res": res, "stage": stage}
        return self._cache

    @property
    def x(self) -> np.ndarray:
        c = self._cat()["cols"]
        return np.column_stack([c[k] for k in self.box])

    @property
    def f(self) -> np.ndarray:
        return self._cat()["res"]["f"]

    @property
    def feasible(self) -> np.ndarray:
        return self._cat()["res"]["feasible"]

    def front(self) -> np.ndarray:
        f = np.where(self.feasible[:, None], self.f, np.nan)
        return non_dominated(f)

    def reasons(self) -> str:
        r = self._cat()["res"]["reason"]
        names, counts = np.unique(r[r != ""], return_counts=True)
        return ", ".join(f"{c} {k}" for k, c in zip(names, counts, strict=True))

    def dataset(self):
        c = self._cat()
        res = c["res"]
        ds = design_dataset("design", c["cols"], res)
        ds["feasible"] = ("design", res["feasible"], {"long_name": "feasible"})
        ds["violation"] = (
            "design",
            res["violation"],
            {"long_name": "largest relative constraint violation"},
        )
        ds["reason"] = ("design", res["reason"], {"long_name": "why the design is infeasible"})
        ds["stage"] = ("design", c["stage"].astype(str), {"long_name": "sample, de or local"})
        return ds


def _penalised(scalar: _Scalar, a: Mapping[str, np.ndarray]) -> np.ndarray:
    v = scalar.value(a["f"])
    miss = np.max(np.maximum(-scalar.eps_margins(a["f"]), 0.0), axis=1, initial=0.0)
    viol = np.maximum(np.where(np.isfinite(a["violation"]), a["violation"], 1e3), miss)
    return np.where(a["feasible"] & (miss == 0), v, _INFEASIBLE + np.minimum(viol, 1e3))


def _global(runner, log, scalar, box, maxiter, popsize, seed):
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


def _local(runner, log, scalar, box, x0):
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
