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
the optimisation every design it evaluated, in the same order. The
optimisation also gets a "raw_same_batches" twin: simulate_batch on the
very batches the study made (the sample's chunks, each generation of
differential evolution, each SLSQP point with its neighbours), one call
each, in order; its ratio is the Python layer's share alone, while the
one-call ratio also carries the cost of small batches (a batch of 11
designs fills one 16-lane group: one of the two cores). Reported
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


class _BatchSizes:
    """Records the size of every simulate_batch call the studies make."""

    def __init__(self):
        # the chunk runner as the studies call it: by name (studies.batch) and
        # looked up at call time (sweeps.local, the stored sample's chunks)
        import islider_rs.studies.batch as sb
        import islider_rs.sweeps.chunk as sc

        self.modules, self.sizes, inner = (sb, sc), [], sc.run_chunk
        self.inner = inner

        def recording(params, names, columns, *a, **kw):
            self.sizes.append(len(columns[0]))
            return inner(params, names, columns, *a, **kw)

        for m in self.modules:
            m.run_chunk = recording

    def close(self):
        for m in self.modules:
            m.run_chunk = self.inner


def _raw_batches(columns, sizes):
    at = 0
    for n in sizes:
        _raw({k: v[at : at + n] for k, v in columns.items()})
        at += n


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=100_000, help="tolerance samples")
    ap.add_argument("--n-opt", type=int, default=16_384, help="optimisation samples")
    ap.add_argument("--maxiter", type=int, default=20, help="differential-evolution generations")
    ap.add_argument("--repeat", type=int, default=1, help="rounds (best kept)")
    args = ap.parse_args()
    warnings.simplefilter("ignore", isl.NotSettledWarning)
    tmp = tempfile.mkdtemp(prefix="islider-exploration-")
    # warm-up: the pool, the imports (xarray, zarr, scipy.stats and
    # scipy.optimize: about 2 s the first study of a process pays once)
    import scipy.optimize
    import scipy.stats  # noqa: F401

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

        rec = _BatchSizes()
        opt, wall, cpu, load = _timed(
            lambda r=r: isl.optimize(
                OBJECTIVES, BOUNDS, CONSTRAINTS, motor=MOTOR, drive=isl.DcMotor(),
                n=args.n_opt, seed=1, refine="global", maxiter=args.maxiter, popsize=16,
                threads=THREADS, store=os.path.join(tmp, f"opt{r}.zarr"), **RUN,
            )
        )  # fmt: skip
        rec.close()
        ev = opt.evaluations
        n_ev = ev.sizes["design"]
        columns = {k: ev[k].values for k in BOUNDS}
        _, w_raw, c_raw, l_raw = _timed(lambda columns=columns: _raw(columns))
        keep("optimize_raw", n_ev, w_raw, c_raw, l_raw)
        assert sum(rec.sizes) == n_ev, (sum(rec.sizes), n_ev)
        _, w_raw, c_raw, l_raw = _timed(
            lambda columns=columns, sizes=rec.sizes: _raw_batches(columns, sizes)
        )
        keep("optimize_raw_same_batches", n_ev, w_raw, c_raw, l_raw)
        n_batches = len(rec.sizes)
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
    for study, raw_name in (
        ("tolerance", "tolerance_raw"),
        ("optimize", "optimize_raw"),
        ("optimize_same_batches", "optimize_raw_same_batches"),
    ):
        raw, st = best[raw_name], best[study.replace("_same_batches", "") + "_study"]
        out[f"{study}_ratio"] = round(raw[1] / st[1], 3)  # designs/s study / raw
        out[f"{study}_ratio_cpu"] = round(raw[2] / st[2], 3)
    out["optimize_batches"] = n_batches
    out["tolerance_yield"] = yield_fraction
    out["optimize_evaluations"] = stages
    out["optimize_front"] = front
    print(json.dumps(out))


if __name__ == "__main__":
    main()
