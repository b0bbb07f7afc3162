"""Steps from an accuracy target (docs/accuracy.md): the 2,000 canonical
designs (benches/canonical_designs.csv; DC start-up, t_end = 1 s,
cylinder="spring", impact="plastic", as benches/sweep.py) with tol = 1e-7
against the fixed dt = 1e-4 s, timed interleaved in one process on 2
threads; the error the tol run reaches against a fine fixed-step reference
(dt = 2.5e-5 s) on the same designs, and that of its grid-sampled peaks;
and SciPy's solve_ivp with events (tests/reference_model.py) on a few
designs at the loosest rtol that reaches the same accuracy. Prints one
JSON line.

    python benches/accuracy.py [--tol 1e-7] [--repeat 5] [--scipy-designs 3]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

import islider_rs as isl

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
RUN = dict(t_end=1.0, cylinder="spring", impact="plastic")
REF_DT = 2.5e-5
COVERED = [n for n, m in isl.METRICS.items() if m.accuracy == "events"]
PEAKS = [n for n, m in isl.METRICS.items() if m.accuracy == "grid" and not n.startswith("t_")]


def load(path: Path) -> dict[str, np.ndarray]:
    data = np.genfromtxt(path, delimiter=",", names=True)
    return {name: np.ascontiguousarray(data[name]) for name in data.dtype.names}


def rel_error(m, ref, names) -> np.ndarray:
    """Per design, max over `names` of |m − ref| / scale, the scale of
    docs/accuracy.md: the reference value, at least 1e-3 of the largest
    value of the same unit among `names`."""
    err = np.zeros(len(np.atleast_1d(ref[names[0]])))
    units: dict[str, list[str]] = {}
    for n in names:
        units.setdefault(isl.METRICS[n].unit, []).append(n)
    for group in units.values():
        vals = np.abs(np.vstack([np.atleast_1d(ref[n]) for n in group]))
        size = np.nan_to_num(np.nanmax(np.where(np.isnan(vals), -np.inf, vals), axis=0))
        for n in group:
            r, x = np.atleast_1d(ref[n]), np.atleast_1d(m[n])
            scale = np.fmax(np.abs(r), 1e-3 * size)
            with np.errstate(invalid="ignore", divide="ignore"):
                e = np.where(x == r, 0.0, np.abs(x - r) / scale)
            err = np.fmax(err, np.nan_to_num(e, nan=0.0))
    return err


def per_metric(m, ref, names) -> dict[str, float]:
    """max over designs of |m − ref| / |ref|, per metric (those not zero
    in most designs: regen_energy is, under the DC motor)."""
    out = {}
    for n in names:
        if not np.nanmedian(np.abs(ref[n])) > 0:
            continue
        with np.errstate(invalid="ignore", divide="ignore"):
            e = np.abs(m[n] - ref[n]) / np.abs(ref[n])
        e = e[np.isfinite(e)]
        if e.size:
            out[n] = float(e.max())
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--csv", type=Path, default=HERE / "canonical_designs.csv")
    ap.add_argument("--tol", type=float, default=1e-7)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--scipy-designs", type=int, default=3)
    args = ap.parse_args()
    designs = load(args.csv)
    n = len(next(iter(designs.values())))
    base, drive, tol = isl.Params(), isl.DcMotor(), args.tol

    def fixed():
        return isl.simulate_batch(base, designs, drive, dt=1e-4, threads=2, **RUN)

    def chosen():
        return isl.simulate_batch(base, designs, drive, tol=tol, threads=2, **RUN)

    chosen(), fixed()  # warm-up (pools, pages)
    t_fixed, t_tol = [], []
    for _ in range(args.repeat):  # interleaved, so that a noisy moment hits both
        for fn, ts in ((fixed, t_fixed), (chosen, t_tol)):
            t0 = time.perf_counter()
            res = fn()
            ts.append(time.perf_counter() - t0)
            if fn is fixed:
                res_fixed = res
            else:
                res_tol = res
    out: dict = {"designs": n, "tol": tol, "kernel": isl._core.KERNEL, "lanes": isl._core.LANES}
    out["seconds_dt_1e-4"] = min(t_fixed)
    out["seconds_tol"] = min(t_tol)
    out["designs_per_s_dt_1e-4"] = n / min(t_fixed)
    out["designs_per_s_tol"] = n / min(t_tol)
    out["speedup"] = min(t_fixed) / min(t_tol)
    out["speedup_median"] = float(np.median(t_fixed) / np.median(t_tol))
    out["all_ok"] = bool((res_tol["status"] == 0).all() and (res_fixed["status"] == 0).all())
    # the steps chosen
    pilot = res_tol["dt"].max()
    out["pilot_dt"] = float(pilot)
    out["share_at_pilot"] = float(np.mean(res_tol["dt"] == pilot))
    steps, counts = np.unique(
        np.round(RUN["t_end"] / res_tol["dt"]).astype(int), return_counts=True
    )
    out["steps_chosen"] = {int(s): int(c) for s, c in zip(steps, counts, strict=True)}

    # accuracy against the fine reference
    ref = isl.simulate_batch(base, designs, drive, dt=REF_DT, threads=2, **RUN)
    err = rel_error(res_tol, ref, COVERED)
    out["share_below_tol"] = float(np.mean(err <= tol))
    out["max_error_over_tol"] = float(err.max() / tol)
    out["median_error"] = float(np.median(err))
    big = err > 1e-12
    q = res_tol["error_estimate"][big] / err[big]
    out["estimate_over_true"] = [float(q.min()), float(np.median(q)), float(q.max())]
    out["max_error_dt_1e-4"] = float(rel_error(res_fixed, ref, COVERED).max())
    # the grid-sampled peaks at the chosen steps (not covered by tol), and at 1e-4
    out["peaks_max_rel_error_tol"] = per_metric(res_tol, ref, PEAKS)
    out["peaks_max_rel_error_dt_1e-4"] = per_metric(res_fixed, ref, PEAKS)

    # SciPy solve_ivp (DOP853, events), a few designs: the loosest rtol
    # (atol = rtol) whose covered metrics are within tol of its own
    # rtol = 1e-12 run, and its time per design
    sys.path.insert(0, str(ROOT / "tests"))
    import reference_model as sref

    k = args.scipy_designs
    ps = [
        base.replace(**{name: float(col[i]) for name, col in designs.items()}).to_dict()
        for i in range(k)
    ]

    def scipy_runs(rtol):
        t0 = time.perf_counter()
        ms = [
            sref.simulate_dc(p, RUN["t_end"], cylinder="spring", impact="plastic", grid_dt=1e-3,
                             rtol=rtol, atol=rtol)["metrics"]
            for p in ps
        ]  # fmt: skip
        return ms, (time.perf_counter() - t0) / k

    ref_ms, _ = scipy_runs(1e-12)
    stack = lambda ms: {c: np.array([m[c] for m in ms]) for c in COVERED}  # noqa: E731
    tried = {}
    for rtol in (1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11):
        ms, sec = scipy_runs(rtol)
        e = float(rel_error(stack(ms), stack(ref_ms), COVERED).max())
        tried[f"{rtol:g}"] = {"max_error": e, "seconds_per_design": sec}
        if e <= tol:
            out["scipy_rtol"] = rtol
            out["scipy_seconds_per_design"] = sec
            out["scipy_designs_per_s_1t"] = 1 / sec
            out["speedup_tol_vs_scipy"] = out["designs_per_s_tol"] / (1 / sec)
            break
    out["scipy_tried"] = tried
    out["cpu"] = os.cpu_count()
    out["load_average"] = os.getloadavg()[0]

    def short(v):
        if isinstance(v, float):
            return float(f"{v:.4g}")
        if isinstance(v, dict):
            return {a: short(b) for a, b in v.items()}
        if isinstance(v, list):
            return [short(b) for b in v]
        return v

    print(json.dumps({a: short(b) for a, b in out.items()}))


if __name__ == "__main__":
    main()
