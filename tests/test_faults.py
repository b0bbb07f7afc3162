"""Fault tests (docs/reliability.md), each fault made in a subprocess or on
the store's files, each wait on a condition with a timeout that fails
loudly, each store fault for both layouts of the one store (a sweep's grid
and a tolerance study's flat list of samples): SIGKILL while the store is
created and mid-run, then a resume equals a clean run; truncated,
bit-flipped and deleted chunks are found and recomputed; a second writer is
refused naming the first's PID (and the command line says so in one line);
a store of another run is refused naming the differences. And Ctrl-C stops
one long design within 0.5 s, in simulate and in simulate_batch."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
import warnings

import numpy as np
import pytest

import islider_rs as isl
from islider_rs.store import StoreInUseError, StoreRepairWarning
from islider_rs.store.checksums import CHECKS_DIR
from islider_rs.sweeps import chunk as chunk_mod

pytestmark = [
    pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals and flock"),
    # 2 s runs (one revolution: finite metrics); the faults are the point,
    # not the settled motion
    pytest.mark.filterwarnings("ignore::islider_rs.NotSettledWarning"),
]

# the two runs, one per layout, each 12 designs in 6 chunks of 2
GRID = {"k": np.linspace(50.0, 150.0, 6), "mu": np.array([0.05, 0.1])}
TOLERANCES = {"k": "20%", "mu": "20%"}
RUN = dict(t_end=2.0, dt=2e-4, chunk_size=2, progress=False)
N_CHUNKS = 6
TIMEOUT = 60.0  # s, for any one wait (a shared machine): a failure, never a hang


def run_grid(store: str | None = None, **kw):
    """The sweep (grid layout): its Dataset."""
    return isl.sweep(GRID, store=store, **{**RUN, **kw})


def run_flat(store: str | None = None, **kw):
    """The tolerance study (flat layout, dim "sample"): its samples."""
    return isl.tolerance(
        isl.Params(), TOLERANCES, n=12, dist="uniform", store=store, **{**RUN, **kw}
    ).samples


RUNS = {"grid": run_grid, "flat": run_flat}
LAYOUTS = sorted(RUNS)
# the zarr key of chunk i: the grid is 6 x 2 in chunks of 1 x 2, the flat list 12 in chunks of 2
KEY = {"grid": "{}.0", "flat": "{}"}
WHAT = {"grid": "sweep", "flat": "study"}

# the child runs this file's run of one layout into the store argv[2] (the
# patch first); it blocks (reading its stdin, which never comes) at the fault
CHILD = """
import importlib.util, sys
from islider_rs.store import zarr_store as store
from islider_rs.sweeps import chunk
spec = importlib.util.spec_from_file_location("faults", {path!r})
faults = importlib.util.module_from_spec(spec)
spec.loader.exec_module(faults)
{patch}
faults.RUNS[sys.argv[1]](sys.argv[2])
print("FINISHED", flush=True)
"""
BLOCK_IN_CREATE = """
orig = store.Store._create
def create(path, *a):
    orig(path, *a)
    print("CREATED", path, flush=True)
    sys.stdin.read()
store.Store._create = staticmethod(create)
"""
BLOCK_AFTER_CHUNKS = """
orig, calls = chunk.run_chunk, []
def run_chunk(*a):
    calls.append(1)
    if len(calls) > {n}:
        print("BLOCKED", flush=True)
        sys.stdin.read()
    return orig(*a)
chunk.run_chunk = run_chunk
"""


def results(ds) -> dict[str, np.ndarray]:
    return {v: ds[v].values for v in (*isl.METRIC_NAMES, "status")}


@pytest.fixture(scope="module")
def references():
    return {layout: results(run()) for layout, run in RUNS.items()}


@pytest.fixture(params=LAYOUTS)
def layout(request) -> str:
    return request.param


@pytest.fixture
def reference(references, layout):
    return references[layout]


def same(ds, ref) -> None:
    for v, want in ref.items():
        got = ds[v].values
        assert got.tobytes() == want.tobytes(), v


def start(layout: str, store: str, patch: str) -> subprocess.Popen:
    script = CHILD.format(path=os.path.abspath(__file__), patch=textwrap.dedent(patch))
    return subprocess.Popen(
        [sys.executable, "-c", script, layout, store],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def wait_for_line(proc: subprocess.Popen, word: str) -> str:
    """The child's first stdout line starting with ``word`` (bounded)."""
    import selectors

    sel = selectors.DefaultSelector()
    assert proc.stdout is not None
    sel.register(proc.stdout, selectors.EVENT_READ)
    deadline = time.monotonic() + TIMEOUT
    while time.monotonic() < deadline:
        if not sel.select(timeout=max(0.0, deadline - time.monotonic())):
            break
        line = proc.stdout.readline()
        if not line:  # exited
            err = proc.stderr.read() if proc.stderr else ""
            pytest.fail(f"child exited before {word!r}: {err[-2000:]}")
        if line.startswith(word):
            return line
    proc.kill()
    pytest.fail(f"no {word!r} from the child within {TIMEOUT} s")


def kill(proc: subprocess.Popen) -> None:
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=TIMEOUT)
    for f in (proc.stdin, proc.stdout, proc.stderr):
        if f is not None:
            f.close()


def count_chunks(monkeypatch) -> list[int]:
    """Wrap run_chunk to count the chunks this process computes."""
    calls: list[int] = []
    orig = chunk_mod.run_chunk

    def counted(*a):
        calls.append(len(a[2][0]))
        return orig(*a)

    monkeypatch.setattr(chunk_mod, "run_chunk", counted)
    return calls


def test_sigkill_while_the_store_is_created_leaves_nothing_to_trip_on(
    tmp_path, layout, reference, monkeypatch
):
    path = str(tmp_path / "s.zarr")
    proc = start(layout, path, BLOCK_IN_CREATE)
    wait_for_line(proc, "CREATED")  # the store is whole beside its path, not renamed
    kill(proc)
    assert not os.path.exists(path)  # created beside, renamed only when whole
    assert any(p.name.startswith("s.zarr.creating-") for p in tmp_path.iterdir())
    calls = count_chunks(monkeypatch)
    same(RUNS[layout](path), reference)
    assert len(calls) == N_CHUNKS
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.zarr"]  # leftovers removed


def test_sigkill_mid_run_then_resume_equals_a_clean_run(tmp_path, layout, reference, monkeypatch):
    path = str(tmp_path / "s.zarr")
    proc = start(layout, path, BLOCK_AFTER_CHUNKS.format(n=3))
    wait_for_line(proc, "BLOCKED")  # 3 chunks computed, the 4th under way
    checks = os.path.join(path, CHECKS_DIR)

    def committed() -> int:  # checksums renamed into place (not "<key>.tmp-<pid>")
        return sum(".tmp-" not in f for f in os.listdir(checks))

    deadline = time.monotonic() + TIMEOUT
    while committed() < 3:  # the writer thread commits the third
        assert time.monotonic() < deadline, "the child did not commit 3 chunks"
        time.sleep(0.01)
    kill(proc)
    calls = count_chunks(monkeypatch)
    same(RUNS[layout](path), reference)
    assert len(calls) == N_CHUNKS - 3  # only the unfinished chunks are recomputed


def _chunk_file(path: str, var: str, key: str) -> str:
    f = os.path.join(path, var, key)
    assert os.path.exists(f), f
    return f


def test_damaged_and_missing_chunks_are_found_and_recomputed(
    tmp_path, layout, reference, monkeypatch
):
    path = str(tmp_path / "s.zarr")
    RUNS[layout](path)
    key = KEY[layout].format
    truncated = _chunk_file(path, "omega_mean", key(1))
    with open(truncated, "r+b") as f:
        f.truncate(os.path.getsize(truncated) // 2)
    flipped = _chunk_file(path, "dwell_right", key(3))
    with open(flipped, "rb") as f:
        data = bytearray(f.read())
    data[len(data) // 2] ^= 0xFF
    with open(flipped, "wb") as f:
        f.write(bytes(data))
    os.unlink(_chunk_file(path, "revolutions", key(4)))
    calls = count_chunks(monkeypatch)
    with pytest.warns(StoreRepairWarning) as rec:
        ds = RUNS[layout](path)
    same(ds, reference)
    assert len(calls) == 3  # the three damaged chunks, no other
    msg = str(rec[0].message)
    for i in (1, 3, 4):
        assert f"chunk {key(i)}:" in msg, msg
    assert truncated in msg  # the unreadable file is named
    # and the repaired store resumes clean
    calls.clear()
    with warnings.catch_warnings():
        warnings.simplefilter("error", StoreRepairWarning)
        same(RUNS[layout](path), reference)
    assert calls == []


def test_a_second_writer_is_refused_naming_the_first(tmp_path, layout, reference):
    path = str(tmp_path / "s.zarr")
    proc = start(layout, path, BLOCK_AFTER_CHUNKS.format(n=1))
    wait_for_line(proc, "BLOCKED")  # the first writer holds the store
    with pytest.raises(StoreInUseError, match=f"in use by PID {proc.pid}") as info:
        RUNS[layout](path)
    assert path in str(info.value)
    kill(proc)  # the lock goes with the process: no stale lock
    same(RUNS[layout](path), reference)


def test_a_store_of_another_run_is_refused_naming_the_differences(tmp_path, layout):
    path = str(tmp_path / "s.zarr")
    RUNS[layout](path)
    with pytest.raises(ValueError, match=f"holds a different {WHAT[layout]}") as info:
        RUNS[layout](path, t_end=2.5)
    assert "options.t_end: 2.0 in the store, 2.5 now" in str(info.value)


# the command line of each layout, writing the store STORE
CLI_CONFIG = {
    "grid": "[grid]\nk = { start = 50.0, stop = 150.0, num = 6 }\nmu = [0.05, 0.1]\n",
    "flat": '[tolerances]\nk = "20%"\nmu = "20%"\n[study]\nn = 12\ndist = "uniform"\n',
}


def _cli(layout: str, config: str, store: str) -> list[str]:
    if layout == "grid":
        return ["sweep", config, "--out", store]
    return ["tolerance", config, "--out", store.removesuffix(".zarr")]  # STEM.zarr


def test_the_cli_reports_a_store_in_use_in_one_line(tmp_path, layout):
    path = str(tmp_path / "s.zarr")
    proc = start(layout, path, BLOCK_AFTER_CHUNKS.format(n=1))
    wait_for_line(proc, "BLOCKED")
    cfg = tmp_path / "c.toml"
    cfg.write_text(CLI_CONFIG[layout] + "[options]\nt_end = 0.05\ndt = 2e-4\nchunk_size = 2\n")
    out = subprocess.run(
        [sys.executable, "-m", "islider_rs.cli", *_cli(layout, str(cfg), path), "--no-progress"],
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
    )
    kill(proc)
    assert out.returncode == 2, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("islider: error:"), out.stderr
    assert "in use by PID" in lines[0]


INTERRUPT = """
import os, signal, sys, threading, time, islider_rs as isl
# Ctrl-C raises KeyboardInterrupt here even if this process was started
# with SIGINT ignored (from a background shell); restored at the end
previous = signal.signal(signal.SIGINT, signal.default_int_handler)
main = threading.main_thread().ident
def interrupt():
    # wait until the main thread is inside the call and the process has
    # burnt 0.5 s of CPU in it (a condition, not a guess), then Ctrl-C
    deadline = time.monotonic() + 60
    while sys._current_frames()[main].f_code.co_name != "{fn}":
        assert time.monotonic() < deadline
        time.sleep(0.001)
    cpu0 = time.process_time()
    while time.process_time() - cpu0 < 0.5:
        assert time.monotonic() < deadline
        time.sleep(0.001)
    global t0
    t0 = time.perf_counter()
    os.kill(os.getpid(), signal.SIGINT)
threading.Thread(target=interrupt, daemon=True).start()
try:
    {call}
    print("NOT INTERRUPTED")
except KeyboardInterrupt:
    print("LATENCY", time.perf_counter() - t0)
finally:
    signal.signal(signal.SIGINT, previous)
"""


@pytest.mark.parametrize(
    "fn, call",
    [
        ("simulate", "isl.simulate(isl.Params(), isl.DcMotor(), 1000.0, dt=1e-3)"),
        (
            "simulate_batch",
            "isl.simulate_batch(isl.Params(), {'k': [100.0]}, isl.DcMotor(), 20000.0)",
        ),
        (
            "simulate_batch",
            "isl.simulate_batch(isl.Params(), {'k': [100.0, 120.0]}, isl.DcMotor(), 20000.0,"
            " threads=2)",
        ),
    ],
)
def test_ctrl_c_stops_one_long_design_within_half_a_second(fn, call):
    script = INTERRUPT.format(fn=fn, call=call)
    out = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=TIMEOUT
    )
    assert out.returncode == 0, out.stderr[-2000:]
    word, value = out.stdout.split()
    assert word == "LATENCY", out.stdout
    assert float(value) <= 0.5, value
