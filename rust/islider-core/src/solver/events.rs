//! Where a step meets a stage change: the segments of a revolution on the
//! unwrapped crank angle, the crossing test, the location of the crossing
//! on the step's cubic Hermite interpolant, and the impact map applied
//! there (docs/model.md §6).

use crate::model::dynamics::Model;
use crate::model::kinematics::Stage;
use crate::options::{Impact, Mechanism};
use crate::simd::lanes::Real;
use std::f64::consts::TAU;

/// 2π − TAU: the part of 2π that TAU's rounding drops [rad].
const TAU_LO: f64 = 2.449_293_598_294_706_4e-16;

/// The segments of one revolution: seg 0 = stage 1 on [θ4 − 2π, θ1],
/// seg 1 = stage 3 on (θ1, θ2), seg 2 = stage 2 on [θ2, θ3], seg 3 =
/// stage 3 on (θ3, θ4). The crank angle is carried as revolutions + angle
/// (the angle on these bounds; revolution n is θ + 2πn unwrapped), so the
/// bounds never shift. The conventional mechanism has one segment
/// [θ4 − 2π, θ4].
#[derive(Clone, Copy, Debug)]
pub struct Segments {
    pub b: [f64; 5],
    pub stage: [Stage; 4],
    pub n: usize,
}

impl Segments {
    pub fn new(model: &Model) -> Self {
        let [t1, t2, t3, t4] = model.geom.theta;
        match model.geom.mechanism {
            Mechanism::Intermittent => Segments {
                b: [t4 - TAU, t1, t2, t3, t4],
                stage: [1, 3, 2, 3],
                n: 4,
            },
            Mechanism::Conventional => Segments {
                b: [t4 - TAU, t4, t4, t4, t4],
                stage: [3, 3, 3, 3],
                n: 1,
            },
        }
    }

    /// Segment, revolution and angle within the revolution of the unwrapped
    /// angle θ (closed bounds go to the stops).
    pub fn locate(&self, theta: f64) -> (usize, i64, f64) {
        // θ − 2π rev with 2π in two parts (Cody–Waite): the product of the
        // first is exact in the fma, the second carries 2π's rounding
        let reduce = |rev: f64| (-rev).mul_add(TAU_LO, (-rev).mul_add(TAU, theta));
        let mut rev = ((theta - self.b[0]) / TAU).floor();
        // the division's rounding can leave the angle a hair outside
        if reduce(rev) < self.b[0] {
            rev -= 1.0;
        } else if reduce(rev) > self.b[self.n] {
            rev += 1.0;
        }
        let local = reduce(rev);
        let seg = if self.n == 1 || local <= self.b[1] {
            0
        } else if local < self.b[2] {
            1
        } else if local <= self.b[3] {
            2
        } else {
            3
        };
        (seg, rev as i64, local)
    }

    /// Bounds (lo, hi) of segment `seg` on the angle within a revolution.
    #[inline]
    pub fn bounds(&self, seg: usize) -> (f64, f64) {
        (self.b[seg], self.b[seg + 1])
    }

    /// Where a crossing of the revolution's end continues: the next
    /// revolution's start (`up`, a crossing of θ4) or the previous one's
    /// end (a crossing of θ4 − 2π backwards).
    #[inline]
    pub fn wrap(&self, up: bool) -> f64 {
        if up {
            self.b[0]
        } else {
            self.b[self.n]
        }
    }
}

/// Fraction s in (0, 1] of a step of length h where the step's quintic
/// Hermite interpolant of θ reaches θb: the interpolant matches θ, θ̇ and θ̈
/// at both ends of the step (values every step has: the state, and the
/// right-hand side at both nodes), so it is within O(h⁶) of the motion and
/// within O(h⁵) — RK4's own local error — of the step's RK4 map. Given
/// relative to θb: f0 = θ0 − θb, f1 = θ1 − θb (of opposite signs, or f1 = 0),
/// w0, w1 = θ̇ and a0, a1 = θ̈ at the ends. Safeguarded Newton on the
/// bracket [0, 1], from the linear guess; the same arithmetic on every path
/// (the lockstep kernel solves it per lane with this function).
#[inline(always)]
pub fn locate_on_hermite(f0: f64, w0: f64, a0: f64, f1: f64, w1: f64, a1: f64, h: f64) -> f64 {
    if f1 == 0.0 {
        return 1.0;
    }
    // p(s) − θb = f0 + m0 s + ½A0 s² + c3 s³ + c4 s⁴ + c5 s⁵
    let (m0, m1) = (h * w0, h * w1);
    let hh = h * h;
    let (aa0, aa1) = (hh * a0, hh * a1);
    let d = f1 - f0;
    let c2 = 0.5 * aa0;
    let c3 = 10.0 * d - 6.0 * m0 - 4.0 * m1 - 1.5 * aa0 + 0.5 * aa1;
    let c4 = -15.0 * d + 8.0 * m0 + 7.0 * m1 + 1.5 * aa0 - aa1;
    let c5 = 6.0 * d - 3.0 * m0 - 3.0 * m1 - 0.5 * aa0 + 0.5 * aa1;
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    let rising = f1 > f0;
    let mut s = (f0 / (f0 - f1)).clamp(0.0, 1.0);
    for _ in 0..64 {
        let f = f0 + s * (m0 + s * (c2 + s * (c3 + s * (c4 + s * c5))));
        let df = m0 + s * (aa0 + s * (3.0 * c3 + s * (4.0 * c4 + s * (5.0 * c5))));
        if f == 0.0 {
            return s;
        }
        if (f < 0.0) == rising {
            lo = s;
        } else {
            hi = s;
        }
        let mut next = s - f / df;
        if !(next > lo && next < hi && next.is_finite()) {
            next = 0.5 * (lo + hi);
        }
        if (next - s).abs() <= 1e-16 || hi - lo <= 1e-16 {
            return next;
        }
        s = next;
    }
    s
}

/// How far RK4's landing at the located fraction may miss θb, relative to
/// the step's turn |θ1 − θ0|, to be corrected onto θb to first order
/// ([`shift_landing`]): the quintic's misses are O(h⁵) (on the canonical
/// designs at most 1e-7 of the turn at dt = 1e-3 s, 1e-12 at 1e-4 s). A
/// larger one (a crank nearly at rest at the bound, a step far longer than
/// the motion's time scale) is refined by Newton on the RK4 map instead.
pub const LANDING_TOL: f64 = 1e-6;

/// The time shift δ = (θb − θ)/θ̇ that moves a landing at (θ, θ̇) onto θb
/// to first order (0 when it is on θb).
#[inline(always)]
pub fn landing_shift<R: Real>(thb: R, theta: R, omega: R) -> R {
    let miss = thb - theta;
    R::select(miss.eq(R::splat(0.0)), R::splat(0.0), miss / omega)
}

/// Whether RK4's landing at θ `landed` after hs of a step of length h that
/// turned the crank from θ0 to θ1 may be shifted by δ onto θb: a miss
/// within [`LANDING_TOL`] of the turn and hs + δ within the step (false on
/// NaN).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn landing_ok<R: Real>(thb: R, landed: R, th0: R, th1: R, hs: R, shift: R, h: R) -> R::Mask {
    let le = |a: R, b: R| R::or(a.lt(b), a.eq(b));
    let miss = (thb - landed).abs();
    let close = le(miss, R::splat(LANDING_TOL) * (th1 - th0).abs());
    let t = hs + shift;
    R::and(close, R::and(le(R::splat(0.0), t), le(t, h)))
}

/// Shift a landing `ys` (after the fraction `frac` = hs/h of a step whose
/// right-hand sides at its ends are k0, k1) by δ in time onto θ = θb: every
/// other component moves by δ f, f interpolated linearly over the step
/// (the error is O(δ h²) + O(δ²): with δ = O(h⁵), far below rounding). The
/// located crossing is then where Newton on the RK4 map would put it, to
/// about rounding, without another RK4 sub-step.
#[inline(always)]
pub fn shift_landing<R: Real, const M: usize>(
    ys: &mut [R; M],
    thb: R,
    shift: R,
    frac: R,
    k0: &[R; M],
    k1: &[R; M],
) {
    for j in 0..M {
        let f = frac.mul_add(k1[j] - k0[j], k0[j]);
        ys[j] = shift.mul_add(f, ys[j]);
    }
    ys[crate::solver::state::ix::THETA] = thb;
}

/// Did a step from θ0 to θ1 leave [lo, hi] upward or downward?
#[inline(always)]
pub fn crossing(th0: f64, th1: f64, lo: f64, hi: f64) -> (bool, bool) {
    let up = th1 > hi || (th1 == hi && th0 < hi);
    let down = !up && (th1 < lo || (th1 == lo && th0 > lo));
    (up, down)
}

/// What the velocity map does at one crossing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Impact1 {
    /// θ̇ after the map [rad/s].
    pub omega_after: f64,
    /// Mechanical energy removed [J] (negative: created).
    pub energy_lost: f64,
    /// Angular impulse the constant-speed drive supplies [N m s].
    pub drive_impulse: f64,
    /// Magnitude of the impulse the engaging constraint takes [N s].
    pub constraint_impulse: f64,
    /// Slider speed ẋ_D before and after [m/s].
    pub slider_speed_before: f64,
    pub slider_speed_after: f64,
}

/// The velocity map at a crossing of θb from stage `from` to `to`, as far
/// as it does not depend on the crank speed: the reduced masses before and
/// after, their mixed product and the slider's and the cylinder's speed
/// ratios there. Every crossing of a design is at one of its segment
/// bounds, so a [`crate::solver::stepper::Stepper`] computes these once per
/// bound and direction; [`Transition::apply`] is the map at a speed.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Transition {
    pub ma: f64,
    pub mb: f64,
    pub mab: f64,
    /// x_D' before and after.
    pub xd_a: f64,
    pub xd_b: f64,
    /// The constraint's ratio (x_D' or x' of the held stage; 0: none).
    pub den: f64,
    /// The free slide is the stage before (else after, or neither).
    pub free_is_a: bool,
    /// The stage after is the free slide.
    pub to_free: bool,
}

impl Transition {
    /// The speed-independent part of [`impact_map`] at θb.
    pub fn new(model: &Model, from: Stage, to: Stage, thb: f64) -> Self {
        let (st, ct) = thb.sin_cos();
        let ka = model.kin(from, st, ct);
        let kb = model.kin(to, st, ct);
        let va = model.velmap(&ka);
        let vb = model.velmap(&kb);
        // J_cᵀ 𝕄 Δv from the products: with (a, b) the maps before and
        // after, one of them the free slide's (3), the other the held
        // stage's (h); the crank and rotor terms cancel
        let (free_is_a, den) = if from == 3 {
            (true, ka.xd_p)
        } else if to == 3 {
            (false, ka.x_p)
        } else {
            (false, 0.0)
        };
        Transition {
            ma: model.mass_product(&va, &va),
            mb: model.mass_product(&vb, &vb),
            mab: model.mass_product(&va, &vb),
            xd_a: ka.xd_p,
            xd_b: kb.xd_p,
            den,
            free_is_a,
            to_free: to == 3,
        }
    }

    /// The velocity map at crank speed w (docs/model.md §6).
    ///
    /// The constraint impulse is the generalized impulse conjugate to the
    /// coordinate the engaging constraint fixes, with θ held: the slide x_D
    /// for a stop (its body-velocity direction J_xD = (J3 − Jh)/x_D'), the
    /// cylinder length x for its free length (J_x = (Jh − J3)/x', x' of the
    /// held stage): Λ = J_cᵀ 𝕄 (J_b θ̇⁺ − J_a θ̇⁻). The drive acts on θ alone
    /// and the loop-closure constraints do no work, so Λ is what the stop
    /// (or the cylinder's end of stroke) takes. Inlined into the event path
    /// (compiled with its instruction set).
    #[inline(always)]
    pub fn apply(&self, impact: Impact, constant_speed: bool, w: f64) -> Impact1 {
        let Transition {
            ma, mb, mab, den, ..
        } = *self;
        let (w_after, energy_lost, drive_impulse) = match (impact, constant_speed) {
            (Impact::Continuous, _) => (w, 0.5 * (ma - mb) * w * w, 0.0),
            (Impact::Plastic, false) => {
                let w_after = mab / mb * w;
                // ½ M̂a θ̇⁻² − ½ M̂b θ̇⁺² = ½ θ̇⁻² (M̂a M̂b − M̂ab²)/M̂b ≥ 0
                (w_after, 0.5 * w * w * (ma * mb - mab * mab) / mb, 0.0)
            }
            (Impact::Plastic, true) => {
                // the drive holds θ̇ and supplies the impulse (M̂b − M̂ab) θ̇;
                // what the impact dissipates is ½ θ̇² |J_b − J_a|²_𝕄.
                let impulse = (mb - mab) * w;
                (w, 0.5 * w * w * (ma + mb - 2.0 * mab), impulse)
            }
        };
        // Δp_3 = J3ᵀ𝕄Δv, Δp_h = Jhᵀ𝕄Δv
        let dp_a = mab * w_after - ma * w; // Jaᵀ𝕄(Jb θ̇⁺ − Ja θ̇⁻)
        let dp_b = mb * w_after - mab * w; // Jbᵀ𝕄(Jb θ̇⁺ − Ja θ̇⁻)
        let (dp_free, dp_held) = if self.free_is_a {
            (dp_a, dp_b)
        } else {
            (dp_b, dp_a)
        };
        let lambda = if den != 0.0 {
            if self.to_free {
                (dp_held - dp_free) / den
            } else {
                (dp_free - dp_held) / den
            }
        } else {
            0.0
        };
        Impact1 {
            omega_after: w_after,
            energy_lost,
            drive_impulse,
            constraint_impulse: lambda.abs(),
            slider_speed_before: self.xd_a * w,
            slider_speed_after: self.xd_b * w_after,
        }
    }
}

/// The velocity map at a crossing of θb from stage `from` to `to` with
/// crank speed w (docs/model.md §6; [`Transition::apply`]).
pub fn impact_map(
    model: &Model,
    impact: Impact,
    constant_speed: bool,
    from: Stage,
    to: Stage,
    thb: f64,
    w: f64,
) -> Impact1 {
    Transition::new(model, from, to, thb).apply(impact, constant_speed, w)
}
