"""report.md states no fixed conclusion: every sentence that concludes
something is chosen by comparing the numbers, so changing a number flips
the sentence."""

import copy
import re

import pytest

import islider_rs as isl
from islider_rs.reproduce import report, runs, table, template


@pytest.fixture(scope="module")
def numbers():
    """The numbers of a quick reproduction, as report_fields takes them."""
    p = isl.Params()
    r = runs.run_all(p, quick=True)
    stats = {k: runs.startup(v) for k, v in r.items() if k.startswith("dc_")}
    tq = runs.torques(r)
    kin = r["kin_pneumatic"]
    return {
        "p": p,
        "rows": table.table_rows(p, r, stats, tq),
        "stats": stats,
        "tq": tq,
        "stops": runs.stop_behaviour(kin),
        "kin_loss": float(kin.metrics["impact_loss"]),
        "dt_kin": r["dt_kin"],
        "dt_dc": r["dt_dc"],
    }


def _text(n, **changes) -> str:
    n = copy.deepcopy(n)
    for path, value in changes.items():
        *keys, last = path.split("__")
        d = n
        for k in keys:
            d = d[k]
        d[last] = value
    return report.report_text(report.report_fields(**n))


def _row(n, key):
    return next(r for r in n["rows"] if r["key"] == key)


def test_the_template_states_no_conclusion_of_its_own():
    for words in (
        "holds",
        "lies between",
        "lies outside",
        "hardly",
        "shorter",
        "longer",
        "overshoots",
        "cannot see",
        "instead of",
        "at the stops, as in the paper",
        "within its rounding",
        "equal the exact",
        "never adds energy",
        "creates energy",
        "needs angular impulses",
        "Paper defaults",
    ):
        assert words not in template.REPORT, words


def test_every_field_is_filled(numbers):
    text = _text(numbers)
    assert "${" not in text and "$" not in re.sub(r"\$\S*\$", "", text.split("| quantity")[0])
    for name in ("fig5.png", "fig6.png", "fig6_spring.png", "torque.png", "| quantity |"):
        assert name in text


def test_the_paper_defaults_conclusions(numbers):
    text = _text(numbers)
    for words in (
        "Paper defaults throughout",
        "jump at a–d and are zero at the stops, as in the paper",
        "the same to the millimetre",
        "equal the exact",
        "shorter, as reading them off sampled curves would give",
        "within its rounding",
        "which never adds energy",
        "creates energy each time the slider leaves a stop",
        "the paper's 70 rad/s lies between the two",
        "so the armature settles near",
        "overshoots,",
        "ours settles earlier than 0.8 s",
        "ours are lower",
        "adds only",
        "So at 4 rad/s the claim holds for the torque.",
        "Under the DC motor it hardly matters",
        'we cannot see the "faster responses"',
        "Even at constant speed the plastic law needs angular impulses",
    ):
        assert words in text, words


def test_conclusions_follow_the_numbers(numbers):
    n = numbers
    pp, pc = "stats__dc_pneumatic_plastic", "stats__dc_pneumatic_continuous"
    sp = "stats__dc_spring_plastic"
    cases = [
        ({f"{pp}__omega_avg_late": 60.0, f"{pc}__omega_avg_late": 65.0}, "lies outside both"),
        ({"tq__spring__diff_rms": 0.0}, "the claim does not hold for the torque"),
        ({"tq__hooke__diff_rms": 1.0}, "no less"),
        ({f"{pp}__current_late": 10.0}, "yet the armature settles near 10 A"),
        ({f"{pp}__t_settle": 0.9, f"{pc}__t_settle": 1.0}, "ours settles later than 0.8 s"),
        ({f"{pp}__t_settle": float("nan")}, "never"),
        ({f"{pp}__current_peak": 81.0, f"{pc}__current_peak": 79.0}, "within the 5 %"),
        ({f"{pp}__omega_max": 1.0, f"{pc}__omega_max": 1.0}, "does not overshoot"),
        ({f"{pp}__event_loss_min": -2.0}, "which here adds up to 2 J"),
        ({f"{pc}__leave_loss_max": 1.0, f"{pc}__leave_loss_min": 1.0}, "creates no energy"),
        ({f"{sp}__current_peak": 60.0}, "Under the DC motor it matters"),
        ({f"{sp}__t_reach": 0.3}, 'we see the "faster responses" of the pneumatic model'),
        ({f"{sp}__t_reach": 0.1}, 'we do not see the "faster responses"'),
        ({"stops__held_speed": 0.01}, "are not zero at the stops (up to 0.01 m/s), unlike"),
        ({"stops__jump_speed": 0.0}, "do not jump at every one of a–d"),
        ({"kin_loss": 0.0}, "the plastic law needs no angular impulses"),
        ({"p": isl.Params(k=50.0)}, "except k = 50"),
    ]
    for changes, words in cases:
        text = _text(n, **changes)
        assert words in text, (changes, words)


def test_dwell_and_angle_comparisons_follow_the_rows(numbers):
    n = copy.deepcopy(numbers)
    _row(n, "dwell_right_exact")["diff"] = -0.002
    _row(n, "dwell_left_exact")["diff"] = -0.003
    _row(n, "theta2")["diff"] = 0.2
    _row(n, "x_max")["diff"] = 0.002
    _row(n, "dwell_left")["ours"] += 1e-3
    text = report.report_text(report.report_fields(**n))
    assert "2.0 ms and 3.0 ms longer" in text
    assert "more than its rounding" in text
    assert "up to 2.0 mm off" in text
    assert "differ by up to 1e+03 µs from the exact" in text
