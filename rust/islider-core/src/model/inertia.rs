//! The load inertia the motor sees: the reduced mass M̂(θ) without the
//! rotor, reflected to the motor shaft, J_load(θ) = (M̂(θ) − Jm gr²)/gr²
//! (docs/metrics.md), and its range over a revolution.
//!
//! Each stage segment of the revolution (the whole revolution for the
//! conventional mechanism) is sampled at [`SAMPLES`] + 1 equally spaced
//! angles, its ends one-sided; an extreme inside a segment is refined by
//! the vertex of the parabola through it and its neighbours. The sampling
//! is lane-generic so a batch computes the same bits as one design.

use crate::model::dynamics::{kin_staged, mass_product, velmap, Consts, Model};
use crate::options::Mechanism;
use crate::simd::lanes::Real;
use crate::simd::maths::sin_cos;
use std::f64::consts::TAU;

/// Intervals per stage segment.
pub const SAMPLES: usize = 64;

/// The segments of a revolution: bounds and stages (as in `events::Segments`).
fn segments(model: &Model) -> (Vec<(f64, f64)>, Vec<u8>) {
    let [t1, t2, t3, t4] = model.geom.theta;
    match model.geom.mechanism {
        Mechanism::Intermittent => (
            vec![(t4 - TAU, t1), (t1, t2), (t2, t3), (t3, t4)],
            vec![1, 3, 2, 3],
        ),
        Mechanism::Conventional => (vec![(t4 - TAU, t4)], vec![3]),
    }
}

/// M̂ at (stage, θ), lane-wise.
#[inline(always)]
fn reduced_mass<R: Real>(c: &Consts<R>, stage: R, theta: R) -> R {
    let (st, ct) = sin_cos(theta);
    let v = velmap(c, &kin_staged(c, stage, st, ct));
    mass_product(c, &v, &v)
}

/// J_load at (stage, θ) of one design [kg m²] (inlined: compiled with the
/// caller's instruction set, FMA in the lockstep kernel).
#[inline(always)]
pub fn j_load(model: &Model, jm: f64, stage: u8, theta: f64) -> f64 {
    let gr2 = model.c.gr * model.c.gr;
    reduced_mass(&model.c, stage as f64, theta) / gr2 - jm
}

/// (min, max) of J_load over the revolution for up to N designs at once
/// (`models.len() <= N`); rotor inertia `jm` of the shared drive.
pub fn j_load_range<R: Real, const N: usize>(
    models: &[&Model],
    c: &Consts<R>,
    jm: f64,
    lane: impl Fn(R, usize) -> f64,
    from_lanes: impl Fn(&[f64; N]) -> R,
) -> Vec<(f64, f64)> {
    let segs: Vec<_> = models.iter().map(|m| segments(m)).collect();
    let n_seg = segs[0].0.len();
    let mut out = vec![(f64::INFINITY, f64::NEG_INFINITY); models.len()];
    for s in 0..n_seg {
        let stage = R::splat(segs[0].1[s] as f64);
        // samples[k][lane]
        let mut samples = [[0.0f64; N]; SAMPLES + 1];
        for (k, row) in samples.iter_mut().enumerate() {
            let th: [f64; N] = std::array::from_fn(|i| {
                let (a, b) = segs[i.min(models.len() - 1)].0[s];
                a + (b - a) * (k as f64 / SAMPLES as f64)
            });
            let m = reduced_mass(c, stage, from_lanes(&th));
            for (i, v) in row.iter_mut().enumerate() {
                *v = lane(m, i);
            }
        }
        for (i, model) in models.iter().enumerate() {
            let (a, b) = segs[i].0[s];
            let gr2 = model.c.gr * model.c.gr;
            let col: Vec<f64> = samples.iter().map(|r| r[i] / gr2 - jm).collect();
            let (lo, hi) = &mut out[i];
            for (k, want_max) in [(argmin(&col), false), (argmax(&col), true)] {
                let mut best = col[k];
                if k > 0 && k < SAMPLES {
                    let h = (b - a) / SAMPLES as f64;
                    let th = a + k as f64 * h;
                    let f = |t: f64| j_load(model, jm, segs[i].1[s], t);
                    // two parabolic steps, the second on a 1/16 finer stencil
                    let mut c = (th, h, (col[k - 1], col[k], col[k + 1]));
                    for _ in 0..2 {
                        let (t0, step, (f0, f1, f2)) = c;
                        let curv = f0 - 2.0 * f1 + f2;
                        if curv == 0.0 {
                            break;
                        }
                        let tv = (t0 + 0.5 * (f0 - f2) / curv * step).clamp(a, b);
                        let fine = step / 16.0;
                        // every value taken is one inside the segment
                        c = (
                            tv,
                            fine,
                            (f((tv - fine).max(a)), f(tv), f((tv + fine).min(b))),
                        );
                        for v in [c.2 .0, c.2 .1, c.2 .2] {
                            best = if want_max { best.max(v) } else { best.min(v) };
                        }
                    }
                }
                if want_max {
                    *hi = hi.max(best);
                } else {
                    *lo = lo.min(best);
                }
            }
        }
    }
    out
}

fn argmin(v: &[f64]) -> usize {
    let mut k = 0;
    for (i, x) in v.iter().enumerate() {
        if *x < v[k] {
            k = i;
        }
    }
    k
}

fn argmax(v: &[f64]) -> usize {
    let mut k = 0;
    for (i, x) in v.iter().enumerate() {
        if *x > v[k] {
            k = i;
        }
    }
    k
}

/// (min, max) of J_load of one design.
pub fn j_load_range_one(model: &Model, jm: f64) -> (f64, f64) {
    j_load_range::<f64, 1>(&[model], &model.c, jm, |m, _| m, |th| th[0])[0]
}
