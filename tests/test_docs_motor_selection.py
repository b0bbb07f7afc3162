"""docs/motor_selection.md's worked example quotes what the package
computes: its summary and every row of its table are what
docs/make_motor_selection.py computes from a fresh select_motor run (so a
change of the model or of the example catalogue that moves a quoted
number fails here until the docs are regenerated)."""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

DOCS = Path(__file__).resolve().parent.parent / "docs"


def test_the_worked_example_quotes_a_fresh_run():
    spec = importlib.util.spec_from_file_location(
        "make_motor_selection", DOCS / "make_motor_selection.py"
    )
    assert spec is not None and spec.loader is not None
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    text = (DOCS / "motor_selection.md").read_text()
    example = text[text.index("## A worked example") :]
    example = example[: example.index("\n## ", 1)]
    quoted = [
        line
        for line in example.splitlines()
        if line.startswith("| ") and not line.startswith(("| motor ", "| … "))
    ]
    sel = script.worked_example()
    fresh = script.table_rows(sel)
    assert len(quoted) >= 8
    assert [line for line in quoted if line not in fresh] == []
    n_pass, best = len(sel.ranked), sel.best
    summary = re.search(r"(\d+) candidates \((\d+) motors x (\d+) gear ratios\), (\d+) pass; "
                        r"best by (\w+): (\S+) at gear ratio (\S+)", example)  # fmt: skip
    assert summary is not None
    assert summary.groups() == (
        str(len(sel.table)),
        str(len(sel.catalogue)),
        str(len(sel.gear_ratios)),
        str(n_pass),
        sel.criterion,
        best["motor"],
        f"{best['gr']:g}",
    )
