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

import json
import os
import shutil
import signal
import subprocess
import sys
import textwrap
import time
import warnings
from typing import Any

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

    def committed() -> int:  # chunks' checksums renamed into place (not "<key>.tmp-<pid>")
        return sum(f.replace(".", "").isdigit() for f in os.listdir(checks))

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


# -- stores that verify (issue 27): coordinates, metadata, identity, I/O ------


@pytest.fixture(scope="module")
def clean_stores(tmp_path_factory, references):
    """One finished store per layout (copied by each test that damages one)."""
    root = tmp_path_factory.mktemp("clean")
    out = {}
    for layout, run in RUNS.items():
        out[layout] = str(root / f"{layout}.zarr")
        run(out[layout])
    return out


@pytest.fixture
def store_copy(tmp_path, clean_stores, layout) -> str:
    path = str(tmp_path / "s.zarr")
    shutil.copytree(clean_stores[layout], path)
    return path


def _flip(file: str) -> None:
    with open(file, "rb") as f:
        data = bytearray(f.read())
    data[len(data) // 2] ^= 0x01
    with open(file, "wb") as f:
        f.write(bytes(data))


def _edit_json(file: str, edit) -> None:
    with open(file) as f:
        doc = json.load(f)
    edit(doc)
    with open(file, "w") as f:
        json.dump(doc, f)


def _consolidated(key: str, field: str, value):
    def edit(doc):
        doc["metadata"][key][field] = value

    return ".zmetadata", edit


# each damage: (the file it names, relative to the store; how it is made)
# for a layout, from the chunk keys and the static arrays: the grid's
# coordinates k (one chunk, "0") and the flat list's design columns (keyed
# like the results)
def damages(layout: str) -> dict[str, tuple[str, Any]]:
    key = KEY[layout].format
    col = {"grid": "0", "flat": key(1)}[layout]
    return {
        "truncated chunk": (f"omega_mean/{key(1)}", lambda f: os.truncate(f, 10)),
        "flipped chunk": (f"dwell_right/{key(3)}", _flip),
        "deleted chunk": (f"revolutions/{key(4)}", os.unlink),
        "flipped coordinate": (f"k/{col}", _flip),
        "deleted coordinate": (f"mu/{col}", os.unlink),
        "dtype in .zmetadata": (
            ".zmetadata",
            lambda f: _edit_json(f, _consolidated("omega_mean/.zarray", "dtype", "<f4")[1]),
        ),
        "fill value in .zarray": (
            "period/.zarray",
            lambda f: _edit_json(f, lambda d: d.update(fill_value=1.0)),
        ),
        "units in .zattrs": (
            "dwell_right/.zattrs",
            lambda f: _edit_json(f, lambda d: d.update(units="ms")),
        ),
        "an attribute in .zmetadata": (
            ".zmetadata",
            lambda f: _edit_json(f, lambda d: d["metadata"][".zattrs"].update(t_end=20.0)),
        ),
    }


DAMAGES = sorted(damages("grid"))


def damage(path: str, layout: str, kind: str) -> str:
    """Make the damage ``kind`` in the store ``path``; the file it names."""
    rel, make = damages(layout)[kind]
    make(os.path.join(path, rel))
    return f"{path}/{rel}"


@pytest.mark.parametrize("kind", DAMAGES)
def test_readers_refuse_a_damaged_store_naming_the_file(store_copy, layout, kind, capsys):
    from islider_rs.cli import main
    from islider_rs.store import StoreDamagedError, verify_store

    file = damage(store_copy, layout, kind)
    with pytest.raises(StoreDamagedError) as info:
        isl.open_store(store_copy)
    msg = str(info.value)
    assert file in msg and "\n" not in msg, msg
    assert any(file in p for p in verify_store(store_copy).problems)
    # islider verify: one line per problem, naming the file, exit 1
    assert main(["verify", store_copy]) == 1
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines and all(ln.startswith(f"{store_copy}: damaged: ") for ln in lines), lines
    assert any(file in ln for ln in lines), lines
    if layout == "grid":  # islider chart reads through the verifying reader
        assert main(["chart", store_copy, "--x", "k", "--y", "mu"]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and file in err[0], err


def test_a_clean_store_verifies_and_reads_what_was_computed(clean_stores, layout, reference):
    from islider_rs.cli import main

    same(isl.open_store(clean_stores[layout]), reference)
    assert main(["verify", clean_stores[layout]]) == 0


@pytest.mark.parametrize(
    "kind",
    ["flipped coordinate", "dtype in .zmetadata", "fill value in .zarray", "units in .zattrs"],
)
def test_a_damaged_static_part_is_refused_on_resume(store_copy, layout, kind, monkeypatch):
    from islider_rs.store import StoreDamagedError

    file = damage(store_copy, layout, kind)
    calls = count_chunks(monkeypatch)
    with pytest.raises(StoreDamagedError, match="delete it and rerun") as info:
        RUNS[layout](store_copy)
    assert file in str(info.value)
    assert calls == []


def test_a_chunk_begun_but_not_committed_reads_as_not_run(store_copy, layout, reference):
    from islider_rs.store import verify_store

    # what a writer stopped between its data and its commit leaves
    os.unlink(os.path.join(store_copy, CHECKS_DIR, KEY[layout].format(2)))
    found = verify_store(store_copy)
    assert found.ok and found.written == [KEY[layout].format(2)], found
    ds = isl.open_store(store_copy)
    rows = slice(2, 3) if layout == "grid" else slice(4, 6)  # the chunk's designs
    assert (ds["status"].values[rows] == -1).all() and (ds["done"].values[rows] == 0).all()
    assert np.isnan(ds["omega_mean"].values[rows]).all()
    keep = np.ones(ds["status"].shape, dtype=bool)
    keep[rows] = False
    for v, want in reference.items():  # the committed chunks as computed
        np.testing.assert_array_equal(ds[v].values[keep], want[keep], err_msg=v)
    if layout == "flat":  # the design columns are not results: never masked
        assert np.isfinite(ds["k"].values).all()


def test_a_deleted_checks_folder_is_rebuilt_by_recomputing(
    store_copy, layout, reference, monkeypatch
):
    from islider_rs.store import StoreDamagedError

    shutil.rmtree(os.path.join(store_copy, CHECKS_DIR))
    with pytest.raises(StoreDamagedError, match="cannot be verified.*rerun its sweep or study"):
        isl.open_store(store_copy)
    calls = count_chunks(monkeypatch)
    with pytest.warns(StoreRepairWarning, match=f"{CHECKS_DIR} was missing") as rec:
        same(RUNS[layout](store_copy), reference)
    assert len(calls) == N_CHUNKS  # no chunk can be verified: all recomputed
    assert "equal this" in str(rec[0].message)  # the static part, against the run's own
    same(isl.open_store(store_copy), reference)


def test_a_store_without_a_static_checksum_is_verified_against_the_run(
    store_copy, layout, reference, monkeypatch
):
    from islider_rs.store import StoreDamagedError

    static = os.path.join(store_copy, CHECKS_DIR, "static")
    os.unlink(static)  # a store written before the static checksum
    with pytest.raises(StoreDamagedError, match="cannot be verified"):
        isl.open_store(store_copy)
    calls = count_chunks(monkeypatch)
    with pytest.warns(StoreRepairWarning, match="no checksum of its coordinates and metadata"):
        same(RUNS[layout](store_copy), reference)
    assert calls == []  # its chunks' checksums verified: nothing recomputed
    same(isl.open_store(store_copy), reference)
    # such a store whose coordinate was changed is refused, naming the file
    os.unlink(static)
    file = damage(store_copy, layout, "flipped coordinate")
    with pytest.raises(StoreDamagedError, match="has no checksum") as info:
        RUNS[layout](store_copy)
    assert file.rsplit("/", 1)[0] in str(info.value)  # the coordinate's array


@pytest.mark.parametrize("spelling", ["slash", "symlink"])
def test_one_lock_however_the_store_is_named(tmp_path, layout, spelling):
    path = str(tmp_path / "s.zarr")
    proc = start(layout, path, BLOCK_AFTER_CHUNKS.format(n=1))
    wait_for_line(proc, "BLOCKED")  # the first writer holds the store
    other = path + "/"
    if spelling == "symlink":
        other = str(tmp_path / "link.zarr")
        os.symlink(path, other)
    with pytest.raises(StoreInUseError, match=f"in use by PID {proc.pid}"):
        RUNS[layout](other)
    kill(proc)


def test_a_new_store_named_with_a_trailing_slash(tmp_path, layout, reference):
    path = str(tmp_path / "s.zarr")
    same(RUNS[layout](path + "/"), reference)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.zarr"]
    same(isl.open_store(path), reference)


def test_a_full_disk_is_one_line_naming_the_file(tmp_path, layout, reference, monkeypatch, capsys):
    import errno

    import zarr.storage._local as local

    from islider_rs.store import StoreIOError

    path = str(tmp_path / "s.zarr")
    target = os.path.join(os.path.realpath(path), "done", KEY[layout].format(2))
    real_put = local._put

    def put(file, value, exclusive=False):  # the disk fills at chunk 2's done flags
        if str(file) == target:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real_put(file, value, exclusive=exclusive)

    monkeypatch.setattr(local, "_put", put)
    with pytest.raises(StoreIOError) as info:
        RUNS[layout](path)
    msg = str(info.value)
    assert f"{path}/done/{KEY[layout].format(2)}" in msg and "disk is full" in msg, msg
    assert "\n" not in msg and len(msg) <= 300 and info.value.errno == errno.ENOSPC
    # the command line: one line, exit 2
    from islider_rs.cli import main

    cfg = tmp_path / "c.toml"
    cfg.write_text(CLI_CONFIG[layout] + "[options]\nt_end = 0.05\ndt = 2e-4\nchunk_size = 2\n")
    cli_path = str(tmp_path / "cli.zarr")
    target = os.path.join(os.path.realpath(cli_path), "done", KEY[layout].format(2))
    assert main([*_cli(layout, str(cfg), cli_path), "--no-progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"{cli_path}/done/" in err[0] and "disk is full" in err[0], err
    monkeypatch.setattr(local, "_put", real_put)
    same(RUNS[layout](path), reference)  # the space freed: the rerun resumes


def test_an_unwritable_directory_is_one_line_naming_the_path(tmp_path, layout, monkeypatch):
    import errno

    from islider_rs.store import StoreIOError
    from islider_rs.store import lock as lock_mod

    ro = tmp_path / "ro"
    ro.mkdir()
    path = str(ro / "s.zarr")
    if os.geteuid() != 0:  # a real read-only directory (root may write any)
        ro.chmod(0o555)
    else:  # as root: the error the kernel gives a read-only file system
        real_open = os.open

        def refuse(file, *a, **kw):
            if str(file).startswith(str(ro)):
                raise OSError(errno.EROFS, os.strerror(errno.EROFS), str(file))
            return real_open(file, *a, **kw)

        monkeypatch.setattr(lock_mod.os, "open", refuse)
    try:
        with pytest.raises(StoreIOError) as info:
            RUNS[layout](path)
    finally:
        ro.chmod(0o755)
    msg = str(info.value)
    assert msg.startswith(f"{path}: cannot create the lock ") and f"{path}.lock" in msg, msg
    assert "give a store" in msg and "\n" not in msg


INTERRUPT = """
import os, signal, sys, threading, time, islider_rs as isl
# Ctrl-C raises KeyboardInterrupt here even if this process was started
# with SIGINT ignored (from a background shell); restored at the end
previous = signal.signal(signal.SIGINT, signal.default_int_handler)
main = threading.main_thread().ident
def inside(name):
    # is the main thread inside the function called name (anywhere on its
    # stack: the core is called from a helper of it)?
    f = sys._current_frames()[main]
    while f is not None and f.f_code.co_name != name:
        f = f.f_back
    return f is not None
def interrupt():
    # wait until the main thread is inside the call and the process has
    # burnt 0.2 s of CPU in it (a condition, not a guess: the core's loop is
    # running), then Ctrl-C
    deadline = time.monotonic() + 60
    while not inside("{fn}"):
        assert time.monotonic() < deadline
        time.sleep(0.001)
    cpu0 = time.process_time()
    while time.process_time() - cpu0 < 0.2:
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
        # 3e6 steps: about 1.4 s of CPU in the fast profile, 0.4 s in release
        ("simulate", "isl.simulate(isl.Params(), isl.DcMotor(), 3000.0, dt=1e-3)"),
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
