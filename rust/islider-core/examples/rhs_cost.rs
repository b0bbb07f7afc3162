//! The cost of one right-hand side and of one RK4 step of the 16-lane
//! AVX-512 kernel, per stage class (`cargo run --release --example rhs_cost`).
//! Each measuring loop is one class's formulas, as the kernel compiles them
//! (one function holding every class's inlined RK4 takes LLVM many minutes).

use islider_core::model::dynamics::{class, Consts};
use islider_core::simd::lanes::{Real, F};
use islider_core::simd::maths::sin_cos;
use islider_core::solver::rhs::{rhs_in, rk4_in, Shared};
use islider_core::solver::state::NY;
use islider_core::*;
use std::time::Instant;

#[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2,avx,fma")]
#[inline(never)]
unsafe fn go<const C: u8>(c: &Consts<F<16>>, sh: &Shared, stage: F<16>, n: usize) -> f64 {
    let mut y = [F::splat(0.3); NY];
    y[1] = F::splat(60.0);
    let mut acc = F::splat(0.0);
    for _ in 0..n {
        let (dy, _) = rhs_in::<F<16>, NY, C>(c, sh, stage, &y, sin_cos(y[0]));
        acc = acc + dy[1];
        y[0] = y[0] + F::splat(1e-6);
    }
    acc.0[0]
}

#[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2,avx,fma")]
#[inline(never)]
unsafe fn go_rk4<const C: u8>(c: &Consts<F<16>>, sh: &Shared, stage: F<16>, n: usize) -> f64 {
    let mut y = [F::splat(0.3); NY];
    y[1] = F::splat(60.0);
    let mut comp = [F::splat(0.0); NY];
    let (mut k1, _) = rhs_in::<F<16>, NY, C>(c, sh, stage, &y, sin_cos(y[0]));
    for _ in 0..n {
        let (y1, c1) = rk4_in::<F<16>, NY, C>(c, sh, stage, &y, sin_cos(y[0]), &comp, &k1, 1e-5);
        let (k1n, _) = rhs_in::<F<16>, NY, C>(c, sh, stage, &y1, sin_cos(y1[0]));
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
    let c: Consts<F<16>> = Consts::gather(&[&m.c; 16]);
    let sh = Shared::new(Drive::default(), Cylinder::Spring);
    if !is_x86_feature_detected!("avx512f") {
        println!("this measures the AVX-512 kernel; this CPU has no AVX-512");
        return;
    }
    for st in [1.0, 3.0] {
        let n = 2_000_000;
        let held = st < 3.0;
        let t0 = Instant::now();
        // SAFETY: AVX-512 was detected above (and the kernel needs the rest of it)
        let r = unsafe {
            if held {
                go::<{ class::HELD }>(&c, &sh, F::splat(st), n)
            } else {
                go::<{ class::FREE }>(&c, &sh, F::splat(st), n)
            }
        };
        let dt = t0.elapsed().as_secs_f64();
        println!(
            "stage {st}: {:.1} ns per 16-lane rhs ({:.2} ns/lane) {r}",
            dt / n as f64 * 1e9,
            dt / n as f64 * 1e9 / 16.0
        );
        let t0 = Instant::now();
        // SAFETY: as above
        let r = unsafe {
            if held {
                go_rk4::<{ class::HELD }>(&c, &sh, F::splat(st), n / 4)
            } else {
                go_rk4::<{ class::FREE }>(&c, &sh, F::splat(st), n / 4)
            }
        };
        let dt = t0.elapsed().as_secs_f64();
        println!(
            "  rk4+rhs: {:.1} ns per 16-lane step ({:.2} ns/lane-step) {r}",
            dt / (n / 4) as f64 * 1e9,
            dt / (n / 4) as f64 * 1e9 / 16.0
        );
    }
}
