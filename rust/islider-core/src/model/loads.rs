//! The loads: every joint and contact force of the mechanism at one node,
//! from the accelerations the reduced solution gives (docs/model.md §10).
//!
//! The full-coordinate model behind them has five bodies — the crank (with
//! the rotor on its axis), rod AB, the cylinder BC, rod CD, the slider —
//! and these joints: pins at O (ground–crank), A (crank–AB), B (AB–cylinder),
//! C (cylinder–CD) and D (CD–slider); a prismatic joint between AB and CD
//! (the cylinder's telescopic guide: it keeps the rods on one axis and
//! carries a force across it and a bending moment, nothing along it); the
//! guide (the slider on the X axis); and the stage's own constraint, the
//! active stop (stages 1, 2) or the cylinder locked at its free length
//! (stage 3). The cylinder is the model's (docs/model.md §4): a uniform rod
//! of its current length x, centre G_s midway between B and C, inertia
//! ms x²/12, no kinetic energy of its own stretching; the force along its
//! axis is its force law (stages 1, 2) or the lock's reaction (stage 3).
//!
//! Given θ, θ̇, θ̈ and the stage, every body's acceleration follows from
//! the kinematics (G̈ = G' θ̈ + G'' θ̇²), and Newton–Euler body by body gives
//! the forces in closed form: the cylinder alone gives its pin forces; the
//! moment of everything beyond A about A and the balance along the axis of
//! CD and the slider give the guide force and the stop force (or the lock
//! force); then the slider, CD and AB in turn. The crank's moment balance is
//! left over: it gives back the drive torque (the tests check it against
//! τa), because the reduced equation of motion is the virtual power of the
//! same Newton–Euler equations along the one free motion.
//!
//! Lane-generic (`R = f64` or `F<N>`), in the formulas of a stage class
//! like [`crate::model::dynamics::reduced_in`], so a batch's lanes give the
//! bits of `simulate`.

use crate::model::dynamics::{class, class_of, Consts, Cylinder, Model};
use crate::model::kinematics::{KinT, Stage};
use crate::simd::lanes::Real;
use crate::simd::maths::sin_cos;

/// Every load at one node. Frame: x along the slide towards the stops, y
/// up, origin at O; forces in N, moments in N m, counter-clockwise positive.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LoadsT<R> {
    /// The ground on the crank at O (x, y).
    pub f_o: [R; 2],
    /// The crank on rod AB at A (x, y).
    pub f_a: [R; 2],
    /// Rod AB on the cylinder at B (x, y): the cylinder's mounting at B.
    pub f_b: [R; 2],
    /// Rod CD on the cylinder at C (x, y): the cylinder's mounting at C.
    pub f_c: [R; 2],
    /// Rod CD on the slider at D (x, y).
    pub f_d: [R; 2],
    /// Axial force of the cylinder, + in compression (pushing B and C
    /// apart): its force law in stages 1 and 2, the lock's in stage 3.
    pub f_cyl: R,
    /// Force of rod AB's side on rod CD's side across the axis, at the
    /// telescopic joint, along ν = (sin φ, cos φ) (the axis A→D turned
    /// 90° counter-clockwise).
    pub f_cyl_side: R,
    /// Bending moment of rod AB's side on rod CD's side at the telescopic
    /// joint, about the cylinder's centre G_s.
    pub m_cyl: R,
    /// The guide's normal force on the slider, + up.
    pub f_guide: R,
    /// The guide's friction force on the slider, along x.
    pub f_friction: R,
    /// The active stop's force on the slider, + when the stop pushes (0 in
    /// the free slide).
    pub f_stop: R,
    /// The torque on the crank its moment balance about O requires, rotor
    /// inertia included [N m]: equals the drive torque τa.
    pub torque: R,
}

/// The loads of one design at one node.
pub type Loads = LoadsT<f64>;

/// The loads at a node of stage `stage` (1, 2, 3 as a real per lane), at
/// (sin θ, cos θ) = (st, ct), with its kinematics `k`, crank speed `w`,
/// crank acceleration `a` and the slider's friction force `f_fric` (the
/// model's, along x: [`crate::model::dynamics::friction_force`]).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn loads<R: Real>(
    c: &Consts<R>,
    cyl: Cylinder,
    stage: R,
    st: R,
    ct: R,
    k: &KinT<R>,
    w: R,
    a: R,
    f_fric: R,
) -> LoadsT<R> {
    match class_of(stage) {
        class::FREE => loads_in::<R, { class::FREE }>(c, cyl, stage, st, ct, k, w, a, f_fric),
        class::HELD => loads_in::<R, { class::HELD }>(c, cyl, stage, st, ct, k, w, a, f_fric),
        _ => loads_in::<R, { class::ANY }>(c, cyl, stage, st, ct, k, w, a, f_fric),
    }
}

/// The cylinder's force law, + in compression: −dV_k/dx in stages 1 and 2
/// (pneumatic 0; the paper's spring k x in stage 1, −k x in stage 2; Hooke
/// −k (x − ls)).
#[inline(always)]
pub fn cylinder_law<R: Real>(c: &Consts<R>, cyl: Cylinder, stage: R, x: R) -> R {
    match cyl {
        Cylinder::Pneumatic => R::splat(0.0),
        Cylinder::Spring => R::select(stage.eq(R::splat(1.0)), c.k, -c.k) * x,
        Cylinder::Hooke => -(c.k * (x - c.ls)),
        // −dV/dx: +pA pushes B and C apart at the right stop (x ≤ ls), −pA
        // pulls them together at the left (x ≥ ls)
        Cylinder::Pressure => R::select(stage.eq(R::splat(1.0)), c.pa, -c.pa),
    }
}

/// [`loads`] for lanes of class `C` (see [`class`]). The derivation and
/// the equation each line comes from: docs/model.md §10.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn loads_in<R: Real, const C: u8>(
    c: &Consts<R>,
    cyl: Cylinder,
    stage: R,
    st: R,
    ct: R,
    k: &KinT<R>,
    w: R,
    a: R,
    f_fric: R,
) -> LoadsT<R> {
    let sp = R::splat;
    let half = sp(0.5);
    let (s, co) = (k.sphi, k.cphi);
    let w2 = w * w;
    // rod rates: φ̇, φ̈, ẋ; the slider's ẍ_D
    let phi_d = k.phi_p * w;
    let phi_dd = k.phi_p * a + k.phi_pp * w2;
    let x_d = k.x_p * w;
    let xd_dd = k.xd_p * a + k.xd_pp * w2;
    // centre accelerations of AB, BC, CD in the rod frame (u along A→D,
    // n = (−sin φ, −cos φ)): G̈ = G' θ̈ + G'' θ̇² (docs/model.md §4)
    let au = -c.l1 * k.s_tp;
    let an = -c.l1 * k.c_tp;
    let bs = c.l2 + half * k.x;
    let pp2 = k.phi_p * k.phi_p;
    let acc = |d1: R, d2: R| d1 * a + d2 * w2;
    let g2u = acc(au, -c.l1 * k.c_tp - c.a2 * pp2);
    let g2n = acc(an + c.a2 * k.phi_p, c.l1 * k.s_tp + c.a2 * k.phi_pp);
    let gsu = acc(au + half * k.x_p, -c.l1 * k.c_tp + half * k.x_pp - bs * pp2);
    let gsn = acc(
        an + bs * k.phi_p,
        c.l1 * k.s_tp + k.x_p * k.phi_p + bs * k.phi_pp,
    );
    let g3u = acc(k.xd_p * co, k.xd_pp * co + c.a3 * pp2);
    let g3n = acc(-k.xd_p * s - c.a3 * k.phi_p, -k.xd_pp * s - c.a3 * k.phi_pp);
    // what each body needs from its joints, D_b = m (G̈ − g) (g = (0, −g):
    // g·u = g sin φ, g·n = g cos φ), and H_b, the rate of its angular
    // momentum about its centre in the sense of φ (clockwise)
    let gu = c.g * s;
    let gn = c.g * co;
    let d2u = c.m2 * (g2u - gu);
    let d2n = c.m2 * (g2n - gn);
    let dsu = c.ms * (gsu - gu);
    let dsn = c.ms * (gsn - gn);
    let d3u = c.m3 * (g3u - gu);
    let d3n = c.m3 * (g3n - gn);
    // the slider, D_4 = (m4 ẍ_D, m4 g), in the rod frame
    let d4x = c.m4 * xd_dd;
    let d4y = c.m4 * c.g;
    let d4u = d4x * co - d4y * s;
    let d4n = -(d4x * s) - d4y * co;
    let h2 = c.i2 * phi_dd;
    let h3 = c.i3 * phi_dd;
    // H_s/x = (ms/12)(x φ̈ + 2 ẋ φ̇): d/dt(ms x²/12 φ̇) over x
    let hs_x = c.is12 * (k.x * phi_dd + sp(2.0) * x_d * phi_d);
    let hs = hs_x * k.x;
    // the stretch term of the cylinder's axial balance, (ms x/12) φ̇²
    let kappa = c.is12 * k.x * phi_d * phi_d;
    // (1) the cylinder across its axis: F_C,n − F_B,n = 2 H_s/x, F_B + F_C = D_s
    let fcn = half * dsn + hs_x;
    let fbn = dsn - fcn;
    // the moment about A of everything beyond A (φ sense), K; r = |AD|
    let r = c.l23 + k.x;
    let kk = h2 + hs + h3 + c.a2 * d2n + bs * dsn + (r - c.a3) * d3n + r * d4n;
    // −K/r = X sin φ + N cos φ (X: the guide's and stop's force on the
    // slider along x, N the guide's along y)
    let q = -(kk / r);
    // along the axis, CD and the slider: X cos φ − N sin φ = D_3,u + D_4,u + F_C,u
    let held = || {
        let law = cylinder_law(c, cyl, stage, k.x);
        let fcu = half * dsu - law - kappa;
        let pu = d3u + d4u + fcu;
        let x_force = co * pu + s * q;
        let n_force = co * q - s * pu;
        // the right stop pushes towards −x, the left one towards +x
        let stop = R::select(stage.eq(sp(1.0)), -x_force, x_force);
        (x_force, n_force, fcu, law, stop, sp(0.0))
    };
    let free = || {
        // the slider slides: X is the friction; the lock takes the axial
        // force. Where x_D' is exactly 0 (a dead centre of the conventional
        // mechanism) the slider stands and feels none: f_fric there is the
        // sign of tanh's rounding shortcut, which only ever enters the
        // dynamics times x_D' (dynamics::friction_force)
        let x_force = R::select(k.xd_p.eq(sp(0.0)), sp(0.0), f_fric);
        let n_force = (q - x_force * s) / co;
        let fcu = x_force * co - n_force * s - d3u - d4u;
        let f_cyl = half * dsu - kappa - fcu;
        (x_force, n_force, fcu, f_cyl, sp(0.0), x_force)
    };
    let (x_force, n_force, fcu, f_cyl, f_stop, f_friction) = match C {
        class::HELD => held(),
        class::FREE => free(),
        _ => {
            let m = stage.eq(sp(3.0));
            let (h, f) = (held(), free());
            (
                R::select(m, f.0, h.0),
                R::select(m, f.1, h.1),
                R::select(m, f.2, h.2),
                R::select(m, f.3, h.3),
                R::select(m, f.4, h.4),
                R::select(m, f.5, h.5),
            )
        }
    };
    let fbu = dsu - fcu;
    // the slider: F_D = D_4 − N ŷ − X x̂
    let fdx = d4x - x_force;
    let fdy = d4y - n_force;
    let fdn = -(fdx * s) - fdy * co;
    // CD across the axis: the prismatic force P n on CD at G_s
    let pn = d3n + fcn + fdn;
    // CD's moment about D: the prismatic couple on CD (φ sense)
    let mp = h3 - c.a3 * d3n - c.l3 * fcn + (c.l3 + half * k.x) * pn;
    // AB: F_A = D_2 + F_B + P n
    let fau = d2u + fbu;
    let fan = d2n + fbn + pn;
    let to_xy = |vu: R, vn: R| [vu * co - vn * s, -(vu * s) - vn * co];
    let f_a = to_xy(fau, fan);
    // the crank: F_O = D_1 + F_A, D_1 = m1 (G̈1 − g), G1 = (l1/2)(cos θ, sin θ)
    let hl = half * c.l1;
    let g1x = hl * (-(st * a) - ct * w2);
    let g1y = hl * (ct * a - st * w2);
    let f_o = [c.m1 * g1x + f_a[0], c.m1 * (g1y + c.g) + f_a[1]];
    // its moment about O: τ = (m1 l1²/3 + Jm gr²) θ̈ + g m1 (l1/2) cos θ + (A × F_A)_z
    let torque = c.i0 * a + c.gm1h * ct + c.l1 * (ct * f_a[1] - st * f_a[0]);
    LoadsT {
        f_o,
        f_a,
        f_b: to_xy(fbu, fbn),
        f_c: to_xy(fcu, fcn),
        f_d: [fdx, fdy],
        f_cyl,
        // ν = −n, and the φ sense is clockwise
        f_cyl_side: -pn,
        m_cyl: -mp,
        f_guide: n_force,
        f_friction,
        f_stop,
        torque,
    }
}

impl Model {
    /// The loads at a node: stage, the angle within the revolution `angle`
    /// (its sine and cosine as the right-hand side takes them), kinematics,
    /// θ̇, θ̈ and the slider's friction force.
    #[inline(always)]
    pub fn loads(
        &self,
        stage: Stage,
        angle: f64,
        k: &KinT<f64>,
        w: f64,
        a: f64,
        f_fric: f64,
    ) -> Loads {
        let (st, ct) = sin_cos(angle);
        loads(
            &self.c,
            self.cylinder,
            stage as f64,
            st,
            ct,
            k,
            w,
            a,
            f_fric,
        )
    }
}
