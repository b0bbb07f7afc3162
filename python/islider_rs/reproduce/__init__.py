"""Reproduce the paper's section 5 (Fig. 5, Fig. 6 and its numbers) side by side
with ours: figures (PNG + SVG), a table (stdout, table.md, table.csv) and a
one-page report.md whose conclusions are computed from the numbers.

    paper.py     what the paper states, and its section 5 conditions
    runs.py      the simulations and the numbers taken from them
    figures.py   Fig. 5, Fig. 6 and the torque figure
    table.py     the table as data, and as text, Markdown and CSV
    template.py  the text of report.md, with fields
    report.py    the fields: numbers, and conclusions chosen by comparing them
    main.py      reproduce(): all of it into one directory

Everything physical comes from the Rust core (:func:`islider_rs.simulate`,
:func:`islider_rs.critical_angles`); this package only runs it, plots and writes.

    >>> from islider_rs.reproduce import reproduce
    >>> out = reproduce("islider-reproduce")        # doctest: +SKIP
    >>> [r["key"] for r in out["rows"]][:4]          # doctest: +SKIP
    ['theta1', 'theta2', 'theta3', 'theta4']
"""

from .main import reproduce
from .paper import OMEGA, PAPER, SETTLE_BAND, T_AVG, T_DC, VT

__all__ = ["OMEGA", "PAPER", "SETTLE_BAND", "T_AVG", "T_DC", "VT", "reproduce"]
