//! The event-located RK4 (docs/model.md §4–7): the energy ledger closes,
//! a free coast conserves energy between events and loses exactly the
//! reported energy at each, the plastic law never creates energy and maps
//! θ̇ by J_bᵀ𝕄J_a / J_bᵀ𝕄J_b (velocity maps by finite differences of the
//! body positions), the continuous law changes the energy by ½(M̂_b − M̂_a)θ̇²,
//! the series obeys eq. (43) and the DC motor equation, and θ(t_end) and the
//! event times converge at 4th order.

use crate::common::*;
use islider_core::solver::state::ix;
use islider_core::{simulate, Event, Impact, Point, RunOptions, Stepper};
use islider_core::{Cylinder, Drive, Mechanism, Model, Params, PmControl};
use std::f64::consts::TAU;

const CYLINDERS: [Cylinder; 4] = [
    Cylinder::Pneumatic,
    Cylinder::Spring,
    Cylinder::Hooke,
    Cylinder::Pressure,
];
const IMPACTS: [Impact; 2] = [Impact::Plastic, Impact::Continuous];

/// Mechanical energy ½ M̂ θ̇² + V of a node, from θ, θ̇ and its stage.
fn energy(m: &Model, pt: &Point) -> f64 {
    let th = pt.y[ix::THETA];
    let w = pt.y[ix::OMEGA];
    let (st, ct) = th.sin_cos();
    0.5 * m.reduced_mass(pt.stage, th) * w * w + m.potential(pt.stage, st, &m.kin(pt.stage, st, ct))
}

fn model(p: &Params, drive: &Drive, cyl: Cylinder) -> Model {
    Model::new(p, drive.jm(), cyl, Mechanism::Intermittent).unwrap()
}

/// (a) E(t) − E(0) = W_motor − W_damping − W_friction − ΣΔE_impact on the
/// DC startup, every cylinder model, both impact laws; once with the code's
/// own energies (`closure`), once with E recomputed here.
#[test]
fn energy_ledger_closes_on_the_dc_startup() {
    let p = Params::default();
    let drive = Drive::default();
    for cyl in CYLINDERS {
        for impact in IMPACTS {
            let m = model(&p, &drive, cyl);
            let opts = RunOptions {
                t_end: 1.0,
                dt: 1e-4,
                impact,
                ..Default::default()
            };
            let ts = simulate(&m, &drive, &opts).unwrap().series;
            let n = ts.t.len();
            assert_eq!(n, 10_001);
            let w_end = ts.w_motor[n - 1];
            assert!(w_end > 100.0, "{w_end}");
            let c = ts.closure();
            assert!(
                c <= 1e-8 * w_end,
                "{cyl:?} {impact:?}: closure {c:e} J of {w_end} J"
            );
            assert!(
                ts.events.len() > 30,
                "{cyl:?} {impact:?}: {} events",
                ts.events.len()
            );
            // E recomputed from θ, θ̇ and the stage by the body table
            let code = match cyl {
                Cylinder::Pneumatic => 0,
                Cylinder::Spring => 1,
                Cylinder::Hooke => 2,
                Cylinder::Pressure => 3,
            };
            let e_of = |i: usize| {
                0.5 * energy_reduced_mass(&p, drive.jm(), ts.stage[i] as u8, ts.theta[i])
                    * ts.omega[i].powi(2)
                    + potential_from_bodies(&p, code, ts.stage[i] as u8, ts.theta[i])
            };
            let e0 = e_of(0);
            for i in (0..n).step_by(97).chain([n - 1]) {
                let flow = ts.w_motor[i] - ts.w_damping[i] - ts.w_friction[i] - ts.impact_loss[i];
                let err = (e_of(i) - e0 - flow).abs();
                assert!(
                    err <= 1e-8 * w_end,
                    "{cyl:?} {impact:?} t={}: {err:e}",
                    ts.t[i]
                );
            }
            // the losses in the ledger are the events' losses
            let sum: f64 = ts.events.iter().map(|e| e.energy_lost).sum();
            assert_close("impact sum", ts.impact_loss[n - 1], sum, 1e-12, sum.abs());
            // the paper's startup: mean speed near 70 rad/s after 0.8 s
            if impact == Impact::Plastic {
                let i08 = 8000;
                let i10 = n - 1;
                let mean = (ts.theta[i10] - ts.theta[i08]) / (ts.t[i10] - ts.t[i08]);
                assert!(mean > 55.0 && mean < 80.0, "{cyl:?}: mean speed {mean}");
            }
        }
    }
}

/// (b) A free coast (PM servo with iq = 0, no damping, no friction): the
/// energy is constant between events and drops at each event by exactly
/// that event's energy_lost.
#[test]
fn free_coast_conserves_energy_between_events() {
    let drive = Drive::PmServo {
        kt: 0.678,
        bm: 0.0,
        jm: 0.0565,
        control: PmControl::Current { iq: 0.0 },
    };
    let p = Params {
        mu: 0.0,
        ..Params::default()
    };
    for cyl in CYLINDERS {
        for impact in IMPACTS {
            let m = model(&p, &drive, cyl);
            let opts = RunOptions {
                t_end: 0.5,
                dt: 1e-4,
                impact,
                theta0: 0.3,
                omega0: 30.0,
                ..Default::default()
            };
            let nodes = record(&m, drive, &opts);
            let evs = events(&nodes);
            assert!(evs.len() >= 6, "{cyl:?} {impact:?}: {} events", evs.len());
            let e_first = match &nodes[0] {
                Node::Sample(pt) => energy(&m, pt),
                _ => unreachable!(),
            };
            let scale = e_first.abs();
            let mut e_ref = e_first;
            let mut lost = 0.0;
            let mut worst = 0.0f64;
            for node in &nodes {
                match node {
                    Node::Sample(pt) => {
                        let e = energy(&m, pt);
                        worst = worst.max((e - e_ref).abs() / scale);
                        assert!(
                            (e - e_ref).abs() <= 1e-9 * scale,
                            "{cyl:?} {impact:?} t={}: drift {:e}",
                            pt.t,
                            (e - e_ref) / scale
                        );
                        assert_eq!(pt.y[ix::W_MOTOR], 0.0);
                    }
                    Node::Event(b, ev, a) => {
                        let eb = energy(&m, b);
                        let ea = energy(&m, a);
                        assert!(
                            (eb - e_ref).abs() <= 1e-9 * scale,
                            "before event at t={}",
                            ev.t
                        );
                        assert_close("jump", eb - ea, ev.energy_lost, 1e-12, scale);
                        assert_eq!(b.stage, ev.from_stage);
                        assert_eq!(a.stage, ev.to_stage);
                        // the same crank position on both sides (the angle
                        // after a crossing of θ4 is that of the next revolution)
                        assert_eq!(b.theta(), ev.theta);
                        assert_close("θ after", a.theta(), ev.theta, 1e-15, ev.theta.abs());
                        assert_eq!((b.t, a.t), (ev.t, ev.t));
                        assert_eq!(b.y[ix::OMEGA], ev.omega_before);
                        assert_eq!(a.y[ix::OMEGA], ev.omega_after);
                        lost += ev.energy_lost;
                        e_ref = ea;
                    }
                }
            }
            let last = match nodes.last().unwrap() {
                Node::Sample(pt) => energy(&m, pt),
                _ => unreachable!(),
            };
            assert!((last - (e_first - lost)).abs() <= 1e-9 * scale);
            println!(
                "{cyl:?} {impact:?}: {} events, worst drift {worst:e}",
                evs.len()
            );
        }
    }
}

/// The critical angle of a stage change.
fn boundary_ok(m: &Model, ev: &Event) -> bool {
    let t = m.geom.theta;
    let local = ev.theta.rem_euclid(std::f64::consts::TAU);
    let (lo, hi) = (
        ev.from_stage.min(ev.to_stage),
        ev.from_stage.max(ev.to_stage),
    );
    let cands: &[f64] = match (lo, hi) {
        (1, 3) => &[t[0], t[3]],
        (2, 3) => &[t[1], t[2]],
        _ => &[],
    };
    cands
        .iter()
        .any(|c| (local - c).abs() < 1e-9 || (local - c).abs() > std::f64::consts::TAU - 1e-9)
}

/// (c) The plastic law never creates energy and is the perfectly inelastic
/// impact J_bᵀ𝕄J_a / J_bᵀ𝕄J_b computed here from finite-difference velocity
/// maps of the bodies; the continuous law keeps θ̇ and changes the energy by
/// ½(M̂_b − M̂_a)θ̇². Several drives and random designs.
#[test]
fn impact_laws() {
    let mut r = rng(41);
    let mut designs = vec![Params::default()];
    designs.extend(random_feasible(&mut r, 12));
    let drives = [
        Drive::default(),
        Drive::PmServo {
            kt: 0.678,
            bm: 0.1,
            jm: 0.01,
            control: PmControl::Current { iq: 15.0 },
        },
        Drive::PmServo {
            kt: 0.678,
            bm: 0.0,
            jm: 0.02,
            control: PmControl::Speed {
                speed_ref: 25.0,
                kp: 2.0,
                ki: 20.0,
                iq_max: 40.0,
            },
        },
        Drive::DcMotor {
            kt: 0.5,
            kb: 0.5,
            ra: 1.0,
            la: 0.01,
            jm: 0.0,
            bm: 0.05,
            vt: 24.0,
        },
    ];
    let mut n_plastic = 0;
    let mut n_cont = 0;
    for (i, p) in designs.iter().enumerate() {
        for drive in drives {
            let cyl = CYLINDERS[i % 3];
            let m = model(p, &drive, cyl);
            for impact in IMPACTS {
                let opts = RunOptions {
                    t_end: 0.4,
                    dt: 1e-4,
                    impact,
                    theta0: 1.0,
                    omega0: 5.0,
                    ..Default::default()
                };
                let mut rec = Rec::default();
                if Stepper::new(&m, drive, impact)
                    .run(&opts, &mut rec)
                    .is_err()
                {
                    // a design may chatter at a stop (Zeno): not this test's business
                    continue;
                }
                for (b, ev, a) in events(&rec.0) {
                    assert!(ev.stage_change);
                    assert!(boundary_ok(&m, &ev), "{ev:?}");
                    assert_eq!(
                        b.y[ix::DRIVE],
                        a.y[ix::DRIVE],
                        "the drive state does not jump"
                    );
                    let w = ev.omega_before;
                    let ma = m.reduced_mass(ev.from_stage, ev.theta);
                    let mb = m.reduced_mass(ev.to_stage, ev.theta);
                    let ja = fd_map(p, ev.from_stage, ev.theta);
                    let jb = fd_map(p, ev.to_stage, ev.theta);
                    let jm = drive.jm();
                    let fa = fd_mass_product(p, jm, &ja, &ja);
                    let fb = fd_mass_product(p, jm, &jb, &jb);
                    let fab = fd_mass_product(p, jm, &ja, &jb);
                    assert_close("Ma", ma, fa, 1e-10, fa);
                    assert_close("Mb", mb, fb, 1e-10, fb);
                    match impact {
                        Impact::Plastic => {
                            n_plastic += 1;
                            assert!(ev.energy_lost >= -1e-12, "plastic created energy: {ev:?}");
                            assert_close("w+", ev.omega_after, fab / fb * w, 1e-9, w.abs());
                            let lost = 0.5 * fa * w * w - 0.5 * fb * ev.omega_after.powi(2);
                            assert_close(
                                "loss",
                                ev.energy_lost,
                                lost,
                                1e-9,
                                0.5 * fa * w * w + 1e-300,
                            );
                        }
                        Impact::Continuous => {
                            n_cont += 1;
                            assert_eq!(ev.omega_after, w);
                            let gain = 0.5 * (mb - ma) * w * w;
                            assert_close(
                                "gain",
                                -ev.energy_lost,
                                gain,
                                1e-12,
                                0.5 * ma * w * w + 1e-300,
                            );
                        }
                    }
                    assert_eq!(ev.impulse, 0.0);
                }
            }
        }
    }
    assert!(n_plastic > 200 && n_cont > 200, "{n_plastic} {n_cont}");
}

/// The series obeys eq. (43) with M̂, M̂', V' computed here (energy route and
/// differences), and the DC motor's La dia/dt = VT − Kb gr θ̇ − Ra ia;
/// τa = gr (Kt ia − gr Bm θ̇). A gear ratio ≠ 1 exposes misplaced factors.
#[test]
fn series_obeys_eq_43_and_the_dc_motor() {
    let p = Params {
        gr: 1.7,
        ..Params::default()
    };
    let (kt, kb, ra, la, jm, bm, vt) = (0.678, 0.6, 0.4, 0.05, 0.0565, 0.226, 60.0);
    let drive = Drive::DcMotor {
        kt,
        kb,
        ra,
        la,
        jm,
        bm,
        vt,
    };
    let m = model(&p, &drive, Cylinder::Spring);
    let dt = 1e-4;
    let opts = RunOptions {
        t_end: 0.6,
        dt,
        ..Default::default()
    };
    let ts = simulate(&m, &drive, &opts).unwrap().series;
    let ev_t: Vec<f64> = ts.events.iter().map(|e| e.t).collect();
    let near_event = |t: f64| ev_t.iter().any(|&te| (te - t).abs() < 3.0 * dt);
    let mut checked = 0;
    for i in (3..ts.t.len() - 3).step_by(7) {
        let (th, w, s) = (ts.theta[i], ts.omega[i], ts.stage[i] as u8);
        let ia = ts.drive_state[i];
        assert_eq!(ts.current[i], ia);
        let tau = p.gr * (kt * ia - p.gr * bm * w);
        assert_close("torque", ts.torque[i], tau, 1e-13, tau.abs() + 1.0);
        if near_event(ts.t[i]) {
            continue;
        }
        checked += 1;
        let mh = energy_reduced_mass(&p, jm, s, th);
        let mp = d1(|t| energy_reduced_mass(&p, jm, s, t), th, 1e-3);
        let vp = d1(|t| potential_from_bodies(&p, 1, s, t), th, 1e-3);
        let xdp = d1(|t| bodies(&p, s, t).d[0], th, 1e-2);
        let qf = if s == 3 {
            -p.mu * p.m4 * p.g * (xdp * w / 1e-3).tanh() * xdp
        } else {
            0.0
        };
        let alpha = (tau + qf - 0.5 * mp * w * w - vp) / mh;
        assert_close("alpha", ts.alpha[i], alpha, 1e-7, alpha.abs() + 10.0);
        // dia/dt by a 4th-order central difference on the grid
        let c = &ts.drive_state;
        let dia = (c[i - 2] - 8.0 * c[i - 1] + 8.0 * c[i + 1] - c[i + 2]) / (12.0 * dt);
        let want = (vt - kb * p.gr * w - ra * ia) / la;
        assert_close("dia/dt", dia, want, 1e-4, want.abs() + 100.0);
        // dθ/dt = θ̇
        let th_c = &ts.theta;
        let dth = (th_c[i - 2] - 8.0 * th_c[i - 1] + 8.0 * th_c[i + 1] - th_c[i + 2]) / (12.0 * dt);
        assert_close("dtheta/dt", dth, w, 1e-6, w.abs() + 1.0);
    }
    assert!(checked > 300, "{checked}");
    assert!(ts.events.len() > 10);
}

/// Time series fields are the time derivatives docs/model.md defines:
/// ẋ = x' θ̇, ẍ = x' θ̈ + x'' θ̇², the same for φ and x_D.
#[test]
fn series_time_derivatives() {
    let p = Params::default();
    let drive = Drive::default();
    let m = model(&p, &drive, Cylinder::Hooke);
    let opts = RunOptions {
        t_end: 0.5,
        dt: 1e-4,
        ..Default::default()
    };
    let ts = simulate(&m, &drive, &opts).unwrap().series;
    for i in (0..ts.t.len()).step_by(13) {
        let (th, w, a, s) = (ts.theta[i], ts.omega[i], ts.alpha[i], ts.stage[i] as u8);
        assert_eq!(s, m.geom.stage_at(th), "stage at t={}", ts.t[i]);
        let (st, ct) = th.sin_cos();
        let k = m.kin(s, st, ct);
        let bd = bodies(&p, s, th);
        assert_close("x", ts.x[i], bd.x, 1e-13, 1.0);
        assert_close("phi", ts.phi[i], bd.phi, 1e-12, 1.0);
        assert_close("xd", ts.xd[i], bd.d[0], 1e-13, 1.0);
        let w2 = w * w;
        let pairs = [
            ("x_dot", ts.x_dot[i], k.x_p * w, p.l1 * w.abs()),
            (
                "x_ddot",
                ts.x_ddot[i],
                k.x_p * a + k.x_pp * w2,
                p.l1 * (a.abs() + 3.0 * w2),
            ),
            ("phi_dot", ts.phi_dot[i], k.phi_p * w, w.abs()),
            (
                "phi_ddot",
                ts.phi_ddot[i],
                k.phi_p * a + k.phi_pp * w2,
                a.abs() + w2,
            ),
            ("xd_dot", ts.xd_dot[i], k.xd_p * w, p.l1 * w.abs()),
            (
                "xd_ddot",
                ts.xd_ddot[i],
                k.xd_p * a + k.xd_pp * w2,
                p.l1 * (a.abs() + 3.0 * w2),
            ),
        ];
        for (what, got, want, scale) in pairs {
            assert_close(what, got, want, 1e-14, scale + 1e-300);
        }
    }
}

fn dc_run(dt: f64, locate_events: bool) -> (f64, Vec<f64>) {
    let p = Params::default();
    let drive = Drive::default();
    let m = model(&p, &drive, Cylinder::Spring);
    let opts = RunOptions {
        t_end: 1.0,
        dt,
        locate_events,
        ..Default::default()
    };
    let ts = simulate(&m, &drive, &opts).unwrap().series;
    assert_eq!(*ts.t.last().unwrap(), 1.0);
    (
        *ts.theta.last().unwrap(),
        ts.events.iter().map(|e| e.t).collect(),
    )
}

/// Errors of θ(t_end) and of the event times (max over events, matched by
/// index) for each dt, against a Richardson reference from dt = 1.25e-5 and
/// 6.25e-6.
fn convergence(dts: &[f64], locate_events: bool) -> (Vec<f64>, Vec<f64>, f64) {
    let (ta, ea) = dc_run(1.25e-5, true);
    let (tb, eb) = dc_run(6.25e-6, true);
    assert_eq!(ea.len(), eb.len());
    let th_ref = tb + (tb - ta) / 15.0;
    let ev_ref: Vec<f64> = ea
        .iter()
        .zip(&eb)
        .map(|(a, b)| b + (b - a) / 15.0)
        .collect();
    let mut err_th = Vec::new();
    let mut err_ev = Vec::new();
    for &dt in dts {
        let (th, ev) = dc_run(dt, locate_events);
        assert_eq!(ev.len(), ev_ref.len(), "dt {dt}: event count");
        err_th.push((th - th_ref).abs());
        err_ev.push(
            ev.iter()
                .zip(&ev_ref)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max),
        );
        println!(
            "dt {dt:e}: theta err {:e}, event err {:e}",
            err_th.last().unwrap(),
            err_ev.last().unwrap()
        );
    }
    (err_th, err_ev, th_ref)
}

/// (d) θ(t_end) and the event times of the DC startup converge at 4th
/// order, dt halved from 4e-4 to 2.5e-5. A pair of runs counts while the
/// finer run's error is above the rounding floor (θ ≈ 60 rad carries
/// ~1e-14 relative rounding per step; times ≈ 1 s): 2e-14 relative for θ,
/// 2e-14 s for the event times.
#[test]
fn fourth_order_convergence_with_located_events() {
    let dts = [4e-4, 2e-4, 1e-4, 5e-5, 2.5e-5];
    let (err_th, err_ev, th_ref) = convergence(&dts, true);
    let floors = [2e-14 * th_ref.abs(), 2e-14];
    for (k, (what, err)) in [("theta(t_end)", &err_th), ("event times", &err_ev)]
        .into_iter()
        .enumerate()
    {
        let mut counted = 0;
        for i in 0..dts.len() - 1 {
            let q = (err[i] / err[i + 1]).log2();
            println!(
                "{what}: order {q:.3} between dt {:e} and {:e}",
                dts[i],
                dts[i + 1]
            );
            if err[i + 1] > floors[k] {
                counted += 1;
                assert!(
                    q >= 3.7,
                    "{what}: order {q} between dt {} and {}",
                    dts[i],
                    dts[i + 1]
                );
            }
        }
        assert!(
            counted >= 3,
            "{what}: only {counted} pairs above the rounding floor"
        );
        // and the finest run is converged to (near) rounding
        assert!(err[dts.len() - 1] <= 1e3 * floors[k], "{what}: {err:?}");
    }
}

/// Without event location (switching the stage at the end of the step that
/// crossed it) the same runs fall to first order: what locating buys.
#[test]
fn without_event_location_rk4_falls_to_first_order() {
    let dts = [4e-4, 2e-4, 1e-4, 5e-5];
    let (err_th, err_ev, _) = convergence(&dts, false);
    for i in 0..dts.len() - 1 {
        let q_th = (err_th[i] / err_th[i + 1]).log2();
        let q_ev = (err_ev[i] / err_ev[i + 1]).log2();
        println!("unlocated: order theta {q_th:.3}, events {q_ev:.3}");
        assert!(q_th < 1.6 && q_ev < 1.6, "unlocated order {q_th} {q_ev}");
    }
    assert!(err_th[0] > 1e-4, "{err_th:?}");
}

/// Running backwards: a negative initial speed with no drive crosses every
/// critical angle downwards, still conserving energy exactly up to the
/// reported losses.
#[test]
fn backward_coast() {
    let drive = Drive::PmServo {
        kt: 0.678,
        bm: 0.0,
        jm: 0.0565,
        control: PmControl::Current { iq: 0.0 },
    };
    let p = Params {
        mu: 0.0,
        ..Params::default()
    };
    let m = model(&p, &drive, Cylinder::Spring);
    let opts = RunOptions {
        t_end: 0.4,
        dt: 1e-4,
        impact: Impact::Plastic,
        theta0: 2.0,
        omega0: -30.0,
        ..Default::default()
    };
    let nodes = record(&m, drive, &opts);
    let evs = events(&nodes);
    assert!(evs.len() >= 4);
    let mut e_ref = None;
    for node in &nodes {
        match node {
            Node::Sample(pt) => {
                let e = energy(&m, pt);
                let r = *e_ref.get_or_insert(e);
                assert!((e - r).abs() <= 1e-9 * r.abs());
            }
            Node::Event(b, ev, a) => {
                assert!(!ev.forward && !ev.revolution_start);
                assert!(ev.omega_before < 0.0);
                assert!(ev.energy_lost >= -1e-12);
                assert_close(
                    "jump",
                    energy(&m, b) - energy(&m, a),
                    ev.energy_lost,
                    1e-12,
                    1.0,
                );
                e_ref = Some(energy(&m, a));
            }
        }
    }
}

/// A revolution is a 2π advance of the crank: consecutive revolution starts
/// are forward crossings of θ4 + 2πk and θ4 + 2π(k+1). A crank that rocks
/// back and forth across θ4 without turning (no drive torque to speak of,
/// no friction) completes no revolution.
#[test]
fn rocking_across_theta4_is_not_a_revolution() {
    let p = Params {
        mu: 0.0,
        ..Params::default()
    };
    for iq in [0.0, 0.5, 0.8] {
        let drive = Drive::PmServo {
            kt: 0.678,
            bm: 0.0,
            jm: 0.0565,
            control: PmControl::Current { iq },
        };
        let m = model(&p, &drive, Cylinder::Spring);
        let t4 = m.geom.theta[3];
        let opts = RunOptions {
            t_end: 6.0,
            dt: 1e-4,
            theta0: t4 - 0.3,
            omega0: 3.0,
            ..Default::default()
        };
        let r = simulate(&m, &drive, &opts).unwrap();
        let th_max = r
            .series
            .theta
            .iter()
            .cloned()
            .fold(f64::NEG_INFINITY, f64::max);
        // the crank never gets half a turn past θ4 ...
        assert!(
            th_max < t4 + std::f64::consts::PI,
            "iq {iq}: theta reached {th_max}"
        );
        // ... yet crosses θ4 forwards several times
        let fwd_t4 = r
            .series
            .events
            .iter()
            .filter(|e| e.forward && e.to_stage == 1 && e.from_stage == 3)
            .count();
        assert!(fwd_t4 >= 2, "iq {iq}: {fwd_t4} forward crossings of theta4");
        let starts: Vec<f64> = r
            .series
            .events
            .iter()
            .filter(|e| e.revolution_start)
            .map(|e| e.theta)
            .collect();
        for w in starts.windows(2) {
            assert_close("revolution span", w[1] - w[0], TAU, 1e-12, 1.0);
        }
        assert_eq!(r.metrics.revolutions(), 0, "iq {iq}: {:?}", r.metrics.last);
        assert!(r.metrics.last.period.is_nan());
    }
}

/// Consecutive revolution starts are 2π apart on every ordinary run too.
#[test]
fn revolution_starts_are_2pi_apart() {
    let p = Params::default();
    let drive = Drive::default();
    let m = model(&p, &drive, Cylinder::Spring);
    let r = simulate(
        &m,
        &drive,
        &RunOptions {
            t_end: 1.5,
            ..Default::default()
        },
    )
    .unwrap();
    let starts: Vec<&Event> = r
        .series
        .events
        .iter()
        .filter(|e| e.revolution_start)
        .collect();
    assert!(starts.len() >= 10);
    for w in starts.windows(2) {
        assert_close("span", w[1].theta - w[0].theta, TAU, 1e-12, 1.0);
        assert!(w[0].forward && w[0].from_stage == 3 && w[0].to_stage == 1);
    }
    assert_eq!(r.metrics.revolutions(), starts.len() - 1);
    // the last revolution's period and dwell times from the events
    let k = r
        .series
        .events
        .iter()
        .rposition(|e| e.revolution_start)
        .unwrap();
    let j = r.series.events[..k]
        .iter()
        .rposition(|e| e.revolution_start)
        .unwrap();
    let evs = &r.series.events[j..=k];
    let period = evs.last().unwrap().t - evs[0].t;
    assert_close("period", r.metrics.last.period, period, 1e-12, period);
    let dwell = |s: u8| -> f64 {
        evs.windows(2)
            .filter(|w| w[0].to_stage == s)
            .map(|w| w[1].t - w[0].t)
            .sum()
    };
    assert_close(
        "dwell right",
        r.metrics.last.dwell_right,
        dwell(1),
        1e-12,
        period,
    );
    assert_close(
        "dwell left",
        r.metrics.last.dwell_left,
        dwell(2),
        1e-12,
        period,
    );
    let loss: f64 = evs[..evs.len() - 1].iter().map(|e| e.energy_lost).sum();
    assert_close("impact loss", r.metrics.last.impact_loss, loss, 1e-12, loss);
    // averages over all complete revolutions
    let n = r.metrics.revolutions() as f64;
    let first = starts[0].t;
    let last = starts.last().unwrap().t;
    assert_close(
        "avg period",
        r.metrics.avg.period,
        (last - first) / n,
        1e-12,
        1.0,
    );
}

/// The PI speed loop: iq = clamp(kp e + ki ∫e, ±iq_max), the integral held
/// while the output saturates in the direction of the error.
#[test]
fn pm_speed_loop_law_and_anti_windup() {
    let p = Params::default();
    let (speed_ref, kp, ki, iq_max) = (40.0, 3.0, 60.0, 12.0);
    let drive = Drive::PmServo {
        kt: 0.678,
        bm: 0.226,
        jm: 0.0565,
        control: PmControl::Speed {
            speed_ref,
            kp,
            ki,
            iq_max,
        },
    };
    let m = model(&p, &drive, Cylinder::Spring);
    let ts = simulate(
        &m,
        &drive,
        &RunOptions {
            t_end: 2.0,
            ..Default::default()
        },
    )
    .unwrap()
    .series;
    let mut held = 0;
    for i in 0..ts.t.len() {
        let err = speed_ref - ts.omega[i];
        let raw = kp * err + ki * ts.drive_state[i];
        let want = raw.clamp(-iq_max, iq_max);
        assert_close("iq", ts.current[i], want, 1e-12, iq_max);
        let tau = p.gr * (0.678 * want - p.gr * 0.226 * ts.omega[i]);
        assert_close("torque", ts.torque[i], tau, 1e-12, 10.0);
        if i + 1 < ts.t.len() && raw > iq_max + 1.0 && err > 0.0 {
            let next_raw = kp * (speed_ref - ts.omega[i + 1]) + ki * ts.drive_state[i + 1];
            if next_raw > iq_max + 1.0 && speed_ref - ts.omega[i + 1] > 0.0 {
                held += 1;
                assert_eq!(
                    ts.drive_state[i + 1],
                    ts.drive_state[i],
                    "integral wound up at t={}",
                    ts.t[i]
                );
            }
        }
    }
    assert!(held > 100, "{held} saturated steps");
}

/// Every metric of docs/model.md §7, recomputed here from the nodes the
/// stepper emits (grid samples and both sides of each stage change), over
/// each complete revolution, against `simulate_metrics`.
#[test]
fn metrics_from_the_nodes() {
    use islider_core::run::simulate::simulate_metrics;
    let p = Params::default();
    let drives = [
        Drive::default(),
        Drive::PmServo {
            kt: 0.678,
            bm: 0.226,
            jm: 0.0565,
            control: PmControl::Speed {
                speed_ref: 30.0,
                kp: 3.0,
                ki: 60.0,
                iq_max: 25.0,
            },
        },
        Drive::ConstantSpeed {
            omega: 30.0,
            kt: 0.678,
            bm: 0.226,
        },
    ];
    for drive in drives {
        let m = model(&p, &drive, Cylinder::Spring);
        let opts = RunOptions {
            t_end: 1.2,
            dt: 1e-4,
            ..Default::default()
        };
        let nodes = record(&m, drive, &opts);
        // one revolution's accumulators
        #[derive(Clone, Copy)]
        struct Acc {
            t0: f64,
            tq0: f64,
            cu0: f64,
            seg_t0: f64,
            dwell: [f64; 2],
            w: [f64; 2],
            tq: f64,
            cu: f64,
            acc: f64,
            x: [f64; 2],
            loss: f64,
        }
        let observe = |a: &mut Acc, pt: &Point| {
            let w = pt.y[ix::OMEGA];
            let (st, ct) = pt.y[ix::THETA].sin_cos();
            let k = m.kin(pt.stage, st, ct);
            a.w = [a.w[0].min(w), a.w[1].max(w)];
            a.tq = a.tq.max(pt.aux.torque.abs());
            a.cu = a.cu.max(pt.aux.current.abs());
            a.acc = a.acc.max((k.xd_p * pt.aux.alpha + k.xd_pp * w * w).abs());
            a.x = [a.x[0].min(k.x), a.x[1].max(k.x)];
        };
        let mut open: Option<Acc> = None;
        let mut revs: Vec<[f64; 13]> = Vec::new();
        for node in &nodes {
            match node {
                Node::Sample(pt) => {
                    if let Some(a) = open.as_mut() {
                        observe(a, pt);
                    }
                }
                Node::Event(b, ev, af) => {
                    if let Some(a) = open.as_mut() {
                        observe(a, b);
                        if ev.from_stage != 3 {
                            a.dwell[(ev.from_stage - 1) as usize] += ev.t - a.seg_t0;
                        }
                        a.seg_t0 = ev.t;
                        if ev.revolution_start {
                            let period = b.t - a.t0;
                            let wm = TAU / period;
                            revs.push([
                                a.dwell[0],
                                a.dwell[1],
                                period,
                                wm,
                                (a.w[1] - a.w[0]) / wm,
                                a.tq,
                                ((b.y[ix::TORQUE2] - a.tq0) / period).sqrt(),
                                a.cu,
                                ((b.y[ix::CURRENT2] - a.cu0) / period).sqrt(),
                                a.acc,
                                a.x[0],
                                a.x[1],
                                a.loss,
                            ]);
                        }
                    }
                    if ev.revolution_start {
                        open = Some(Acc {
                            t0: af.t,
                            tq0: af.y[ix::TORQUE2],
                            cu0: af.y[ix::CURRENT2],
                            seg_t0: af.t,
                            dwell: [0.0; 2],
                            w: [f64::INFINITY, f64::NEG_INFINITY],
                            tq: 0.0,
                            cu: 0.0,
                            acc: 0.0,
                            x: [f64::INFINITY, f64::NEG_INFINITY],
                            loss: 0.0,
                        });
                    }
                    if let Some(a) = open.as_mut() {
                        observe(a, af);
                        a.loss += ev.energy_lost;
                    }
                }
            }
        }
        let mt = simulate_metrics(&m, &drive, &opts).unwrap();
        assert!(revs.len() >= 3, "{drive:?}: {} revolutions", revs.len());
        assert_eq!(mt.revolutions(), revs.len());
        let last = mt.last.to_array();
        let avg = mt.avg.to_array();
        for q in 0..13 {
            let want_last = revs.last().unwrap()[q];
            let want_avg = revs.iter().map(|r| r[q]).sum::<f64>() / revs.len() as f64;
            let name = islider_core::METRIC_NAMES[q];
            assert_close(
                &format!("{drive:?} last {name}"),
                last[q],
                want_last,
                1e-12,
                want_last.abs() + 1e-12,
            );
            assert_close(
                &format!("{drive:?} avg {name}"),
                avg[q],
                want_avg,
                1e-12,
                want_avg.abs() + 1e-12,
            );
        }
        // the speed does fluctuate for the dynamic drives
        if !drive.is_constant_speed() {
            assert!(mt.last.omega_fluctuation > 0.01);
        }
    }
}

/// The crank angle is carried as revolutions + angle (docs/model.md §6):
/// every node's angle stays within its revolution's bounds [θ4 − 2π, θ4]
/// and `theta()` unwraps it by 2π per revolution; a run started 1000
/// revolutions further on (theta0 + 2000π) is the same run, 1000
/// revolutions on, to the rounding of the start angle's reduction.
#[test]
fn crank_angle_is_carried_as_revolutions_plus_angle() {
    let p = Params::default();
    let drive = Drive::default();
    let m = model(&p, &drive, Cylinder::Spring);
    let [_, _, _, t4] = crit(&p);
    let (lo, hi) = (t4 - TAU, t4);
    let opts = |theta0: f64| RunOptions {
        t_end: 1.5,
        theta0,
        ..Default::default()
    };
    let samples = |nodes: &[Node]| -> Vec<Point> {
        nodes
            .iter()
            .filter_map(|n| match n {
                Node::Sample(pt) => Some(*pt),
                _ => None,
            })
            .collect()
    };
    let theta_a = 0.3;
    let near = samples(&record(&m, drive, &opts(theta_a)));
    let far = samples(&record(&m, drive, &opts(theta_a + 1000.0 * TAU)));
    assert_eq!(near.len(), far.len());
    let slack = 1e-12;
    for pt in near.iter().chain(far.iter()) {
        let a = pt.y[ix::THETA];
        assert!(
            a >= lo - slack && a <= hi + slack,
            "angle {a} outside [{lo}, {hi}]"
        );
        assert_eq!(pt.theta(), a + pt.rev as f64 * TAU);
    }
    let last = near.last().unwrap();
    assert!(last.rev >= 10, "{} revolutions", last.rev);
    for (a, b) in near.iter().zip(&far) {
        assert_eq!(b.rev, a.rev + 1000);
        assert!((a.y[ix::THETA] - b.y[ix::THETA]).abs() <= 1e-11);
        assert!((a.y[ix::OMEGA] - b.y[ix::OMEGA]).abs() <= 1e-9 * a.y[ix::OMEGA].abs().max(1.0));
    }
}
