"""The cam rise laws (docs/model.md §9): the textbook peak coefficients,
a unit rise, continuity of s, v, a at the segment joints, derivatives by
finite differences, and an unknown law named with a did-you-mean."""

import numpy as np
import pytest

import islider_rs as isl

U = np.linspace(0.0, 1.0, 400_001)
PEAKS = {  # C_v, C_a, C_j and the relative tolerance of the printed digits
    "cycloidal": ((2.0, 2 * np.pi, 4 * np.pi**2), 1e-9),
    "poly345": ((1.875, 5.7735, 60.0), 1e-4),
    "modified_sine": ((1.76, 5.528, 69.47), 1e-3),
}


def test_the_laws_are_the_core_choices():
    assert isl.CHOICES["cam_law"] == ("cycloidal", "modified_sine", "poly345")


@pytest.mark.parametrize("law", sorted(PEAKS))
def test_peak_coefficients(law):
    r = isl.cam_law(law, U)
    want, rtol = PEAKS[law]
    got = [np.abs(r[k]).max() for k in ("v", "a", "j")]
    np.testing.assert_allclose(got, want, rtol=rtol)


def test_modified_sine_exact_coefficients():
    r = isl.cam_law("modified_sine", U)
    a_peak = 4 * np.pi**2 / (np.pi + 4)
    np.testing.assert_allclose(
        [np.abs(r[k]).max() for k in ("v", "a", "j")],
        [a_peak / np.pi, a_peak, 4 * np.pi * a_peak],
        rtol=1e-9,
    )
    # the acceleration peaks at the joints u = 1/8 and 7/8
    k = isl.cam_law("modified_sine", np.array([0.125, 0.875]))
    np.testing.assert_allclose(k["a"], [a_peak, -a_peak], rtol=1e-14)


@pytest.mark.parametrize("law", sorted(PEAKS))
def test_unit_rise_dwells_and_symmetry(law):
    r = isl.cam_law(law, np.array([0.0, 1.0]))
    np.testing.assert_allclose(r["s"], [0.0, 1.0], atol=1e-15)
    np.testing.assert_allclose(r["v"], [0.0, 0.0], atol=1e-14)
    np.testing.assert_allclose(r["a"], [0.0, 0.0], atol=1e-12)
    out = isl.cam_law(law, np.array([-0.5, 1.5]))
    assert list(out["s"]) == [0.0, 1.0]
    for k in ("v", "a", "j"):
        assert list(out[k]) == [0.0, 0.0]
    u = np.linspace(0, 1, 101)
    np.testing.assert_allclose(isl.cam_law(law, u)["s"] + isl.cam_law(law, 1 - u)["s"], 1.0,
                               atol=1e-14)  # fmt: skip
    assert (np.diff(isl.cam_law(law, u)["s"]) > 0).all()


def test_modified_sine_continuous_at_its_joints():
    eps = 1e-10
    for joint in (0.125, 0.875):
        r = isl.cam_law("modified_sine", np.array([joint - eps, joint + eps]))
        for k in ("s", "v", "a", "j"):
            assert abs(r[k][1] - r[k][0]) < 1e-7, (joint, k)


@pytest.mark.parametrize("law", sorted(PEAKS))
def test_derivatives_by_finite_differences(law):
    h = 1e-5
    u = np.linspace(0.01, 0.99, 197)
    u = u[(np.abs(u - 0.125) > 3 * h) & (np.abs(u - 0.875) > 3 * h)]
    r0, rp, rm = (isl.cam_law(law, u + s) for s in (0.0, h, -h))
    for f, df, tol in (("s", "v", 1e-8), ("v", "a", 1e-7), ("a", "j", 1e-5)):
        np.testing.assert_allclose(r0[df], (rp[f] - rm[f]) / (2 * h), atol=tol, err_msg=df)


def test_errors_and_shapes():
    with pytest.raises(isl.UnknownNameError, match="did you mean 'cycloidal'") as exc:
        isl.cam_law("cycloid", [0.5])
    assert exc.value.param == "cam_law" and exc.value.rule == 15
    with pytest.raises(isl.UnknownNameError):
        isl.cam_law(3, [0.5])
    with pytest.raises(ValueError, match="u=NaN must be finite"):
        isl.cam_law("poly345", [0.2, np.nan])
    with pytest.raises(TypeError, match="u must be"):
        isl.cam_law("poly345", ["a"])
    r = isl.cam_law("poly345", np.full((2, 3), 0.5))
    assert r["s"].shape == (2, 3) and isl.cam_law("poly345", 0.5)["s"].shape == ()
    np.testing.assert_allclose(r["s"], 0.5, atol=1e-15)
