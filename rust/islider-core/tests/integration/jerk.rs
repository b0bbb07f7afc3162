//! The higher derivatives of the time series (docs/model.md §7): the
//! slider's jerk at constant speed is x_D''' ω³ exactly, and the crank's
//! jerk θ⃛ of `Higher::at` is the time derivative of the θ̈ series under a
//! DC motor (Richardson central differences of the series, away from stage
//! changes); the difference's four right-hand sides, taken as the lanes of
//! one, are the scalar's bit for bit.

use crate::common::*;
use islider_core::model::dynamics::V_EPS;
use islider_core::model::kinematics::third;
use islider_core::series::time_series::{Higher, JERK_STEP};
use islider_core::simd::lanes::F;
use islider_core::solver::state::ix;
use islider_core::PmControl;
use islider_core::{simulate, Cylinder, Drive, Impact, Mechanism, Model, Params, RunOptions};
use islider_core::{Point, Stepper, TimeSeries};
use rand::Rng;

/// The paper's servo motor with the given control.
fn servo(control: PmControl) -> Drive {
    Drive::PmServo {
        kt: 0.678,
        bm: 0.226,
        jm: 0.0565,
        control,
    }
}

/// Node i of a run's series rebuilt as a point of `stepper` (θ as the
/// series has it, unwrapped; the aux of the right-hand side there).
fn node(stepper: &Stepper, s: &TimeSeries, i: usize) -> Point {
    let mut y = [0.0; islider_core::solver::state::NY];
    y[ix::THETA] = s.theta[i];
    y[ix::OMEGA] = s.omega[i];
    y[ix::DRIVE] = s.drive_state[i];
    let stage = s.stage[i] as u8;
    let (_, aux) = stepper.rhs(stage, &y);
    Point {
        t: s.t[i],
        y,
        rev: 0,
        stage,
        aux,
    }
}

#[test]
fn constant_speed_jerk_is_xd_ppp_omega_cubed() {
    let mut designs = vec![Params::default()];
    designs.extend(random_feasible(&mut rng(31), 20));
    let omega = 9.0;
    let drive = Drive::ConstantSpeed {
        omega,
        kt: 0.678,
        bm: 0.226,
    };
    for p in designs {
        let m = Model::new(&p, 0.0, Cylinder::Pneumatic, Mechanism::Intermittent).unwrap();
        let opts = RunOptions {
            t_end: 1.0,
            dt: 1e-3,
            ..Default::default()
        };
        let r = simulate(&m, &drive, &opts).unwrap();
        let s = &r.series;
        for i in 0..s.t.len() {
            let th = s.theta[i];
            let (st, ct) = th.sin_cos();
            let stage = s.stage[i] as u8;
            let k3 = third(&m.geom, stage, st, ct, &m.kin(stage, st, ct));
            let want = k3.xd_ppp * omega * omega * omega;
            // (the run's sin θ and cos θ are the lanes' polynomial, ~1 ulp)
            assert_close("xd_dddot", s.xd_dddot[i], want, 1e-12, want.abs().max(1.0));
            if stage != 3 {
                assert_eq!(s.xd_dddot[i], 0.0);
            }
        }
    }
}

#[test]
fn crank_jerk_is_the_time_derivative_of_alpha() {
    let p = Params::default();
    let drive = Drive::default();
    let m = Model::new(&p, drive.jm(), Cylinder::Spring, Mechanism::Intermittent).unwrap();
    let dt = 1e-5;
    let opts = RunOptions {
        t_end: 0.3,
        dt,
        cylinder: Cylinder::Spring,
        ..Default::default()
    };
    let r = simulate(&m, &drive, &opts).unwrap();
    let s = &r.series;
    let stepper = Stepper::new(&m, drive, Impact::Plastic);
    let n = s.t.len();
    let near_event = |t: f64| s.events.iter().any(|e| (e.t - t).abs() <= 3.0 * dt);
    let mut checked = 0;
    let mut scale = 0.0f64;
    let mut worst = 0.0f64;
    for i in 2..n - 2 {
        if near_event(s.t[i]) || (i - 2..=i + 2).any(|j| s.stage[j] != s.stage[i]) {
            continue;
        }
        // the node, rebuilt from the series' state
        let pt = node(&stepper, s, i);
        // the series' θ is unwrapped; the run carried the angle within its
        // revolution, whose sine and cosine may differ in the last bits
        let tol = 1e-9 * (1.0 + s.alpha[i].abs());
        assert!(
            (pt.aux.alpha - s.alpha[i]).abs() <= tol,
            "{} vs {}",
            pt.aux.alpha,
            s.alpha[i]
        );
        let got = Higher::at(&stepper, &pt).alpha_dot;
        // Richardson: O(dt⁴) truncation; the series' own RK4 error is a
        // smooth O(dt⁴) too
        let a = &s.alpha;
        let d1 = (a[i + 1] - a[i - 1]) / (2.0 * dt);
        let d2 = (a[i + 2] - a[i - 2]) / (4.0 * dt);
        let want = (4.0 * d1 - d2) / 3.0;
        worst = worst.max((got - want).abs());
        scale = scale.max(want.abs());
        checked += 1;
    }
    assert!(checked > n * 9 / 10, "{checked} of {n}");
    assert!(scale > 1e4, "θ⃛ up to {scale:e}");
    // measured: 5e-12 of max |θ⃛|, mostly the reference's rounding
    // (ε |θ̈| / dt ≈ 1e-7 rad/s³)
    assert_close("alpha_dot", worst, 0.0, 1e-10, scale);
}

#[test]
fn alpha_in_lanes_is_the_scalar_rhs_bit_for_bit() {
    // the jerk's difference evaluates θ̈ at four states as the lanes of one
    // right-hand side (Stepper::alpha_lanes): each lane must be what the
    // scalar right-hand side gives for its state, for every stage, drive
    // and cylinder, and for states where the friction's tanh saturates in
    // some lanes only
    let drives = [
        Drive::default(),
        servo(PmControl::Speed {
            speed_ref: 40.0,
            kp: 2.0,
            ki: 20.0,
            iq_max: 30.0,
        }),
        servo(PmControl::Current { iq: 12.0 }),
    ];
    let mut r = rng(47);
    let mut designs = vec![Params::default()];
    designs.extend(random_feasible(&mut r, 12));
    let (mut checked, mut mixed) = (0, 0);
    for p in &designs {
        for cyl in [Cylinder::Pneumatic, Cylinder::Spring, Cylinder::Hooke] {
            for drive in drives {
                let m = Model::new(p, drive.jm(), cyl, Mechanism::Intermittent).unwrap();
                let stepper = Stepper::new(&m, drive, Impact::Plastic);
                for stage in 1..=3u8 {
                    for _ in 0..20 {
                        let y: [[f64; islider_core::solver::state::NY]; 4] =
                            std::array::from_fn(|_| {
                                let mut y = [0.0; islider_core::solver::state::NY];
                                y[ix::THETA] = r.gen_range(-20.0..20.0);
                                // slow and fast: the tanh saturates in some lanes
                                y[ix::OMEGA] =
                                    r.gen_range(-1.0..1.0) * 10f64.powf(r.gen_range(-4.0..2.5));
                                y[ix::DRIVE] = r.gen_range(-60.0..60.0);
                                y
                            });
                        let lanes: [F<4>; islider_core::solver::state::NY] =
                            std::array::from_fn(|i| F(std::array::from_fn(|l| y[l][i])));
                        let got = stepper.alpha_lanes(stage, &lanes);
                        // lanes where the friction's tanh is needed beside
                        // lanes where it saturates (the lanes then compute
                        // it for all)
                        let needs: Vec<bool> = y
                            .iter()
                            .map(|yl| {
                                let xd_p = stepper.rhs(stage, yl).1.red.kin.xd_p;
                                xd_p != 0.0 && (xd_p * yl[ix::OMEGA] / V_EPS).abs() < 20.0
                            })
                            .collect();
                        if needs.contains(&true) && needs.contains(&false) {
                            mixed += 1;
                        }
                        for (l, yl) in y.iter().enumerate() {
                            let want = stepper.rhs(stage, yl).1.alpha;
                            assert_eq!(
                                got.0[l].to_bits(),
                                want.to_bits(),
                                "stage {stage}, {cyl:?}, {drive:?}: lane {l} {} vs {want}",
                                got.0[l]
                            );
                            checked += 1;
                        }
                    }
                }
            }
        }
    }
    assert_eq!(checked, designs.len() * 3 * 3 * 3 * 20 * 4);
    assert!(
        mixed > 100,
        "{mixed} groups with tanh needed in some lanes only"
    );
}

/// θ⃛ as `Higher::at` computed it with four scalar right-hand sides (its
/// code before they became the lanes of one), for the test below.
fn alpha_dot_scalar(stepper: &Stepper, pt: &Point) -> f64 {
    let w = pt.y[ix::OMEGA];
    let alpha = pt.aux.alpha;
    let ds = stepper
        .drive
        .eval(stepper.model.c.gr, w, pt.y[ix::DRIVE])
        .ds;
    let dy = [w, alpha, ds];
    let h = JERK_STEP / w.abs().max(alpha.abs().sqrt()).max(1.0);
    let g = |hj: f64| {
        let mut y = pt.y;
        for (i, d) in [ix::THETA, ix::OMEGA, ix::DRIVE].into_iter().zip(dy) {
            y[i] = pt.y[i] + hj * d;
        }
        stepper.rhs(pt.stage, &y).1.alpha
    };
    let (m2, m1, p1, p2) = (g(-2.0 * h), g(-h), g(h), g(2.0 * h));
    (m2 - 8.0 * m1 + 8.0 * p1 - p2) / (12.0 * h)
}

#[test]
fn crank_jerk_in_lanes_is_the_scalar_difference_bit_for_bit() {
    // at every node of real runs (DC motor and servo, three cylinders, the
    // paper's design and random ones, both impact laws), Higher::at gives
    // the bits of the same difference taken with four scalar evaluations
    let drives = [Drive::default(), servo(PmControl::Current { iq: 12.0 })];
    let mut designs = vec![Params::default()];
    designs.extend(random_feasible(&mut rng(53), 4));
    let mut checked = 0;
    for p in &designs {
        for cyl in [Cylinder::Pneumatic, Cylinder::Spring, Cylinder::Hooke] {
            for drive in drives {
                for impact in [Impact::Plastic, Impact::Continuous] {
                    let m = Model::new(p, drive.jm(), cyl, Mechanism::Intermittent).unwrap();
                    let opts = RunOptions {
                        t_end: 0.4,
                        dt: 2e-4,
                        cylinder: cyl,
                        impact,
                        ..Default::default()
                    };
                    let Ok(r) = simulate(&m, &drive, &opts) else {
                        continue;
                    };
                    let s = &r.series;
                    let stepper = Stepper::new(&m, drive, impact);
                    for i in 0..s.t.len() {
                        let pt = node(&stepper, s, i);
                        let got = Higher::at(&stepper, &pt).alpha_dot;
                        let want = alpha_dot_scalar(&stepper, &pt);
                        assert_eq!(got.to_bits(), want.to_bits(), "node {i}: {got} vs {want}");
                        checked += 1;
                    }
                }
            }
        }
    }
    assert!(checked > 100_000, "{checked} nodes");
}
