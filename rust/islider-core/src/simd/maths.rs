//! The elementary functions of the kernels, sin/cos, tanh and acos, as
//! polynomials in the lane operations of [`crate::simd::lanes`]: a lane
//! computes them bit for bit as one design does, which libm's would not
//! (it differs from any vector version).

#![allow(clippy::needless_range_loop)] // lane loops read best indexed

use crate::simd::lanes::{Real, F};

/// Horner evaluation of c[0] x^(n−1) + … + c[n−1].
#[inline(always)]
fn horner<R: Real>(x: R, c: &[f64]) -> R {
    let mut acc = R::splat(c[0]);
    for &ci in &c[1..] {
        acc = acc.mul_add(x, R::splat(ci));
    }
    acc
}

// Cephes sin/cos minimax coefficients on [−π/4, π/4] (relative error ~1e-16).
const SIN_C: [f64; 6] = [
    1.589_623_015_765_465_7e-10,
    -2.505_074_776_285_780_7e-8,
    2.755_731_362_138_572_5e-6,
    -1.984_126_982_958_954e-4,
    8.333_333_333_322_118e-3,
    -1.666_666_666_666_663e-1,
];
const COS_C: [f64; 6] = [
    -1.135_853_652_138_768_2e-11,
    2.087_570_084_197_473e-9,
    -2.755_731_417_929_674e-7,
    2.480_158_728_885_170_5e-5,
    -1.388_888_888_887_305_6e-3,
    4.166_666_666_666_659e-2,
];
// π/2 in three parts (fdlibm): k·PIO2_1 is exact for |k| < 2^20.
const PIO2_1: f64 = 1.570_796_326_734_125_6;
const PIO2_2: f64 = 6.077_100_506_303_966e-11;
const PIO2_3: f64 = 2.022_266_248_711_166_5e-21;

/// (sin x, cos x) to about 1 ulp for |x| < 2^20 · π/2 (≈ 1.6e6 rad).
#[inline(always)]
pub fn sin_cos<R: Real>(x: R) -> (R, R) {
    let k = (x * R::splat(std::f64::consts::FRAC_2_PI) + R::splat(0.5)).floor();
    let r = ((x - k * R::splat(PIO2_1)) - k * R::splat(PIO2_2)) - k * R::splat(PIO2_3);
    let z = r * r;
    let s = r + r * z * horner(z, &SIN_C);
    let c = R::splat(1.0) - R::splat(0.5) * z + z * z * horner(z, &COS_C);
    // quadrant q = k mod 4
    let q = k - R::splat(4.0) * (k * R::splat(0.25)).floor();
    let q1 = q.eq(R::splat(1.0));
    let q2 = q.eq(R::splat(2.0));
    let q3 = q.eq(R::splat(3.0));
    let sin = R::select(q1, c, R::select(q2, -s, R::select(q3, -c, s)));
    let cos = R::select(q1, -s, R::select(q2, -c, R::select(q3, s, c)));
    (sin, cos)
}

/// (sin Δ, 1 − cos Δ) for |Δ| ≤ π/4 (the polynomials of [`sin_cos`]
/// without its range reduction; 1 − cos Δ kept small, so that adding it
/// loses nothing).
#[inline(always)]
fn sin_vers_small<R: Real>(d: R) -> (R, R) {
    let z = d * d;
    let s = d + d * z * horner(z, &SIN_C);
    let vers = R::splat(0.5) * z - z * z * horner(z, &COS_C);
    (s, vers)
}

/// (sin(θ+Δ), cos(θ+Δ)) from (s0, c0) = (sin θ, cos θ) and Δ by angle
/// addition, sin(θ+Δ) = s0 + (c0 sin Δ − s0 (1 − cos Δ)) and likewise the
/// cosine: about 2 ulp, against [`sin_cos`]'s 1 ulp of the *rounded* angle
/// (whose rounding, ~10⁻¹⁴ rad at θ ≈ 100 rad, is larger). `at` = θ + Δ
/// rounded: a lane with |Δ| > π/4 (a step far too long to be accurate
/// anyway) takes [`sin_cos`] of it instead, so every lane's value depends
/// on its own numbers only.
#[inline(always)]
pub fn sin_cos_shift<R: Real>(at: R, s0: R, c0: R, d: R) -> (R, R) {
    let near = d.abs().lt(R::splat(std::f64::consts::FRAC_PI_4));
    let (sd, vd) = sin_vers_small(d);
    let s = s0 + c0.mul_add(sd, -(s0 * vd));
    let c = c0 - s0.mul_add(sd, c0 * vd);
    if R::all(near) {
        (s, c)
    } else {
        let (sf, cf) = sin_cos(at);
        (R::select(near, s, sf), R::select(near, c, cf))
    }
}

/// 2^(−n) for an integer-valued 0 ≤ n < 64, exactly, by its binary digits.
#[inline(always)]
fn exp2_neg_int<R: Real>(n: R) -> R {
    let mut out = R::splat(1.0);
    let mut rest = n;
    let mut p = 32.0f64;
    let mut factor = 2.0f64.powi(-32);
    for _ in 0..6 {
        let take = R::lt(R::splat(p - 0.5), rest);
        out = R::select(take, out * R::splat(factor), out);
        rest = R::select(take, rest - R::splat(p), rest);
        p *= 0.5;
        factor = factor.sqrt();
    }
    out
}

/// e^(−y) for 0 ≤ y ≤ 40.
#[inline(always)]
fn exp_neg<R: Real>(y: R) -> R {
    const LN2_HI: f64 = 6.931_471_803_691_238e-1;
    const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
    let k = (y * R::splat(std::f64::consts::LOG2_E) + R::splat(0.5)).floor();
    // r = k ln2 − y ∈ [−ln2/2, ln2/2]; e^(−y) = 2^(−k) e^r
    let r = (k * R::splat(LN2_HI) - y) + k * R::splat(LN2_LO);
    // Taylor to degree 13 on |r| ≤ 0.35: error < 1e-17
    const C: [f64; 14] = [
        1.0 / 6_227_020_800.0,
        1.0 / 479_001_600.0,
        1.0 / 39_916_800.0,
        1.0 / 3_628_800.0,
        1.0 / 362_880.0,
        1.0 / 40_320.0,
        1.0 / 5_040.0,
        1.0 / 720.0,
        1.0 / 120.0,
        1.0 / 24.0,
        1.0 / 6.0,
        0.5,
        1.0,
        1.0,
    ];
    horner(r, &C) * exp2_neg_int(k)
}

/// tanh x, absolute error ~1e-16 (tanh = ±1 to rounding beyond |x| = 20).
#[inline(always)]
pub fn tanh<R: Real>(x: R) -> R {
    let a = x.abs().min(R::splat(20.0));
    let e = exp_neg(R::splat(2.0) * a);
    let t = (R::splat(1.0) - e) / (R::splat(1.0) + e);
    R::select(x.lt(R::splat(0.0)), -t, t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sin_cos_matches_libm() {
        let mut worst = 0.0f64;
        for i in 0..200_001 {
            let x = -300.0 + 600.0 * i as f64 / 200_000.0;
            let (s, c) = sin_cos(x);
            worst = worst.max((s - x.sin()).abs()).max((c - x.cos()).abs());
        }
        assert!(worst < 4e-16, "{worst}");
    }

    #[test]
    fn sin_cos_shift_matches_libm() {
        let mut worst = 0.0f64;
        for i in 0..20_001 {
            let th = -300.0 + 600.0 * i as f64 / 20_000.0;
            let (s0, c0) = (th.sin(), th.cos());
            for d in [1e-9, -3e-4, 2e-3, 0.05, -0.3, 0.78] {
                let (s, c) = sin_cos_shift(th + d, s0, c0, d);
                worst = worst
                    .max((s - (th + d).sin()).abs())
                    .max((c - (th + d).cos()).abs());
            }
        }
        // a few ulp, plus the rounding of th + d in libm's argument
        assert!(worst < 1e-13, "{worst}");
        // past π/4 the lane takes sin_cos of the rounded angle
        assert_eq!(sin_cos_shift(2.0, 0.0, 1.0, 2.0), sin_cos(2.0));
    }

    #[test]
    fn tanh_matches_libm() {
        let mut worst = 0.0f64;
        for i in 0..200_001 {
            let x = -50.0 + 100.0 * i as f64 / 200_000.0;
            worst = worst.max((tanh(x) - x.tanh()).abs());
        }
        for x in [1e-12, -3e-9, 1e-5, 0.0] {
            worst = worst.max((tanh(x) - f64::tanh(x)).abs());
        }
        assert!(worst < 4e-16, "{worst}");
    }

    #[test]
    fn lanes_equal_scalar_bit_for_bit() {
        let xs = [0.3, -2.0, 17.5, 1e3, -0.0, 5.0, 1.0e-9, 40.0];
        let v = F(xs);
        let (s, c) = sin_cos(v);
        let t = tanh(v * F::splat(3.0));
        let (sh, ch) = sin_cos_shift(v, s, c, F::splat(0.3));
        for i in 0..8 {
            let (s1, c1) = sin_cos_shift(xs[i], s.0[i], c.0[i], 0.3);
            assert_eq!(
                (sh.0[i].to_bits(), ch.0[i].to_bits()),
                (s1.to_bits(), c1.to_bits())
            );
            let (si, ci) = sin_cos(xs[i]);
            assert_eq!(s.0[i].to_bits(), si.to_bits());
            assert_eq!(c.0[i].to_bits(), ci.to_bits());
            assert_eq!(t.0[i].to_bits(), tanh(xs[i] * 3.0).to_bits());
        }
    }
}

const ACOS_PI: f64 = std::f64::consts::PI;
const PIO2_HI: f64 = std::f64::consts::FRAC_PI_2;
const PIO2_LO: f64 = 6.123_233_995_736_766e-17;
const ACOS_P: [f64; 6] = [
    3.479_331_075_960_212e-5,
    7.915_349_942_898_145e-4,
    -4.005_553_450_067_941e-2,
    2.012_125_321_348_629_3e-1,
    -3.255_658_186_224_009e-1,
    1.666_666_666_666_666_6e-1,
];
const ACOS_Q: [f64; 5] = [
    7.703_815_055_590_194e-2,
    -6.882_839_716_054_533e-1,
    2.020_945_760_233_505_7,
    -2.403_394_911_734_414,
    1.0,
];

/// fdlibm's rational part of acos, z P(z) / Q(z), in plain multiply and
/// add (the scalar acos runs on the baseline target, without FMA).
#[inline(always)]
fn acos_r<R: Real>(z: R) -> R {
    let poly = |c: &[f64]| {
        c[1..]
            .iter()
            .fold(R::splat(c[0]), |acc, &ci| acc * z + R::splat(ci))
    };
    z * poly(&ACOS_P) / poly(&ACOS_Q)
}

/// acos x for x in [−1, 1] (fdlibm's rational approximation, about 1 ulp),
/// several times faster than libm's; NaN outside [−1, 1].
#[inline(always)]
pub fn acos(x: f64) -> f64 {
    let ax = x.abs();
    if ax >= 1.0 {
        return if x == 1.0 {
            0.0
        } else if x == -1.0 {
            ACOS_PI
        } else {
            f64::NAN
        };
    }
    if ax < 0.5 {
        PIO2_HI - (x - (PIO2_LO - x * acos_r(x * x)))
    } else if x < 0.0 {
        let z = (1.0 + x) * 0.5;
        let s = z.sqrt();
        let w = acos_r(z) * s - PIO2_LO;
        ACOS_PI - 2.0 * (s + w)
    } else {
        let z = (1.0 - x) * 0.5;
        let s = z.sqrt();
        // split s = df + (s − df) with df exact in half the bits (fdlibm)
        let df = f64::from_bits(s.to_bits() & 0xffff_ffff_0000_0000);
        let c = (z - df * df) / (s + df);
        let w = acos_r(z) * s + c;
        2.0 * (df + w)
    }
}

/// [`acos`] of N lanes without branches: each lane computes every branch
/// with the scalar function's operations and keeps its own, so each lane
/// has the scalar result's bits for every x but NaN (NaN for NaN; which
/// NaN may differ).
#[inline(always)]
pub fn acos_lanes<const N: usize>(x: F<N>) -> F<N> {
    let s = F::<N>::splat;
    let ax = x.abs();
    // |x| < 0.5
    let small = s(PIO2_HI) - (x - (s(PIO2_LO) - x * acos_r(x * x)));
    // 0.5 ≤ |x| < 1 (z as the scalar's two branches form it)
    let z = F::select(x.lt(s(0.0)), (s(1.0) + x) * s(0.5), (s(1.0) - x) * s(0.5));
    let sq = z.sqrt();
    let rz = acos_r(z);
    let negative = s(ACOS_PI) - s(2.0) * (sq + (rz * sq - s(PIO2_LO)));
    let df =
        F(sq.0.map(|v| f64::from_bits(v.to_bits() & 0xffff_ffff_0000_0000)));
    let c = (z - df * df) / (sq + df);
    let positive = s(2.0) * (df + (rz * sq + c));
    // |x| ≥ 1 (NaN is none of these, as in the scalar's tests)
    let edge = F::select(
        x.eq(s(1.0)),
        s(0.0),
        F::select(x.eq(s(-1.0)), s(ACOS_PI), s(f64::NAN)),
    );
    let at_least_one = F::or(s(1.0).lt(ax), ax.eq(s(1.0)));
    let inside = F::select(
        ax.lt(s(0.5)),
        small,
        F::select(x.lt(s(0.0)), negative, positive),
    );
    F::select(at_least_one, edge, inside)
}

/// arccos of one design or of N lanes: [`acos`], or branch-free
/// [`acos_lanes`] with the same bits per lane.
pub trait Acos: Real {
    fn acos(self) -> Self;
}

impl Acos for f64 {
    #[inline(always)]
    fn acos(self) -> f64 {
        acos(self)
    }
}

impl<const N: usize> Acos for F<N> {
    #[inline(always)]
    fn acos(self) -> Self {
        acos_lanes(self)
    }
}

#[cfg(test)]
mod acos_tests {
    #[test]
    fn acos_matches_libm() {
        let mut worst = 0.0f64;
        for i in 0..=400_000 {
            let x = -1.0 + 2.0 * i as f64 / 400_000.0;
            let want = x.acos();
            worst = worst.max((super::acos(x) - want).abs() / want.max(1e-300).max(1e-3));
        }
        assert!(worst < 5e-16, "{worst}");
        assert!(super::acos(1.5).is_nan() && super::acos(f64::NAN).is_nan());
        assert_eq!(super::acos(1.0), 0.0);
    }

    /// The branch-free lanes give the scalar acos's bits on every branch,
    /// at the branch boundaries and on the special values, in any lane
    /// (NaN for NaN).
    #[test]
    fn acos_lanes_match_the_scalar_bits() {
        use super::F;
        let mut xs: Vec<f64> = (0..=200_000)
            .map(|i| -1.0 + 2.0 * i as f64 / 200_000.0)
            .collect();
        for b in [0.5f64, 1.0] {
            for x in [b, -b] {
                xs.extend([
                    x,
                    f64::from_bits(x.to_bits() - 1),
                    f64::from_bits(x.to_bits() + 1),
                ]);
            }
        }
        xs.extend([
            0.0,
            -0.0,
            1e-300,
            -1e-300,
            1.5,
            -1.5,
            f64::INFINITY,
            -f64::INFINITY,
            f64::NAN,
        ]);
        let bits = |v: f64| if v.is_nan() { u64::MAX } else { v.to_bits() };
        for (k, chunk) in xs.chunks(8).enumerate() {
            // rotate the values across the lanes
            let lanes: [f64; 8] = std::array::from_fn(|i| chunk[(i + k) % chunk.len()]);
            let got = super::acos_lanes(F(lanes));
            for i in 0..8 {
                assert_eq!(
                    bits(got.0[i]),
                    bits(super::acos(lanes[i])),
                    "x = {:e}",
                    lanes[i]
                );
            }
        }
    }
}
