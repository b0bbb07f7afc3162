//! The right-hand side of the state equation (eq. 43 with the drive) and
//! one classical RK4 step, lane-generic: `R = f64` for one design, `F<N>`
//! for N designs in lockstep (docs/model.md §4–6).

use crate::drives::Drive;
use crate::model::dynamics::{class, class_of, friction_in, kin_in, reduced_in, Consts};
use crate::options::Cylinder;
use crate::simd::lanes::{build, Real};
use crate::simd::maths::{sin_cos, sin_cos_shift};
use crate::solver::state::{ix, AuxT, NY};

/// What the right-hand side needs besides the per-design constants: the
/// drive and the cylinder model, shared by every lane.
#[derive(Clone, Copy, Debug)]
pub struct Shared {
    pub drive: Drive,
    pub cylinder: Cylinder,
    kt: f64,
    bm: f64,
    constant_speed: bool,
}

impl Shared {
    pub fn new(drive: Drive, cylinder: Cylinder) -> Self {
        let (kt, bm) = drive.kt_bm();
        Shared {
            drive,
            cylinder,
            kt,
            bm,
            constant_speed: drive.is_constant_speed(),
        }
    }
}

/// Right-hand side of the state equation (eq. 43 with the drive), lane-wise:
/// θ̈ = (τa + Q_friction − ½ M̂' θ̇² − V') / M̂, or, at constant speed, the
/// torque that keeps θ̈ = 0.
#[inline(always)]
pub fn rhs<R: Real, const M: usize>(
    c: &Consts<R>,
    sh: &Shared,
    stage: R,
    y: &[R; M],
) -> ([R; NY], AuxT<R>) {
    let sc = sin_cos(y[ix::THETA]);
    match class_of(stage) {
        class::FREE => rhs_in::<R, M, { class::FREE }>(c, sh, stage, y, sc),
        class::HELD => rhs_in::<R, M, { class::HELD }>(c, sh, stage, y, sc),
        _ => rhs_in::<R, M, { class::ANY }>(c, sh, stage, y, sc),
    }
}

/// [`rhs`] for lanes of class `C` (see [`class`]), given (sin θ, cos θ).
#[inline(always)]
pub fn rhs_in<R: Real, const M: usize, const C: u8>(
    c: &Consts<R>,
    sh: &Shared,
    stage: R,
    y: &[R; M],
    (st, ct): (R, R),
) -> ([R; NY], AuxT<R>) {
    let sp = R::splat;
    let k = kin_in::<R, C>(c, stage, st, ct);
    let red = reduced_in::<R, C>(c, sh.cylinder, stage, k, ct);
    let w = y[ix::OMEGA];
    let (q_fric, f_fric) = friction_in::<R, C>(c, &red.kin, w);
    // a held slider feels no friction (q_fric = −0): the sums leave it out
    let held = C == class::HELD;
    let gr = c.gr;
    let half = sp(0.5);
    let (alpha, torque, current, ds) = if sh.constant_speed {
        let t = half * red.m_p * w * w + red.v_p;
        let torque = if held { t } else { t - q_fric };
        let current = (torque / gr + gr * sp(sh.bm) * w) / sp(sh.kt);
        (sp(0.0), torque, current, sp(0.0))
    } else {
        let d = sh.drive.eval(gr, w, y[ix::DRIVE]);
        let applied = if held { d.torque } else { d.torque + q_fric };
        // 1/M̂ depends on θ only: its division runs while the drive and the
        // friction (θ̇, s) are evaluated, off the critical path
        let inv_m = sp(1.0) / red.m;
        let alpha = (applied - half * red.m_p * w * w - red.v_p) * inv_m;
        (alpha, d.torque, d.current, d.ds)
    };
    let p_motor = gr * sp(sh.kt) * current * w;
    let p_damping = gr * gr * sp(sh.bm) * w * w;
    let p_friction = -q_fric * w;
    let dy = [
        w,
        alpha,
        ds,
        torque * torque,
        current * current,
        p_motor - p_damping - p_friction,
        p_motor,
        p_damping,
        p_friction,
    ];
    (
        dy,
        AuxT {
            red,
            alpha,
            torque,
            current,
            q_fric,
            f_fric,
        },
    )
}

/// One classical RK4 step of length h from y, k1 = f(y) given, lane-wise.
/// The update y + h/6 (k1 + 2k2 + 2k3 + k4) is summed with compensation
/// (`comp` carries what rounding dropped, as in Kahan summation), so that
/// the rounding of ~10⁴–10⁶ small increments onto θ ≈ 10² rad does not
/// swamp RK4's O(h⁴) error. Returns (y_new, comp_new).
#[inline(always)]
pub fn rk4<R: Real, const M: usize>(
    c: &Consts<R>,
    sh: &Shared,
    stage: R,
    y: &[R; M],
    comp: &[R; M],
    k1: &[R; M],
    h: f64,
) -> ([R; M], [R; M]) {
    let sc = sin_cos(y[ix::THETA]);
    let h = R::splat(h);
    match class_of(stage) {
        class::FREE => rk4_in::<R, M, { class::FREE }>(c, sh, stage, y, sc, comp, k1, h),
        class::HELD => rk4_in::<R, M, { class::HELD }>(c, sh, stage, y, sc, comp, k1, h),
        _ => rk4_in::<R, M, { class::ANY }>(c, sh, stage, y, sc, comp, k1, h),
    }
}

/// [`rk4`] for lanes of class `C`, given `sc` = (sin θ, cos θ) at y, with
/// a step h per lane (h/2 and h/6 formed lane by lane, the same bits as
/// from one h).
///
/// The stages' angles are θ + Δ with Δ = (h/2) k1_θ, (h/2) k2_θ, h k3_θ;
/// their sines and cosines come from (sin θ, cos θ) by angle addition
/// ([`sin_cos_shift`]), and Δ's polynomials depend only on θ̇ at the step's
/// start and the earlier stages, so they run beside the stages' other
/// work, off the step's critical path.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn rk4_in<R: Real, const M: usize, const C: u8>(
    c: &Consts<R>,
    sh: &Shared,
    stage: R,
    y: &[R; M],
    (s0, c0): (R, R),
    comp: &[R; M],
    k1: &[R; M],
    h: R,
) -> ([R; M], [R; M]) {
    let hf = h;
    let hh = R::splat(0.5) * h;
    let zero = R::splat(0.0);
    // arrays built element by element (no copy of y to overwrite: a copy
    // of a whole array of vectors compiles to a call of memcpy), written
    // out by `build` (see there why not `from_fn` or a loop)
    let yt: [R; M] = build!(zero, M, |i| hh.mul_add(k1[i], y[i]));
    let sc2 = sin_cos_shift(yt[ix::THETA], s0, c0, hh * k1[ix::THETA]);
    let (k2, _) = rhs_in::<R, M, C>(c, sh, stage, &yt, sc2);
    let yt: [R; M] = build!(zero, M, |i| hh.mul_add(k2[i], y[i]));
    let sc3 = sin_cos_shift(yt[ix::THETA], s0, c0, hh * k2[ix::THETA]);
    let (k3, _) = rhs_in::<R, M, C>(c, sh, stage, &yt, sc3);
    let yt: [R; M] = build!(zero, M, |i| hf.mul_add(k3[i], y[i]));
    let sc4 = sin_cos_shift(yt[ix::THETA], s0, c0, hf * k3[ix::THETA]);
    let (k4, _) = rhs_in::<R, M, C>(c, sh, stage, &yt, sc4);
    let h6 = h / R::splat(6.0);
    let two = R::splat(2.0);
    let incr: [R; M] = build!(zero, M, |i| h6
        .mul_add(two.mul_add(k2[i] + k3[i], k1[i]) + k4[i], comp[i]));
    let out: [R; M] = build!(zero, M, |i| y[i] + incr[i]);
    let cout: [R; M] = build!(zero, M, |i| incr[i] - (out[i] - y[i]));
    (out, cout)
}
