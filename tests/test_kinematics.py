"""Kinematics (docs/model.md §2) against the paper's numbers, closed
forms, finite differences and the independent reference model."""

import numpy as np
import pytest
import reference_model as ref

import islider_rs as isl

DEG = np.pi / 180


def test_critical_angles_paper():
    t = isl.critical_angles(isl.Params()) / DEG
    np.testing.assert_allclose(t, [39.9, 124.5, 235.5, 320.1], atol=0.05)


def test_dwell_times_at_4_rad_s():
    p = isl.Params()
    right, left = isl.dwell_angles(p)
    assert abs(right / 4.0 - 0.347915) < 5e-7
    assert abs(left / 4.0 - 0.483998) < 5e-7
    r = isl.simulate(p, isl.ConstantSpeed(4.0), 2 * 2 * np.pi / 4 + 0.2)
    assert r.metrics["revolutions"] >= 1
    assert abs(r.metrics["dwell_right"] - right / 4.0) < 1e-9
    assert abs(r.metrics["dwell_left"] - left / 4.0) < 1e-9
    assert abs(r.metrics["period"] - 2 * np.pi / 4.0) < 1e-9


def test_cylinder_range():
    p = isl.Params()
    k = isl.kinematics(p, np.linspace(0, 2 * np.pi, 100_001))
    assert abs(k["x"].min() - 0.055) < 1e-6
    assert abs(k["x"].max() - 0.095) < 1e-6


def test_any_shape_and_any_angle():
    p = isl.Params()
    th = np.linspace(-7, 20, 24).reshape(2, 3, 4)
    k = isl.kinematics(p, th)
    assert k["x"].shape == th.shape
    k2 = isl.kinematics(p, th + 2 * np.pi)
    np.testing.assert_allclose(k2["xd"], k["xd"], atol=1e-12)
    np.testing.assert_array_equal(k2["stage"], k["stage"])
    assert isl.kinematics(p, 0.3)["x"].shape == ()
    with pytest.raises(ValueError, match="theta"):
        isl.kinematics(p, [0.0, np.nan])
    with pytest.raises(TypeError, match="theta"):
        isl.kinematics(p, ["a"])


def test_stage_table():
    p = isl.Params()
    t1, t2, t3, t4 = isl.critical_angles(p)
    eps = 1e-9
    th = np.array([0, t1 - eps, t1 + eps, t2 - eps, t2 + eps, np.pi, t3 - eps, t3 + eps,
                   t4 - eps, t4 + eps])  # fmt: skip
    st = isl.kinematics(p, th)["stage"]
    np.testing.assert_array_equal(st, [1, 1, 3, 3, 2, 2, 2, 3, 3, 1])


def test_against_reference_model(designs):
    th = np.linspace(0, 2 * np.pi, 97)
    for p in designs[:60]:
        k = isl.kinematics(p, th)
        r = ref.kinematics(p.to_dict(), None, th)
        for key in ("x", "x_p", "phi", "phi_p", "xd", "xd_p"):
            np.testing.assert_allclose(k[key], r[key], rtol=1e-9, atol=1e-12, err_msg=key)
        for key in ("x_pp", "phi_pp", "xd_pp"):
            np.testing.assert_allclose(k[key], r[key], rtol=1e-6, atol=1e-8, err_msg=key)
        np.testing.assert_array_equal(k["stage"], r["stage"])


def test_derivatives_by_finite_differences(designs):
    h = 1e-5
    for p in [isl.Params(), *designs]:
        t = isl.critical_angles(p)
        # interior points of each stage (not straddling a critical angle)
        th = np.concatenate([
            np.linspace(-t[0] + 0.01, t[0] - 0.01, 7),
            np.linspace(t[0] + 0.01, t[1] - 0.01, 7),
            np.linspace(t[1] + 0.01, t[2] - 0.01, 7),
            np.linspace(t[2] + 0.01, t[3] - 0.01, 7),
        ])  # fmt: skip
        k0, kp, km = (isl.kinematics(p, th + s) for s in (0.0, h, -h))
        for f in ("x", "phi", "xd"):
            d1 = (kp[f] - km[f]) / (2 * h)
            d2 = (kp[f] - 2 * k0[f] + km[f]) / h**2
            np.testing.assert_allclose(k0[f + "_p"], d1, rtol=1e-6, atol=1e-9)
            np.testing.assert_allclose(k0[f + "_pp"], d2, rtol=1e-3, atol=5e-5)


def test_loop_closure_and_continuity(designs):
    for p in [isl.Params(), *designs[:50]]:
        th = np.linspace(0, 2 * np.pi, 401)
        k = isl.kinematics(p, th)
        l1, r = p.l1, p.l2 + p.l3 + k["x"]
        np.testing.assert_allclose(l1 * np.sin(th) - r * np.sin(k["phi"]), 0, atol=1e-12)
        np.testing.assert_allclose(l1 * np.cos(th) + r * np.cos(k["phi"]) - k["xd"], 0,
                                   atol=1e-12)  # fmt: skip
        for tb in isl.critical_angles(p):
            lo, hi = isl.kinematics(p, np.array([tb - 1e-10, tb + 1e-10]))["x"], None
            k2 = isl.kinematics(p, np.array([tb - 1e-10, tb + 1e-10]))
            for f in ("x", "phi", "xd"):
                assert abs(k2[f][1] - k2[f][0]) < 1e-9, (f, tb)
            del lo, hi


def test_conventional_is_stage_three(designs):
    th = np.linspace(-1, 8, 301)
    for p in [isl.Params(), *designs[:30]]:
        c = isl.kinematics(p, th, mechanism="conventional")
        assert (c["stage"] == 3).all()
        np.testing.assert_allclose(c["x"], p.l2 * 0 + p.ls, atol=0)
        i = isl.kinematics(p, th)
        free = i["stage"] == 3
        for f in ("phi", "phi_p", "phi_pp", "xd", "xd_p", "xd_pp"):
            np.testing.assert_array_equal(c[f][free], i[f][free])
        # textbook slider-crank position
        lam = p.l1 / (p.l2 + p.l3 + p.ls)
        xd = p.l1 * np.cos(th) + (p.l2 + p.l3 + p.ls) * np.sqrt(1 - (lam * np.sin(th)) ** 2)
        np.testing.assert_allclose(c["xd"], xd, rtol=1e-13)


def test_design_stops_inverts_dwell_angles(designs):
    for p in designs:
        right, left = isl.dwell_angles(p)
        d, e = isl.design_stops(right, left, base=p)
        assert abs(d - p.d) < 1e-12 and abs(e - p.e) < 1e-12
    d, e = isl.design_stops(*isl.dwell_angles(isl.Params()), l1=0.065, l2=0.052, l3=0.053,
                            ls=0.075)  # fmt: skip
    assert abs(d - 0.16) < 1e-12 and abs(e - 0.07) < 1e-12


def test_design_stops_errors():
    with pytest.raises(ValueError, match="dwell_angle_right"):
        isl.design_stops(-0.1, 1.0)
    with pytest.raises(ValueError, match="dwell_angle_left"):
        isl.design_stops(1.0, 7.0)
    # the old argument names say what to use instead
    with pytest.raises(TypeError, match="takes 'dwell_angle_right' now"):
        isl.design_stops(dwell_right=1.0, dwell_left=1.0)
    with pytest.raises(ValueError, match="must be < 2π"):
        isl.design_stops(3.0, 3.5)
    # a very long right dwell needs the cylinder shorter than nothing
    with pytest.raises(ValueError, match="no feasible stops.*zero length"):
        isl.design_stops(5.5, 0.5)


def test_dwell_map_matches_dwell_angles(designs):
    d = np.array([p.d for p in designs])
    e = np.array([p.e for p in designs])
    base = isl.Params()
    m = isl.dwell_map(base, {"d": d, "e": e})
    for i in range(len(d)):
        try:
            want = isl.dwell_angles(base.replace(d=d[i], e=e[i]))
        except ValueError as exc:
            assert m["status"][i] == exc.rule and np.isnan(m["right"][i])
        else:
            assert m["status"][i] == 0
            assert (m["right"][i], m["left"][i]) == want


def test_dwell_map_out_reuse():
    base = isl.Params()
    g = {"d": np.linspace(0.12, 0.2, 101), "e": np.linspace(0.03, 0.09, 101)}
    first = isl.dwell_map(base, g)
    again = isl.dwell_map(base, g, out=first)
    assert again["right"] is first["right"] and again["status"] is first["status"]
    fresh = isl.dwell_map(base, g)
    for k in ("right", "left", "status"):
        np.testing.assert_array_equal(again[k], fresh[k])
    with pytest.raises(ValueError, match="length 101"):
        isl.dwell_map(base, g, out=isl.dwell_map(base, {"d": [0.16, 0.15]}))
    with pytest.raises(TypeError, match="out"):
        isl.dwell_map(base, g, out={"right": np.zeros(101)})


def _interior(p, margin=0.01, n=7):
    """Angles inside each stage of a revolution (not straddling a critical angle)."""
    t = isl.critical_angles(p)
    return np.concatenate([
        np.linspace(-t[0] + margin, t[0] - margin, n),
        np.linspace(t[0] + margin, t[1] - margin, n),
        np.linspace(t[1] + margin, t[2] - margin, n),
        np.linspace(t[2] + margin, t[3] - margin, n),
    ])  # fmt: skip


def test_third_derivatives_by_finite_differences(designs):
    # x''', φ''', x_D''' against central differences of the analytic second
    # derivatives: truncation h²/6 |q⁽⁵⁾| and rounding ε |q''| / h, both far
    # below the tolerance with h = 1e-5
    h = 1e-5
    for p in [isl.Params(), *designs]:
        th = _interior(p)
        k0, kp, km = (isl.kinematics(p, th + s) for s in (0.0, h, -h))
        for f in ("x", "phi", "xd"):
            d3 = (kp[f + "_pp"] - km[f + "_pp"]) / (2 * h)
            scale = max(np.abs(d3).max(), 1e-3)
            np.testing.assert_allclose(k0[f + "_ppp"], d3, rtol=1e-6, atol=1e-7 * scale,
                                       err_msg=f)  # fmt: skip
        free = k0["stage"] == 3
        assert (k0["x_ppp"][free] == 0).all() and (k0["xd_ppp"][~free] == 0).all()


def test_third_derivatives_of_the_free_slide_closed_form(designs):
    # the textbook slider–crank, differentiated independently: with
    # λ = l1/L, u = λ sin θ, c = √(1 − u²), φ = asin u and
    # x_D = l1 cos θ + L c (q = L c = √(L² − l1² sin² θ))
    th = np.linspace(-1.0, 7.5, 401)
    n = 0
    for p in [isl.Params(), *designs]:
        big_l = p.l2 + p.l3 + p.ls
        if p.l1 >= 0.95 * big_l:
            continue
        n += 1
        k = isl.kinematics(p, th, mechanism="conventional")
        lam = p.l1 / big_l
        u, u1, u2, u3 = lam * np.sin(th), lam * np.cos(th), -lam * np.sin(th), -lam * np.cos(th)
        c = np.sqrt(1 - u**2)
        phi3 = u3 / c + 3 * u * u1 * u2 / c**3 + u1**3 / c**3 + 3 * u**2 * u1**3 / c**5
        s = big_l**2 - (p.l1 * np.sin(th)) ** 2
        s1, s2, s3 = (-(p.l1**2) * np.sin(2 * th), -2 * p.l1**2 * np.cos(2 * th),
                      4 * p.l1**2 * np.sin(2 * th))  # fmt: skip
        q = np.sqrt(s)
        xd3 = p.l1 * np.sin(th) + s3 / (2 * q) - 0.75 * s1 * s2 / q**3 + 0.375 * s1**3 / q**5
        np.testing.assert_allclose(k["phi_ppp"], phi3, rtol=1e-9, atol=1e-10 * np.abs(phi3).max())
        np.testing.assert_allclose(k["xd_ppp"], xd3, rtol=1e-9, atol=1e-10 * np.abs(xd3).max())
        assert (k["x_ppp"] == 0).all()
    assert n > 100
