//! The right-hand side of the state equation (eq. 43 with the drive) and
//! one classical RK4 step, lane-generic: `R = f64` for one design, `F<N>`
//! for N designs in lockstep (docs/model.md §4–6).

use crate::drives::Drive;
use crate::dynamics::{friction, reduced, Consts};
use crate::lanes::{sin_cos, Real};
use crate::options::Cylinder;
use crate::stepping::{ix, AuxT, NY};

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
    let sp = R::splat;
    let (st, ct) = sin_cos(y[ix::THETA]);
    let red = reduced(c, sh.cylinder, stage, st, ct);
    let w = y[ix::OMEGA];
    let q_fric = friction(c, &red.kin, w);
    let gr = c.gr;
    let half = sp(0.5);
    let (alpha, torque, current, ds) = if sh.constant_speed {
        let torque = half * red.m_p * w * w + red.v_p - q_fric;
        let current = (torque / gr + gr * sp(sh.bm) * w) / sp(sh.kt);
        (sp(0.0), torque, current, sp(0.0))
    } else {
        let d = sh.drive.eval(gr, w, y[ix::DRIVE]);
        let alpha = (d.torque + q_fric - half * red.m_p * w * w - red.v_p) / red.m;
        (alpha, d.torque, d.current, d.ds)
    };
    let dy = [
        w,
        alpha,
        ds,
        torque * torque,
        current * current,
        gr * sp(sh.kt) * current * w,
        gr * gr * sp(sh.bm) * w * w,
        -q_fric * w,
    ];
    (
        dy,
        AuxT {
            red,
            alpha,
            torque,
            current,
            q_fric,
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
    h: R,
) -> ([R; M], [R; M]) {
    let hh = R::splat(0.5) * h;
    let mut yt = *y;
    for i in 0..M {
        yt[i] = hh.mul_add(k1[i], y[i]);
    }
    let (k2, _) = rhs(c, sh, stage, &yt);
    for i in 0..M {
        yt[i] = hh.mul_add(k2[i], y[i]);
    }
    let (k3, _) = rhs(c, sh, stage, &yt);
    for i in 0..M {
        yt[i] = h.mul_add(k3[i], y[i]);
    }
    let (k4, _) = rhs(c, sh, stage, &yt);
    let h6 = h / R::splat(6.0);
    let two = R::splat(2.0);
    let mut out = *y;
    let mut cout = *comp;
    for i in 0..M {
        let incr = h6.mul_add(two.mul_add(k2[i] + k3[i], k1[i]) + k4[i], comp[i]);
        out[i] = y[i] + incr;
        cout[i] = incr - (out[i] - y[i]);
    }
    (out, cout)
}
