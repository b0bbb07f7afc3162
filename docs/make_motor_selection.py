"""Draw the figures of docs/motor_selection.md and print the table its
worked example quotes: the example catalogue (illustrative values, not a
vendor's) on the paper's design, as ``islider select-motor --example``
runs it.

    python docs/make_motor_selection.py [--out docs/img]
"""

from __future__ import annotations

import argparse
import warnings
from pathlib import Path

import islider_rs as isl
from islider_rs import charts

HERE = Path(__file__).resolve().parent

#: The worked example: what `islider select-motor --example` sets.
EXAMPLE = dict(
    gear_ratios=[1, 2, 3, 5, 7, 10],
    crank_speed="600 rpm",
    criterion="torque_cont",
    inertia_ratio_max=10.0,
    targets={"dwell_right": ("19 ms", None), "period": (None, "105 ms")},
    t_end=10.0,
    until="settled",
)


def worked_example() -> isl.MotorSelection:
    """The worked example's selection (the example catalogue on the paper's design)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", isl.NotSettledWarning)  # the table's settled column
        return isl.select_motor(
            isl.Params(), isl.MotorCatalogue.example(), progress=False, **EXAMPLE
        )


HEAD = ("motor", "ratio", "passes", "utilisation", "binding", "period [ms]",
        "dwell_right [ms]", "why not")  # fmt: skip


def table_rows(sel: isl.MotorSelection) -> list[str]:
    """Every candidate as a Markdown table row, in the order the worked
    example shows them: the passing rows ranked, then the misses, nearest
    first."""
    t = sel.table
    rest = t[~t["passes"]].sort_values("utilisation", kind="stable", na_position="last")
    return [
        f"| {r.motor} | {r.gr:g}:1 | {'yes' if r.passes else 'no'} | {r.utilisation:.3f} | "
        f"{r.binding} | {r.period * 1e3:.1f} | {r.dwell_right * 1e3:.2f} | {r.failure} |"
        for r in [*sel.ranked.itertuples(), *rest.itertuples()]
    ]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=HERE / "img")
    args = ap.parse_args()
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    sel = worked_example()
    written = charts.motor_selection(sel, out=out / "motor_selection")
    written += charts.utilisation_chart(sel, n=5, out=out / "motor_utilisation")
    for f in written:
        if f.endswith(".svg"):
            Path(f).unlink()  # the docs show the PNGs
        else:
            print(f)
    # the rows the worked example quotes: the six best, then the six nearest misses
    n_pass = len(sel.ranked)
    rows = table_rows(sel)
    print(sel)
    print("| " + " | ".join(HEAD) + " |")
    print("|---" * len(HEAD) + "|")
    print("\n".join(rows[:6] + rows[n_pass : n_pass + 6]))
    t = sel.table
    unsettled = t[(t["status"] == 0) & ~t["settled"]]
    print(f"not settled by t_end: {len(unsettled)}: {sorted(set(unsettled['motor']))}")


if __name__ == "__main__":
    main()
