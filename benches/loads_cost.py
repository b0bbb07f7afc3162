"""What the load metrics cost a batch: the canonical sweep (the 2,000
designs of benches/canonical_designs.csv, DC start-up, spring model,
plastic impacts, t_end = 1 s, dt = 1e-4) with loads=False (the default:
the SIMD kernel, load metrics NaN) and loads=True (each design on the
scalar path, every node's loads taken in), on 2 threads, interleaved
``--repeat`` times in one process, the order alternated; prints one JSON
line with the best and median wall time of each and the ratio of medians;
then the loads' own cost on the scalar path alone (the first
``--small-designs`` designs in batches smaller than half the SIMD width,
which run on the scalar path with or without loads, 1 thread).

    python benches/loads_cost.py [--repeat 3] [--designs 2000] [--small-designs 280]
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np
from sweep import DEFAULT_CSV, load

import islider_rs as isl


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--designs", type=int, default=2000)
    ap.add_argument("--small-designs", type=int, default=280)
    args = ap.parse_args()
    designs = {k: v[: args.designs] for k, v in load(DEFAULT_CSV).items()}
    base, drive = isl.Params(), isl.DcMotor()
    kw = dict(t_end=1.0, dt=1e-4, cylinder="spring", impact="plastic", threads=2)
    isl.simulate_batch(base, {k: v[:16] for k, v in designs.items()}, drive, **kw)  # warm-up
    times: dict[bool, list[float]] = {False: [], True: []}
    for i in range(args.repeat):
        for loads in (False, True) if i % 2 == 0 else (True, False):
            t0 = time.perf_counter()
            isl.simulate_batch(base, designs, drive, loads=loads, **kw)
            times[loads].append(time.perf_counter() - t0)
    med = {k: float(np.median(v)) for k, v in times.items()}
    # the loads' own cost on the scalar path: batches smaller than half the
    # SIMD width run there with or without loads (batch/parallel.rs)
    small = max(1, isl._core.LANES // 2 - 1)
    n_small = min(args.small_designs, len(next(iter(designs.values()))))
    chunks = [{k: v[i : i + small] for k, v in designs.items()} for i in range(0, n_small, small)]
    kw1 = {**kw, "threads": 1}
    scalar: dict[bool, list[float]] = {False: [], True: []}
    for i in range(args.repeat):
        for loads in (False, True) if i % 2 == 0 else (True, False):
            t0 = time.perf_counter()
            for c in chunks:
                isl.simulate_batch(base, c, drive, loads=loads, **kw1)
            scalar[loads].append(time.perf_counter() - t0)
    smed = {k: float(np.median(v)) for k, v in scalar.items()}
    print(
        json.dumps(
            {
                "designs": len(next(iter(designs.values()))),
                "threads": 2,
                "best_s": {"loads_off": min(times[False]), "loads_on": min(times[True])},
                "median_s": {"loads_off": med[False], "loads_on": med[True]},
                "ratio_on_over_off": med[True] / med[False],
                "scalar_path": {
                    "designs": n_small,
                    "threads": 1,
                    "median_s": {"loads_off": smed[False], "loads_on": smed[True]},
                    "ratio_on_over_off": smed[True] / smed[False],
                },
                "kernel": isl._core.KERNEL,
                "lanes": isl._core.LANES,
                "load_avg": os.getloadavg()[0],
            }
        )
    )


if __name__ == "__main__":
    main()
