"""Every SIMD kernel this machine supports gives the same bits: the batch
under ISLIDER_KERNEL=portable / avx2 / the default (each in its own process,
the kernel being chosen once per process) equals simulate() per design, and
the analytic dwell map equals dwell_angles() per design."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

import islider_rs as isl

SCRIPT = """
import json, sys, numpy as np, islider_rs as isl
cols = {k: np.array(v) for k, v in json.loads(sys.stdin.read()).items()}
m = isl.simulate_batch(isl.Params(), cols, isl.DcMotor(), 0.3, dt=2e-4, cylinder="spring",
                       threads=2)
dm = isl.dwell_map(isl.Params(), cols)
print(json.dumps({"kernel": isl._core.KERNEL,
                  "bits": {k: np.asarray(v, dtype=np.float64).view(np.uint64).tolist()
                           for k, v in m.items()},
                  "dwell": {k: np.asarray(dm[k], dtype=np.float64).view(np.uint64).tolist()
                            for k in ("right", "left")}}))
"""


def _run(kernel: str, cols: dict) -> dict:
    env = {**__import__("os").environ, "ISLIDER_KERNEL": kernel}
    out = subprocess.run(
        [sys.executable, "-c", SCRIPT],
        input=json.dumps({k: v.tolist() for k, v in cols.items()}),
        capture_output=True, text=True, env=env, check=True,
    )  # fmt: skip
    return json.loads(out.stdout)


def test_every_kernel_gives_simulates_bits(designs):
    ds = designs[:21]  # more than one group of every kernel's width, with a partial group
    cols = {f: np.array([getattr(p, f) for p in ds]) for f in isl.FIELDS}
    want = {}
    want_dwell = {"right": [], "left": []}
    for p in ds:
        r = isl.simulate(p, isl.DcMotor(), 0.3, dt=2e-4, cylinder="spring")
        for k, v in r.metrics.items():
            want.setdefault(k, []).append(np.float64(v).view(np.uint64))
        for k, v in zip(("right", "left"), isl.dwell_angles(p), strict=True):
            want_dwell[k].append(int(np.float64(v).view(np.uint64)))
    seen = set()
    for kernel in ("portable", "avx2", "default"):
        got = _run(kernel, cols)
        seen.add(got["kernel"])
        for k, bits in want.items():
            assert got["bits"][k] == [int(b) for b in bits], (got["kernel"], k)
        assert got["dwell"] == want_dwell, got["kernel"]
    if len(seen) < 2:
        pytest.skip(f"this machine runs only the {seen.pop()} kernel")
