"""islider_rs.reproduce: the paper's section 5 side by side with ours."""

import csv
import math

import numpy as np
import pytest
from matplotlib.image import imread

from islider_rs.reproduce import reproduce


@pytest.fixture(scope="module")
def rep(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce")
    return reproduce(str(out), quick=True, echo=False), out


def _rows(rep):
    return {r["key"]: r for r in rep[0]["rows"]}


def test_writes_every_file(rep):
    result, out = rep
    names = {
        f"{stem}.{ext}"
        for stem in ("fig5", "fig6", "fig6_spring", "torque")
        for ext in ("png", "svg")
    } | {"table.md", "table.csv", "report.md"}
    assert {p.name for p in out.iterdir()} >= names
    assert sorted(result["files"]) == sorted(str(out / n) for n in names)
    for name in names:
        assert (out / name).stat().st_size > 0, name


@pytest.mark.parametrize("stem", ["fig5", "fig6", "fig6_spring", "torque"])
def test_pngs_are_images(rep, stem):
    img = imread(rep[1] / f"{stem}.png")
    assert img.ndim == 3 and img.shape[0] > 300 and img.shape[1] > 600
    assert np.ptp(img[..., :3]) > 0.5  # not blank


def test_critical_angles_match_the_paper(rep):
    rows = _rows(rep)
    for i, paper in enumerate((39.9, 124.5, 235.5, 320.1), 1):
        r = rows[f"theta{i}"]
        assert r["paper"] == paper
        assert abs(r["ours"] - paper) < 0.05


def test_dwell_times_match_the_paper(rep):
    rows = _rows(rep)
    assert abs(rows["dwell_right"]["ours"] - 0.346) < 0.002
    assert abs(rows["dwell_left"]["ours"] - 0.482) < 0.002
    assert rows["dwell_right_exact"]["ours"] == pytest.approx(0.347915, abs=1e-6)
    assert rows["dwell_left_exact"]["ours"] == pytest.approx(0.483998, abs=1e-6)
    # the simulated (event-located) dwell equals the exact one
    assert rows["dwell_right"]["ours"] == pytest.approx(rows["dwell_right_exact"]["ours"], abs=1e-9)
    assert rows["dwell_left"]["ours"] == pytest.approx(rows["dwell_left_exact"]["ours"], abs=1e-9)


def test_cylinder_range_and_startup_numbers(rep):
    rows = _rows(rep)
    assert rows["x_min"]["ours"] == pytest.approx(0.055, abs=1e-6)
    assert rows["x_max"]["ours"] == pytest.approx(0.095, abs=1e-6)
    for imp in ("plastic", "continuous"):
        mean = rows[f"omega_avg_pneumatic_{imp}"]["ours"]
        assert 50 < mean < 90  # the paper: about 70 rad/s
        assert abs(rows[f"omega_mean_pneumatic_{imp}"]["ours"] - mean) < 2
        assert 0 < rows[f"t_reach_pneumatic_{imp}"]["ours"] < 0.8
        assert 0 < rows[f"current_peak_pneumatic_{imp}"]["ours"] < 150  # VT / Ra = 150 A
    # plastic impacts dissipate, so they settle slower than the continuous law
    assert (
        rows["omega_avg_pneumatic_plastic"]["ours"] < rows["omega_avg_pneumatic_continuous"]["ours"]
    )
    assert rows["torque_rms_spring"]["ours"] > rows["torque_rms_pneumatic"]["ours"] > 0


def test_table_files_agree_with_the_rows(rep):
    result, out = rep
    with open(out / "table.csv", newline="", encoding="utf-8") as f:
        table = list(csv.DictReader(f))
    assert [r["key"] for r in table] == [r["key"] for r in result["rows"]]
    for row, ours in zip(table, result["rows"], strict=True):
        assert float(row["ours"]) == ours["ours"] or math.isnan(ours["ours"])
    md = (out / "table.md").read_text(encoding="utf-8")
    assert "39.868" in md and "0.347915" in md
    report = (out / "report.md").read_text(encoding="utf-8")
    for name in ("fig5.png", "fig6.png", "fig6_spring.png", "torque.png", "plastic"):
        assert name in report
