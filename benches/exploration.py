"""Design exploration at kernel speed (issue 11): a tolerance study and a
3-objective optimisation, each beside one raw simulate_batch call on the
same designs, measured in the same run.

tolerance  isl.tolerance of the paper's design under the paper's DC motor
           from rest (cylinder="spring", until="settled", t_end = 4 s as the
           time limit, dt = 2e-4 s: the settled metrics), tolerances
           l1 ±0.05 mm, d ±0.1 mm, e ±0.1 mm, k ±5 %, ms ±5 % (normal,
           ±3σ), spec dwell_right 20.0–20.5 ms and dwell_left ≥ 27.5 ms,
           ``--n`` samples (default 100,000) into a Zarr store in a
           temporary directory, progress bar on (stderr).
optimize   isl.optimize of dwell_right (max), current_rms (min),
           hit_speed_right (min) over d, e, k, ms, l1 (the boxes below),
           with current_peak <= 60 A, dwell_left >= 25 ms and
           MotorLimits(torque_peak=45, speed_max=100), the same run
           options, ``--n-opt`` Sobol samples (default 16,384) into a
           store, then refine="global": differential_evolution
           (vectorized, each generation one batch of popsize·5 = 80
           designs, ``--maxiter`` generations) and SLSQP.

Each study's "raw" twin is simulate_batch(Params(), the same design
columns, threads=2) in one call: for the tolerance study its samples, for
the optimisation every design it evaluated, in the same order. Reported
per case: wall time [s], designs/s, CPU time (user + system, all threads)
and the ratio study/raw of designs/s; the cases alternate raw, study (best
of ``--repeat`` rounds). One JSON line at the end; the load average before
each case says how busy the machine was.

    python benches/exploration.py [--n 100000] [--n-opt 16384] [--maxiter 20] [--repeat 1]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import sys
import tempfile
import time
import warnings

import islider_rs as isl

RUN = dict(t_end=4.0, dt=2e-4, cylinder="spring", until="settled")
THREADS = 2
TOLERANCES = {"l1": 0.05e-3, "d": 0.1e-3, "e": 0.1e-3, "k": "5%", "ms": "5%"}
SPEC = {"dwell_right": (0.0200, 0.0205), "dwell_left": (0.0275, None)}
BOUNDS = {
    "d": (0.150, 0.170),
    "e": (0.065, 0.080),
    "k": (50.0, 200.0),
    "ms": (0.3, 0.7),
    "l1": (0.060, 0.070),
}
OBJECTIVES = {"dwell_right": "max", "current_rms": "min", "hit_speed_right": "min"}
CONSTRAINTS = {"current_peak": ("<=", 60.0), "dwell_left": (">=", 0.025)}
MOTOR = isl.MotorLimits(torque_peak=45.0, speed_max=100.0)


def _cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def _timed(fn):
    load = os.getloadavg()[0]
    c0, t0 = _cpu(), time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0, _cpu() - c0, load


def _raw(columns):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", isl.NotSettledWarning)
        return isl.simulate_batch(
            isl.Params(), columns, isl.DcMotor(), threads=THREADS, invalid="nan", **RUN
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=100_000, help="tolerance samples")
    ap.add_argument("--n-opt", type=int, default=16_384, help="optimisation samples")
    ap.add_argument("--maxiter", type=int, default=20, help="differential-evolution generations")
    ap.add_argument("--repeat", type=int, default=1, help="rounds (best kept)")
    args = ap.parse_args()
    warnings.simplefilter("ignore", isl.NotSettledWarning)
    tmp = tempfile.mkdtemp(prefix="islider-exploration-")
    # warm-up: the pool, the imports (xarray, zarr, scipy)
    isl.tolerance(isl.Params(), {"d": 1e-4}, n=32, progress=False, drive=isl.DcMotor(), **RUN)

    best: dict[str, tuple] = {}

    def keep(name, n, wall, cpu, load):
        if name not in best or wall < best[name][1]:
            best[name] = (n, wall, cpu, load)
        print(f"{name}: {n} designs, {wall:.2f} s, {n / wall:,.0f} designs/s, "
              f"CPU {cpu:.1f} s, load {load:.1f}", file=sys.stderr)  # fmt: skip

    for r in range(args.repeat):
        res, wall, cpu, load = _timed(
            lambda r=r: isl.tolerance(
                isl.Params(), TOLERANCES, n=args.n, seed=1, spec=SPEC, drive=isl.DcMotor(),
                threads=THREADS, store=os.path.join(tmp, f"tol{r}.zarr"), **RUN,
            )
        )  # fmt: skip
        columns = {k: res.samples[k].values for k in TOLERANCES}
        _, w_raw, c_raw, l_raw = _timed(lambda columns=columns: _raw(columns))
        keep("tolerance_raw", args.n, w_raw, c_raw, l_raw)
        keep("tolerance_study", args.n, wall, cpu, load)
        yield_fraction = res.yield_fraction

        opt, wall, cpu, load = _timed(
            lambda r=r: isl.optimize(
                OBJECTIVES, BOUNDS, CONSTRAINTS, motor=MOTOR, drive=isl.DcMotor(),
                n=args.n_opt, seed=1, refine="global", maxiter=args.maxiter, popsize=16,
                threads=THREADS, store=os.path.join(tmp, f"opt{r}.zarr"), **RUN,
            )
        )  # fmt: skip
        ev = opt.evaluations
        n_ev = ev.sizes["design"]
        columns = {k: ev[k].values for k in BOUNDS}
        _, w_raw, c_raw, l_raw = _timed(lambda columns=columns: _raw(columns))
        keep("optimize_raw", n_ev, w_raw, c_raw, l_raw)
        keep("optimize_study", n_ev, wall, cpu, load)
        stages = {s: int((ev["stage"].values == s).sum()) for s in ("sample", "de", "local")}
        front = opt.front.sizes["design"]

    out: dict[str, object] = {"threads": THREADS, "cpus": os.cpu_count()}
    for name, (n, wall, cpu, load) in best.items():
        out[f"{name}_designs"] = n
        out[f"{name}_wall_s"] = round(wall, 3)
        out[f"{name}_designs_per_s"] = round(n / wall, 1)
        out[f"{name}_cpu_s"] = round(cpu, 2)
        out[f"{name}_load_avg_1min"] = round(load, 2)
    for study in ("tolerance", "optimize"):
        raw, st = best[f"{study}_raw"], best[f"{study}_study"]
        out[f"{study}_ratio"] = round(raw[1] / st[1], 3)  # designs/s study / raw
        out[f"{study}_ratio_cpu"] = round(raw[2] / st[2], 3)
    out["tolerance_yield"] = yield_fraction
    out["optimize_evaluations"] = stages
    out["optimize_front"] = front
    print(json.dumps(out))


if __name__ == "__main__":
    main()
