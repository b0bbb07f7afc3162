"""islider_rs against a numba peer of the same model, in one process,
interleaved: the 2,000 canonical designs (benches/canonical_designs.csv;
DC start-up from rest, t_end = 1 s, cylinder="spring", impact="plastic")
at dt = 1e-4 s, and at the accuracy a design study needs — islider_rs with
tol = 1e-7 and at dt = 1e-3 s against the peer at h = 1e-3 and 5e-4 s.
Each run's error is the largest relative error of dwell_right over the
designs against a fine islider_rs reference (dt = 2.5e-5 s), which the peer
agrees with to ~1e-11 at h = 1e-4.

The peer is ``numba_sweep.py`` (``@njit(parallel=True)``, prange over the
designs, fixed-step RK4 with Hermite event location and the plastic impact
map: what a skilled Python user would write instead). It lives in the
team's reference material, ``../shared/bench/peers/`` beside the
repository, and needs ``pip install numba``; where either is missing this
script says so and exits 0.

The cases run in turn, N rounds (the order rotates each round), so a
change of the machine's speed within the run affects every case alike; the
figures are medians, the ratios are of medians (peer / islider_rs: > 1
means islider_rs is faster). Both use 2 threads unless --threads.

    python benches/peers.py [--repeat 5] [--threads 2]
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
PEER = HERE.parent.parent / "shared" / "bench" / "peers" / "numba_sweep.py"
RUN = dict(t_end=1.0, cylinder="spring", impact="plastic")
REF_DT = 2.5e-5


def load_designs() -> dict[str, np.ndarray]:
    data = np.genfromtxt(HERE / "canonical_designs.csv", delimiter=",", names=True)
    return {name: np.ascontiguousarray(data[name]) for name in data.dtype.names}


def load_peer():
    """The numba peer module, or None with the reason printed."""
    if not PEER.exists():
        print(
            f"benches/peers.py: no peer at {PEER} (the team's reference material is not "
            "beside this clone); nothing to compare"
        )
        return None
    if importlib.util.find_spec("numba") is None:
        print("benches/peers.py: numba is not installed (pip install numba); nothing to compare")
        return None
    spec = importlib.util.spec_from_file_location("numba_sweep", PEER)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=5, help="rounds of every case (default 5)")
    ap.add_argument("--threads", type=int, default=2, help="threads of both (default 2)")
    args = ap.parse_args()

    peer = load_peer()
    if peer is None:
        sys.exit(0)
    import islider_rs as isl

    cols = load_designs()
    n = len(cols["d"])
    base = isl.Params()
    drive = isl.DcMotor()
    peer_args = [cols[k] for k in ("l1", "d", "e", "k", "ms")]

    def ours(**step):
        return lambda: isl.simulate_batch(base, cols, drive, threads=args.threads, **RUN, **step)[
            "dwell_right"
        ]

    def theirs(h):
        return lambda: peer.sweep(
            *peer_args, t_end=RUN["t_end"], h=h, cylinder="spring", threads=args.threads
        )["dwell_right"]

    cases = {
        "islider_dt1e-4": ours(dt=1e-4),
        "numba_h1e-4": theirs(1e-4),
        "islider_tol1e-7": ours(tol=1e-7),
        "islider_dt1e-3": ours(dt=1e-3),
        "numba_h1e-3": theirs(1e-3),
        "numba_h5e-4": theirs(5e-4),
    }
    ref = ours(dt=REF_DT)()
    peer.sweep(*[c[:2] for c in peer_args], t_end=0.01, h=1e-3, threads=args.threads)  # compile

    times: dict[str, list[float]] = {k: [] for k in cases}
    errors: dict[str, float] = {}
    names = list(cases)
    for r in range(args.repeat):
        for name in names[r % len(names) :] + names[: r % len(names)]:
            t0 = time.perf_counter()
            dwell = cases[name]()
            times[name].append(time.perf_counter() - t0)
            ok = np.isfinite(ref) & np.isfinite(dwell)
            errors[name] = float(np.max(np.abs(dwell[ok] - ref[ok]) / np.abs(ref[ok])))
    med = {k: statistics.median(v) for k, v in times.items()}
    out = {
        "designs": n,
        "threads": args.threads,
        "repeat": args.repeat,
        "load_avg_1min": round(os.getloadavg()[0], 2),
        "wall_median_s": {k: round(v, 4) for k, v in med.items()},
        "wall_min_s": {k: round(min(v), 4) for k, v in times.items()},
        "error_dwell_right": {k: float(f"{v:.3g}") for k, v in errors.items()},
        "ratio_peer_over_islider": {
            "dt1e-4_vs_h1e-4": round(med["numba_h1e-4"] / med["islider_dt1e-4"], 3),
            "tol1e-7_vs_h1e-3": round(med["numba_h1e-3"] / med["islider_tol1e-7"], 3),
            "tol1e-7_vs_h5e-4": round(med["numba_h5e-4"] / med["islider_tol1e-7"], 3),
            "dt1e-3_vs_h1e-3": round(med["numba_h1e-3"] / med["islider_dt1e-3"], 3),
        },
        "tol1e-7_over_dt1e-4_speed": round(med["islider_dt1e-4"] / med["islider_tol1e-7"], 3),
    }
    print(json.dumps(out))


if __name__ == "__main__":
    main()
