"""reproduce(): run the paper's section 5, draw the figures, write the
table and the report into one directory."""

from __future__ import annotations

import time
from pathlib import Path

from .._params import Params
from .figures import fig5, fig6, torque_figure
from .report import report_fields, write_report
from .runs import run_all, startup, stop_behaviour, torques
from .table import table_rows, text_table, write_tables


def reproduce(out_dir: str, quick: bool = False, *, echo: bool = True) -> dict:
    """Run the paper's section 5 and write, into ``out_dir``: fig5.png/.svg
    (Fig. 5a–d), fig6.png/.svg (Fig. 6a–b, pneumatic), fig6_spring.png/.svg,
    torque.png/.svg, table.md, table.csv and report.md.

    ``quick=True`` samples more coarsely (for tests). ``echo`` prints the
    table to stdout. Returns ``{"rows": [...], "files": [...], "out_dir": ...,
    "seconds": {...}}``; each row has key, quantity, unit, paper, ours, diff
    (ours − paper, NaN where the paper gives no number) and note.
    """
    t0 = time.perf_counter()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    p = Params()
    runs = run_all(p, quick)
    stats = {k: startup(v) for k, v in runs.items() if k.startswith("dc_")}
    tq = torques(runs)
    rows = table_rows(p, runs, stats, tq)
    t_sim = time.perf_counter() - t0

    files = []
    files += fig5(runs, out)
    files += fig6(runs, out, "pneumatic", "fig6", stats)
    files += fig6(runs, out, "spring", "fig6_spring", stats)
    files += torque_figure(runs, out, tq)
    files += write_tables(rows, out)
    kin = runs["kin_pneumatic"]
    fields = report_fields(
        p,
        rows,
        stats,
        tq,
        stop_behaviour(kin),
        float(kin.metrics["impact_loss"]),
        runs["dt_kin"],
        runs["dt_dc"],
        runs["dc_pneumatic_plastic"],
    )
    files.append(write_report(out, fields))
    seconds = {"simulate": t_sim, "total": time.perf_counter() - t0, "runs": runs["seconds"]}
    if echo:
        print(text_table(rows))
        print(f"\nwrote {len(files)} files to {out} in {seconds['total']:.1f} s")
    return {"rows": rows, "files": files, "out_dir": str(out), "seconds": seconds}
