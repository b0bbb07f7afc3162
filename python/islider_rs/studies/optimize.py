"""optimize(): multi-objective design on the batch engine — a space-filling
sample of a box of parameters run in chunks, the non-dominated feasible
designs under metric constraints and a motor's limits, and refinement of
the chosen design with ``scipy.optimize`` (SLSQP with gradients from one
batch call of central differences; optionally first
``differential_evolution(vectorized=True)``, each generation one batch)."""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from .._api import METRIC_NAMES
from .._diagnosis import diagnose
from .._drives import drive_or_default
from .._motor import MotorLimits
from .._options import RunOptions
from .._params import Params, params_or_default
from .._vocab import check_name
from ..store.layouts import FlatLayout
from ..sweeps.run import run_options
from .batch import Runner
from .pareto import Scalarisation, non_dominated, normaliser
from .problem import Problem, check_constraints, check_objectives
from .refine import global_search, local_search
from .results import OptimizeResult
from .sampling import check_bounds, check_count, space_filling
from .spec import study_attrs, study_spec

if TYPE_CHECKING:  # typing.Unpack is Python >= 3.11; the annotations are never evaluated
    from typing_extensions import Unpack

    from .._drives import Drive
    from .._options import RunOptionsKw

REFINE = ("local", "global", "none")


def optimize(
    objectives: Mapping[str, Any],
    bounds: Mapping[str, tuple[float, float]],
    constraints: Mapping[str, tuple[str, float]] | None = None,
    motor: MotorLimits | None = None,
    drive: Drive | None = None,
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
    **run: Unpack[RunOptionsKw],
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
        st = runner.open_store(store, "design", sample, attrs, spec)
    log = _Log(box, problem)
    log.add(sample, runner.run(sample, desc="optimize", store=st), "sample")

    # 2., 3. the front of the sample and the choice on it
    front = log.front()
    if not front.any():
        res = log.results()
        d = diagnose(res["status"], res["settled"], t_end=opts.t_end, until=opts.until)
        fix = (
            d.fix
            if d is not None
            else ("widen the bounds, relax the constraints or take more samples")
        )
        raise ValueError(f"none of the {n} designs is feasible ({log.reasons()}): {fix}")
    ideal, scale = normaliser(log.f[front])
    scalar = Scalarisation(objs, w, eps, ideal, scale)
    chosen = int(np.flatnonzero(front)[np.argmin(scalar.rank(log.f[front], log.feasible[front]))])

    # 4. refinement
    result = result_de = None
    if refine != "none":
        x0 = log.x[chosen]
        if refine == "global":
            x0, result_de = global_search(runner, log, scalar, box, maxiter, popsize, seed)
        result = local_search(runner, log, scalar, box, x0)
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

    def results(self) -> dict[str, np.ndarray]:
        """Every design's metrics, status and assessment, concatenated."""
        return self._cat()["res"]

    def reasons(self) -> str:
        r = self._cat()["res"]["reason"]
        names, counts = np.unique(r[r != ""], return_counts=True)
        return ", ".join(f"{c} {k}" for k, c in zip(names, counts, strict=True))

    def dataset(self):
        c = self._cat()
        res = c["res"]
        ds = FlatLayout("design", c["cols"]).dataset(res)
        ds["feasible"] = ("design", res["feasible"], {"long_name": "feasible"})
        ds["violation"] = (
            "design",
            res["violation"],
            {"long_name": "largest relative constraint violation"},
        )
        ds["reason"] = ("design", res["reason"], {"long_name": "why the design is infeasible"})
        ds["stage"] = ("design", c["stage"].astype(str), {"long_name": "sample, de or local"})
        return ds
