"""The commented example config of each design study (``islider
tolerance|sensitivity|optimize --example``): they run as they are, in
seconds; metric names and units from the vocabulary."""

from __future__ import annotations

import math

from .._vocab import METRICS


def _unit(unit: str) -> str:
    """A unit as the help and the examples write it, as it is typed (the
    display vocabulary's input_text)."""
    from ..display import input_text

    return input_text(unit)


def _m(name: str) -> str:
    return f"{METRICS[name].long_name} [{_unit(METRICS[name].unit)}]"


def example(kind: str) -> str:
    """The commented example config of a study ("tolerance",
    "sensitivity", "optimize"); it runs as is in seconds."""
    text = {"tolerance": _TOLERANCE, "sensitivity": _SENSITIVITY, "optimize": _OPTIMIZE}[kind]
    names = {m: _m(m) for m in METRICS}
    return text.format(inf=math.inf, **names)


_COMMON = """
[base]
# Params fields not studied (default: the paper's section 5 values), SI units.
k = 100.0

[drive]
kind = "dc"                  # "dc", "pm" or "constant_speed", and that drive's fields
vt = 60.0                    # armature voltage [V]

[options]
t_end = 4.0                  # [s]; with until = "settled", the time limit
dt = 2e-4                    # RK4 step [s] (or tol = 1e-7: steps from an accuracy target)
cylinder = "spring"          # "pneumatic", "spring" or "hooke"
until = "settled"            # "t_end" or "settled": the periodic motion's metrics
# threads = 2                # threads per batch call (default: all cores)
"""

_TOLERANCE = (
    """\
# An islider_rs tolerance study: `islider tolerance tolerance.toml`.
# Values in SI units, or with a unit: "0.1 mm", "20 ms", "4 s".
# Writes tolerance.zarr, *_summary.csv, *_variance_share.csv and charts.

[study]
n = 400                      # samples
dist = "normal"              # "normal" (a tolerance is ±sigmas standard deviations) or "uniform"
sigmas = 3.0
method = "mc"                # "mc" (numpy default_rng(seed)) or "sobol" (scipy.stats.qmc)
seed = 1

[tolerances]
# half-widths in the parameter's unit, or a share of the nominal value as "N%"
l1 = 0.05e-3
d = 0.1e-3
e = 0.1e-3
k = "5%"

[spec]
# [lo, hi] in the metric's unit; inf or -inf for an open side
dwell_right = [0.0200, 0.0205]   # {dwell_right}
dwell_left = [0.0275, inf]       # {dwell_left}
"""
    + _COMMON
    + """
[charts]
metrics = ["dwell_right", "dwell_left", "current_rms", "hit_speed_right"]
"""
)

_SENSITIVITY = (
    """\
# An islider_rs sensitivity study: `islider sensitivity sensitivity.toml`.
# Writes sensitivity.zarr, sensitivity_sensitivity.csv and a tornado chart per metric.

[study]
names = ["l1", "d", "e", "k", "ms", "m4", "mu"]   # Params fields
rel_step = 1e-4              # each step h = rel_step * |value|; D(h) and D(2h) give the error
# steps = {{ k = 0.5 }}        # or absolute steps [the parameter's unit]
"""
    + _COMMON
    + """
[charts]
metrics = ["dwell_right", "dwell_left", "current_rms"]
"""
)

_OPTIMIZE = (
    """\
# An islider_rs design optimisation: `islider optimize optimize.toml`.
# Writes optimize.zarr (the sample; the front and every evaluation), *_front.csv,
# *_best.csv and the front's chart.

[study]
n = 256                      # space-filling sample (the first n of a scrambled Sobol sequence)
seed = 1
sampler = "sobol"            # or "lhs"
refine = "local"             # "local" (SLSQP from the chosen design), "global" (first
                             # differential evolution, each generation one batch) or "none"

[objectives]
dwell_right = "max"          # {dwell_right}
current_rms = "min"          # {current_rms}
hit_speed_right = "min"      # {hit_speed_right}

[bounds]
d = [0.150, 0.170]
e = [0.065, 0.080]
k = [50.0, 200.0]
ms = [0.3, 0.7]
l1 = [0.060, 0.070]

[constraints]
current_peak = ["<=", 60.0]  # {current_peak}
dwell_left = [">=", 0.025]   # {dwell_left}

[motor]
# MotorLimits at the motor shaft; every utilisation (demand / limit) must be <= 1
torque_peak = 45.0
speed_max = 100.0

# [weights]                  # the weighted choice (default equal), on objectives normalised
# dwell_right = 2.0          # to the front's range
# [epsilon]                  # or an epsilon-constraint choice: these objectives at least this
# current_rms = 40.0         # good, the first other one optimised
"""
    + _COMMON
)
