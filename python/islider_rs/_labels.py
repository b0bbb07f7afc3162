"""Readable names of the Params fields and the metrics, for labels, chart
axes and store attributes (one place for both)."""

#: What each Params field is (for labels and attrs).
PARAM_LONG_NAMES: dict[str, str] = {
    "l1": "crank OA length",
    "l2": "rod AB length",
    "l3": "rod CD length",
    "ls": "cylinder free length",
    "d": "right stop",
    "e": "left stop",
    "m1": "crank mass",
    "m2": "rod AB mass",
    "m3": "rod CD mass",
    "m4": "slider mass",
    "ms": "cylinder mass",
    "g": "gravity",
    "mu": "slider friction coefficient",
    "k": "cylinder spring stiffness",
    "gr": "gear ratio",
}

#: What each metric is (without the _avg suffix).
METRIC_LONG_NAMES: dict[str, str] = {
    "dwell_right": "dwell time at the right stop",
    "dwell_left": "dwell time at the left stop",
    "period": "cycle period",
    "omega_mean": "mean crank speed",
    "omega_fluctuation": "crank speed fluctuation (max-min)/mean",
    "torque_peak": "peak drive torque",
    "torque_rms": "RMS drive torque",
    "current_peak": "peak motor current",
    "current_rms": "RMS motor current",
    "accel_peak": "peak slider acceleration",
    "x_min": "minimum cylinder length",
    "x_max": "maximum cylinder length",
    "impact_loss": "energy lost at impacts per revolution",
    "revolutions": "complete revolutions",
}
