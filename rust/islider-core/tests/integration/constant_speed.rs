//! Constant crank speed (docs/model.md §5–7): events at the exact times
//! (θb − θ0)/ω, analytic dwell times, the plastic impact's impulse and loss
//! from finite-difference velocity maps, the drive torque against a
//! textbook Newton–Euler inverse dynamics of the slider–crank written here,
//! the revolution metrics, and a PM servo speed loop settling on its
//! reference.

use crate::common::*;
use islider_core::metrics::table::RevStats;
use islider_core::solver::state::ix;
use islider_core::{simulate, Event, Impact, RunOptions, Stepper};
use islider_core::{Cylinder, Drive, Mechanism, Model, Params, PmControl};
use std::f64::consts::{PI, TAU};

fn cs(omega: f64) -> Drive {
    Drive::ConstantSpeed {
        omega,
        kt: 0.678,
        bm: 0.226,
    }
}

fn model(p: &Params, mech: Mechanism) -> Model {
    Model::new(p, 0.0, Cylinder::Spring, mech).unwrap()
}

/// Every crossing of a critical angle between θ0 and θ0 + ω t_end, in
/// order: (time, angle, from, to).
fn expected_crossings(t: [f64; 4], theta0: f64, omega: f64, t_end: f64) -> Vec<(f64, f64, u8, u8)> {
    // forward: θ1: 1→3, θ2: 3→2, θ3: 2→3, θ4: 3→1
    let fwd = [(t[0], 1, 3), (t[1], 3, 2), (t[2], 2, 3), (t[3], 3, 1)];
    let th_end = theta0 + omega * t_end;
    let (lo, hi) = (theta0.min(th_end), theta0.max(th_end));
    let mut v = Vec::new();
    for n in -30..30 {
        for &(b, from, to) in &fwd {
            let th = b + n as f64 * TAU;
            if th > lo && th <= hi {
                let (f, tt) = if omega > 0.0 { (from, to) } else { (to, from) };
                v.push(((th - theta0) / omega, th, f, tt));
            }
        }
    }
    v.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap());
    v
}

/// (e) Events at exact times, both directions; dwell = 2θ1/ω and (θ3 − θ2)/ω.
#[test]
fn events_at_exact_times_and_analytic_dwell() {
    let p = Params::default();
    let m = model(&p, Mechanism::Intermittent);
    let t = m.geom.theta;
    for (omega, theta0, t_end, dt) in [
        (4.0, 0.0, 3.2, 1e-3),
        (4.0, 2.5, 5.0, 7e-4),
        (25.3, -1.0, 1.1, 1e-4),
        (-7.0, 1.0, 2.0, 3e-4),
        (60.0, 0.3, 0.4, 1e-4),
        // several crossings inside one step
        (300.0, 0.1, 0.2, 0.01),
        (-450.0, 0.1, 0.1, 0.0123),
    ] {
        let opts = RunOptions {
            t_end,
            dt,
            theta0,
            ..Default::default()
        };
        let r = simulate(&m, &cs(omega), &opts).unwrap();
        let ev = &r.series.events;
        let want = expected_crossings(t, theta0, omega, t_end);
        assert_eq!(ev.len(), want.len(), "omega {omega}: {ev:?}");
        for (e, w) in ev.iter().zip(&want) {
            assert!(
                (e.t - w.0).abs() <= 1e-12 * (1.0 + w.0),
                "omega {omega}: t {} vs {}",
                e.t,
                w.0
            );
            assert!(
                (e.theta - w.1).abs() <= 1e-12 * (1.0 + w.1.abs()),
                "theta {} vs {}",
                e.theta,
                w.1
            );
            assert_eq!((e.from_stage, e.to_stage), (w.2, w.3));
            assert_eq!(e.forward, omega > 0.0);
            assert_eq!(e.omega_before, omega);
            assert_eq!(e.omega_after, omega);
        }
        // θ(t) = θ0 + ω t on the grid
        for (tk, th) in r.series.t.iter().zip(&r.series.theta) {
            assert!((th - (theta0 + omega * tk)).abs() <= 1e-11, "theta at {tk}");
        }
        let revs = ev.iter().filter(|e| e.revolution_start).count();
        let mt = r.metrics;
        assert_eq!(mt.revolutions(), revs.saturating_sub(1));
        if omega > 0.0 && revs >= 2 {
            assert!((mt.last.dwell_right - 2.0 * t[0] / omega).abs() <= 1e-9);
            assert!((mt.last.dwell_left - (t[2] - t[1]) / omega).abs() <= 1e-9);
            assert!((mt.avg.dwell_right - 2.0 * t[0] / omega).abs() <= 1e-9);
            assert!((mt.avg.dwell_left - (t[2] - t[1]) / omega).abs() <= 1e-9);
        } else {
            assert!(mt.last.period.is_nan() && mt.avg.dwell_right.is_nan());
        }
    }
    // the paper's numbers at 4 rad/s
    let r = simulate(
        &m,
        &cs(4.0),
        &RunOptions {
            t_end: 3.2,
            dt: 1e-3,
            ..Default::default()
        },
    )
    .unwrap();
    assert!((r.metrics.last.dwell_right - 0.347915).abs() <= 1e-6);
    assert!((r.metrics.last.dwell_left - 0.483998).abs() <= 1e-6);
}

/// At constant speed the plastic impact dissipates ½θ̇²|J_b − J_a|²_𝕄 and
/// the drive supplies the angular impulse (M̂_b − J_bᵀ𝕄J_a) θ̇ (and its work
/// impulse·θ̇), with J from finite differences of the body positions; the
/// ledger closes.
#[test]
fn impulse_and_loss_at_constant_speed() {
    let mut designs = vec![Params::default()];
    designs.extend(random_feasible(&mut rng(51), 10));
    for p in designs {
        let m = model(&p, Mechanism::Intermittent);
        let omega = 13.0;
        for impact in [Impact::Plastic, Impact::Continuous] {
            let opts = RunOptions {
                t_end: 1.2,
                dt: 2e-4,
                theta0: 0.2,
                impact,
                ..Default::default()
            };
            let nodes = record(&m, cs(omega), &opts);
            let evs = events(&nodes);
            assert!(evs.len() >= 8);
            for (b, ev, a) in evs {
                let ja = fd_map(&p, ev.from_stage, ev.theta);
                let jb = fd_map(&p, ev.to_stage, ev.theta);
                let fa = fd_mass_product(&p, 0.0, &ja, &ja);
                let fb = fd_mass_product(&p, 0.0, &jb, &jb);
                let fab = fd_mass_product(&p, 0.0, &ja, &jb);
                let ke = 0.5 * fa * omega * omega;
                match impact {
                    Impact::Plastic => {
                        let loss = 0.5 * omega * omega * (fa + fb - 2.0 * fab);
                        assert_close("loss", ev.energy_lost, loss, 1e-9, ke);
                        assert!(ev.energy_lost >= -1e-12);
                        assert_close(
                            "impulse",
                            ev.impulse,
                            (fb - fab) * omega,
                            1e-9,
                            fa * omega.abs(),
                        );
                    }
                    Impact::Continuous => {
                        assert_close(
                            "loss",
                            ev.energy_lost,
                            0.5 * (fa - fb) * omega * omega,
                            1e-9,
                            ke,
                        );
                        assert_eq!(ev.impulse, 0.0);
                    }
                }
                let dw = a.y[ix::W_MOTOR] - b.y[ix::W_MOTOR];
                assert_close("work of the impulse", dw, ev.impulse * omega, 1e-12, ke);
            }
            let ts = simulate(&m, &cs(omega), &opts).unwrap().series;
            let w_end = ts.w_motor.last().unwrap().abs();
            assert!(
                ts.closure() <= 1e-9 * w_end,
                "closure {:e} of {w_end}",
                ts.closure()
            );
        }
    }
}

/// Textbook inverse dynamics of a slider–crank, Newton–Euler: crank about O,
/// one rigid rod A–D of length L made of three uniform collinear rods (AB,
/// the cylinder at its free length, CD), slider D on the X axis with the
/// friction force −μ m4 g tanh(ẋ_D / 1e-3). θ̈ = 0. Returns the crank torque
/// and the slider acceleration.
fn newton_euler(p: &Params, theta: f64, omega: f64) -> (f64, f64) {
    let l = p.l2 + p.l3 + p.ls;
    let (st, ct) = theta.sin_cos();
    let a = [p.l1 * ct, p.l1 * st];
    let a_dot = [-p.l1 * omega * st, p.l1 * omega * ct];
    let a_dd = [-p.l1 * omega * omega * ct, -p.l1 * omega * omega * st];
    // rod direction e = (cos β, −sin β) from A to D; n = de/dβ
    let sb = p.l1 * st / l;
    let cb = (1.0 - sb * sb).sqrt();
    let e = [cb, -sb];
    let n = [-sb, -cb];
    // D_y = A_y + L e_y = 0 at all times
    let b_dot = -a_dot[1] / (l * n[1]);
    let b_dd = -(a_dd[1] - l * b_dot * b_dot * e[1]) / (l * n[1]);
    let d_dot_x = a_dot[0] + l * b_dot * n[0];
    let d_dd_x = a_dd[0] + l * (b_dd * n[0] - b_dot * b_dot * e[0]);
    // composite rod: mass, centre (distance s_g from A), inertia about it
    let parts = [
        (p.m2, p.l2, 0.5 * p.l2),
        (p.ms, p.ls, p.l2 + 0.5 * p.ls),
        (p.m3, p.l3, p.l2 + p.ls + 0.5 * p.l3),
    ];
    let mr: f64 = parts.iter().map(|q| q.0).sum();
    let s_g = parts.iter().map(|q| q.0 * q.2).sum::<f64>() / mr;
    let i_g: f64 = parts
        .iter()
        .map(|q| q.0 * q.1 * q.1 / 12.0 + q.0 * (q.2 - s_g).powi(2))
        .sum();
    let g_dd = [
        a_dd[0] + s_g * (b_dd * n[0] - b_dot * b_dot * e[0]),
        a_dd[1] + s_g * (b_dd * n[1] - b_dot * b_dot * e[1]),
    ];
    let alpha_rod = -b_dd; // e points at angle −β
                           // slider: m4 ẍ_D = −F_Dx + friction (F_D: force of the slider on the rod)
    let fric = -p.mu * p.m4 * p.g * (d_dot_x / 1e-3).tanh();
    let f_dx = fric - p.m4 * d_dd_x;
    // rod: mr G̈ = F_A + F_D − mr g ŷ;  I_G α = r_A × F_A + r_D × F_D
    let r_a = [-s_g * e[0], -s_g * e[1]];
    let r_d = [(l - s_g) * e[0], (l - s_g) * e[1]];
    let f_ax = mr * g_dd[0] - f_dx;
    let y0 = mr * (g_dd[1] + p.g); // = F_Ay + F_Dy
    let f_dy = (i_g * alpha_rod - r_a[0] * y0 + r_a[1] * f_ax + r_d[1] * f_dx) / (r_d[0] - r_a[0]);
    let f_ay = y0 - f_dy;
    // crank: 0 = τ − A × F_A − m1 g (l1/2) cos θ
    let tau = a[0] * f_ay - a[1] * f_ax + p.m1 * p.g * 0.5 * p.l1 * ct;
    (tau, d_dd_x)
}

/// (f) The conventional mechanism's drive torque and current, and the
/// intermittent mechanism's in stage 3, equal the Newton–Euler inverse
/// dynamics.
#[test]
fn drive_torque_equals_newton_euler() {
    let mut designs = vec![
        Params::default(),
        Params {
            gr: 1.3,
            mu: 0.3,
            ..Params::default()
        },
    ];
    designs.extend(
        random_feasible(&mut rng(52), 30)
            .into_iter()
            .filter(|p| p.validate(false).is_ok()),
    );
    let mut n_int = 0;
    for p in designs {
        for mech in [Mechanism::Conventional, Mechanism::Intermittent] {
            let m = model(&p, mech);
            for omega in [25.0, -9.0, 0.3] {
                let drive = cs(omega);
                let opts = RunOptions {
                    t_end: TAU / omega.abs() * 1.1,
                    dt: 1e-3 / omega.abs(),
                    theta0: 0.1,
                    ..Default::default()
                };
                let ts = simulate(&m, &drive, &opts).unwrap().series;
                let refs: Vec<(f64, f64)> = ts
                    .theta
                    .iter()
                    .map(|&th| newton_euler(&p, th, omega))
                    .collect();
                let peak = refs.iter().map(|r| r.0.abs()).fold(0.0, f64::max);
                for (i, &(tau, xdd)) in refs.iter().enumerate() {
                    if ts.stage[i] != 3.0 {
                        continue;
                    }
                    if mech == Mechanism::Intermittent {
                        n_int += 1;
                    }
                    assert_close(
                        &format!("torque {mech:?} omega {omega} th {}", ts.theta[i]),
                        ts.torque[i],
                        tau,
                        1e-9,
                        peak,
                    );
                    assert_close(
                        "torque (pointwise)",
                        ts.torque[i],
                        tau,
                        1e-9,
                        tau.abs() + 1e-6 * peak,
                    );
                    let cur = (tau / p.gr + p.gr * 0.226 * omega) / 0.678;
                    assert_close("current", ts.current[i], cur, 1e-9, cur.abs() + peak);
                    assert_close(
                        "accel",
                        ts.xd_ddot[i],
                        xdd,
                        1e-9,
                        (p.l1 + 1.0) * omega * omega,
                    );
                    assert_eq!(ts.alpha[i], 0.0);
                }
            }
        }
    }
    assert!(n_int > 1000);
}

/// Quadrature of f over [a, b] (composite Simpson, n even).
fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    let h = (b - a) / n as f64;
    let mut s = f(a) + f(b);
    for i in 1..n {
        s += f(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0
}

/// (g) Revolution metrics at constant speed: period 2π/ω, mean speed ω, no
/// fluctuation, and (for the conventional mechanism) peak and RMS torque and
/// current and the peak slider acceleration against the Newton–Euler
/// values; every complete revolution the same.
#[test]
fn revolution_metrics_at_constant_speed() {
    let p = Params::default();
    let (kt, bm) = (0.678, 0.226);
    for mech in [Mechanism::Conventional, Mechanism::Intermittent] {
        let m = model(&p, mech);
        for omega in [4.0, 31.0] {
            let period = TAU / omega;
            let opts = RunOptions {
                t_end: 3.3 * period,
                dt: period / 4000.0,
                theta0: 0.25,
                ..Default::default()
            };
            let r = simulate(&m, &cs(omega), &opts).unwrap();
            let mt = r.metrics;
            assert_eq!(mt.revolutions(), 2, "{mech:?}");
            for s in [mt.last, mt.avg] {
                assert!((s.period - period).abs() <= 1e-12 * period);
                assert!((s.omega_mean - omega).abs() <= 1e-12 * omega);
                assert_eq!(s.omega_fluctuation, 0.0);
            }
            let close = |a: &RevStats, b: &RevStats| {
                for (x, y) in a.to_array().iter().zip(b.to_array().iter()) {
                    let both_nan = x.is_nan() && y.is_nan();
                    assert!(
                        both_nan || (x - y).abs() <= 1e-9 * (x.abs() + 1e-9),
                        "{a:?} vs {b:?}"
                    );
                }
            };
            close(&mt.last, &mt.avg);
            let t4 = m.geom.theta[3];
            if mech == Mechanism::Conventional {
                // against Newton–Euler over one revolution θ4 → θ4 + 2π
                let tau = |th: f64| newton_euler(&p, th, omega).0;
                let cur = |th: f64| (tau(th) + bm * omega) / kt;
                let n = 20_000;
                let tau_rms = (simpson(|th| tau(th).powi(2), t4, t4 + TAU, n) / TAU).sqrt();
                let cur_rms = (simpson(|th| cur(th).powi(2), t4, t4 + TAU, n) / TAU).sqrt();
                assert_close("torque rms", mt.last.torque_rms, tau_rms, 1e-9, tau_rms);
                assert_close("current rms", mt.last.current_rms, cur_rms, 1e-9, cur_rms);
                // peaks over the nodes: the grid samples of the revolution and
                // its two ends
                let ts = &r.series;
                let t_start = (t4 + TAU - 0.25) / omega;
                let nodes: Vec<f64> = ts
                    .theta
                    .iter()
                    .zip(&ts.t)
                    .filter(|(_, &t)| t > t_start && t < t_start + period)
                    .map(|(&th, _)| th)
                    .chain([t4 + TAU, t4 + 2.0 * TAU])
                    .collect();
                let peak = |f: &dyn Fn(f64) -> f64| {
                    nodes.iter().map(|&th| f(th).abs()).fold(0.0, f64::max)
                };
                let tp = peak(&tau);
                assert_close("torque peak", mt.last.torque_peak, tp, 1e-9, tp);
                let cp = peak(&cur);
                assert_close("current peak", mt.last.current_peak, cp, 1e-9, cp);
                let ap = peak(&|th| newton_euler(&p, th, omega).1);
                assert_close("accel peak", mt.last.accel_peak, ap, 1e-9, ap);
                assert_eq!((mt.last.x_min, mt.last.x_max), (p.ls, p.ls));
                assert_eq!(mt.last.impact_loss, 0.0);
                assert_eq!((mt.last.dwell_right, mt.last.dwell_left), (0.0, 0.0));
                // the sampled peak is the continuous one to sampling accuracy
                let fine = (0..100_000)
                    .map(|i| tau(TAU * i as f64 / 1e5).abs())
                    .fold(0.0, f64::max);
                assert!((mt.last.torque_peak - fine).abs() <= 1e-4 * fine);
            } else {
                assert!((mt.last.x_min - 0.055).abs() <= 1e-6, "{}", mt.last.x_min);
                assert!((mt.last.x_max - 0.095).abs() <= 1e-6, "{}", mt.last.x_max);
                assert!((mt.last.dwell_right - 2.0 * m.geom.theta[0] / omega).abs() <= 1e-9);
                // the revolution's impact loss: the four events from its start
                let ev: Vec<&Event> = r.series.events.iter().collect();
                let starts: Vec<usize> =
                    (0..ev.len()).filter(|&i| ev[i].revolution_start).collect();
                let last_start = starts[starts.len() - 2];
                let loss: f64 = ev[last_start..last_start + 4]
                    .iter()
                    .map(|e| e.energy_lost)
                    .sum();
                assert_close("impact loss", mt.last.impact_loss, loss, 1e-12, loss);
                assert!(loss > 0.0);
            }
        }
    }
}

/// (g) A PM servo on a PI speed loop settles on its reference: in a periodic
/// steady state ∫(ω_ref − θ̇) dt over a revolution vanishes, so the mean
/// speed 2π/period equals ω_ref.
#[test]
fn pm_servo_speed_loop_settles() {
    let p = Params::default();
    for (speed_ref, cyl) in [(20.0, Cylinder::Spring), (45.0, Cylinder::Pneumatic)] {
        let iq_max = 60.0;
        let drive = Drive::PmServo {
            kt: 0.678,
            bm: 0.226,
            jm: 0.0565,
            control: PmControl::Speed {
                speed_ref,
                kp: 3.0,
                ki: 60.0,
                iq_max,
            },
        };
        let m = Model::new(&p, drive.jm(), cyl, Mechanism::Intermittent).unwrap();
        let opts = RunOptions {
            t_end: 4.0,
            dt: 1e-4,
            ..Default::default()
        };
        let r = simulate(&m, &drive, &opts).unwrap();
        let mt = r.metrics;
        assert!(mt.revolutions() > 5);
        let err = (mt.last.omega_mean - speed_ref).abs() / speed_ref;
        println!(
            "speed_ref {speed_ref}: omega_mean {} ({err:e}), fluctuation {}",
            mt.last.omega_mean, mt.last.omega_fluctuation
        );
        assert!(
            err < 1e-3,
            "omega_mean {} vs {speed_ref}",
            mt.last.omega_mean
        );
        assert!(r.series.current.iter().all(|c| c.abs() <= iq_max));
        assert!(mt.last.current_peak <= iq_max);
        // last two revolutions nearly identical (periodic steady state)
        assert!((mt.last.period - TAU / speed_ref).abs() <= 1e-3 * TAU / speed_ref);
    }
    let _ = PI;
}

/// A constant-speed run passes its impulses through the drive, not θ̇.
#[test]
fn constant_speed_state_is_imposed() {
    let p = Params::default();
    let m = model(&p, Mechanism::Intermittent);
    let opts = RunOptions {
        t_end: 0.5,
        dt: 1e-4,
        omega0: 99.0,
        ..Default::default()
    };
    let nodes = record(&m, cs(12.0), &opts);
    for n in &nodes {
        let pt = match n {
            Node::Sample(pt) => *pt,
            Node::Event(b, _, a) => {
                assert_eq!(b.y[ix::OMEGA], a.y[ix::OMEGA]);
                *a
            }
        };
        assert_eq!(pt.y[ix::OMEGA], 12.0, "omega0 is ignored at constant speed");
        assert_eq!(pt.aux.alpha, 0.0);
    }
    let _ = Stepper::new(&m, cs(12.0), Impact::Plastic);
}

/// The conventional mechanism of a design whose stops are unreachable
/// (its critical angles do not exist) still counts revolutions, at θ = 0.
#[test]
fn conventional_marker_without_stops() {
    let p = Params {
        d: 0.5,
        ..Params::default()
    };
    assert!(p.validate(true).is_err());
    let m = model(&p, Mechanism::Conventional);
    let omega = 10.0;
    let r = simulate(
        &m,
        &cs(omega),
        &RunOptions {
            t_end: 2.1,
            dt: 1e-3,
            theta0: 0.5,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(r.series.events.is_empty(), "no stage changes");
    assert_eq!(r.metrics.revolutions(), 2);
    assert!((r.metrics.last.period - TAU / omega).abs() <= 1e-12);
    assert_eq!(r.metrics.last.impact_loss, 0.0);
}
