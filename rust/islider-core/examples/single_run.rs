//! One design, as interactive use runs it: the paper's DC start-up to
//! t_end = 1.5 s (`simulate()` with its full time series), on the core
//! alone: `cargo run --release -p islider-core --example single_run
//! [-- REPEAT]`. Prints the best of REPEAT (default 30) for the run with
//! its series, for the same run with its metrics only (what the series
//! adds), and for tol = 1e-7 with its series.

use islider_core::run::simulate::simulate_metrics;
use islider_core::*;
use std::time::Instant;

fn best_ms(repeat: usize, mut f: impl FnMut()) -> f64 {
    f();
    (0..repeat)
        .map(|_| {
            let t0 = Instant::now();
            f();
            t0.elapsed().as_secs_f64() * 1e3
        })
        .fold(f64::INFINITY, f64::min)
}

fn main() {
    let repeat: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(30);
    let drive = Drive::default();
    let opts = RunOptions {
        t_end: 1.5,
        ..Default::default()
    };
    let model = RunSpec { drive, opts }
        .model(&Params::default())
        .expect("the paper's design");
    let mut samples = 0;
    let series = best_ms(repeat, || {
        let r = simulate(&model, &drive, &opts).expect("runs");
        samples = r.series.t.len();
    });
    let metrics = best_ms(repeat, || {
        simulate_metrics(&model, &drive, &opts).expect("runs");
    });
    let tol_opts = RunOptions {
        tol: Some(1e-7),
        ..opts
    };
    let tol = best_ms(repeat, || {
        simulate(&model, &drive, &tol_opts).expect("runs");
    });
    println!(
        "dt = {:e}: with the series ({samples} samples) {series:.2} ms, metrics only \
         {metrics:.2} ms; tol = 1e-7 with the series {tol:.2} ms (best of {repeat})",
        opts.dt
    );
}
