//! Reduced dynamics (docs/model.md §4): the closed-form M̂ against the
//! paper's coordinate partitioning and against the kinetic energy of the
//! body table (2T/θ̇² with finite-difference velocities of bodies placed by
//! our own loop closure); M̂' and V' against Richardson central differences
//! of M̂ and of V; V against the body heights; friction against its formula.

use crate::common::*;
use islider_core::model::dynamics::V_EPS;
use islider_core::model::partition::reduced_mass_partitioned;
use islider_core::{Cylinder, Mechanism, Model, Params};
use rand::Rng;
use std::f64::consts::TAU;

const CYLINDERS: [(Cylinder, u8); 4] = [
    (Cylinder::Pneumatic, 0),
    (Cylinder::Spring, 1),
    (Cylinder::Hooke, 2),
    (Cylinder::Pressure, 3),
];

/// The paper's design with the DC rotor, then random designs with random
/// rotor inertias.
fn designs(seed: u64, n: usize) -> Vec<(Params, f64)> {
    let mut r = rng(seed);
    let mut out = vec![(Params::default(), 0.0565), (Params::default(), 0.0)];
    for p in random_feasible(&mut r, n) {
        let jm = r.gen_range(0.0..0.1);
        out.push((p, jm));
    }
    out
}

/// Sample angles of every stage, ends included.
fn stage_points(m: &Model, n: usize) -> Vec<(u8, f64)> {
    let mut v = Vec::new();
    for (s, a, b) in stage_ranges(m.geom.theta) {
        for th in grid(a, b, n) {
            v.push((s, th));
        }
    }
    v
}

#[test]
fn closed_form_equals_coordinate_partitioning() {
    for (p, jm) in designs(31, 300) {
        let m = Model::new(&p, jm, Cylinder::Spring, Mechanism::Intermittent).unwrap();
        for (s, th) in stage_points(&m, 50) {
            let a = m.reduced_mass(s, th);
            let b = reduced_mass_partitioned(&m, s, th);
            assert_close(&format!("M stage {s} th {th} {p:?}"), a, b, 1e-12, b);
            let (st, ct) = th.sin_cos();
            assert_eq!(m.reduced(s, st, ct).m, a);
            assert!(a > 0.0);
        }
    }
}

#[test]
fn closed_form_equals_energy_route() {
    let mut worst = 0.0f64;
    for (p, jm) in designs(32, 200) {
        let m = Model::new(&p, jm, Cylinder::Pneumatic, Mechanism::Intermittent).unwrap();
        for (s, th) in stage_points(&m, 20) {
            let a = m.reduced_mass(s, th);
            let b = energy_reduced_mass(&p, jm, s, th);
            worst = worst.max((a - b).abs() / b);
            assert_close(&format!("M stage {s} th {th} {p:?}"), a, b, 1e-10, b);
        }
    }
    println!("worst relative difference to 2T/w^2: {worst:e}");
}

#[test]
fn conventional_mechanism_energy_route() {
    let p = Params::default();
    let m = Model::new(&p, 0.0565, Cylinder::Spring, Mechanism::Conventional).unwrap();
    for i in 0..=360 {
        let th = TAU * i as f64 / 360.0;
        let a = m.reduced_mass(3, th);
        let b = energy_reduced_mass(&p, 0.0565, 3, th);
        assert_close("M conventional", a, b, 1e-10, b);
    }
}

/// M̂' against differences of M̂ and V' against differences of V, in every
/// stage and for every cylinder model; V against the body heights.
#[test]
fn derivatives_of_reduced_mass_and_potential() {
    let mut worst = [0.0f64; 2];
    for (p, jm) in designs(33, 200) {
        for (cyl, code) in CYLINDERS {
            let m = Model::new(&p, jm, cyl, Mechanism::Intermittent).unwrap();
            let pot = |s: u8, th: f64| {
                let (st, ct) = th.sin_cos();
                m.potential(s, st, &m.kin(s, st, ct))
            };
            let pts = stage_points(&m, 20);
            // scales: M̂ itself for M̂'; the largest |V'| of the design (or
            // g m1 l1 when it is tiny) for V'
            let vscale = pts
                .iter()
                .map(|&(s, th)| d1(|t| pot(s, t), th, 1e-3).abs())
                .fold(p.g * p.m1 * p.l1 * 1e-3 + 1e-12, f64::max);
            for &(s, th) in &pts {
                let (st, ct) = th.sin_cos();
                let red = m.reduced(s, st, ct);
                let mp = d1(|t| m.reduced_mass(s, t), th, 1e-3);
                let vp = d1(|t| pot(s, t), th, 1e-3);
                let what = format!("{cyl:?} stage {s} th {th} {p:?}");
                worst[0] = worst[0].max((red.m_p - mp).abs() / red.m);
                worst[1] = worst[1].max((red.v_p - vp).abs() / vscale);
                assert_close(
                    &format!("M' {what}"),
                    red.m_p,
                    mp,
                    1e-9,
                    red.m.max(mp.abs()),
                );
                assert_close(
                    &format!("V' {what}"),
                    red.v_p,
                    vp,
                    1e-9,
                    vscale.max(vp.abs()),
                );
                // V itself from the heights of the bodies
                let v_b = potential_from_bodies(&p, code, s, th);
                let vref = p.g * (p.m1 + p.m2 + p.ms + p.m3) * (p.l1 + big_l(&p))
                    + p.k * p.ls * p.ls
                    + 1e-12;
                assert_close(&format!("V {what}"), pot(s, th), v_b, 1e-12, vref);
            }
        }
    }
    println!(
        "worst relative error of M' {:e}, of V' {:e}",
        worst[0], worst[1]
    );
}

/// The cylinder models differ only by V_k, exactly as docs/model.md writes it.
#[test]
fn cylinder_models_differ_only_by_the_spring() {
    let p = Params::default();
    let mk = |c| Model::new(&p, 0.0565, c, Mechanism::Intermittent).unwrap();
    let (pn, sp, ho) = (
        mk(Cylinder::Pneumatic),
        mk(Cylinder::Spring),
        mk(Cylinder::Hooke),
    );
    for (s, a, b) in stage_ranges(pn.geom.theta) {
        for th in grid(a, b, 50) {
            let (st, ct) = th.sin_cos();
            let k = pn.kin(s, st, ct);
            let (x, ls, kk) = (k.x, p.ls, p.k);
            let (rp, rs, rh) = (
                pn.reduced(s, st, ct),
                sp.reduced(s, st, ct),
                ho.reduced(s, st, ct),
            );
            assert_eq!(rp.m, rs.m);
            assert_eq!(rp.m_p, rh.m_p);
            let (fs, fh) = match s {
                1 => (-kk * x * k.x_p, kk * (x - ls) * k.x_p),
                2 => (kk * x * k.x_p, kk * (x - ls) * k.x_p),
                _ => (0.0, 0.0),
            };
            assert_close("spring V'", rs.v_p - rp.v_p, fs, 1e-12, 1.0);
            assert_close("hooke V'", rh.v_p - rp.v_p, fh, 1e-12, 1.0);
        }
    }
}

/// Q_fric = −μ m4 g tanh(ẋ_D / v_ε) x_D' in stage 3, zero at the stops.
#[test]
fn friction_generalized_force() {
    let mut ds = designs(34, 50);
    ds.truncate(20);
    for (p, jm) in ds {
        let m = Model::new(&p, jm, Cylinder::Spring, Mechanism::Intermittent).unwrap();
        for (s, th) in stage_points(&m, 20) {
            let (st, ct) = th.sin_cos();
            let k = m.kin(s, st, ct);
            for w in [-50.0, -0.01, 0.0, 1e-4, 3.0, 70.0] {
                let xdp = d1(|t| bodies(&p, s, t).d[0], th, 1e-2);
                let want = if s == 3 {
                    -p.mu * p.m4 * p.g * (xdp * w / V_EPS).tanh() * xdp
                } else {
                    0.0
                };
                assert_close(
                    "friction",
                    m.friction(&k, w),
                    want,
                    1e-9,
                    p.mu * p.m4 * p.g * p.l1 + 1e-12,
                );
            }
        }
    }
    assert_eq!(V_EPS, 1e-3);
}
