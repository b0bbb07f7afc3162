"""Writes golden_metrics.npz: the metrics of random feasible designs under
every drive, cylinder model, impact law and mechanism, as computed by the
code at commit e817d99 (before the restructure). tests/test_golden.py checks
that every later version gives the same bits. Run from the repository root:
``python tests/data/make_golden.py`` (only to re-baseline deliberately)."""

from __future__ import annotations

import pathlib
import sys

import numpy as np

import islider_rs as isl

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))
from conftest import random_designs  # noqa: E402

DRIVES = {
    "constant_speed": isl.ConstantSpeed(omega=25.0),
    "dc": isl.DcMotor(),
    "pm_iq": isl.PmServo(iq=30.0),
    "pm_pi": isl.PmServo(speed_ref=40.0, kp=2.0, ki=20.0, iq_max=40.0),
}
N = 120
T_END = 0.5
DT = 2e-4


def main() -> None:
    designs = random_designs(N, seed=2026)
    cols = {f: np.array([getattr(p, f) for p in designs]) for f in isl.FIELDS}
    out: dict[str, np.ndarray] = {f"design.{f}": c for f, c in cols.items()}
    base = isl.Params()
    for dname, drive in DRIVES.items():
        for cyl in ("pneumatic", "spring", "hooke"):
            for imp in ("plastic", "continuous"):
                for mech in ("intermittent", "conventional"):
                    if mech == "conventional" and imp == "continuous":
                        continue  # no stage changes: the impact law is unused
                    m = isl.simulate_batch(
                        base,
                        cols,
                        drive,
                        T_END,
                        dt=DT,
                        cylinder=cyl,
                        impact=imp,
                        mechanism=mech,
                        threads=2,
                    )
                    assert (m["status"] == 0).all()
                    key = f"{dname}/{cyl}/{imp}/{mech}"
                    for name in isl.METRIC_NAMES:
                        out[f"{key}.{name}"] = m[name]
    # full time series of single runs (theta0, omega0, stepping across)
    runs = {
        "dc_start": dict(drive=isl.DcMotor(), t_end=0.6, cylinder="spring"),
        "pm_theta0": dict(drive=isl.PmServo(iq=25.0), t_end=0.4, theta0=1.0, omega0=5.0),
        "cs_stepped": dict(drive=isl.ConstantSpeed(10.0), t_end=0.7, locate_events=False),
    }
    for rname, kw in runs.items():
        r = isl.simulate(designs[3], **kw)
        for ch in isl.SERIES:
            out[f"series.{rname}.{ch}"] = getattr(r, ch)
        for k, v in r.events.to_dict().items():
            out[f"events.{rname}.{k}"] = v
        out[f"closure.{rname}"] = np.array(r.closure)
    theta = np.linspace(-1.0, 7.5, 2001)
    for i in (0, 1, 2):
        for mech in ("intermittent", "conventional"):
            for k, v in isl.kinematics(designs[i], theta, mechanism=mech).items():
                out[f"kin.{i}.{mech}.{k}"] = v
    dm = isl.dwell_map(base, {"d": np.linspace(0.1, 0.2, 301), "e": np.linspace(0.03, 0.12, 301)})
    for k, v in dm.items():
        out[f"dwell_map.{k}"] = v
    path = pathlib.Path(__file__).with_name("golden_metrics.npz")
    np.savez_compressed(path, **out)
    print(f"wrote {path} ({len(out)} arrays)")


if __name__ == "__main__":
    main()
