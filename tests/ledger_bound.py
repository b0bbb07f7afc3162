"""The energy ledger of a run recomputed from its series, independently of
the core's own check, and the bound docs/reliability.md documents for it:
a run returned as valid closes its ledger within max(1e-8, 0.1 (ω_max dt)⁴)
of the energy that flowed (tests/test_ledger_check.py, tests/test_fuzz.py)."""

from __future__ import annotations

import numpy as np

import islider_rs as isl

# documented in docs/reliability.md ("When a run counts as valid")
LEDGER_K = 0.1
LEDGER_FLOOR = 1e-8


def relative_closure(r: isl.Result) -> float:
    """|E − E0 − (W_m − W_d − W_f − ΣΔE)| at the end over the energy that flowed."""
    e = r.energy
    energy = e["kinetic"] + e["potential"]
    wm, wd, wf, loss = (e[k][-1] for k in ("w_motor", "w_damping", "w_friction", "impact_loss"))
    losses = sum(abs(ev.energy_lost) for ev in r.events)
    flowed = abs(energy[0]) + abs(energy[-1]) + abs(wm) + abs(wd) + abs(wf) + losses
    closure = abs(energy[-1] - energy[0] - (wm - wd - wf - loss))
    return closure / flowed if flowed > 0 else closure


def bound(r: isl.Result) -> float:
    """The documented bound at the run's step and the fastest crank speed sampled."""
    a = float(np.abs(r.omega).max()) * r.metrics["dt"]
    return max(LEDGER_FLOOR, LEDGER_K * a**4)
