"""Draw the figures of docs/drawings.md and docs/model.md §1 with the
package's own charts (nothing drawn by hand): the conventions figure, the
poses at θ1…θ4, a frame of the animation of the DC start-up, a target map
an honest sweep map and the loads of the settled DC start-up.

    python docs/make_drawings.py [--out docs/img]
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np
from PIL import Image

import islider_rs as isl
from islider_rs import charts

HERE = Path(__file__).resolve().parent


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=HERE / "img")
    args = ap.parse_args()
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    p = isl.Params()
    written = charts.conventions(p, out=out / "conventions")
    written += charts.poses(p, out=out / "poses")
    # one frame of the animation of the DC start-up (the frame at t = 1.5 s)
    r = isl.simulate(p, isl.DcMotor(), 2.0)
    with tempfile.TemporaryDirectory() as tmp:
        gif = charts.animate(r, out=Path(tmp) / "run.gif", fps=10, progress=False)
        with Image.open(gif) as im:
            im.seek(15)
            im.convert("RGB").save(out / "animation_frame.png")
    written.append(str(out / "animation_frame.png"))
    # the target map of the design_for example: 25 ms and 35 ms at 600 rpm
    omega = 600 * 2 * np.pi / 60
    drive = isl.ConstantSpeed(omega=omega)
    d, e = isl.design_for(0.025, 0.035, drive=drive)
    written += charts.target_map(
        p,
        {"dwell_right": "25 ms", "dwell_left": "35 ms"},
        design=(d, e),
        drive=drive,
        out=out / "target_map",
    )
    # the example sweep's map: 3 x 3 designs, drawn as cells
    ds = isl.sweep(
        {"d": [0.15, 0.16, 0.17], "e": np.linspace(0.06, 0.08, 3)},
        drive=isl.DcMotor(),
        t_end=4.0,
        dt=2e-4,
        until="settled",
        progress=False,
    )
    written += charts.sweep_map(ds, "d", "e", "dwell_right", out=out / "dwell_map_dynamic")
    written += charts.kinematic_map(p, out=out / "dwell_map_kinematic")
    # the loads of the DC start-up, settled (docs/model.md §10)
    r = isl.simulate(p, isl.DcMotor(), 4.0, until="settled", loads=True)
    written += charts.loads(r, out=out / "loads")
    for f in written:
        if f.endswith(".svg"):
            Path(f).unlink()  # the docs show the PNGs
        else:
            print(f)


if __name__ == "__main__":
    main()
