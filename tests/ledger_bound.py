"""The energy ledger of a run recomputed from its series, independently of
the core's own check, and the bound docs/reliability.md documents for it:
a run returned as valid closes its ledger within max(1e-8, 0.1 (ω dt)⁴) of
the energy that flowed, ω the faster of the drive's top speed and the
fastest speed reached (tests/test_ledger_check.py, tests/test_fuzz.py)."""

from __future__ import annotations

import math

import numpy as np

import islider_rs as isl

# documented in docs/reliability.md ("When a run counts as valid")
LEDGER_K = 0.1
LEDGER_FLOOR = 1e-8


def relative_closure(r: isl.Result) -> float:
    """|E − E0 − (W_net − ΣΔE)| at the end over the energy that flowed,
    S = |E0| + |E| + |W_net| + Σ|ΔE| + τ_peak |θ − θ0| (W_net = W_motor −
    W_damping − W_friction; τ_peak over the samples)."""
    e = r.energy
    energy = e["kinetic"] + e["potential"]
    w_net = e["w_motor"][-1] - e["w_damping"][-1] - e["w_friction"][-1]
    loss = e["impact_loss"][-1]
    losses = sum(abs(ev.energy_lost) for ev in r.events)
    drive_work = float(np.abs(r.torque).max()) * abs(r.theta[-1] - r.theta[0])
    flowed = abs(energy[0]) + abs(energy[-1]) + abs(w_net) + losses + drive_work
    closure = abs(energy[-1] - energy[0] - (w_net - loss))
    return closure / flowed if flowed > 0 else closure


def top_speed(drive, gr: float) -> float:
    """The drive's top crank speed the step rule assumes [rad/s]
    (docs/reliability.md): the imposed speed, a DC motor's no-load speed,
    a PM servo's kt iq / (gr bm) at constant current, twice speed_ref."""
    if isinstance(drive, isl.ConstantSpeed):
        return abs(drive.omega)
    if isinstance(drive, isl.DcMotor):
        resist = abs(drive.kb * gr) + (drive.ra * gr * drive.bm / abs(drive.kt) if drive.kt else 0)
        return abs(drive.vt) / resist if resist > 0 else math.inf
    if drive.speed_ref is not None:
        return 2 * abs(drive.speed_ref)
    return abs(drive.kt * drive.iq) / (gr * drive.bm) if drive.bm > 0 else math.inf


def bound(r: isl.Result, drive=None, gr: float = 1.0) -> float:
    """The documented bound at the run's step, for the faster of the drive's
    top speed and the fastest crank speed sampled (drive None: the speed
    sampled alone, a tighter bound)."""
    w = float(np.abs(r.omega).max())
    top = 0.0 if drive is None else top_speed(drive, gr)
    a = (max(w, top) if math.isfinite(top) else w) * r.metrics["dt"]
    return max(LEDGER_FLOOR, LEDGER_K * a**4)
