"""The animation: frames are samples of the run's own grid; a GIF opens
with Pillow with one frame per sample and the figure's size; the linkage
moves and a stop flashes at an impact; MP4 without ffmpeg is a one-line
error naming it (ffmpeg is not needed by the suite); islider animate."""

import os
import shutil
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

import islider_rs as isl
from islider_rs import charts
from islider_rs.cli import main


@pytest.fixture(scope="module")
def run():
    return isl.simulate(isl.Params(), isl.DcMotor(), 0.4, dt=1e-3)


def test_frames_are_samples_of_the_run_grid():
    t = np.linspace(0.0, 2.0, 20001)  # a 2 s run at dt = 1e-4
    idx = charts.frame_samples(t, fps=30, speed=1.0)
    assert len(idx) == 61  # 0, 1/30, ..., 2 s
    want = np.arange(61) / 30.0
    assert np.all(t[idx] <= want + 1e-12)
    assert np.all(t[np.minimum(idx + 1, t.size - 1)] > want - 1e-12)
    # ten times slower: ten times the frames
    assert len(charts.frame_samples(t, fps=30, speed=0.1)) == 601
    # an uneven grid: the last sample at or before each frame's time
    tu = np.array([0.0, 0.01, 0.5, 0.52, 1.0])
    np.testing.assert_array_equal(charts.frame_samples(tu, fps=4, speed=1.0), [0, 1, 2, 3, 4])


def test_gif_frames_size_and_motion(run, tmp_path):
    out = tmp_path / "run.gif"
    fps, speed = 20, 1.0
    path = charts.animate(run, out=out, fps=fps, speed=speed, progress=False)
    assert path == str(out)
    n = len(charts.frame_samples(run.t, fps, speed))
    with Image.open(out) as im:
        assert im.format == "GIF"
        assert im.n_frames == n == 9
        assert im.size == (1080, 450)  # 12 x 5 in at 90 dpi
        assert im.info["duration"] == 50
        im.seek(0)
        first = np.asarray(im.convert("RGB"), dtype=int)
        im.seek(n - 1)
        last = np.asarray(im.convert("RGB"), dtype=int)
    assert np.abs(first - last).sum() > 0  # the linkage and the cursor moved


def test_a_stop_flashes_in_the_frame_after_an_impact(run, tmp_path):
    hits = run.events.t[np.asarray(run.events.constraint) == "right_stop"]
    assert hits.size
    # frames 1 ms apart: the frame at the first impact's sample shows the flash
    fps, speed = 50.0, 0.05
    idx = charts.frame_samples(run.t, fps, speed)
    k = int(np.searchsorted(run.t[idx], hits[0]))
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from islider_rs.charts.linkage import points_from_state
    from islider_rs.charts.mechanism import STOP, STOP_FLASH, LinkageDrawing

    fig = Figure()
    FigureCanvasAgg(fig)
    d = LinkageDrawing(fig.add_subplot(), run.options["params"])
    pts = points_from_state(
        run.options["params"],
        run.theta[idx],
        run.x[idx],
        run.phi[idx],
        run.xd[idx],
        run.stage[idx],
    )
    window = speed / fps
    t = run.t[idx[k]]
    flash = {"right": bool(((hits > t - window) & (hits <= t)).any()), "left": False}
    d.update(pts.at(k), flash)
    from matplotlib.colors import to_rgba

    assert d.stops["right"].get_facecolor() == to_rgba(STOP_FLASH)
    assert d.stops["left"].get_facecolor() == to_rgba(STOP)


def test_bad_arguments(run, tmp_path):
    with pytest.raises(ValueError, match=r"\.gif or \.mp4"):
        charts.animate(run, out=tmp_path / "a.avi", progress=False)
    with pytest.raises(ValueError, match="fps"):
        charts.animate(run, out=tmp_path / "a.gif", fps=0, progress=False)
    with pytest.raises(TypeError, match="Result"):
        charts.animate({"t": [0, 1]}, out=tmp_path / "a.gif", progress=False)


def test_mp4_without_ffmpeg_names_it(tmp_path):
    env = {**os.environ, "PATH": ""}
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "islider_rs.cli",
            "animate",
            "--t-end",
            "0.05",
            "--dt",
            "1e-3",
            "--no-progress",
            "--out",
            str(tmp_path / "a.mp4"),
        ],
        capture_output=True,
        text=True,
        env=env,
        cwd=tmp_path,
    )
    assert out.returncode == 2, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("islider: error: ")
    assert "'ffmpeg'" in lines[0] and "PATH" in lines[0]
    assert not (tmp_path / "a.mp4").exists()


@pytest.mark.skipif(shutil.which("ffmpeg") is None, reason="ffmpeg is not on the PATH")
def test_mp4_with_ffmpeg(run, tmp_path):
    out = charts.animate(run, out=tmp_path / "a.mp4", fps=10, progress=False)
    assert os.path.getsize(out) > 1000


def test_cli_animate(tmp_path, capsys):
    out = tmp_path / "cli.gif"
    argv = ["animate", "--t-end", "0.3", "--dt", "1e-3", "--fps", "10", "--no-progress"]
    assert main([*argv, "--out", str(out)]) == 0
    assert f"wrote {out}" in capsys.readouterr().out
    with Image.open(out) as im:
        assert im.n_frames == 4  # 0, 0.1, 0.2, 0.3 s


def test_cli_bad_output_is_refused_before_the_run(tmp_path, capsys):
    assert main(["animate", "--out", str(tmp_path / "a.avi")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--out" in err[0] and ".gif or .mp4" in err[0]


@pytest.mark.parametrize("fps", [30, 20, 7, 60])
def test_a_gif_at_1x_plays_in_real_time(fps):
    """A GIF's frame delay is whole centiseconds: 30 frames/s is 3 cs, so
    the frames are sampled 30 ms of run apart, not 1/30 s (issue 29: the
    animation played 1.11x fast at "1x real time")."""
    from islider_rs.charts.animate import played_fps

    f = played_fps(".gif", fps)
    delay_ms = round(1000.0 / f)  # what the GIF stores
    assert delay_ms % 10 == 0 and delay_ms >= 20
    t = np.linspace(0.0, 2.0, 20001)
    idx = charts.frame_samples(t, f, 1.0)
    # run time per frame = the GIF's delay: 1x is real time, to the grid's 0.1 ms
    np.testing.assert_allclose(np.diff(t[idx]), delay_ms / 1000.0, atol=1.01e-4)
    assert played_fps(".mp4", fps) == fps


def test_a_gif_stores_the_delay_its_frames_are_sampled_at(run, tmp_path):
    out = tmp_path / "run30.gif"
    charts.animate(run, out=out, fps=30, speed=1.0, progress=False)
    with Image.open(out) as im:
        assert im.info["duration"] == 30
        assert im.n_frames == len(charts.frame_samples(run.t, 100 / 3, 1.0))


def test_a_stop_flashes_only_while_the_slider_is_held_there():
    """At 5 frames/s a frame comes 0.2 s after the last: a stop hit since then
    flashes only if the slider is still at it (not mid-slide)."""
    from islider_rs.charts.animate import flashes
    from islider_rs.charts.run_chart import impacts

    r = isl.simulate(isl.Params(), isl.DcMotor(), 2.0, dt=1e-3)
    idx = charts.frame_samples(r.t, 5, 1.0)
    times, stage, hits = r.t[idx], r.stage[idx], impacts(r)
    f = flashes(hits, times, stage)
    assert f[:, 0].any() and f[:, 1].any()
    assert np.all(stage[f[:, 0]] == 1) and np.all(stage[f[:, 1]] == 2)
    # each flash has a hit of that stop since the frame before
    for k in np.flatnonzero(f[:, 0]):
        lo = times[k - 1] if k else -np.inf
        assert ((hits["right"] > lo) & (hits["right"] <= times[k])).any()
    # the rule before (any hit in the last 0.2 s) flashed frames mid-slide
    window = 0.2
    old = np.array([((hits["right"] > t - window) & (hits["right"] <= t)).any() for t in times])
    assert (old & (stage != 1)).any()
