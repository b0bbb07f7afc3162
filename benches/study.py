"""Design studies at kernel speed (issue 10, part 3): a sweep of 10^6
designs into a Zarr store against simulate_batch on the same designs.

The grid: 6 parameters x 10 values around the paper's design (every point
feasible), the outer product in C order (l1 slowest, mu fastest):

    l1 = linspace(0.060, 0.070, 10)   crank [m]
    d  = linspace(0.150, 0.170, 10)   right stop [m]
    e  = linspace(0.065, 0.080, 10)   left stop [m]  (> L - 2 l1 = 0.06)
    k  = linspace(50, 200, 10)        spring stiffness [N/m]
    ms = linspace(0.3, 0.7, 10)       cylinder mass [kg]
    mu = linspace(0.05, 0.15, 10)     friction coefficient [-]

The run: the paper's DC motor (isl.DcMotor()), cylinder="spring", plastic
impacts, dt = 1e-4 s, threads = 2, with a running start so that a short run
is a whole revolution: the crank at theta0 = 5 rad (before every design's
theta4, 5.36 to 5.82 rad) turning at omega0 = 60 rad/s (near the motor's
running speed), t_end = 0.15 s (1500 RK4 steps a design): every design
completes one revolution, both impacts included, and every metric is
finite. (A start-up from rest completes no revolution in 0.1 s: 48 of the
56 metrics would be NaN, no impact would happen, and the store would hold
little but NaN.) ``--n N`` scales the grid down to round(N^(1/6)) values
per parameter (same ranges).

Each case runs in a fresh Python process (so that its peak memory is its
own), the cases interleaved over ``--repeat`` rounds (a, b, c, a, b, c, ...):

    batch     simulate_batch(Params(), flat columns of the grid, threads=2)
    store     sweep(grid, store=<tmp>/study.zarr, threads=2), progress bar on
              (stderr)
    memory    sweep(grid, threads=2), no store (the results in memory)
    dwell     isl.dwell_map on 4*10^6 random designs (outputs reused, out=)

A case reports its wall time (the one call, after a small warm-up call);
its CPU time, user + system of all its threads ("ratio_cpu_batch_store"
near 1 says that the sweep adds little work, even when other processes
share the cores and the wall times are noisy; "load_avg_1min" is the load
average before each case); and its memory, from /proc/self/status: VmRSS after the imports, the grid
columns and the warm-up ("rss_base"), and VmHWM, the peak resident set of
the process, read right after the call ("rss_peak"); "rss_added" = peak -
base is what the call itself needed. After the timing each case hashes the
bits of every metric and status in C order of the grid (blake2b), so that
"same_bits" says the sweep's numbers are simulate_batch's. Prints one JSON
line (best round of each case).

    python benches/study.py [--n 1000000] [--repeat 1] [--no-memory]
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
import warnings

import numpy as np

RANGES = {
    "l1": (0.060, 0.070),
    "d": (0.150, 0.170),
    "e": (0.065, 0.080),
    "k": (50.0, 200.0),
    "ms": (0.3, 0.7),
    "mu": (0.05, 0.15),
}
RUN = dict(t_end=0.15, dt=1e-4, theta0=5.0, omega0=60.0, cylinder="spring", impact="plastic")
THREADS = 2
DWELL_DESIGNS = 4_000_000


def values_per_param(n: int) -> int:
    return max(1, round(n ** (1 / len(RANGES))))


def make_grid(n: int) -> dict[str, np.ndarray]:
    m = values_per_param(n)
    return {k: np.linspace(lo, hi, m) for k, (lo, hi) in RANGES.items()}


def flat_columns(grid: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    mesh = np.meshgrid(*grid.values(), indexing="ij")
    return {k: np.ascontiguousarray(m.ravel()) for k, m in zip(grid, mesh, strict=True)}


def proc_status(key: str) -> int:
    """A /proc/self/status memory line (VmRSS, VmHWM) in bytes."""
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(key + ":"):
                return int(line.split()[1]) * 1024
    raise KeyError(key)


def cpu_seconds() -> float:
    """User + system CPU time of this process (all its threads) [s]."""
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def bits_hash(get) -> str:
    """blake2b of every metric's and status' bits, C order, in output order."""
    import islider_rs as isl

    h = hashlib.blake2b(digest_size=16)
    for m in [*isl.METRIC_NAMES, "status"]:
        h.update(np.ascontiguousarray(get(m)).tobytes())
    return h.hexdigest()


def run_case(case: str, n: int) -> dict:
    """One case, in this (fresh) process."""
    import islider_rs as isl

    base = isl.Params()
    drive = isl.DcMotor()
    out: dict = {"case": case}
    # a 0.05 s start-up is a transient on purpose (short); not a finding here
    warnings.simplefilter("ignore", isl.NotSettledWarning)
    if case == "dwell":
        rng = np.random.default_rng(0)
        m = DWELL_DESIGNS
        designs = {
            "l1": rng.uniform(0.055, 0.075, m),
            "d": rng.uniform(0.15, 0.17, m),
            "e": rng.uniform(0.06, 0.08, m),
        }
        res = isl.dwell_map(base, designs)
        times = []
        for _ in range(3):
            t0 = time.perf_counter()
            isl.dwell_map(base, designs, out=res)
            times.append(time.perf_counter() - t0)
        out["designs"] = m
        out["seconds"] = min(times)
        out["designs_per_s"] = m / min(times)
        return out

    grid = make_grid(n)
    n = int(np.prod([len(v) for v in grid.values()]))
    warm = {k: v[:2] for k, v in grid.items()}
    isl.sweep(warm, base, drive, progress=False, threads=THREADS, **RUN)  # imports, pools
    cols = flat_columns(grid) if case == "batch" else None
    tmp = tempfile.TemporaryDirectory(prefix="islider_study_")
    store = os.path.join(tmp.name, "study.zarr")
    out["rss_base"] = proc_status("VmRSS")
    out["load_before"] = os.getloadavg()[0]
    c0 = cpu_seconds()
    t0 = time.perf_counter()
    if case == "batch":
        res = isl.simulate_batch(base, cols, drive, threads=THREADS, invalid="nan", **RUN)
    elif case == "store":
        ds = isl.sweep(grid, base, drive, store=store, threads=THREADS, progress=True, **RUN)
    elif case == "memory":
        ds = isl.sweep(grid, base, drive, threads=THREADS, progress=False, **RUN)
    else:
        raise SystemExit(f"unknown case {case!r}")
    seconds = time.perf_counter() - t0
    out["cpu_seconds"] = cpu_seconds() - c0
    out["rss_peak"] = proc_status("VmHWM")
    out["rss_added"] = out["rss_peak"] - out["rss_base"]
    out["designs"] = n
    out["seconds"] = seconds
    out["designs_per_s"] = n / seconds
    if case == "batch":
        out["all_ok"] = bool((res["status"] == 0).all())
        out["bits"] = bits_hash(lambda m: res[m])
    else:
        out["all_ok"] = bool((ds["status"].values == 0).all())
        out["bits"] = bits_hash(lambda m: ds[m].values)
    if case == "store":
        out["store_bytes"] = sum(
            os.path.getsize(os.path.join(d, f)) for d, _, fs in os.walk(store) for f in fs
        )
        import zarr

        out["chunk_shape"] = list(zarr.open_group(store, mode="r")["done"].chunks)
    tmp.cleanup()
    return out


def child(case: str, n: int) -> dict:
    proc = subprocess.run(
        [sys.executable, os.path.abspath(__file__), "--case", case, "--n", str(n)],
        stdout=subprocess.PIPE,
        text=True,
        check=True,
    )
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--n", type=int, default=1_000_000, help="designs (about; 10^6)")
    ap.add_argument("--repeat", type=int, default=1, help="interleaved rounds")
    ap.add_argument("--no-memory", action="store_true", help="skip the sweep without a store")
    ap.add_argument("--case", help=argparse.SUPPRESS)  # one case, in a child process
    args = ap.parse_args()
    if args.case:
        print(json.dumps(run_case(args.case, args.n)))
        return

    import islider_rs as isl

    cases = ["batch", "store"] + ([] if args.no_memory else ["memory"])
    best: dict[str, dict] = {}
    rounds: dict[str, list] = {case: [] for case in cases}
    for _ in range(args.repeat):
        for case in cases:
            r = child(case, args.n)
            rounds[case].append([round(r["seconds"], 2), round(r["load_before"], 2)])
            if case not in best or r["seconds"] < best[case]["seconds"]:
                best[case] = r
    dwell = child("dwell", args.n)

    grid = make_grid(args.n)
    b, s = best["batch"], best["store"]
    out = {
        "designs": b["designs"],
        "grid": {k: [float(v[0]), float(v[-1]), len(v)] for k, v in grid.items()},
        "run": {**RUN, "drive": "DcMotor()", "threads": THREADS},
        "kernel": isl._core.KERNEL,
        "lanes": isl._core.LANES,
        "repeat": args.repeat,
        "batch_designs_per_s": b["designs_per_s"],
        "store_designs_per_s": s["designs_per_s"],
        "ratio_store_batch": s["designs_per_s"] / b["designs_per_s"],
        "batch_seconds": b["seconds"],
        "store_seconds": s["seconds"],
        "batch_cpu_seconds": b["cpu_seconds"],
        "store_cpu_seconds": s["cpu_seconds"],
        "ratio_cpu_batch_store": b["cpu_seconds"] / s["cpu_seconds"],
        "batch_rss_peak_mib": b["rss_peak"] / 2**20,
        "batch_rss_added_mib": b["rss_added"] / 2**20,
        "store_rss_peak_mib": s["rss_peak"] / 2**20,
        "store_rss_added_mib": s["rss_added"] / 2**20,
        "store_chunk_shape": s["chunk_shape"],
        "store_mib_on_disk": s["store_bytes"] / 2**20,
    }
    if "memory" in best:
        m = best["memory"]
        out["memory_designs_per_s"] = m["designs_per_s"]
        out["ratio_memory_batch"] = m["designs_per_s"] / b["designs_per_s"]
        out["memory_rss_peak_mib"] = m["rss_peak"] / 2**20
        out["memory_rss_added_mib"] = m["rss_added"] / 2**20
    out["load_avg_1min"] = [round(r["load_before"], 2) for r in best.values()]
    out["rounds_seconds_load"] = rounds  # every round: [seconds, load average before]
    out["all_ok"] = all(r["all_ok"] for r in best.values())
    out["same_bits"] = len({r["bits"] for r in best.values()}) == 1
    out["dwell_map_designs"] = dwell["designs"]
    out["dwell_map_designs_per_s"] = dwell["designs_per_s"]
    out["rss"] = "VmRSS after setup / VmHWM after the call, /proc/self/status, one process a case"
    out["cpu"] = os.cpu_count()
    print(json.dumps({k: (round(v, 4) if isinstance(v, float) else v) for k, v in out.items()}))


if __name__ == "__main__":
    main()
