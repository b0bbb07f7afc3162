//! Steps from an accuracy target on the core alone, for kernel work without
//! the Python build: `cargo run --release -p islider-core --example accuracy
//! [-- THREADS [REPEAT [TOL [DESIGNS]]]]`. The canonical designs of
//! benches/canonical_designs.csv (DC start-up, spring, plastic, t_end = 1 s)
//! with tol (default 1e-7) against the fixed dt = 1e-4, and fixed-step runs
//! of 256 to 1,024 steps (64, dt = 1/64 s, breaks rule 19 now): the part of a run's cost that does not shrink with
//! the step (the stage changes, located by the scalar stepper) bounds what
//! tol's two pilot runs per design can gain (docs/accuracy.md).

use islider_core::batch::isa::Isa;
use islider_core::batch::parallel::run_batch;
use islider_core::metrics::table::{column_index, N_METRICS};
use islider_core::*;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

mod common;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let threads: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(2);
    let repeat: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(3);
    let tol: f64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(1e-7);
    let (fields, cols) = common::canonical_columns();
    let n_designs: usize = args
        .get(4)
        .and_then(|s| s.parse().ok())
        .unwrap_or(usize::MAX);
    let designs = common::first_designs(&fields, &cols, n_designs);
    let n = designs.len;
    let opts = RunOptions {
        t_end: 1.0,
        cylinder: Cylinder::Spring,
        impact: Impact::Plastic,
        ..Default::default()
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("pool");
    let mut out = vec![0.0; n * N_METRICS];
    let mut status = vec![0; n];
    let cancel = AtomicBool::new(false);
    let mut time = |opts: RunOptions, out: &mut [f64]| {
        let spec = RunSpec {
            drive: Drive::default(),
            opts,
        };
        let mut best = f64::INFINITY;
        for _ in 0..repeat {
            let t0 = Instant::now();
            pool.install(|| run_batch(&designs, &spec, out, &mut status, &cancel));
            best = best.min(t0.elapsed().as_secs_f64());
        }
        assert!(status.iter().all(|&s| s == 0), "every design runs");
        best
    };
    let fixed = time(opts, &mut out);
    let chosen = time(
        RunOptions {
            tol: Some(tol),
            ..opts
        },
        &mut out,
    );
    let dt = column_index("dt").expect("dt");
    let steps: f64 = (0..n).map(|i| 1.0 / out[i * N_METRICS + dt]).sum::<f64>() / n as f64;
    println!(
        "kernel {:?} threads {threads}: dt = 1e-4 {fixed:.4} s, tol = {tol:e} {chosen:.4} s \
         ({:.2}x; mean steps of the chosen run {steps:.0})",
        (Isa::current().name(), Isa::current().lanes()),
        fixed / chosen
    );
    let mut line = String::from("fixed-step runs, seconds by steps:");
    // (64 steps, 0.016 s a step, turn the crank too far a step at the DC
    // motor's top speed: rule 19 refuses them)
    for steps in [256usize, 512, 1024, 10_000] {
        let s = time(
            RunOptions {
                dt: 1.0 / steps as f64,
                ..opts
            },
            &mut out,
        );
        line += &format!(" {steps}: {s:.4}");
    }
    println!("{line}");
}
