//! Where a step meets a stage change: the segments of a revolution on the
//! unwrapped crank angle, the crossing test, the location of the crossing
//! on the step's cubic Hermite interpolant, and the impact map applied
//! there (docs/model.md §6).

use crate::model::dynamics::Model;
use crate::model::kinematics::Stage;
use crate::options::{Impact, Mechanism};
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

/// Cubic Hermite interpolant of θ over a step of length h, at fraction s.
#[inline]
fn hermite(s: f64, th0: f64, w0: f64, th1: f64, w1: f64, h: f64) -> (f64, f64) {
    let s2 = s * s;
    let s3 = s2 * s;
    let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
    let h10 = s3 - 2.0 * s2 + s;
    let h01 = -2.0 * s3 + 3.0 * s2;
    let h11 = s3 - s2;
    let d00 = 6.0 * s2 - 6.0 * s;
    let d10 = 3.0 * s2 - 4.0 * s + 1.0;
    let d01 = -d00;
    let d11 = 3.0 * s2 - 2.0 * s;
    (
        h00 * th0 + h10 * h * w0 + h01 * th1 + h11 * h * w1,
        d00 * th0 + d10 * h * w0 + d01 * th1 + d11 * h * w1,
    )
}

/// Fraction s in (0, 1] of the step where the interpolant reaches θb,
/// by safeguarded Newton on the bracket [0, 1].
pub fn locate_on_hermite(thb: f64, th0: f64, w0: f64, th1: f64, w1: f64, h: f64) -> f64 {
    let f0 = th0 - thb;
    let f1 = th1 - thb;
    if f1 == 0.0 {
        return 1.0;
    }
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    let rising = f1 > f0;
    let mut s = (f0 / (f0 - f1)).clamp(0.0, 1.0);
    for _ in 0..64 {
        let (v, dv) = hermite(s, th0, w0, th1, w1, h);
        let f = v - thb;
        if f == 0.0 {
            return s;
        }
        if (f < 0.0) == rising {
            lo = s;
        } else {
            hi = s;
        }
        let mut next = s - f / dv;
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

/// The velocity map at a crossing of θb from stage `from` to `to` with
/// crank speed w (docs/model.md §6).
///
/// The constraint impulse is the generalized impulse conjugate to the
/// coordinate the engaging constraint fixes, with θ held: the slide x_D
/// for a stop (its body-velocity direction J_xD = (J3 − Jh)/x_D'), the
/// cylinder length x for its free length (J_x = (Jh − J3)/x', x' of the
/// held stage): Λ = J_cᵀ 𝕄 (J_b θ̇⁺ − J_a θ̇⁻). The drive acts on θ alone and
/// the loop-closure constraints do no work, so Λ is what the stop (or the
/// cylinder's end of stroke) takes. Inlined into the event path (compiled
/// with its instruction set).
#[inline(always)]
pub fn impact_map(
    model: &Model,
    impact: Impact,
    constant_speed: bool,
    from: Stage,
    to: Stage,
    thb: f64,
    w: f64,
) -> Impact1 {
    let (st, ct) = thb.sin_cos();
    let ka = model.kin(from, st, ct);
    let kb = model.kin(to, st, ct);
    let va = model.velmap(&ka);
    let vb = model.velmap(&kb);
    let ma = model.mass_product(&va, &va);
    let mb = model.mass_product(&vb, &vb);
    let mab = model.mass_product(&va, &vb);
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
    // J_cᵀ 𝕄 Δv from the products already formed: with (a, b) the maps
    // before and after, one of them the free slide's (3), the other the
    // held stage's (h); the crank and rotor terms cancel
    let (free_is_a, den) = if from == 3 {
        (true, ka.xd_p)
    } else if to == 3 {
        (false, ka.x_p)
    } else {
        (false, 0.0)
    };
    // Δp_3 = J3ᵀ𝕄Δv, Δp_h = Jhᵀ𝕄Δv
    let dp_a = mab * w_after - ma * w; // Jaᵀ𝕄(Jb θ̇⁺ − Ja θ̇⁻)
    let dp_b = mb * w_after - mab * w; // Jbᵀ𝕄(Jb θ̇⁺ − Ja θ̇⁻)
    let (dp_free, dp_held) = if free_is_a {
        (dp_a, dp_b)
    } else {
        (dp_b, dp_a)
    };
    let lambda = if den != 0.0 {
        if to == 3 {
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
        slider_speed_before: ka.xd_p * w,
        slider_speed_after: kb.xd_p * w_after,
    }
}
