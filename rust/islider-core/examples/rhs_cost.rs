use islider_core::dynamics::Consts;
use islider_core::lanes::{Real, F};
use islider_core::rhs::{rhs, rk4, Shared};
use islider_core::*;
use std::time::Instant;

#[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2,avx,fma")]
unsafe fn go(c: &Consts<F<8>>, sh: &Shared, stage: F<8>, n: usize) -> f64 {
    let mut y = [F::splat(0.3); 8];
    y[1] = F::splat(60.0);
    let mut acc = F::splat(0.0);
    for _ in 0..n {
        let (dy, _) = rhs(c, sh, stage, &y);
        acc = acc + dy[1];
        y[0] = y[0] + F::splat(1e-6);
    }
    acc.0[0]
}

#[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2,avx,fma")]
unsafe fn go_rk4(c: &Consts<F<8>>, sh: &Shared, stage: F<8>, n: usize) -> f64 {
    let mut y = [F::splat(0.3); 8];
    y[1] = F::splat(60.0);
    let mut comp = [F::splat(0.0); 8];
    let (mut k1, _) = rhs(c, sh, stage, &y);
    for _ in 0..n {
        let (y1, c1) = rk4(c, sh, stage, &y, &comp, &k1, 1e-5);
        let (k1n, _) = rhs(c, sh, stage, &y1);
        y = y1;
        comp = c1;
        k1 = k1n;
    }
    y[0].0[0]
}

fn main() {
    let m = Model::new(
        &Params::default(),
        0.0565,
        Cylinder::Spring,
        Mechanism::Intermittent,
    )
    .unwrap();
    let c: Consts<F<8>> = Consts::gather(&[&m.c; 8]);
    let sh = Shared::new(Drive::default(), Cylinder::Spring);
    for st in [1.0, 3.0] {
        let n = 2_000_000;
        let t0 = Instant::now();
        let r = unsafe { go(&c, &sh, F::splat(st), n) };
        let dt = t0.elapsed().as_secs_f64();
        println!(
            "stage {st}: {:.1} ns per 8-lane rhs ({:.2} ns/lane) {r}",
            dt / n as f64 * 1e9,
            dt / n as f64 * 1e9 / 8.0
        );
        let t0 = Instant::now();
        let r = unsafe { go_rk4(&c, &sh, F::splat(st), n / 4) };
        let dt = t0.elapsed().as_secs_f64();
        println!(
            "  rk4+rhs: {:.1} ns per 8-lane step ({:.2} ns/lane-step) {r}",
            dt / (n / 4) as f64 * 1e9,
            dt / (n / 4) as f64 * 1e9 / 8.0
        );
    }
}
