"""Observed order of convergence of fixed-step RK4 on the DC startup
(t_end = 1 s, spring model, plastic impacts), with stage changes located
(the default) and stepped across (locate_events=False, the stage switched at
the end of the step that crossed it). Errors of θ(t_end) and of the event
times against a run at dt = 1.5625e-6 s. Prints a table and one JSON line.

    python benches/convergence.py
"""

from __future__ import annotations

import json

import numpy as np

import islider_rs as isl

DTS = [4e-4, 2e-4, 1e-4, 5e-5, 2.5e-5]
REF_DT = 1.5625e-6


def run(dt: float, locate: bool):
    return isl.simulate(isl.Params(), isl.DcMotor(), 1.0, dt=dt, cylinder="spring",
                        locate_events=locate)  # fmt: skip


def orders(errors: list[float]) -> list[float]:
    return [float(np.log2(a / b)) for a, b in zip(errors[:-1], errors[1:], strict=True)]


def main() -> None:
    ref = run(REF_DT, True)
    out = {}
    for locate in (True, False):
        th_err, ev_err = [], []
        for dt in DTS:
            r = run(dt, locate)
            th_err.append(abs(r.theta[-1] - ref.theta[-1]))
            n = min(len(r.events), len(ref.events))
            ev_err.append(float(np.abs(r.events.t[:n] - ref.events.t[:n]).max()))
        key = "located" if locate else "stepped_across"
        out[key] = {
            "dt": DTS,
            "theta_error": th_err,
            "event_time_error": ev_err,
            "theta_order": orders(th_err),
            "event_order": orders(ev_err),
        }
        print(f"events {key}:")
        print("      dt     |θ(1 s) error|   order   max |event t error|   order")
        for i, dt in enumerate(DTS):
            o1 = f"{out[key]['theta_order'][i - 1]:6.2f}" if i else "      "
            o2 = f"{out[key]['event_order'][i - 1]:6.2f}" if i else "      "
            print(f"  {dt:9.2e}   {th_err[i]:12.3e}   {o1}     {ev_err[i]:12.3e}      {o2}")
    print(json.dumps(out))


if __name__ == "__main__":
    main()
