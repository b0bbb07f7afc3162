//! Property tests over raw parameter vectors (docs/reliability.md): any
//! mix of ordinary, extreme and non-finite values for the design, the
//! drive and the step goes through the batch and the one-design path
//! without a panic, and a design reported ok (status 0) has no infinite
//! metric and a finite revolution count. Fixed seed: deterministic in CI;
//! `ISLIDER_PROPTEST_CASES=1000000` for a long run.

use islider_core::batch::parallel::{run_batch, Designs};
use islider_core::error::RULES;
use islider_core::metrics::table::N_METRICS;
use islider_core::model::params::{Params, N_FIELDS};
use islider_core::{Drive, PmControl, RunOptions, RunSpec};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use std::sync::atomic::AtomicBool;

fn config(default_cases: u32) -> Config {
    let cases = std::env::var("ISLIDER_PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default_cases);
    Config {
        cases,
        rng_seed: RngSeed::Fixed(13),
        failure_persistence: None,
        ..Config::default()
    }
}

/// A value: the default scaled by a factor near 1 (mostly), or an extreme.
fn value(base: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => (0.3f64..1.7).prop_map(move |f| base * f),
        1 => prop::sample::select(vec![
            f64::NAN,
            f64::INFINITY,
            -f64::INFINITY,
            0.0,
            -0.0,
            -base,
            1e300,
            1e-300,
            5e-324,
            1e12,
            1e-12,
            1e30,
        ]),
    ]
}

fn params() -> impl Strategy<Value = [f64; N_FIELDS]> {
    let d = Params::default().to_array();
    let strategies: Vec<_> = d.iter().map(|&b| value(b)).collect();
    strategies.prop_map(|v| {
        let mut a = [0.0; N_FIELDS];
        a.copy_from_slice(&v);
        a
    })
}

fn drive() -> impl Strategy<Value = Drive> {
    prop_oneof![
        (value(4.0), value(0.678), value(0.226)).prop_map(|(omega, kt, bm)| Drive::ConstantSpeed {
            omega,
            kt,
            bm
        }),
        (
            value(0.678),
            value(0.4),
            value(0.05),
            value(60.0),
            value(0.226)
        )
            .prop_map(|(kt, ra, la, vt, bm)| Drive::DcMotor {
                kt,
                kb: 0.678,
                ra,
                la,
                jm: 0.0565,
                bm,
                vt,
            }),
        (value(20.0), value(0.226)).prop_map(|(iq, bm)| Drive::PmServo {
            kt: 0.678,
            bm,
            jm: 0.0565,
            control: PmControl::Current { iq },
        }),
    ]
}

fn step() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => (-5.0f64..-2.0).prop_map(|e| 10f64.powf(e)),
        1 => prop::sample::select(vec![0.3, 0.7, 1.0, 5e-324, f64::NAN, -1e-4]),
    ]
}

/// The relative closure of a run's ledger at its end, from its series
/// (energies, works and torque at the grid samples; docs/reliability.md),
/// and the fastest |θ̇| sampled.
fn series_ledger(ts: &islider_core::TimeSeries) -> (f64, f64) {
    let n = ts.t.len() - 1;
    let e = |i: usize| ts.kinetic[i] + ts.potential[i];
    let w_net = ts.w_motor[n] - ts.w_damping[n] - ts.w_friction[n];
    let losses: f64 = ts.events.iter().map(|ev| ev.energy_lost.abs()).sum();
    let peak = |v: &[f64]| v.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    let drive_work = peak(&ts.torque) * (ts.theta[n] - ts.theta[0]).abs();
    let flowed = e(0).abs() + e(n).abs() + w_net.abs() + losses + drive_work;
    let closure = (e(n) - e(0) - (w_net - ts.impact_loss[n])).abs();
    let rel = if flowed > 0.0 {
        closure / flowed
    } else {
        closure
    };
    (rel, peak(&ts.omega))
}

fn known_status(s: i32) -> bool {
    s == 0 || RULES.iter().any(|r| r.code() == s)
}

proptest! {
    #![proptest_config(config(96))]

    /// A batch of four designs: no panic, every status a known code, and
    /// every design reported ok has only finite-or-NaN metrics.
    #[test]
    fn a_batch_reports_nothing_non_finite_as_ok(
        rows in prop::collection::vec(params(), 4),
        drive in drive(),
        dt in step(),
        theta0 in value(1.0),
    ) {
        let opts = RunOptions { t_end: 0.03, dt, theta0, ..RunOptions::default() };
        let spec = RunSpec { drive, opts };
        if spec.validate().is_err() {
            return Ok(()); // refused up front, with a named error
        }
        let cols: Vec<Vec<f64>> = (0..N_FIELDS).map(|f| rows.iter().map(|r| r[f]).collect()).collect();
        let designs = Designs {
            base: Params::default(),
            columns: cols.iter().enumerate().map(|(i, c)| (i, c.as_slice())).collect(),
            len: rows.len(),
        };
        let mut out = vec![0.0; rows.len() * N_METRICS];
        let mut status = vec![-7; rows.len()];
        run_batch(&designs, &spec, &mut out, &mut status, &AtomicBool::new(false));
        for (i, s) in status.iter().enumerate() {
            prop_assert!(known_status(*s), "design {i}: status {s}");
            let row = &out[i * N_METRICS..(i + 1) * N_METRICS];
            if *s == 0 {
                prop_assert!(row.iter().all(|v| !v.is_infinite()), "design {i}: {row:?}");
                let (one_status, one) = spec.run_design(&designs.get(i));
                prop_assert_eq!(one_status, 0);
                // the one-design path gives the same bits
                let bits: Vec<u64> = one.to_array().iter().map(|v| v.to_bits()).collect();
                let batch_bits: Vec<u64> = row.iter().map(|v| v.to_bits()).collect();
                prop_assert_eq!(bits, batch_bits);
                // and its ledger, read from the full series, closes within the bound
                let model = spec.model(&designs.get(i)).expect("status 0");
                let ts = islider_core::simulate(&model, &spec.drive, &spec.opts)
                    .expect("status 0")
                    .series;
                let (rel, w_max) = series_ledger(&ts);
                let top = islider_core::solver::step_limits::top_speed(&spec.drive, model.c.gr);
                let w_ref = if top.is_finite() { w_max.max(top) } else { w_max };
                let allowed = islider_core::metrics::ledger::bound(w_ref, dt, true);
                prop_assert!(rel <= allowed, "design {i}: ledger open by {rel} > {allowed}");
            } else if *s == islider_core::Rule::NoRevolution.code() {
                // a run without a revolution: its run-level metrics, 0 revolutions
                let (one_status, one) = spec.run_design(&designs.get(i));
                prop_assert_eq!(one_status, *s);
                prop_assert_eq!(one.run.revolutions, 0.0);
                let bits: Vec<u64> = one.to_array().iter().map(|v| v.to_bits()).collect();
                let batch_bits: Vec<u64> = row.iter().map(|v| v.to_bits()).collect();
                prop_assert_eq!(bits, batch_bits);
            } else {
                prop_assert!(row.iter().all(|v| v.is_nan()), "design {i}: status {s}, {row:?}");
            }
        }
    }
}
