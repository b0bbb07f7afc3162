"""The objectives, constraints and motor limits of a design study, checked
as arguments and turned, for a batch's results, into minimised objective
vectors, constraint margins and a verdict per design (feasible, or the
first reason not: the core's rule, not settled, a constraint, a motor
limit)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from .._api import METRIC_NAMES
from .._motor import check_motor
from .._vocab import METRICS, RULES, check_name

SENSES = ("min", "max", "target")
UTILISATION = "utilisation_"  # the prefix of check_motor's columns
OPS = ("<=", ">=")


def check_objectives(objectives: Any) -> dict[str, tuple[str, float]]:
    """{metric: (sense, target)}: "min", "max", or ("target", value) —
    the squared distance to value, minimised."""
    if not isinstance(objectives, Mapping) or not objectives:
        raise TypeError(
            "objectives must be a non-empty mapping of metric -> 'min' | 'max' | ('target', value)"
        )
    out = {}
    for name, sense in objectives.items():
        name = check_name("metric", name, METRIC_NAMES, "objectives")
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
        name = check_name("metric", name, METRIC_NAMES, "constraints")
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
            used = check_motor({m: res[m] for m in METRIC_NAMES}, self.motor, gr=gr)
            for k, v in used.items():  # demand / limit: the margin 1 − that ≥ 0 passes
                if k.startswith(UTILISATION):
                    out.append(1.0 - np.asarray(v, dtype=float))
                    names.append(f"motor {k[len(UTILISATION) :]}")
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
