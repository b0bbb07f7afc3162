"""One design as interactive use runs it (issue 10, part 4): `simulate()` of
the paper's DC start-up, t_end = 1.5 s, with its full time series, at the
default dt = 1e-4 s and with tol = 1e-7; best and median of --repeat calls
each, interleaved. Prints one JSON line.

    python benches/single_run.py [--repeat 30]

The core alone (no Python, and the same run with its metrics only, which
says what the series costs): cargo run --release -p islider-core --example
single_run.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import islider_rs as isl


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--repeat", type=int, default=30)
    args = ap.parse_args()

    p, drive = isl.Params(), isl.DcMotor()
    runs = {
        "dt_1e-4": lambda: isl.simulate(p, drive, 1.5),
        "tol_1e-7": lambda: isl.simulate(p, drive, 1.5, tol=1e-7),
    }
    times: dict[str, list[float]] = {name: [] for name in runs}
    samples = {name: len(run().t) for name, run in runs.items()}  # warm-up
    for _ in range(args.repeat):
        for name, run in runs.items():
            t0 = time.perf_counter()
            run()
            times[name].append(time.perf_counter() - t0)
    out: dict[str, object] = {"t_end": 1.5}
    for name, ts in times.items():
        out[f"ms_{name}"] = round(1e3 * min(ts), 3)
        out[f"ms_{name}_median"] = round(1e3 * statistics.median(ts), 3)
        out[f"samples_{name}"] = samples[name]
    print(json.dumps(out))


if __name__ == "__main__":
    main()
