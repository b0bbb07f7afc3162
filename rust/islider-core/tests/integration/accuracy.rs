//! Steps from an accuracy target (run/step_choice.rs, docs/accuracy.md),
//! through the batch: a design's metrics with `tol` are bit-identical to
//! its single `simulate_metrics` run, for any position and thread count;
//! the step the plan chose is the run's; Ctrl-C still interrupts; the
//! configurations the step choice cannot serve are refused.

use crate::common::*;
use islider_core::batch::parallel::run_batch;
use islider_core::metrics::table::{column_index, N_METRICS};
use islider_core::run::simulate::simulate_metrics;
use islider_core::{
    Cylinder, Drive, Mechanism, Model, Params, PmControl, Rule, RunOptions, RunSpec,
};
use rand::seq::SliceRandom;
use std::sync::atomic::AtomicBool;

fn spec(tol: f64) -> RunSpec {
    RunSpec {
        drive: Drive::default(),
        opts: RunOptions {
            cylinder: Cylinder::Spring,
            t_end: 0.5,
            tol: Some(tol),
            ..Default::default()
        },
    }
}

fn run(designs: &[Params], spec: &RunSpec, cancel: bool) -> (Vec<f64>, Vec<i32>) {
    let cols = columns(designs);
    let d = designs_over(&cols);
    let mut out = vec![0.0; designs.len() * N_METRICS];
    let mut status = vec![-1; designs.len()];
    run_batch(&d, spec, &mut out, &mut status, &AtomicBool::new(cancel));
    (out, status)
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

fn single(p: &Params, s: &RunSpec) -> Result<[f64; N_METRICS], islider_core::Error> {
    Model::new(p, s.drive.jm(), s.opts.cylinder, s.opts.mechanism)
        .and_then(|m| simulate_metrics(&m, &s.drive, &s.opts))
        .map(|m| m.to_array())
}

#[test]
fn tol_batch_equals_single_runs_bit_for_bit_in_any_order_and_thread_count() {
    let s = spec(1e-8);
    let mut designs = random_feasible(&mut rng(71), 40);
    designs.push(Params {
        e: 0.2, // infeasible: its rule, as without tol
        ..Params::default()
    });
    let (out, status) = run(&designs, &s, false);
    let dt = column_index("dt").unwrap();
    let est = column_index("error_estimate").unwrap();
    let mut steps = Vec::new();
    for (i, p) in designs.iter().enumerate() {
        let row = &out[i * N_METRICS..(i + 1) * N_METRICS];
        match single(p, &s) {
            Ok(m) => {
                // 0, or no_revolution (its metrics kept) for a run without one
                let revs = column_index("revolutions").unwrap();
                let want = if m[revs] >= 1.0 {
                    0
                } else {
                    Rule::NoRevolution.code()
                };
                assert_eq!(status[i], want, "design {i}");
                assert_eq!(bits(row), bits(&m), "design {i}");
                assert!(
                    row[est] >= 0.0 && row[est].is_finite(),
                    "design {i}: {}",
                    row[est]
                );
                // the step is one of the grid's: t_end / n, n an integer
                let n = 0.5 / row[dt];
                assert!((n - n.round()).abs() < 1e-9, "{n}");
                steps.push(n.round() as u64);
            }
            Err(e) => assert_eq!(status[i], e.rule.code()),
        }
    }
    steps.sort_unstable();
    steps.dedup();
    assert!(
        steps.len() >= 2,
        "some designs needed a finer step: {steps:?}"
    );
    // shuffled, on 1 and 3 threads: each row moves with its design
    let mut idx: Vec<usize> = (0..designs.len()).collect();
    idx.shuffle(&mut rng(72));
    let perm: Vec<Params> = idx.iter().map(|&i| designs[i]).collect();
    for threads in [1, 3] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let (out2, status2) = pool.install(|| run(&perm, &s, false));
        for (j, &i) in idx.iter().enumerate() {
            assert_eq!(status2[j], status[i]);
            assert_eq!(
                bits(&out2[j * N_METRICS..(j + 1) * N_METRICS]),
                bits(&out[i * N_METRICS..(i + 1) * N_METRICS])
            );
        }
    }
}

#[test]
fn the_chosen_run_is_the_fixed_step_run_at_that_step() {
    let s = spec(1e-7);
    let designs = random_feasible(&mut rng(73), 12);
    let (out, _) = run(&designs, &s, false);
    let dt = column_index("dt").unwrap();
    let est = column_index("error_estimate").unwrap();
    for (i, p) in designs.iter().enumerate() {
        let row = &out[i * N_METRICS..(i + 1) * N_METRICS];
        let fixed = RunSpec {
            opts: RunOptions {
                dt: row[dt],
                tol: None,
                ..s.opts
            },
            ..s
        };
        let m = single(p, &fixed).unwrap();
        for c in 0..N_METRICS {
            if c != est {
                assert_eq!(row[c].to_bits(), m[c].to_bits(), "design {i}, column {c}");
            }
        }
        assert!(m[est].is_nan(), "a fixed-step run has no estimate");
    }
}

#[test]
fn ctrl_c_interrupts_a_tol_batch() {
    let designs = random_feasible(&mut rng(74), 20);
    let (out, status) = run(&designs, &spec(1e-7), true);
    assert!(
        status.iter().all(|&s| s == Rule::Interrupted.code()),
        "{status:?}"
    );
    assert!(out.iter().all(|v| v.is_nan() || *v == 0.0));
}

#[test]
fn tol_refuses_what_it_cannot_estimate() {
    // the servo's current limit: the whole call
    let mut s = spec(1e-7);
    s.drive = Drive::PmServo {
        kt: 0.678,
        bm: 0.226,
        jm: 0.0565,
        control: PmControl::Speed {
            speed_ref: 40.0,
            kp: 2.0,
            ki: 20.0,
            iq_max: 40.0,
        },
    };
    let e = s.validate().unwrap_err();
    assert_eq!((e.param.as_str(), e.rule), ("tol", Rule::BadOption));
    let (_, status) = run(&[Params::default()], &s, false);
    assert_eq!(status, vec![Rule::BadOption.code()]);
    // without the limit it runs
    if let Drive::PmServo {
        control: PmControl::Speed { iq_max, .. },
        ..
    } = &mut s.drive
    {
        *iq_max = f64::INFINITY;
    }
    assert!(s.validate().is_ok());
    // the conventional mechanism with friction: per design
    let mut s = spec(1e-7);
    s.opts.mechanism = Mechanism::Conventional;
    let with_mu = Params::default();
    let without = Params {
        mu: 0.0,
        ..Params::default()
    };
    let (_, status) = run(&[with_mu, without], &s, false);
    assert_eq!(status, vec![Rule::AccuracyNotReached.code(), 0]);
    let e = single(&with_mu, &s).unwrap_err();
    assert_eq!((e.param.as_str(), e.rule), ("mu", Rule::AccuracyNotReached));
}
