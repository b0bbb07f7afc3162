"""The points of the linkage [m] at crank angles, from the core's
kinematics (or a run's own series): O, A, B, C, D, E and the stops, with
A = l1 (cos θ, sin θ), u = (cos φ, −sin φ) the unit vector from A to D,
B = A + l2 u, C = A + (l2 + x) u, D = (x_D, 0) (docs/model.md §1). The
coordinates every drawing and the animation use."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .._api import kinematics
from .._params import Params, params_or_default


@dataclass(frozen=True)
class LinkagePoints:
    """The points of the linkage [m], arrays of theta's shape (the 2-D
    points with a last axis of 2), and the values they come from."""

    theta: np.ndarray  # crank angle [rad]
    stage: np.ndarray  # 1, 2, 3
    x: np.ndarray  # cylinder length [m]
    phi: np.ndarray  # rod angle [rad]
    xd: np.ndarray  # slider position, from O [m]
    O: np.ndarray  # noqa: E741 - the frame pivot's name
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    E: np.ndarray  # the point x = l1 on the slide line, where d and e are measured from
    right_stop: np.ndarray  # D at the right stop, (l1 + d, 0)
    left_stop: np.ndarray  # D at the left stop, (l1 + e, 0)

    def at(self, i: Any) -> LinkagePoints:
        """The points of one sample (an index into the arrays)."""
        pick = {f: np.asarray(getattr(self, f))[i] for f in ("theta", "stage", "x", "phi", "xd")}
        pts = {f: np.asarray(getattr(self, f))[i] for f in ("A", "B", "C", "D")}
        return LinkagePoints(
            **pick, **pts, O=self.O, E=self.E, right_stop=self.right_stop, left_stop=self.left_stop
        )


def points_from_state(
    p: Params, theta: Any, x: Any, phi: Any, xd: Any, stage: Any
) -> LinkagePoints:
    """The linkage's points from (θ, x, φ, x_D, stage) as the core reports
    them (kinematics or a run's series); arrays broadcast together."""
    th, xx, ph, xdd, st = np.broadcast_arrays(
        *(np.asarray(v, dtype=float) for v in (theta, x, phi, xd, stage))
    )
    a = p.l1 * np.stack([np.cos(th), np.sin(th)], axis=-1)
    u = np.stack([np.cos(ph), -np.sin(ph)], axis=-1)
    return LinkagePoints(
        theta=th,
        stage=st.astype(int),
        x=xx,
        phi=ph,
        xd=xdd,
        O=np.zeros(2),
        A=a,
        B=a + p.l2 * u,
        C=a + (p.l2 + xx)[..., None] * u,
        D=np.stack([xdd, np.zeros_like(xdd)], axis=-1),
        E=np.array([p.l1, 0.0]),
        right_stop=np.array([p.l1 + p.d, 0.0]),
        left_stop=np.array([p.l1 + p.e, 0.0]),
    )


def mechanism_points(p: Params | None, theta: Any = 0.0) -> LinkagePoints:
    """The points :func:`mechanism` draws at crank angle(s) ``theta`` [rad],
    in metres, from :func:`islider_rs.kinematics` (DesignError for an
    infeasible design)."""
    p = params_or_default(p, "p")
    th = np.asarray(theta, dtype=float)
    k = kinematics(p, th)
    return points_from_state(p, th, k["x"], k["phi"], k["xd"], k["stage"])


def barrel(x_lo: float, x_hi: float) -> tuple[float, float]:
    """(barrel length from B, rod length from the piston to C) of the drawn
    cylinder whose length x = |BC| spans [x_lo, x_hi]: the piston, at
    x − rod from B, stays inside the barrel (5 % of it clear at each end)
    over the whole stroke. The barrel is at least 0.6 x_lo long and 1/0.85
    of the stroke (a stroke longer than about 0.8 x_lo has the barrel
    reach past C at the shortest x)."""
    stroke = x_hi - x_lo
    body = max(stroke / 0.85, 0.6 * x_lo)
    lo, hi = x_hi - 0.95 * body, x_lo - 0.05 * body  # the rods that keep the piston in
    return body, 0.5 * (lo + hi)
