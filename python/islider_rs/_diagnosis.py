"""What went wrong across the designs of a batch, a sweep or a study, and
the fix: every design refused by one rule (the core's rule, with the fix
its table gives), none completing a revolution, none settled by the time
limit. A study that ends without a result says why in one sentence instead
of a 0 % yield or NaN everywhere.

The rules, their texts and fixes are the core's (``isl.RULES``); this
module only counts status codes and the ``settled`` flag and picks the
sentence. The warnings a run, a batch or a study gives live here too.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ._errors import rule_code
from ._vocab import RULES

__all__ = [
    "Diagnosis",
    "NoResultWarning",
    "NoRevolutionWarning",
    "NotSettledWarning",
    "StageModelWarning",
    "batch_warnings",
    "diagnose",
    "reasons_text",
    "status_counts",
]


class NotSettledWarning(UserWarning):
    """A run asked to stop once settled reached its time limit first."""


class NoRevolutionWarning(UserWarning):
    """A run ended before the crank completed a revolution: the metrics of a
    revolution are NaN (in a batch, status ``no_revolution``)."""


class StageModelWarning(UserWarning):
    """A run with ``loads=True`` whose staged model does not hold
    (``stage_model_holds`` is 0, docs/model.md §10): a stop would have to
    pull on the slider while it dwells, or the pressure cylinder could not
    hold its free length in the free slide, so the run's dwell times are
    not the mechanism's."""


class NoResultWarning(UserWarning):
    """No design of a batch or a study gave a result: every one broke a
    rule (the message names it and the fix)."""


#: The status code of a run that completed no revolution (the core's rule).
NO_REVOLUTION = rule_code("no_revolution")


@dataclass(frozen=True)
class Diagnosis:
    """What went wrong across the designs (``what``), what to change
    (``fix``) and the warning class that says it."""

    what: str
    fix: str
    category: type[Warning]

    @property
    def message(self) -> str:
        return f"{self.what}: {self.fix}"


def status_counts(status: np.ndarray) -> dict[int, int]:
    """{status code: designs}, most frequent first (0 included)."""
    codes, n = np.unique(np.asarray(status, dtype=np.int64).ravel(), return_counts=True)
    order = np.argsort(-n, kind="stable")
    return {int(codes[i]): int(n[i]) for i in order}


def _name(code: int) -> str:
    rule = RULES.get(code)
    return rule.name if rule is not None else f"status {code}"


def reasons_text(counts: Mapping[int, int]) -> str:
    """'12 no_revolution, 4 right_stop_unreached' (the codes other than 0)."""
    return ", ".join(f"{n} {_name(c)}" for c, n in counts.items() if c != 0)


def _t(t_end: float) -> str:
    return f"t_end={t_end:g} s"


def diagnose(
    status: np.ndarray,
    settled: np.ndarray | None = None,
    *,
    t_end: float,
    until: str,
    what: str = "designs",
) -> Diagnosis | None:
    """Why no design of ``status`` (and ``settled``, per design) gave a
    usable result, and the fix; None if some did (or there are none).

    Every design refused by rules: the rule most of them break, its
    condition and the core's fix (none completing a revolution: raise
    t_end). With until="settled", none of those that ran settled: raise
    t_end (a suggestion twice as long)."""
    status = np.asarray(status).ravel()
    n = status.size
    if n == 0:
        return None
    ok = status == 0
    if not ok.any():
        counts = status_counts(status)
        worst = next(iter(counts))
        rule = RULES.get(worst)
        if worst == NO_REVOLUTION:
            head = (
                f"none of the {n} {what} completed a revolution by {_t(t_end)}"
                if counts[worst] == n
                else f"none of the {n} {what} gave a result ({reasons_text(counts)}); "
                f"{counts[worst]} completed no revolution by {_t(t_end)}"
            )
            fix = rule.fix if rule is not None else "raise t_end"
            return Diagnosis(head, fix, NoRevolutionWarning)
        share = f"all {n}" if counts[worst] == n else f"{counts[worst]} of the {n}"
        if rule is None:
            return Diagnosis(
                f"none of the {n} {what} gave a result: {share} have status {worst}",
                "see isl.RULES",
                NoResultWarning,
            )
        others = "" if counts[worst] == n else f" ({reasons_text(counts)})"
        return Diagnosis(
            f"none of the {n} {what} gave a result{others}: {share} break rule "
            f"{rule.name} ({rule.condition}: {rule.text})",
            rule.fix,
            NoResultWarning,
        )
    if until == "settled" and settled is not None:
        s = np.asarray(settled).ravel()
        if not (s[ok] == 1.0).any():
            ran = int(np.count_nonzero(ok))
            of = f"none of the {n} {what}" if ran == n else f"none of the {ran} {what} that ran"
            return Diagnosis(
                f"{of} settled by {_t(t_end)}",
                f"raise t_end above {t_end:g} s (e.g. to {2 * t_end:g} s: until='settled' "
                "stops each run once it settles)",
                NotSettledWarning,
            )
    return None


def batch_warnings(
    status: np.ndarray, settled: np.ndarray, *, t_end: float, until: str
) -> list[tuple[str, type[Warning]]]:
    """The warnings a batch's results call for, as (message, category): with
    until="settled", how many of the designs that ran to a result did not
    settle. (A batch says the rest in ``status``: a rule broken, or
    no_revolution; the studies and the sweep diagnose across it.)"""
    out: list[tuple[str, type[Warning]]] = []
    if until == "settled":
        ok = np.asarray(status).ravel() == 0
        unsettled = int(np.count_nonzero(ok & (np.asarray(settled).ravel() != 1.0)))
        if unsettled:
            out.append(
                (
                    f"{unsettled} of {int(np.count_nonzero(ok))} designs did not settle "
                    f"by t_end={t_end:g} s: out['settled'] is 0 there and their metrics "
                    "are the last revolution's; give a longer t_end",
                    NotSettledWarning,
                )
            )
    return out
