"""The benchmark designs kept in the repository (benches/canonical_designs.csv,
described in benches/README.md): 2,000 feasible designs, and the same
numbers as the team's copy beside the repository when there is one."""

from pathlib import Path

import numpy as np
import pytest

import islider_rs as isl

ROOT = Path(__file__).resolve().parents[1]
CSV = ROOT / "benches" / "canonical_designs.csv"
# the team's reference copy, beside the repository (absent in a plain clone)
SHARED_CSV = (
    Path(__file__).resolve().parents[1].parent / "shared" / "bench" / "canonical_designs.csv"
)
COLUMNS = ("l1", "d", "e", "k", "ms")


def load(path: Path) -> np.ndarray:
    data = np.genfromtxt(path, delimiter=",", names=True)
    assert data.dtype.names == COLUMNS
    return np.column_stack([data[name] for name in COLUMNS])


def test_two_thousand_feasible_designs():
    table = load(CSV)
    assert table.shape == (2000, len(COLUMNS))
    assert np.isfinite(table).all()
    assert len({tuple(row) for row in table}) == 2000  # no design twice
    res = isl.dwell_map(isl.Params(), {name: table[:, j] for j, name in enumerate(COLUMNS)})
    assert (res["status"] == 0).all(), np.flatnonzero(res["status"])[:10]
    assert np.isfinite(res["right"]).all() and np.isfinite(res["left"]).all()


def test_same_as_the_shared_copy():
    if not SHARED_CSV.exists():
        pytest.skip("no shared benchmark copy beside the repository")
    ours, theirs = load(CSV), load(SHARED_CSV)
    assert ours.shape == theirs.shape
    np.testing.assert_array_equal(ours, theirs)
