"""What the paper (Fung, Chiang & Chen 2009, section 5) states, and the
conditions of its section 5 that the reproduction uses."""

from __future__ import annotations

from typing import TypedDict


class Paper(TypedDict):
    """What the paper states: its critical angles [deg] and numbers [SI]."""

    theta_deg: tuple[float, float, float, float]
    dwell_right: float
    dwell_left: float
    x_min: float
    x_max: float
    omega_mean: float
    t_mean: float
    current_peak: float
    current_axis: float


# What the paper states (section 5). The peak current is read from Fig. 6b only.
PAPER: Paper = {
    "theta_deg": (39.9, 124.5, 235.5, 320.1),  # rounded to 0.1 deg
    "dwell_right": 0.346,  # s, at 4 rad/s
    "dwell_left": 0.482,  # s
    "x_min": 0.055,  # m
    "x_max": 0.095,  # m
    "omega_mean": 70.0,  # rad/s, "reaches its averaged speed 70 rad/s after 0.8 s"
    "t_mean": 0.8,  # s
    "current_peak": 80.0,  # A, read from Fig. 6b (no number in the text)
    "current_axis": 100.0,  # A, the top of Fig. 6b's axis
}
THETA_ROUNDING = 0.1  # deg: the paper's angles are rounded to this

OMEGA = 4.0  # rad/s, section 5.1
VT = 60.0  # V, section 5.2
T_DC = 1.4  # s, the span of Fig. 6
T_AVG = 0.8  # s, the speed is averaged over [T_AVG, T_DC]
SETTLE_BAND = 0.02  # the one-revolution mean speed stays within ±2 % of it
