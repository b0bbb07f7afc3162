use islider_core::batch::parallel::{dwell_batch, Designs};
use islider_core::Params;
use std::time::Instant;

fn main() {
    let n = 4_000_000usize;
    let mut s = 12345u64;
    let mut rnd = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let l1: Vec<f64> = (0..n).map(|_| 0.055 + 0.02 * rnd()).collect();
    let d: Vec<f64> = (0..n).map(|_| 0.15 + 0.02 * rnd()).collect();
    let e: Vec<f64> = (0..n).map(|_| 0.06 + 0.02 * rnd()).collect();
    let designs = Designs {
        base: Params::default(),
        columns: vec![(0, &l1[..]), (4, &d[..]), (5, &e[..])],
        len: n,
    };
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let (mut r, mut l, mut st) = (vec![0.0; n], vec![0.0; n], vec![0i32; n]);
        pool.install(|| dwell_batch(&designs, &mut r, &mut l, &mut st));
        let t0 = Instant::now();
        pool.install(|| dwell_batch(&designs, &mut r, &mut l, &mut st));
        let dt = t0.elapsed().as_secs_f64();
        let bad = st.iter().filter(|&&x| x != 0).count();
        println!(
            "{threads} threads: {:.1} M designs/s ({bad} infeasible)",
            n as f64 / dt / 1e6
        );
    }
}
