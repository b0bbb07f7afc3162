//! The canonical sweep on the core alone, for kernel work without the
//! Python build: `cargo run --release -p islider-core --example canonical
//! [-- THREADS [REPEAT [DESIGNS [DT]]]]`. Reads benches/canonical_designs.csv,
//! runs the benchmark of benches/sweep.py (DC start-up, spring, plastic,
//! t_end = 1 s, dt = 1e-4 unless DT is given) and prints the RK4 steps/s and a hash of every metric's bits
//! (equal hashes: bit-identical results), and how the stage changes were
//! landed (in the SIMD lanes or by the scalar path).

use islider_core::batch::isa::Isa;
use islider_core::batch::parallel::run_batch;
use islider_core::metrics::table::N_METRICS;
use islider_core::*;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

mod common;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let threads: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(1);
    let repeat: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(3);
    let (fields, cols) = common::canonical_columns();
    let n_designs: usize = args
        .get(3)
        .and_then(|s| s.parse().ok())
        .unwrap_or(usize::MAX);
    let designs = common::first_designs(&fields, &cols, n_designs);
    let dt: f64 = args.get(4).and_then(|s| s.parse().ok()).unwrap_or(1e-4);
    let n = designs.len;
    let spec = RunSpec {
        drive: Drive::default(),
        opts: RunOptions {
            t_end: 1.0,
            dt,
            cylinder: Cylinder::Spring,
            impact: Impact::Plastic,
            ..Default::default()
        },
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("pool");
    let mut out = vec![0.0; n * N_METRICS];
    let mut status = vec![0; n];
    let cancel = AtomicBool::new(false);
    let mut best = f64::INFINITY;
    for _ in 0..repeat {
        let t0 = Instant::now();
        pool.install(|| run_batch(&designs, &spec, &mut out, &mut status, &cancel));
        best = best.min(t0.elapsed().as_secs_f64());
    }
    let steps = n as f64 * spec.opts.n_steps() as f64;
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for v in &out {
        hash = (hash ^ v.to_bits()).wrapping_mul(0x100_0000_01b3);
    }
    let bad = status.iter().filter(|&&s| s != 0).count();
    let [lanes, continued, refined, scalar, packed] = islider_core::batch::landing::counts();
    println!(
        "kernel {:?} threads {threads}: {best:.4} s, {:.2} M RK4 steps/s, {:.1} ns/step/core, hash {hash:016x}, {bad} failed",
        (Isa::current().name(), Isa::current().lanes()),
        steps / best / 1e6,
        best * threads as f64 / steps * 1e9,
    );
    let per_run = |v: u64| v / repeat as u64;
    println!(
        "crossings a run: {} landed in the lanes ({} continued by the scalar path; {} given to a pack of 4), {} refined, {} scalar alone",
        per_run(lanes),
        per_run(continued),
        per_run(packed),
        per_run(refined),
        per_run(scalar)
    );
}
