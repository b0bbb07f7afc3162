"""How much of a sweep's grid is feasible, before it runs: every design's
design-level rules checked by the core (nothing integrated), counted by the
rule each breaks. A grid with no feasible design is an error naming the rule
most of them break; one that is mostly infeasible is said once
(:class:`MostlyInfeasibleWarning`)."""

from __future__ import annotations

import warnings
from collections import Counter

import numpy as np

from .._core import DesignError
from .._vocab import RULES


class MostlyInfeasibleWarning(UserWarning):
    """Most designs of a sweep's grid are infeasible (their metrics are NaN)."""


def _rule_text(code: int) -> str:
    rule = RULES.get(code)
    if rule is None:
        return f"status {code}"
    return f"{rule.condition} ({rule.text})"


def check_counts(counts: Counter, total: int, names) -> None:
    """Raise or warn from the status counts of a grid (code -> designs;
    code 0 feasible). DesignError (param: the rule's parameter if it names
    one, else the first swept name) if no design is feasible."""
    bad = total - counts.get(0, 0)
    if total == 0 or bad == 0:
        return
    worst, n_worst = max(((c, n) for c, n in counts.items() if c != 0), key=lambda cn: cn[1])
    share = f"{n_worst} of the {total}" if n_worst < total else f"all {total}"
    if bad == total:
        rule = RULES.get(worst)
        param = rule.lhs if rule is not None and rule.lhs else list(names)[0]
        err = DesignError(
            f"no design of the sweep's grid is feasible: {share} break {_rule_text(worst)}; "
            "change the grid's ranges"
        )
        err.param, err.rule = param, worst
        raise err
    if bad > total / 2:
        warnings.warn(
            f"{bad} of the sweep's {total} designs are infeasible (NaN metrics, status > 0); "
            f"{share} break {_rule_text(worst)}",
            MostlyInfeasibleWarning,
            stacklevel=4,
        )


def count_status(status: np.ndarray, counts: Counter) -> None:
    """Add a block's status codes to ``counts``."""
    codes, n = np.unique(np.asarray(status, dtype=np.int64), return_counts=True)
    for c, k in zip(codes.tolist(), n.tolist(), strict=True):
        counts[c] += k
