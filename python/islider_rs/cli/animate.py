"""``islider animate``: one design's run (the options of ``islider
simulate``; default the paper's design at DC start-up from rest for 2 s),
written as an animation of the linkage beside its traces (GIF, or MP4 with
ffmpeg), with a progress bar."""

from __future__ import annotations

import time

from .parser import CliError
from .simulate import run_design


def cmd_animate(args) -> int:
    from ..charts.animate import animate, check_output

    try:  # before the run: a wrong suffix or a missing ffmpeg costs nothing
        check_output(args.out)
    except ValueError as exc:
        raise CliError(f"argument --out: {exc}") from exc
    except FileNotFoundError as exc:
        raise CliError(str(exc)) from exc
    r, _ = run_design(args)
    start = time.perf_counter()
    try:
        path = animate(
            r,
            out=args.out,
            fps=args.fps,
            speed=args.speed,
            units=args.units,
            progress=not args.no_progress,
        )
    except (ValueError, TypeError) as exc:
        raise CliError(f"argument --out/--fps/--speed: {exc}") from exc
    except FileNotFoundError as exc:  # ffmpeg missing: the message names it
        raise CliError(str(exc)) from exc
    except OSError as exc:
        raise CliError(f"argument --out: cannot write {args.out}: {exc.strerror or exc}") from exc
    wall = time.perf_counter() - start
    print(f"wrote {path} ({r.t[-1]:.3g} s of the run, rendered in {wall:.2f} s)")
    return 0
