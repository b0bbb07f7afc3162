use islider_core::batch::isa::Isa;
use islider_core::batch::parallel::{self, Designs};
use islider_core::RunSpec;
use islider_core::*;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

fn main() {
    let n = 512;
    let d: Vec<f64> = (0..n).map(|i| 0.15 + 0.02 * i as f64 / n as f64).collect();
    let spec = RunSpec {
        drive: Drive::default(),
        opts: RunOptions {
            t_end: 1.0,
            dt: 1e-4,
            cylinder: Cylinder::Spring,
            ..Default::default()
        },
    };
    let designs = Designs {
        base: Params::default(),
        columns: vec![(4, &d[..])],
        len: n,
    };
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut out = vec![0.0; n * metrics::table::N_METRICS];
        let mut st = vec![0; n];
        let t0 = Instant::now();
        pool.install(|| {
            parallel::run_batch(&designs, &spec, &mut out, &mut st, &AtomicBool::new(false))
        });
        let s = t0.elapsed().as_secs_f64();
        println!(
            "{threads} threads: {:.3} s, {:.1} M steps/s ({:?})",
            s,
            n as f64 * 1e4 / s / 1e6,
            (Isa::current().name(), Isa::current().lanes())
        );
    }
    // raw: two OS threads each doing the same scalar work
    for threads in [1usize, 2] {
        let t0 = Instant::now();
        std::thread::scope(|sc| {
            for _ in 0..threads {
                sc.spawn(|| {
                    let mut x = 1.0f64;
                    for i in 0..200_000_000u64 {
                        x = x * 1.0000001 + (i as f64) * 1e-12;
                    }
                    std::hint::black_box(x);
                });
            }
        });
        println!(
            "raw fp loop x{threads}: {:.3} s",
            t0.elapsed().as_secs_f64()
        );
    }
}
