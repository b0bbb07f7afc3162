"""The canonical sweep benchmark (issue 4): the 2,000 designs of
benches/canonical_designs.csv (see benches/README.md), DC startup, spring
model (paper law), plastic impacts, t_end = 1 s, dt = 1e-4 (2e7 RK4 steps),
on 1 and 2 threads; the analytic dwell map; and a straightforward SciPy solve_ivp
implementation of the same model (tests/reference_model.py) timed on a few
designs and extrapolated. Prints one JSON line.

    python benches/sweep.py [--csv PATH] [--scipy-designs 3] [--repeat 3]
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
DEFAULT_CSV = HERE / "canonical_designs.csv"


def load(path: Path) -> dict[str, np.ndarray]:
    data = np.genfromtxt(path, delimiter=",", names=True)
    return {name: np.ascontiguousarray(data[name]) for name in data.dtype.names}


def best_of(repeat: int, fn) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--csv", type=Path, default=DEFAULT_CSV)
    ap.add_argument("--scipy-designs", type=int, default=3)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()

    designs = load(args.csv)
    n = len(next(iter(designs.values())))
    base = isl.Params()
    drive = isl.DcMotor()
    kw = dict(t_end=1.0, dt=1e-4, cylinder="spring", impact="plastic")
    steps = n * round(kw["t_end"] / kw["dt"])

    isl.simulate_batch(base, {k: v[:16] for k, v in designs.items()}, drive, **kw)  # warm-up
    out = {"designs": n, "rk4_steps": steps, "kernel": isl._core.KERNEL, "lanes": isl._core.LANES}
    for threads in (1, 2):
        s = best_of(
            args.repeat, lambda t=threads: isl.simulate_batch(base, designs, drive, threads=t, **kw)
        )
        out[f"seconds_{threads}t"] = s
        out[f"designs_per_s_{threads}t"] = n / s
        out[f"rk4_steps_per_s_{threads}t"] = steps / s
        out[f"ns_per_step_per_core_{threads}t"] = s * threads / steps * 1e9
    out["speedup_2t"] = out["seconds_1t"] / out["seconds_2t"]
    res = isl.simulate_batch(base, designs, drive, threads=2, **kw)
    out["all_ok"] = bool((res["status"] == 0).all())

    # the analytic dwell map, 4 million designs (reusing its output arrays,
    # and allocating them anew each call: first-touch page faults cost ~half)
    rng = np.random.default_rng(0)
    m = 4_000_000
    grid = {
        "l1": rng.uniform(0.055, 0.075, m),
        "d": rng.uniform(0.15, 0.17, m),
        "e": rng.uniform(0.06, 0.08, m),
    }
    res = isl.dwell_map(base, grid)
    s = best_of(args.repeat, lambda: isl.dwell_map(base, grid, out=res))
    out["dwell_map_designs_per_s"] = m / s  # outputs preallocated (out=)
    s = best_of(args.repeat, lambda: isl.dwell_map(base, grid))
    out["dwell_map_designs_per_s_fresh_outputs"] = m / s

    # SciPy solve_ivp (DOP853, rtol = atol = 1e-12, events), a few designs
    sys.path.insert(0, str(ROOT / "tests"))
    import reference_model as ref

    k = args.scipy_designs
    if k > 0:  # --scipy-designs 0 skips the reference
        t0 = time.perf_counter()
        for i in range(k):
            p = base.replace(**{name: float(col[i]) for name, col in designs.items()}).to_dict()
            ref.simulate_dc(p, kw["t_end"], cylinder="spring", impact="plastic", grid_dt=kw["dt"])
        per_design = (time.perf_counter() - t0) / k
        out["scipy_seconds_per_design"] = per_design
        out["scipy_extrapolated_seconds_1t"] = per_design * n
        out["speedup_vs_scipy_2t"] = per_design * n / out["seconds_2t"]
    out["cpu"] = os.cpu_count()
    print(json.dumps({k: (round(v, 4) if isinstance(v, float) else v) for k, v in out.items()}))


if __name__ == "__main__":
    main()
