"""Calls a type checker must reject: run options (and parameters) of the
wrong type or name. mypy checks this file with the package (pyproject.toml,
.ci/run); each ``# type: ignore[code]`` names the error mypy must report on
its line, and with ``warn_unused_ignores`` a call it accepted — or rejected
for another reason — fails the check. Never run: the calls are type
checked only."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import islider_rs as isl

if TYPE_CHECKING:
    from typing_extensions import assert_type


def rejected(p: isl.Params, drive: isl.DcMotor) -> None:
    isl.simulate(p, drive, 1.0, tol="1e-7")  # type: ignore[arg-type]
    isl.simulate(p, drive, 1.0, until=3)  # type: ignore[arg-type]
    isl.simulate(p, drive, 1.0, tole=1e-7)  # type: ignore[call-arg]
    isl.simulate(p, drive, "1.0")  # type: ignore[arg-type]
    isl.simulate_batch(p, {"d": [0.16]}, drive, 1.0, locate_events="yes")  # type: ignore[arg-type]
    isl.sweep({"d": [0.16]}, settle_tol="1e-9")  # type: ignore[arg-type]
    isl.design_for(0.3, 0.2, cylinder=1)  # type: ignore[arg-type]
    isl.design_for(0.3, 0.2, tol=None)  # type: ignore[arg-type]
    isl.tolerance(p, {"d": 1e-4}, theta0="0")  # type: ignore[arg-type]
    isl.sensitivity(p, ["d"], mechanism=0)  # type: ignore[arg-type]
    isl.optimize({"dwell_right": "max"}, {"d": (0.15, 0.17)}, t_end="2")  # type: ignore[arg-type]
    isl.RunOptions(t_end=1.0, theta0="0")  # type: ignore[arg-type]
    isl.RunOptions(t_end=1.0).replace(until=1)  # type: ignore[arg-type]
    isl.RunOptions()  # type: ignore[call-arg]
    isl.Params(l1="65 mm")  # type: ignore[arg-type]
    isl.Params(l11=0.065)  # type: ignore[call-arg]


def accepted(p: isl.Params, drive: isl.DcMotor) -> None:
    r = isl.simulate(p, drive, 1.0, tol=1e-7, until="settled", settle_tol=1e-9, theta0=0)
    isl.simulate_batch(p, {"d": [0.16]}, drive, dt=2e-4, cylinder="spring", tol=None)
    isl.sweep({"d": [0.16]}, drive=drive, t_end=None, options=isl.RunOptions(t_end=1.0))
    isl.design_for(0.3, 0.2, tol=1e-6, until="t_end")
    isl.tolerance(p, {"d": 1e-4}, t_end=1.0, dt=None)
    o = isl.RunOptions(t_end=1, locate_events=False).replace(tol=1e-7, t_end=None)
    assert_type(o.tol, float | None)
    assert_type(o.until, str)
    assert_type(r.options, dict[str, Any])
    assert_type(r.metrics["dwell_right"], float)
    assert_type(p.l1, float)
