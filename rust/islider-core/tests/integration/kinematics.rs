//! Kinematics (docs/model.md §2): critical angles and dwell times of the
//! paper, the cylinder's range, every θ-derivative against finite
//! differences of the stage formulas themselves, loop closure, continuity
//! at the critical angles, the conventional mechanism, and the closed-form
//! inverse of eq. (1).

use crate::common::*;
use islider_core::design::inverse::stop_for_angle;
use islider_core::model::kinematics::{
    critical_angles, dwell_angles, kinematics_at, kinematics_table, third, Geometry, Kin, Mechanism,
};
use islider_core::Params;
use std::f64::consts::{PI, TAU};

fn geom(p: &Params) -> Geometry {
    Geometry::new(p, Mechanism::Intermittent).unwrap()
}

fn kin_at(g: &Geometry, stage: u8, theta: f64) -> Kin {
    let (st, ct) = theta.sin_cos();
    g.kin(stage, st, ct)
}

#[test]
fn critical_angles_of_the_paper() {
    let t = critical_angles(&Params::default()).unwrap();
    let want = [39.9, 124.5, 235.5, 320.1];
    for i in 0..4 {
        let deg = t[i].to_degrees();
        assert!(
            (deg - want[i]).abs() <= 0.05,
            "theta{} = {deg} deg, paper {}",
            i + 1,
            want[i]
        );
    }
    // and the Geometry carries the same angles
    assert_eq!(geom(&Params::default()).theta, t);
}

#[test]
fn dwell_times_at_4_rad_per_s() {
    let omega = 4.0;
    let t = critical_angles(&Params::default()).unwrap();
    let right = 2.0 * t[0] / omega;
    let left = (t[2] - t[1]) / omega;
    assert!((right - 0.347915).abs() <= 1e-6, "right dwell {right}");
    assert!((left - 0.483998).abs() <= 1e-6, "left dwell {left}");
    let (ar, al) = dwell_angles(&Params::default()).unwrap();
    assert!((ar / omega - 0.347915).abs() <= 1e-6);
    assert!((al / omega - 0.483998).abs() <= 1e-6);
}

#[test]
fn cylinder_length_spans_0_055_to_0_095() {
    let p = Params::default();
    let g = geom(&p);
    let n = 200_000;
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let (mut at_lo, mut at_hi) = (0.0, 0.0);
    for i in 0..n {
        let th = TAU * i as f64 / n as f64;
        let (_, k) = kinematics_at(&g, th);
        if k.x < lo {
            lo = k.x;
            at_lo = th;
        }
        if k.x > hi {
            hi = k.x;
            at_hi = th;
        }
    }
    assert!((lo - 0.055).abs() <= 1e-6, "x_min {lo}");
    assert!((hi - 0.095).abs() <= 1e-6, "x_max {hi}");
    assert!((lo - (p.d - p.l2 - p.l3)).abs() <= 1e-12);
    assert!((hi - (2.0 * p.l1 + p.e - p.l2 - p.l3)).abs() <= 1e-12);
    assert!(at_lo.abs() < 1e-9, "x_min at theta = {at_lo}");
    assert!((at_hi - PI).abs() < 1e-9, "x_max at theta = {at_hi}");
}

/// Every first and second θ-derivative of every stage against Richardson
/// central differences of the same stage's x, φ (via Kin::phi) and x_D.
fn check_derivatives(p: &Params) {
    let g = geom(p);
    let t = g.theta;
    let l1 = p.l1;
    // stages 1 and 2 are also checked over the whole circle: the integrator
    // extends each stage's formulas past its bounds.
    let mut ranges: Vec<(u8, f64, f64, bool)> = stage_ranges(t)
        .iter()
        .map(|&(s, a, b)| (s, a, b, true))
        .collect();
    ranges.push((1, 0.0, TAU, false));
    ranges.push((2, 0.0, TAU, false));
    for (stage, a, b, own) in ranges {
        let n = 40;
        let pts: Vec<f64> = grid(a, b, n).collect();
        let f_x = |th: f64| kin_at(&g, stage, th).x;
        let f_phi = |th: f64| kin_at(&g, stage, th).phi();
        let f_xd = |th: f64| kin_at(&g, stage, th).xd;
        // steps well inside the radius of convergence: r(θ) of a stop at
        // x_D = c has complex zeros at θ = 2πn ± iδ, δ ≈ (c − l1)/sqrt(l1 c).
        let hmax = |th: f64| match stage {
            1 | 2 => {
                let c = l1 + if stage == 1 { p.d } else { p.e };
                let delta = (c - l1) / (l1 * c).sqrt();
                let w = th.rem_euclid(TAU).min(TAU - th.rem_euclid(TAU));
                0.1 * w.hypot(delta)
            }
            _ => 1.0,
        };
        // reference values and their scales over the stage
        let refs: Vec<[f64; 6]> = pts
            .iter()
            .map(|&th| {
                let h1 = hmax(th).min(1e-2);
                let h2 = hmax(th).min(2e-2);
                [
                    d1(f_x, th, h1),
                    d2(f_x, th, h2),
                    d1(f_phi, th, h1),
                    d2(f_phi, th, h2),
                    d1(f_xd, th, h1),
                    d2(f_xd, th, h2),
                ]
            })
            .collect();
        let names = ["x_p", "x_pp", "phi_p", "phi_pp", "xd_p", "xd_pp"];
        // floors for quantities that vanish identically (x' in stage 3,
        // x_D' at a stop): lengths by l1, angles by 1.
        let floor = [l1, l1, 1.0, 1.0, l1, l1];
        let mut scale = [0.0f64; 6];
        for r in &refs {
            for q in 0..6 {
                scale[q] = scale[q].max(r[q].abs());
            }
        }
        for q in 0..6 {
            scale[q] = scale[q].max(1e-3 * floor[q]);
        }
        for (&th, r) in pts.iter().zip(refs.iter()) {
            let k = kin_at(&g, stage, th);
            let got = [k.x_p, k.x_pp, k.phi_p, k.phi_pp, k.xd_p, k.xd_pp];
            for q in 0..6 {
                let tol = if q % 2 == 0 { 1e-9 } else { 1e-7 };
                assert_close(
                    &format!("{} stage {stage} theta {th} design {p:?}", names[q]),
                    got[q],
                    r[q],
                    tol,
                    scale[q],
                );
            }
            // sin(θ+φ), cos(θ+φ) and the unit (sin φ, cos φ)
            // (outside its own range a stop's r = |A − D| can be as small as
            // c − l1 = d or e, and r² = l1² + c² − 2 l1 c cos θ loses digits)
            let tol = if own { 1e-13 } else { 1e-10 };
            let phi = k.phi();
            assert_close("s_tp", k.s_tp, (th + phi).sin(), tol, 1.0);
            assert_close("c_tp", k.c_tp, (th + phi).cos(), tol, 1.0);
            assert_close("unit", k.sphi.hypot(k.cphi), 1.0, tol, 1.0);
        }
    }
}

#[test]
fn derivatives_match_finite_differences_paper_design() {
    check_derivatives(&Params::default());
}

#[test]
fn derivatives_match_finite_differences_random_designs() {
    let mut r = rng(11);
    for p in random_feasible(&mut r, 200) {
        check_derivatives(&p);
    }
}

/// The third θ-derivatives of every stage ([`third`]) against Richardson
/// central differences of the same stage's x'', φ'' and x_D'' (the second
/// derivatives are checked against the positions above).
fn check_third_derivatives(p: &Params) {
    let g = geom(p);
    let l1 = p.l1;
    let mut ranges: Vec<(u8, f64, f64)> = stage_ranges(g.theta).to_vec();
    ranges.push((1, 0.0, TAU));
    ranges.push((2, 0.0, TAU));
    for (stage, a, b) in ranges {
        let pts: Vec<f64> = grid(a, b, 40).collect();
        let f_x = |th: f64| kin_at(&g, stage, th).x_pp;
        let f_phi = |th: f64| kin_at(&g, stage, th).phi_pp;
        let f_xd = |th: f64| kin_at(&g, stage, th).xd_pp;
        // as in check_derivatives: steps inside the radius of convergence
        let hmax = |th: f64| match stage {
            1 | 2 => {
                let c = l1 + if stage == 1 { p.d } else { p.e };
                let delta = (c - l1) / (l1 * c).sqrt();
                let w = th.rem_euclid(TAU).min(TAU - th.rem_euclid(TAU));
                (0.1 * w.hypot(delta)).min(1e-2)
            }
            _ => 1e-2,
        };
        let refs: Vec<[f64; 3]> = pts
            .iter()
            .map(|&th| {
                let h = hmax(th);
                [d1(f_x, th, h), d1(f_phi, th, h), d1(f_xd, th, h)]
            })
            .collect();
        let floor = [l1, 1.0, l1];
        let mut scale = [0.0f64; 3];
        for r in &refs {
            for q in 0..3 {
                scale[q] = scale[q].max(r[q].abs()).max(1e-3 * floor[q]);
            }
        }
        let names = ["x_ppp", "phi_ppp", "xd_ppp"];
        for (&th, r) in pts.iter().zip(refs.iter()) {
            let (st, ct) = th.sin_cos();
            let k = g.kin(stage, st, ct);
            let k3 = third(&g, stage, st, ct, &k);
            let got = [k3.x_ppp, k3.phi_ppp, k3.xd_ppp];
            for q in 0..3 {
                assert_close(
                    &format!("{} stage {stage} theta {th} design {p:?}", names[q]),
                    got[q],
                    r[q],
                    1e-8,
                    scale[q],
                );
            }
            // what vanishes identically in the stage
            if stage == 3 {
                assert_eq!(k3.x_ppp, 0.0);
            } else {
                assert_eq!(k3.xd_ppp, 0.0);
            }
        }
    }
    // the conventional mechanism's third derivatives are stage 3's (where
    // the design is one: L > l1)
    let Ok(gc) = Geometry::new(p, Mechanism::Conventional) else {
        return;
    };
    for th in grid(-1.0, 7.0, 50) {
        let (st, ct) = th.sin_cos();
        let (k, kc) = (g.kin(3, st, ct), gc.kin(3, st, ct));
        assert_eq!(third(&g, 3, st, ct, &k), third(&gc, 3, st, ct, &kc));
    }
}

#[test]
fn third_derivatives_match_finite_differences_paper_design() {
    check_third_derivatives(&Params::default());
}

#[test]
fn third_derivatives_match_finite_differences_random_designs() {
    let mut r = rng(21);
    for p in random_feasible(&mut r, 200) {
        check_third_derivatives(&p);
    }
}

/// The kinematics table carries the third derivatives of each angle's stage.
#[test]
fn kinematics_table_has_third_derivatives() {
    let g = geom(&Params::default());
    let th: Vec<f64> = grid(-1.0, 7.5, 301).collect();
    let t = kinematics_table(&g, &th);
    for (i, &a) in th.iter().enumerate() {
        let (stage, k) = kinematics_at(&g, a);
        let (st, ct) = a.sin_cos();
        let k3 = third(&g, stage, st, ct, &k);
        assert_eq!(t.stage[i], stage);
        assert_eq!(
            (t.x_ppp[i], t.phi_ppp[i], t.xd_ppp[i]),
            (k3.x_ppp, k3.phi_ppp, k3.xd_ppp)
        );
    }
}

/// l1 sin θ − (l2+l3+x) sin φ = 0 and l1 cos θ + (l2+l3+x) cos φ − x_D = 0.
fn check_loop_closure(p: &Params) {
    let g = geom(p);
    for (stage, a, b) in stage_ranges(g.theta) {
        for th in grid(a, b, 200) {
            let k = kin_at(&g, stage, th);
            let r = p.l2 + p.l3 + k.x;
            let c1 = p.l1 * th.sin() - r * k.sphi;
            let c2 = p.l1 * th.cos() + r * k.cphi - k.xd;
            assert!(
                c1.abs() <= 1e-12 && c2.abs() <= 1e-12,
                "closure {c1:e} {c2:e} stage {stage} th {th}"
            );
            // the stage's own constraint
            match stage {
                1 => assert!((k.xd - (p.l1 + p.d)).abs() <= 1e-15),
                2 => assert!((k.xd - (p.l1 + p.e)).abs() <= 1e-15),
                _ => assert!((k.x - p.ls).abs() <= 1e-15),
            }
            // the body table built independently agrees on x, φ, x_D
            let bd = bodies(p, stage, th);
            assert_close("x", k.x, bd.x, 1e-13, 1.0);
            assert_close("xd", k.xd, bd.d[0], 1e-13, 1.0);
            assert_close("phi", k.phi(), bd.phi, 1e-12, 1.0);
        }
    }
}

#[test]
fn loop_closure_holds() {
    check_loop_closure(&Params::default());
    let mut r = rng(12);
    for p in random_feasible(&mut r, 200) {
        check_loop_closure(&p);
    }
}

/// The stages mean what docs/model.md says: in stage 1 the slider is pressed on
/// the right stop and the cylinder is shorter than ls; in stage 2 it is on
/// the left stop and longer; in stage 3 the rigid rod puts the slider
/// strictly between the stops.
#[test]
fn stages_are_physical() {
    let mut designs = vec![Params::default()];
    designs.extend(random_feasible(&mut rng(13), 200));
    for p in designs {
        let g = geom(&p);
        let (cd, ce) = (p.l1 + p.d, p.l1 + p.e);
        for i in 0..720 {
            let th = TAU * (i as f64 + 0.5) / 720.0;
            let (stage, k) = kinematics_at(&g, th);
            let rigid = kin_at(&g, 3, th).xd;
            let tol = 1e-12;
            match stage {
                1 => assert!(k.x <= p.ls + tol && rigid >= cd - tol, "stage 1 at {th}"),
                // (with L < l1 the rigid rod may not reach the X axis at all)
                2 => assert!(
                    k.x >= p.ls - tol && (rigid.is_nan() || rigid <= ce + tol),
                    "stage 2 at {th}"
                ),
                3 => assert!(rigid > ce - tol && rigid < cd + tol, "stage 3 at {th}"),
                _ => panic!("stage {stage}"),
            }
            // x > 0 always (the cylinder never collapses)
            assert!(k.x > 0.0);
            // the stage is a function of θ mod 2π
            for n in [-3.0, -1.0, 1.0, 5.0] {
                assert_eq!(g.stage_at(th + n * TAU), stage);
            }
        }
        // the closed bounds belong to the stops
        let t = g.theta;
        assert_eq!(g.stage_at(t[0]), 1);
        assert_eq!(g.stage_at(t[1]), 2);
        assert_eq!(g.stage_at(t[2]), 2);
        assert_eq!(g.stage_at(t[3]), 1);
        assert_eq!(g.stage_at(0.0), 1);
        assert_eq!(g.stage_at(PI), 2);
        // critical angles as written in eqs. (1), (5)
        let c = crit(&p);
        for i in 0..4 {
            assert_close("theta_i", t[i], c[i], 1e-14, 1.0);
        }
        assert!(0.0 < t[0] && t[0] < t[1] && t[1] < PI);
    }
}

/// x_D, x and φ are continuous across every critical angle.
#[test]
fn continuity_at_critical_angles() {
    let mut designs = vec![Params::default()];
    designs.extend(random_feasible(&mut rng(14), 200));
    for p in designs {
        let g = geom(&p);
        let t = g.theta;
        let pairs = [(t[0], 1, 3), (t[1], 3, 2), (t[2], 2, 3), (t[3], 3, 1)];
        for (thb, a, b) in pairs {
            let ka = kin_at(&g, a, thb);
            let kb = kin_at(&g, b, thb);
            assert_close("x", ka.x, kb.x, 1e-13, p.ls);
            assert_close("x = ls", ka.x, p.ls, 1e-13, p.ls);
            assert_close("xd", ka.xd, kb.xd, 1e-13, p.l1 + p.d);
            assert_close("phi", ka.phi(), kb.phi(), 1e-12, 1.0);
        }
    }
}

#[test]
fn conventional_mechanism_is_stage_3_everywhere() {
    let mut designs = vec![Params::default()];
    designs.extend(
        random_feasible(&mut rng(15), 100)
            .into_iter()
            .filter(|p| p.validate(false).is_ok())
            .take(50),
    );
    // designs feasible only as a conventional slider-crank (no stops)
    let mut r = rng(16);
    let mut extra = 0;
    while extra < 50 {
        let p = random_params(&mut r);
        if p.validate(false).is_ok() && p.validate(true).is_err() && p.l1 < 0.95 * big_l(&p) {
            designs.push(p);
            extra += 1;
        }
    }
    for p in designs {
        let gc = Geometry::new(&p, Mechanism::Conventional).unwrap();
        for i in 0..=360 {
            let th = -TAU + 2.0 * TAU * i as f64 / 360.0;
            let (stage, k) = kinematics_at(&gc, th);
            assert_eq!(stage, 3);
            let (st, ct) = th.sin_cos();
            assert_eq!(k, gc.kin_free(st, ct));
            // the textbook slider-crank
            let l = big_l(&p);
            let xd = p.l1 * ct + (l * l - (p.l1 * st).powi(2)).sqrt();
            assert_close("xd", k.xd, xd, 1e-13, l);
            assert_close("x", k.x, p.ls, 0.0, 1.0);
        }
    }
}

#[test]
fn stop_for_angle_inverts_the_critical_angles() {
    let mut designs = vec![Params::default()];
    designs.extend(random_feasible(&mut rng(17), 300));
    for p in &designs {
        let t = critical_angles(p).unwrap();
        let l = big_l(p);
        assert_close("d", stop_for_angle(p.l1, l, t[0]), p.d, 1e-12, 1.0);
        assert_close("e", stop_for_angle(p.l1, l, t[1]), p.e, 1e-12, 1.0);
        // from dwell angles (right = 2 θ1, left = θ3 − θ2 = 2π − 2θ2)
        let (dr, dl) = dwell_angles(p).unwrap();
        assert_close("d", stop_for_angle(p.l1, l, dr / 2.0), p.d, 1e-12, 1.0);
        assert_close("e", stop_for_angle(p.l1, l, PI - dl / 2.0), p.e, 1e-12, 1.0);
    }
    // the other way: design d, e for wanted dwell angles, then measure them
    let mut r = rng(18);
    let mut n = 0;
    while n < 200 {
        let mut p = random_params(&mut r);
        use rand::Rng;
        let want_right: f64 = r.gen_range(0.2..2.5);
        let want_left: f64 = r.gen_range(0.2..2.5);
        let l = big_l(&p);
        p.d = stop_for_angle(p.l1, l, want_right / 2.0);
        p.e = stop_for_angle(p.l1, l, PI - want_left / 2.0);
        if p.validate(true).is_err() {
            continue;
        }
        n += 1;
        let (dr, dl) = dwell_angles(&p).unwrap();
        assert_close("dwell right", dr, want_right, 1e-12, 1.0);
        assert_close("dwell left", dl, want_left, 1e-12, 1.0);
    }
}

/// `design_stops` gives the stops of wanted dwell angles (the inverse of
/// eqs. 1 and 5) and names the offending input when there are none.
#[test]
fn design_stops_inverts_the_dwell_angles() {
    use islider_core::design::inverse::design_stops;
    use islider_core::Rule;
    let mut designs = vec![Params::default()];
    designs.extend(
        random_feasible(&mut rng(19), 300)
            .into_iter()
            .filter(|p| p.l1 < big_l(p)),
    );
    assert!(designs.len() > 100);
    for p in &designs {
        let (dr, dl) = dwell_angles(p).unwrap();
        let (d, e) = design_stops(dr, dl, p).unwrap();
        assert_close("d", d, p.d, 1e-12, 1.0);
        assert_close("e", e, p.e, 1e-12, 1.0);
    }
    let p = Params::default();
    // the paper's dwell times at 4 rad/s give back the paper's stops
    let (d, e) = design_stops(4.0 * 0.347915, 4.0 * 0.483998, &p).unwrap();
    assert!(
        (d - 0.16).abs() < 1e-5 && (e - 0.07).abs() < 1e-5,
        "{d} {e}"
    );
    for (dr, dl, name) in [
        (0.0, 1.0, "dwell_angle_right"),
        (-1.0, 1.0, "dwell_angle_right"),
        (f64::NAN, 1.0, "dwell_angle_right"),
        (1.0, 7.0, "dwell_angle_left"),
        (1.0, f64::INFINITY, "dwell_angle_left"),
        (3.5, 3.0, "dwell_angle_left"),
    ] {
        let err = design_stops(dr, dl, &p).unwrap_err();
        assert_eq!(err.param, name, "{err:?}");
        assert!(err.message.contains(name), "{err:?}");
        assert!(
            matches!(err.rule, Rule::BadOption | Rule::NotFinite),
            "{err:?}"
        );
    }
    // feasible angles whose stops break a rule: the rule's parameter is named
    let err = design_stops(6.0, 0.2, &p).unwrap_err();
    assert!(err.param == "d" || err.param == "e", "{err:?}");
    assert!(err.message.contains(&err.param));
}

/// Feasible intermittent designs with a crank longer than the rod
/// (L < l1; Params::validate(true) accepts them, and their critical angles
/// are well defined with l1 sin θc < L) also have their stops designed.
#[test]
fn design_stops_for_a_crank_longer_than_the_rod() {
    use islider_core::design::inverse::design_stops;
    let designs: Vec<Params> = random_feasible(&mut rng(20), 400)
        .into_iter()
        .filter(|p| p.l1 > big_l(p))
        .collect();
    assert!(designs.len() >= 5, "{}", designs.len());
    for p in &designs {
        let t = crit(p);
        assert!(p.l1 * t[0].sin() < big_l(p) && p.l1 * t[1].sin() < big_l(p));
        let (dr, dl) = dwell_angles(p).unwrap();
        let (d, e) = design_stops(dr, dl, p).unwrap_or_else(|err| panic!("{p:?}: {err}"));
        assert_close("d", d, p.d, 1e-12, 1.0);
        assert_close("e", e, p.e, 1e-12, 1.0);
    }
}
