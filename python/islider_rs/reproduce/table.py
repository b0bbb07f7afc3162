"""The table of the reproduction, as data (one dict per row: key, quantity,
case, unit, paper, ours, diff = ours − paper, note) and as text: for the
terminal, Markdown (table.md, the report) and CSV (table.csv)."""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Any

import numpy as np

from .._api import critical_angles
from .._params import Params
from .paper import OMEGA, PAPER, SETTLE_BAND, T_AVG, T_DC
from .runs import CYLINDERS, DC_CYLINDERS, IMPACTS

COLUMNS = ("key", "quantity", "case", "unit", "paper", "ours", "diff", "note")


def _row(key, quantity, case, unit, paper, ours, note="") -> dict[str, Any]:
    diff = ours - paper if isinstance(paper, (int, float)) and not math.isnan(paper) else math.nan
    return {
        "key": key,
        "quantity": quantity,
        "case": case,
        "unit": unit,
        "paper": paper,
        "ours": ours,
        "diff": diff,
        "note": note,
    }


def table_rows(p: Params, runs, stats, tq) -> list[dict[str, Any]]:
    """The rows, in order: geometry, constant speed, DC startups, torques."""
    nan = math.nan
    crit = critical_angles(p)
    th = np.degrees(crit)
    m = runs["kin_pneumatic"].metrics
    k4 = f"{OMEGA:g} rad/s"
    rows = [
        _row(
            f"theta{i + 1}",
            f"critical angle θ{i + 1}",
            "geometry",
            "deg",
            PAPER["theta_deg"][i],
            float(th[i]),
            "eqs. (1), (5)",
        )
        for i in range(4)
    ]
    rows += [
        _row(
            "dwell_right",
            "dwell at the right stop (stage 1)",
            k4,
            "s",
            PAPER["dwell_right"],
            float(m["dwell_right"]),
            "metrics['dwell_right']",
        ),
        _row(
            "dwell_right_exact",
            "  exact 2θ1/ω",
            k4,
            "s",
            PAPER["dwell_right"],
            float(2 * crit[0] / OMEGA),
            "paper read it off sampled curves",
        ),
        _row(
            "dwell_left",
            "dwell at the left stop (stage 2)",
            k4,
            "s",
            PAPER["dwell_left"],
            float(m["dwell_left"]),
            "metrics['dwell_left']",
        ),
        _row(
            "dwell_left_exact",
            "  exact (θ3 − θ2)/ω",
            k4,
            "s",
            PAPER["dwell_left"],
            float((crit[2] - crit[1]) / OMEGA),
            "",
        ),
        _row(
            "x_min",
            "cylinder length, minimum",
            k4,
            "m",
            PAPER["x_min"],
            float(m["x_min"]),
            "Fig. 5d",
        ),
        _row(
            "x_max",
            "cylinder length, maximum",
            k4,
            "m",
            PAPER["x_max"],
            float(m["x_max"]),
            "Fig. 5d",
        ),
    ]
    for cyl in DC_CYLINDERS:
        for imp in IMPACTS:
            s = stats[f"dc_{cyl}_{imp}"]
            case = f"DC, {cyl}, {imp}"
            rows += [
                _row(
                    f"omega_avg_{cyl}_{imp}",
                    f"mean crank speed, t ∈ [{T_AVG:g}, {T_DC:g}] s",
                    case,
                    "rad/s",
                    PAPER["omega_mean"],
                    s["omega_avg_late"],
                    "Fig. 6a",
                ),
                _row(
                    f"omega_mean_{cyl}_{imp}",
                    "  mean crank speed, last revolution",
                    case,
                    "rad/s",
                    PAPER["omega_mean"],
                    s["omega_mean_rev"],
                    "metrics['omega_mean']",
                ),
                _row(
                    f"t_reach_{cyl}_{imp}",
                    "  first t with θ̇ ≥ that mean",
                    case,
                    "s",
                    PAPER["t_mean"],
                    s["t_reach"],
                    f"paper: 'after {PAPER['t_mean']:g} s'",
                ),
                _row(
                    f"t_settle_{cyl}_{imp}",
                    f"  1-rev mean within ±{100 * SETTLE_BAND:g} % after",
                    case,
                    "s",
                    PAPER["t_mean"],
                    s["t_settle"],
                    "running mean, 1 revolution",
                ),
                _row(
                    f"current_peak_{cyl}_{imp}",
                    "  peak armature current",
                    case,
                    "A",
                    PAPER["current_peak"],
                    s["current_peak"],
                    f"at t = {s['t_current_peak']:.3f} s; paper: read from Fig. 6b",
                ),
                _row(
                    f"omega_fluct_{cyl}_{imp}",
                    "  speed fluctuation (max − min)/mean",
                    case,
                    "1",
                    nan,
                    s["omega_fluct"],
                    "last revolution",
                ),
            ]
    for cyl in CYLINDERS:
        rows.append(
            _row(
                f"torque_rms_{cyl}",
                "RMS driving torque",
                f"{k4}, {cyl}",
                "N m",
                nan,
                tq[cyl]["rms"],
                "last complete revolution",
            )
        )
    for cyl in CYLINDERS[1:]:
        rows.append(
            _row(
                f"torque_diff_rms_{cyl}",
                "  RMS of (model − pneumatic) torque",
                f"{k4}, {cyl}",
                "N m",
                nan,
                tq[cyl]["diff_rms"],
                "one revolution from θ = 0",
            )
        )
    return rows


def _fmt(v: Any, unit: str) -> str:
    """A number of the table: the digits its unit warrants."""
    if isinstance(v, str):
        return v
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "—"
    if unit == "deg":
        return f"{v:.3f}"
    if unit == "s":
        return f"{v:.6f}" if abs(v) < 10 else f"{v:.3f}"
    if unit == "m":
        return f"{v:.6f}" if abs(v) >= 5e-7 else "0.000000"
    return f"{v:.4g}" if abs(v) < 1 else f"{v:.2f}"


def _paper_fmt(row) -> str:
    v = row["paper"]
    if isinstance(v, float) and math.isnan(v):
        return "—"
    if row["key"].startswith("current_peak"):
        return f"≈{v:g} (fig.)"  # read off the figure
    if row["key"].startswith(("omega_avg", "omega_mean", "t_reach", "t_settle")):
        return f"≈{v:g}"  # "reaches its averaged speed 70 rad/s after 0.8 s"
    return f"{v:g}"


def markdown_table(rows) -> str:
    lines = [
        "| quantity | case | unit | paper | ours | ours − paper | note |",
        "|---|---|---|---:|---:|---:|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['quantity'].strip()} | {r['case']} | {r['unit']} | {_paper_fmt(r)} | "
            f"{_fmt(r['ours'], r['unit'])} | {_fmt(r['diff'], r['unit'])} | {r['note']} |"
        )
    return "\n".join(lines) + "\n"


def text_table(rows) -> str:
    w = max(len(r["quantity"]) for r in rows)
    wc = max(len(r["case"]) for r in rows)
    head = (
        f"{'quantity':<{w}}  {'case':<{wc}}  {'unit':>5}  {'paper':>12}  {'ours':>10}  "
        f"{'ours-paper':>10}"
    )
    lines = [head, "-" * len(head)]
    for r in rows:
        lines.append(
            f"{r['quantity']:<{w}}  {r['case']:<{wc}}  {r['unit']:>5}  {_paper_fmt(r):>12}  "
            f"{_fmt(r['ours'], r['unit']):>10}  {_fmt(r['diff'], r['unit']):>10}"
        )
    return "\n".join(lines)


def write_tables(rows, out: Path) -> list[str]:
    """Write table.md and table.csv into ``out``; returns their paths."""
    md = out / "table.md"
    md.write_text(markdown_table(rows), encoding="utf-8")
    path = out / "table.csv"
    with path.open("w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        w.writeheader()
        for r in rows:
            w.writerow(
                {
                    k: (
                        ""
                        if isinstance(v, float) and math.isnan(v)
                        else (v.strip() if isinstance(v, str) else repr(float(v)))
                    )
                    for k, v in r.items()
                }
            )
    return [str(md), str(path)]
