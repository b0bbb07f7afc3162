"""The linkage moving, from a :func:`islider_rs.simulate` run: the mechanism
drawing beside the run's traces (crank speed, current, slider position with
the stops, the stages shaded), a cursor at the frame's time, and each stop
flashing in the frames where the slider hits it. Frames are samples of the
run's own time grid (nothing is simulated again).

GIF through Pillow (matplotlib's own dependency): the still parts are drawn
once and each frame redraws only the moving artists (blitting). MP4: the
same frames piped into ffmpeg, when ``ffmpeg`` is on the PATH.
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from ..display import resolve
from .labels import drive_of
from .linkage import points_from_state
from .mechanism import LinkageDrawing
from .run_chart import TRACES, draw_trace, impacts

_FORMATS = (".gif", ".mp4")


def frame_samples(t: np.ndarray, fps: float, speed: float) -> np.ndarray:
    """The indices into the run's time grid ``t`` [s] of the frames at
    ``fps`` frames per second played at ``speed`` × real time: frame k shows
    the last sample at or before t[0] + k·speed/fps."""
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ValueError("the run must have at least 2 samples to animate")
    step = speed / fps  # run time per frame [s]
    n = int(np.floor((t[-1] - t[0]) / step * (1 + 1e-12))) + 1
    times = t[0] + step * np.arange(n)
    return np.clip(np.searchsorted(t, times, side="right") - 1, 0, t.size - 1)


def played_fps(fmt: str, fps: float) -> float:
    """The frame rate an animation of format ``fmt`` really plays at: a
    GIF's frame delay is a whole number of centiseconds (at least 2: viewers
    play shorter delays at 10 cs), so 30 frames/s is 3 cs, 33.3 frames/s;
    an MP4's is ``fps``. The frames are sampled at this rate, so "1×" is
    real time."""
    if fmt == ".gif":
        return 100.0 / max(2, round(100.0 / fps))
    return fps


#: The stages at each stop (the slider held there): a stop flashes only then.
_AT_STOP = {"right": 1, "left": 2}


def flashes(hits: Mapping[str, np.ndarray], times: np.ndarray, stage: np.ndarray) -> np.ndarray:
    """(n_frames, 2) bool: whether the right and left stop flash in each
    frame: the slider hit it since the previous frame and is held there in
    this frame (not mid-slide, however few the frames per second)."""
    times = np.asarray(times, dtype=float)
    prev = np.concatenate([[-np.inf], times[:-1]])
    out = np.zeros((times.size, 2), dtype=bool)
    for j, side in enumerate(("right", "left")):
        h = np.sort(np.asarray(hits.get(side, []), dtype=float))
        since = np.searchsorted(h, times, side="right") > np.searchsorted(h, prev, side="right")
        out[:, j] = since & (np.asarray(stage) == _AT_STOP[side])
    return out


def _check(result, out, fps, speed) -> tuple[Path, str]:
    for attr in ("t", "theta", "x", "phi", "xd", "stage", "events", "options"):
        if not hasattr(result, attr):
            raise TypeError(
                f"result must be an islider_rs.Result of simulate(), not {type(result).__name__}"
            )
    path, fmt = check_output(out)
    for name, v, hi in (("fps", fps, 120.0), ("speed", speed, 1e3)):
        if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
            raise TypeError(f"{name} must be a number, not {type(v).__name__}")
        if not (0 < float(v) <= hi):
            raise ValueError(f"{name}={v!r} must be > 0 and <= {hi:g}")
    return path, fmt


def check_output(out) -> tuple[Path, str]:
    """(path, ".gif" | ".mp4") of an animation's output; ValueError for
    another suffix, FileNotFoundError naming ffmpeg for an MP4 without it."""
    if isinstance(out, bool) or not isinstance(out, (str, os.PathLike)):
        raise TypeError(f"out must be a path ending in .gif or .mp4, not {type(out).__name__}")
    path = Path(os.fspath(out))
    fmt = path.suffix.lower()
    if fmt not in _FORMATS:
        raise ValueError(f"out={os.fspath(out)!r} must end in .gif or .mp4")
    if fmt == ".mp4":
        from matplotlib import rcParams

        program = rcParams["animation.ffmpeg_path"]
        if shutil.which(program) is None:
            raise FileNotFoundError(
                f"writing {path.name} (MP4) needs the program {program!r}, which is not on "
                "the PATH: install ffmpeg (e.g. apt-get install ffmpeg or conda install "
                "ffmpeg), or write a .gif"
            )
    return path, fmt


def animate(
    result,
    out: str | os.PathLike = "run.gif",
    fps: float = 30,
    speed: float = 1.0,
    units: str | Mapping[str, str] | None = None,
    dpi: float = 90,
    progress: bool = True,
) -> str:
    """Write an animation of a :func:`islider_rs.simulate` run.

    out: ``.gif`` (Pillow) or ``.mp4`` (ffmpeg, when on the PATH; otherwise
    a FileNotFoundError naming it); fps: frames per second of the
    animation; speed: run time per animation time (0.1: ten times slower
    than real time). Frames are the run's own samples at
    t0 + k·speed/fps (:func:`frame_samples`). The drawing shows the linkage
    to scale (display ``units``, default mm and degrees), the traces the
    crank speed [rpm by default], the current [A] and x_D with the stops,
    the stages shaded; the stop the slider hits flashes red in the frame
    after each impact while the slider is held there (:func:`flashes`). A
    GIF plays at :func:`played_fps` (whole-centisecond delays: 30 → 33.3
    frames/s) and is sampled at that rate, so ``speed=1`` is real time.
    ``progress``: a tqdm bar. Returns the path written.
    """
    path, fmt = _check(result, out, fps, speed)
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from tqdm.auto import tqdm

    units = resolve(units)
    p = result.options["params"]
    fps = played_fps(fmt, float(fps))  # a GIF's frame delay is whole centiseconds
    idx = frame_samples(result.t, fps, float(speed))
    pts = points_from_state(
        p, result.theta[idx], result.x[idx], result.phi[idx], result.xd[idx], result.stage[idx]
    )
    times = np.asarray(result.t, dtype=float)[idx]
    flash_at = flashes(impacts(result), times, np.asarray(result.stage)[idx])

    fig = Figure(figsize=(12.0, 5.0), dpi=dpi, layout="constrained")
    FigureCanvasAgg(fig)
    gs = fig.add_gridspec(3, 2, width_ratios=[1.45, 1.0])
    ax_m = fig.add_subplot(gs[:, 0])
    trace_axes = [fig.add_subplot(gs[i, 1]) for i in range(3)]
    for a in trace_axes[:-1]:
        a.sharex(trace_axes[-1])
        a.tick_params(labelbottom=False)
    drawing = LinkageDrawing(
        ax_m, p, units=units, dimensions=True, critical=True, fontsize=8.5, lean=True
    )
    clock = ax_m.text(0.01, 0.02, "", transform=ax_m.transAxes, fontsize=9, ha="left")
    moving_traces = {}
    for ax, name in zip(trace_axes, TRACES, strict=True):
        y = draw_trace(ax, result, name, units)
        cursor = ax.axvline(times[0], color="#d32f2f", lw=1.0)
        dot = ax.plot([times[0]], [y[idx[0]]], marker="o", ms=4, color="#d32f2f")[0]
        moving_traces[name] = (cursor, dot, y)
    trace_axes[-1].set_xlabel("time t [s]", fontsize=8.5)
    o = result.options
    fig.suptitle(
        f"{drive_of(o['drive'])}, {o['cylinder']} cylinder, {o['impact']} impacts: "
        f"played at {float(speed):g}× real time, {fps:.3g} frames/s; the stop the "
        "slider hits flashes red",
        fontsize=10,
    )

    def update(k: int) -> list:
        t = times[k]
        flash = {"right": bool(flash_at[k, 0]), "left": bool(flash_at[k, 1])}
        changed = drawing.update(pts.at(k), flash)
        clock.set_text(f"t = {t:.3f} s")
        for cursor, dot, y in moving_traces.values():
            cursor.set_xdata([t, t])
            dot.set_data([t], [y[idx[k]]])
            changed = [*changed, cursor, dot]
        return [*changed, clock]

    artists = update(0)
    bar = tqdm(total=len(idx), desc=f"animate {path.name}", unit="frame", disable=not progress)
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        if fmt == ".gif":
            _write_gif(fig, artists, update, len(idx), path, float(fps), bar)
        else:
            _write_mp4(fig, artists, update, len(idx), path, float(fps), bar)
    finally:
        bar.close()
    return str(path)


def _frames(fig, artists, update, n: int, bar):
    """Blit: draw the still parts once, then per frame restore them and draw
    only the moving artists; yields each frame as an (h, w, 3) uint8 array."""
    for a in artists:
        a.set_animated(True)
    canvas = fig.canvas
    canvas.draw()
    fig.set_layout_engine("none")  # the layout of the first draw, kept
    background = canvas.copy_from_bbox(fig.bbox)
    for k in range(n):
        canvas.restore_region(background)
        for a in update(k):
            fig.draw_artist(a)
        yield np.asarray(canvas.buffer_rgba())[..., :3]
        bar.update(1)


def _write_gif(fig, artists, update, n: int, path: Path, fps: float, bar) -> None:
    """The blitted frames, quantised to one palette; Pillow writes them."""
    from PIL import Image

    frames = []
    palette = None
    for rgb in _frames(fig, artists, update, n, bar):
        img = Image.fromarray(rgb.copy())
        if palette is None:  # one palette for every frame (the figure's colours are few)
            palette = img.quantize(colors=255, method=Image.Quantize.FASTOCTREE)
        frames.append(img.quantize(palette=palette, dither=Image.Dither.NONE))
    frames[0].save(
        path,
        save_all=True,
        append_images=frames[1:],
        duration=round(1000.0 / fps),  # whole centiseconds: played_fps
        loop=0,
        optimize=False,
    )


def _write_mp4(fig, artists, update, n: int, path: Path, fps: float, bar) -> None:
    """The blitted frames as raw RGB into ffmpeg (H.264, yuv420p: plays
    everywhere; odd sizes padded to even)."""
    import subprocess

    from matplotlib import rcParams

    w, h = fig.canvas.get_width_height(physical=True)
    cmd = [
        rcParams["animation.ffmpeg_path"], "-y", "-loglevel", "error",
        "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{w}x{h}", "-r", f"{fps:g}", "-i", "-",
        "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-vcodec", "libx264", "-pix_fmt", "yuv420p",
        "-metadata", f"title={path.stem}", "-metadata", "artist=islider_rs", os.fspath(path),
    ]  # fmt: skip
    proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stderr=subprocess.PIPE)
    assert proc.stdin is not None and proc.stderr is not None
    try:
        for rgb in _frames(fig, artists, update, n, bar):
            proc.stdin.write(np.ascontiguousarray(rgb).tobytes())
    except BrokenPipeError:  # ffmpeg stopped: its message below
        pass
    finally:
        try:
            proc.stdin.close()  # ffmpeg ends (also when Ctrl-C stopped the frames)
        except BrokenPipeError:
            pass
        err = proc.stderr.read().decode(errors="replace").strip()
        proc.stderr.close()
        code = proc.wait()
    if code != 0:
        raise RuntimeError(f"ffmpeg failed writing {path} (exit {code}): {err.splitlines()[-1:]}")
