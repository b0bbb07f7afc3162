"""Deprecated shim: the long names now come from the core's tables
(:mod:`islider_rs._vocab`). Kept only until every module reads _vocab."""

from ._vocab import METRICS, PARAMS

PARAM_LONG_NAMES: dict[str, str] = {n: f.long_name for n, f in PARAMS.items()}
METRIC_LONG_NAMES: dict[str, str] = {n: m.long_name for n, m in METRICS.items()}
