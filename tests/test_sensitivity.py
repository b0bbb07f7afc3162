"""isl.sensitivity: against the analytic derivatives of the kinematic dwell
times at constant speed (from eqs. 1 and 5, derived here), the elasticity's
definition, and the places it must refuse a number (a discrete metric, a
design on a rule boundary)."""

import math

import numpy as np
import pytest

import islider_rs as isl

OMEGA = 4.0
CONST = dict(drive=isl.ConstantSpeed(omega=OMEGA), t_end=3.15, dt=1e-3)


def _dwell_derivatives(p: isl.Params) -> dict[tuple[str, str], float]:
    """d(dwell time)/d(param) [s/m] at constant speed, in closed form.

    cos θ = A = (l1² + c² − L²) / (2 l1 c), c = l1 + d (θ1) or l1 + e (θ2):
    ∂A/∂c = (c² − l1² + L²) / (2 l1 c²), ∂A/∂l1 (c fixed) = (l1² − c² + L²) / (2 l1² c),
    ∂A/∂L = −L / (l1 c); dθ = −dA / sin θ. dwell_right = 2 θ1/ω,
    dwell_left = (θ3 − θ2)/ω = (2π − 2 θ2)/ω."""
    l1, big_l = p.l1, p.l2 + p.l3 + p.ls
    out = {}
    for metric, stop, sign in (("dwell_right", p.d, 2.0), ("dwell_left", p.e, -2.0)):
        c = l1 + stop
        a = (l1**2 + c**2 - big_l**2) / (2 * l1 * c)
        s = math.sqrt(1 - a * a)
        da_dc = (c**2 - l1**2 + big_l**2) / (2 * l1 * c**2)
        da_dl1 = (l1**2 - c**2 + big_l**2) / (2 * l1**2 * c)
        da_dl = -big_l / (l1 * c)
        k = -sign / (s * OMEGA)
        stop_name = "d" if metric == "dwell_right" else "e"
        other = "e" if metric == "dwell_right" else "d"
        out[metric, stop_name] = k * da_dc
        out[metric, other] = 0.0
        out[metric, "l1"] = k * (da_dl1 + da_dc)  # c = l1 + stop moves with l1
        out[metric, "ls"] = k * da_dl
    return out


def test_dwell_derivatives_match_the_closed_form():
    p = isl.Params()
    sen = isl.sensitivity(p, names=["d", "e", "l1", "ls"], rel_step=1e-4, **CONST)
    for (m, k), want in _dwell_derivatives(p).items():
        got = float(sen.derivative.sel(metric=m, param=k))
        if want == 0.0:
            assert got == 0.0, (m, k, got)
        else:
            assert abs(got / want - 1) < 1e-6, (m, k, got, want)
            # the error estimate is small and says so
            assert float(sen.error.sel(metric=m, param=k)) < 1e-6 * abs(want)
        assert sen.note.sel(metric=m, param=k) == ""
    # elasticity = ∂m/∂p · p / m, with the metric's value at the design
    t_right = 2 * isl.critical_angles(p)[0] / OMEGA
    assert float(sen.value.sel(metric="dwell_right")) == pytest.approx(t_right, rel=1e-12)
    e = float(sen.elasticity.sel(metric="dwell_right", param="d"))
    assert e == pytest.approx(_dwell_derivatives(p)["dwell_right", "d"] * p.d / t_right, rel=1e-6)
    assert sen.derivative.dims == ("metric", "param")


def test_one_batch_of_1_plus_4k_designs():
    sen = isl.sensitivity(isl.Params(), names=["d", "e"], rel_step=1e-3, **CONST)
    s = sen.samples
    assert s.sizes["design"] == 1 + 4 * 2
    assert sorted(s["offset"].values[s["param"].values == "d"]) == [-2, -1, 1, 2]
    d = s["d"].values[s["param"].values == "d"]
    assert np.allclose(np.sort(d), 0.16 + np.array([-2, -1, 1, 2]) * 1.6e-4, rtol=0, atol=1e-15)
    assert sen.step == {"d": pytest.approx(1.6e-4), "e": pytest.approx(7e-5)}


def test_says_where_it_is_not_differentiable():
    # e within 2 steps of d: e + 2h breaks the stop order
    p = isl.Params(e=0.16 - 1.2e-5)
    sen = isl.sensitivity(p, names=["d", "e"], rel_step=1e-4, **CONST)
    note = str(sen.note.sel(metric="dwell_left", param="e"))
    assert "rule boundary" in note and "stops_not_ordered" in note
    assert np.isnan(sen.derivative.sel(metric="dwell_left", param="e"))
    # a count is never differentiated
    rev = str(sen.note.sel(metric="revolutions", param="d"))
    assert "discrete" in rev and np.isnan(sen.derivative.sel(metric="revolutions", param="d"))


@pytest.mark.parametrize(
    "kw, exc, text",
    [
        ({"names": ["dd"]}, isl.UnknownNameError, "dd"),
        ({"names": ["d", "d"]}, ValueError, "twice"),
        ({"rel_step": 0.5}, ValueError, "rel_step"),
        ({"names": ["mu"], "p": isl.Params(mu=0.0)}, ValueError, "steps"),
    ],
)
def test_bad_input_names_the_argument(kw, exc, text):
    args = {"p": isl.Params(), "names": ["d"], **CONST}
    with pytest.raises(exc) as info:
        isl.sensitivity(**{**args, **kw})
    assert text in str(info.value)
