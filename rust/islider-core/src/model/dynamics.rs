//! The reduced dynamics of eq. (43): M̂(θ) θ̈ + ½ M̂'(θ) θ̇² + V'(θ) = Q_θ.
//!
//! This file is where the reduced mass lives (docs/model.md §4). The fast
//! closed form here writes every body's centre velocity per unit θ̇, G', in
//! the rod's own frame (u along A→D, n = u'/φ'), so
//!
//!   M̂ = m1 l1²/3 + Jm gr² + Σ_{AB,BC,CD} (m |G'|² + I_G φ'²) + m4 x_D'²
//!
//! and M̂' = 2 Σ m G'·G'' + 2 I φ'φ'' + I_s' φ'² + 2 m4 x_D' x_D''.
//! The coordinate-partitioning route of the paper (eqs. 40–43, nalgebra) is
//! in [`crate::model::partition`]; the tests check one against the other, and both
//! against the energy 2T/θ̇² and finite differences.
//!
//! Two of the paper's printed energies are wrong and are *not* followed:
//! eq. (26) keeps only rod CD's rotation about its centre and drops the
//! translation of its centre (m3 l3² φ̇²/8 when D is held); and one cross
//! term of eq. (27) (the cylinder) has a sign that does not follow from its
//! centre G_s. The body table of docs/model.md §4 is used instead.

use crate::error::check_nonnegative;
use crate::error::{Error, Result, Rule};
use crate::model::kinematics::{kin_free, kin_stop, Geometry, Kin, KinT, Stage};
use crate::model::params::Params;
use crate::model::pressure::cylinder_force;
pub use crate::options::Cylinder;
use crate::options::Mechanism;
use crate::simd::lanes::{Real, F};
use crate::simd::maths::tanh;

/// Smoothing speed of the Coulomb friction, v_ε [m/s] (docs/model.md §4).
pub const V_EPS: f64 = 1e-3;

/// Body velocities per unit θ̇ (the velocity map J of docs/model.md §6),
/// for the three rod bodies in the (u, n) frame, plus φ' and x_D'.
/// The crank and rotor terms are the same in every stage and are kept in
/// [`Consts::i0`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VelMapT<R> {
    pub g2u: R,
    pub g2n: R,
    pub gsu: R,
    pub gsn: R,
    pub g3u: R,
    pub g3n: R,
    pub phi_p: R,
    pub xd_p: R,
    /// Cylinder length (its inertia is ms x²/12).
    pub x: R,
}
pub type VelMap = VelMapT<f64>;

/// One evaluation of the reduced model at (stage, θ).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ReducedT<R> {
    pub kin: KinT<R>,
    /// M̂ [kg m²].
    pub m: R,
    /// M̂' = dM̂/dθ [kg m²/rad].
    pub m_p: R,
    /// V' = dV/dθ [N m].
    pub v_p: R,
}
pub type Reduced = ReducedT<f64>;

impl<const N: usize> ReducedT<F<N>> {
    /// The evaluation of lane i.
    #[inline(always)]
    pub fn lane(&self, i: usize) -> Reduced {
        ReducedT {
            kin: self.kin.lane(i),
            m: self.m.0[i],
            m_p: self.m_p.0[i],
            v_p: self.v_p.0[i],
        }
    }
}

/// Per-design constants of the reduced model, computed once; `R = f64` for
/// one design, `R = F<N>` for N designs in lockstep.
#[derive(Clone, Copy, Debug)]
pub struct Consts<R> {
    pub l1: R,
    pub l2: R,
    pub l3: R,
    pub ls: R,
    pub big_l: R,
    /// l1 / L (sin φ = (l1/L) sin θ in the free slide).
    pub l1_over_l: R,
    pub l23: R,
    /// x_D at the right and left stop.
    pub cd: R,
    pub ce: R,
    /// m1 l1²/3 + Jm gr²: crank and rotor, the same in every stage.
    pub i0: R,
    /// Centroidal inertias of AB and CD, m l²/12.
    pub i2: R,
    pub i3: R,
    /// ms/12 (the cylinder's inertia is ms x²/12).
    pub is12: R,
    /// Half lengths l2/2, l3/2.
    pub a2: R,
    pub a3: R,
    /// g m1 l1/2.
    pub gm1h: R,
    /// μ m4 g.
    pub fric: R,
    pub m1: R,
    pub m2: R,
    pub ms: R,
    pub m3: R,
    pub m4: R,
    pub g: R,
    pub k: R,
    pub gr: R,
    /// The pressure cylinder's force p·A = pc π bore²/4 [N] ([`cylinder_force`]).
    pub pa: R,
}

macro_rules! consts_fields {
    ($m:ident) => {
        $m!(
            l1, l2, l3, ls, big_l, l1_over_l, l23, cd, ce, i0, i2, i3, is12, a2, a3, gm1h, fric,
            m1, m2, ms, m3, m4, g, k, gr, pa
        )
    };
}

impl<const N: usize> Consts<F<N>> {
    /// The constants of N designs, lane i from `lanes[i]`.
    pub fn gather(lanes: &[&Consts<f64>; N]) -> Self {
        macro_rules! build {
            ($($f:ident),*) => {
                Consts { $($f: F(std::array::from_fn(|i| lanes[i].$f)),)* }
            };
        }
        consts_fields!(build)
    }

    /// The constants of one design in every lane.
    #[inline(always)]
    pub fn splat(one: &Consts<f64>) -> Self {
        macro_rules! build {
            ($($f:ident),*) => {
                Consts { $($f: F([one.$f; N]),)* }
            };
        }
        consts_fields!(build)
    }
}

/// Which stages the lanes of one evaluation are in. The stage never changes
/// within an RK4 step (stage changes are events), so a step is evaluated
/// with the formulas of its class: [`class::HELD`] (stages 1 and 2, the
/// slider at a stop: x_D' = x_D'' = 0) and [`class::FREE`] (stage 3, the
/// cylinder rigid: x = ls, x' = x'' = 0) drop the terms that are exactly
/// zero there; [`class::ANY`] (a SIMD group whose lanes are in both) keeps
/// them all. Dropping a term that is exactly ±0 from a sum leaves every
/// other rounding as it was, so a lane gets the same bits in any class that
/// contains its stage (up to the sign of an exact zero), and a batch stays
/// bit-identical to `simulate`.
pub mod class {
    /// Lanes in stages 1 and 2 as well as 3.
    pub const ANY: u8 = 0;
    /// Every lane in stage 1 or 2.
    pub const HELD: u8 = 1;
    /// Every lane in stage 3.
    pub const FREE: u8 = 2;
}

/// The class of a step's lanes (see [`class`]).
#[inline(always)]
pub fn class_of<R: Real>(stage: R) -> u8 {
    let is_free = stage.eq(R::splat(3.0));
    if R::all(is_free) {
        class::FREE
    } else if !R::any(is_free) {
        class::HELD
    } else {
        class::ANY
    }
}

/// Kinematics of `stage` (1, 2, 3 as a real, per lane) at (sin θ, cos θ).
#[inline(always)]
pub fn kin_staged<R: Real>(c: &Consts<R>, stage: R, st: R, ct: R) -> KinT<R> {
    // compute only the branch(es) some lane needs: lanes that start
    // together mostly share a stage, and a lane's value is the same either way
    match class_of(stage) {
        class::FREE => kin_in::<R, { class::FREE }>(c, stage, st, ct),
        class::HELD => kin_in::<R, { class::HELD }>(c, stage, st, ct),
        _ => kin_in::<R, { class::ANY }>(c, stage, st, ct),
    }
}

/// Kinematics of `stage` for lanes of class `C` (see [`class`]).
#[inline(always)]
pub fn kin_in<R: Real, const C: u8>(c: &Consts<R>, stage: R, st: R, ct: R) -> KinT<R> {
    match C {
        class::FREE => kin_free_of(c, st, ct),
        class::HELD => kin_held_of(c, stage, st, ct),
        _ => KinT::select(
            stage.eq(R::splat(3.0)),
            kin_free_of(c, st, ct),
            kin_held_of(c, stage, st, ct),
        ),
    }
}

#[inline(always)]
fn kin_free_of<R: Real>(c: &Consts<R>, st: R, ct: R) -> KinT<R> {
    kin_free(c.l1, c.big_l, c.l1_over_l, c.ls, st, ct)
}

#[inline(always)]
fn kin_held_of<R: Real>(c: &Consts<R>, stage: R, st: R, ct: R) -> KinT<R> {
    let stop_c = R::select(stage.eq(R::splat(1.0)), c.cd, c.ce);
    kin_stop(c.l1, c.l23, stop_c, st, ct)
}

/// Velocity map: body centre velocities per unit θ̇ in the (u, n) frame.
///
/// With A' = l1(−sin θ, cos θ): A'·u = −l1 sin(θ+φ), A'·n = −l1 cos(θ+φ);
/// G2 = A + (l2/2)u, Gs = A + (l2 + x/2)u, G3 = D − (l3/2)u, D = (x_D, 0).
#[inline(always)]
pub fn velmap<R: Real>(c: &Consts<R>, k: &KinT<R>) -> VelMapT<R> {
    let au = -c.l1 * k.s_tp;
    let an = -c.l1 * k.c_tp;
    let bs = c.l2 + R::splat(0.5) * k.x;
    VelMapT {
        g2u: au,
        g2n: an + c.a2 * k.phi_p,
        gsu: au + R::splat(0.5) * k.x_p,
        gsn: an + bs * k.phi_p,
        g3u: k.xd_p * k.cphi,
        g3n: -k.xd_p * k.sphi - c.a3 * k.phi_p,
        phi_p: k.phi_p,
        xd_p: k.xd_p,
        x: k.x,
    }
}

/// J_bᵀ 𝕄 J_a: the mass-weighted product of two velocity maps at the same
/// angle; M̂ when a = b.
#[inline(always)]
pub fn mass_product<R: Real>(c: &Consts<R>, a: &VelMapT<R>, b: &VelMapT<R>) -> R {
    c.i0 + c.m2 * (a.g2u * b.g2u + a.g2n * b.g2n)
        + c.ms * (a.gsu * b.gsu + a.gsn * b.gsn)
        + c.m3 * (a.g3u * b.g3u + a.g3n * b.g3n)
        + (c.i2 + c.i3 + c.is12 * a.x * b.x) * a.phi_p * b.phi_p
        + c.m4 * a.xd_p * b.xd_p
}

/// M̂, M̂' and V' at (stage, sin θ, cos θ).
#[inline(always)]
pub fn reduced<R: Real>(c: &Consts<R>, cyl: Cylinder, stage: R, st: R, ct: R) -> ReducedT<R> {
    match class_of(stage) {
        class::FREE => {
            let k = kin_in::<R, { class::FREE }>(c, stage, st, ct);
            reduced_in::<R, { class::FREE }>(c, cyl, stage, k, ct)
        }
        class::HELD => {
            let k = kin_in::<R, { class::HELD }>(c, stage, st, ct);
            reduced_in::<R, { class::HELD }>(c, cyl, stage, k, ct)
        }
        _ => {
            let k = kin_in::<R, { class::ANY }>(c, stage, st, ct);
            reduced_in::<R, { class::ANY }>(c, cyl, stage, k, ct)
        }
    }
}

/// M̂, M̂' and V' from the kinematics `k` of lanes of class `C` (see
/// [`class`]; `ct` = cos θ): the hot path of the integrator.
///
/// M̂' = 2 Σ m G'·G'' + 2 I φ'φ'' + (ms x x'/6) φ'² + 2 m4 x_D' x_D'', with
/// G'' in the (u, n) frame from A''·u = −l1 cos(θ+φ), A''·n = l1 sin(θ+φ),
/// u' = φ' n, n' = −φ' u; V' = g Σ m G'_y + V_k' with u_y = −sin φ,
/// n_y = −cos φ. Each sum is written in one order for every class; a class
/// leaves out only its exactly-zero terms (x_D' x_D'' terms while held, x'
/// x'' terms in the free slide).
#[inline(always)]
pub fn reduced_in<R: Real, const C: u8>(
    c: &Consts<R>,
    cyl: Cylinder,
    stage: R,
    k: KinT<R>,
    ct: R,
) -> ReducedT<R> {
    // may x_D', x_D'' (slides) and x', x'' (stretches) be nonzero?
    let slides = C != class::HELD;
    let stretches = C != class::FREE;
    let half = R::splat(0.5);
    let two = R::splat(2.0);
    // velocity map (as [`velmap`], without its zero terms)
    let au = -c.l1 * k.s_tp;
    let an = -c.l1 * k.c_tp;
    let bs = c.l2 + half * k.x;
    let g2u = au;
    let g2n = an + c.a2 * k.phi_p;
    let gsu = if stretches { au + half * k.x_p } else { au };
    let gsn = an + bs * k.phi_p;
    // held: x_D' = 0, so G3' = −(l3/2) φ' n only (g3u = 0)
    let g3u = k.xd_p * k.cphi;
    let g3n = if slides {
        -k.xd_p * k.sphi - c.a3 * k.phi_p
    } else {
        -(c.a3 * k.phi_p)
    };
    let pp2 = k.phi_p * k.phi_p;
    let a2u = -c.l1 * k.c_tp - c.a2 * pp2;
    let a2n = c.l1 * k.s_tp + c.a2 * k.phi_pp;
    let asu = if stretches {
        -c.l1 * k.c_tp + half * k.x_pp - bs * pp2
    } else {
        -c.l1 * k.c_tp - bs * pp2
    };
    let asn = if stretches {
        c.l1 * k.s_tp + k.x_p * k.phi_p + bs * k.phi_pp
    } else {
        c.l1 * k.s_tp + bs * k.phi_pp
    };
    let a3u = k.xd_pp * k.cphi + c.a3 * pp2;
    let a3n = if slides {
        -k.xd_pp * k.sphi - c.a3 * k.phi_pp
    } else {
        -(c.a3 * k.phi_pp)
    };
    let irod = c.i2 + c.i3 + c.is12 * k.x * k.x;
    // M̂ = J_aᵀ 𝕄 J_a (as [`mass_product`])
    let t3 = if slides {
        g3u * g3u + g3n * g3n
    } else {
        g3n * g3n
    };
    let m_rods = c.i0
        + c.m2 * (g2u * g2u + g2n * g2n)
        + c.ms * (gsu * gsu + gsn * gsn)
        + c.m3 * t3
        + irod * k.phi_p * k.phi_p;
    let m = if slides {
        m_rods + c.m4 * k.xd_p * k.xd_p
    } else {
        m_rods
    };
    let p3 = if slides {
        g3u * a3u + g3n * a3n
    } else {
        g3n * a3n
    };
    let p_rods = c.m2 * (g2u * a2u + g2n * a2n)
        + c.ms * (gsu * asu + gsn * asn)
        + c.m3 * p3
        + irod * k.phi_p * k.phi_pp;
    let p_all = if slides {
        p_rods + c.m4 * k.xd_p * k.xd_pp
    } else {
        p_rods
    };
    let m_p = if stretches {
        two * p_all + two * c.is12 * k.x * k.x_p * pp2
    } else {
        two * p_all
    };
    let gy = |gu: R, gn: R| -(gu * k.sphi + gn * k.cphi);
    let gy3 = if slides {
        gy(g3u, g3n)
    } else {
        -(g3n * k.cphi)
    };
    let v_grav = c.gm1h * ct + c.g * (c.m2 * gy(g2u, g2n) + c.ms * gy(gsu, gsn) + c.m3 * gy3);
    // the spring acts through x' only: nothing in the free slide
    let v_p = if stretches || matches!(cyl, Cylinder::Pneumatic) {
        v_grav + spring_p(c, cyl, stage, &k)
    } else {
        v_grav
    };
    ReducedT {
        kin: k,
        m,
        m_p,
        v_p,
    }
}

/// dV_k/dθ of the cylinder model (x' = 0 in stage 3, so no term there).
#[inline(always)]
fn spring_p<R: Real>(c: &Consts<R>, cyl: Cylinder, stage: R, k: &KinT<R>) -> R {
    match cyl {
        Cylinder::Pneumatic => R::splat(0.0),
        // eq. (39): −k x x' in stage 1, +k x x' in stage 2
        Cylinder::Spring => R::select(stage.eq(R::splat(1.0)), -c.k, c.k) * k.x * k.x_p,
        Cylinder::Hooke => c.k * (k.x - c.ls) * k.x_p,
        // pA (ls − x) in stage 1 (x ≤ ls), pA (x − ls) in stage 2 (x ≥ ls)
        Cylinder::Pressure => R::select(stage.eq(R::splat(1.0)), -c.pa, c.pa) * k.x_p,
    }
}

/// Generalized friction force on θ in the free slide [N m]:
/// −μ m4 g tanh(x_D' θ̇ / v_ε) x_D' (zero while the slider is held, x_D' = 0):
/// the slider's friction force ([`friction_force`]) times x_D'.
#[inline(always)]
pub fn friction<R: Real>(c: &Consts<R>, k: &KinT<R>, omega: R) -> R {
    friction_force(c, k, omega) * k.xd_p
}

/// The guide's friction force on the slider along x [N]:
/// −μ m4 g tanh(ẋ_D / v_ε), ẋ_D = x_D' θ̇ (the model's normal force m4 g,
/// docs/model.md §4; 0 while the slider is held).
#[inline(always)]
pub fn friction_force<R: Real>(c: &Consts<R>, k: &KinT<R>, omega: R) -> R {
    let z = k.xd_p * omega * R::splat(1.0 / V_EPS);
    // tanh z rounds to ±1 for |z| ≥ 20, and a held slider (x_D' = 0) feels
    // none: when every lane is one or the other, skip the polynomial (the
    // result is the same to the bit)
    let needs_tanh = R::and(z.abs().lt(R::splat(20.0)), R::not(k.xd_p.eq(R::splat(0.0))));
    let th = if R::any(needs_tanh) {
        tanh(z)
    } else {
        R::select(z.lt(R::splat(0.0)), R::splat(-1.0), R::splat(1.0))
    };
    -c.fric * th
}

/// [`friction`] and [`friction_force`] for lanes of class `C` (see
/// [`class`]): a held slider (x_D' = 0) feels none, −0 exactly as
/// [`friction`] gives it. Returns (generalized force on θ, force on the slider).
#[inline(always)]
pub fn friction_in<R: Real, const C: u8>(c: &Consts<R>, k: &KinT<R>, omega: R) -> (R, R) {
    if C == class::HELD {
        (R::splat(-0.0), R::splat(-0.0))
    } else {
        let f = friction_force(c, k, omega);
        (f * k.xd_p, f)
    }
}

/// The mechanical model of one design: its geometry (the scalar store of
/// the lengths and critical angles, what the kinematics read) and the
/// constants of the reduced model (everything the right-hand side reads,
/// derived once from the parameters; gathered into SIMD lanes for a batch),
/// with the cylinder model and the rotor inertia.
#[derive(Clone, Copy, Debug)]
pub struct Model {
    pub geom: Geometry,
    pub cylinder: Cylinder,
    /// Rotor inertia Jm [kg m²] (on the motor shaft).
    pub jm: f64,
    /// The constants of the reduced model (crank + rotor inertia in `c.i0`).
    pub c: Consts<f64>,
}

impl Model {
    /// Build and validate the model (docs/model.md §3, M̂ > 0 included).
    pub fn new(p: &Params, jm: f64, cylinder: Cylinder, mechanism: Mechanism) -> Result<Self> {
        let geom = Geometry::new(p, mechanism)?;
        check_nonnegative("jm", jm)?;
        let i0 = p.m1 * p.l1 * p.l1 / 3.0 + jm * p.gr * p.gr;
        if i0 <= 0.0 {
            // Without crank or rotor inertia M̂ vanishes where every rod
            // body momentarily stops; require one of them.
            return Err(Error::new(
                "m1",
                Rule::ReducedMassNotPositive,
                "the reduced mass M̂ must be > 0: give the crank (m1) or the rotor (jm) a mass"
                    .to_string(),
            ));
        }
        let c = Consts {
            l1: p.l1,
            l2: p.l2,
            l3: p.l3,
            ls: p.ls,
            big_l: geom.big_l,
            l1_over_l: p.l1 / geom.big_l,
            l23: geom.l23,
            cd: geom.cd,
            ce: geom.ce,
            i0,
            i2: p.m2 * p.l2 * p.l2 / 12.0,
            i3: p.m3 * p.l3 * p.l3 / 12.0,
            is12: p.ms / 12.0,
            a2: 0.5 * p.l2,
            a3: 0.5 * p.l3,
            gm1h: p.g * p.m1 * p.l1 * 0.5,
            fric: p.mu * p.m4 * p.g,
            m1: p.m1,
            m2: p.m2,
            ms: p.ms,
            m3: p.m3,
            m4: p.m4,
            g: p.g,
            k: p.k,
            gr: p.gr,
            pa: cylinder_force(p.pc, p.bore),
        };
        Ok(Model {
            geom,
            cylinder,
            jm,
            c,
        })
    }

    /// The stage's kinematics at (sin θ, cos θ).
    #[inline(always)]
    pub fn kin(&self, stage: Stage, st: f64, ct: f64) -> Kin {
        kin_staged(&self.c, stage as f64, st, ct)
    }

    /// Velocity map of a kinematic state (see [`velmap`]).
    #[inline(always)]
    pub fn velmap(&self, k: &Kin) -> VelMap {
        velmap(&self.c, k)
    }

    /// J_bᵀ 𝕄 J_a (see [`mass_product`]).
    #[inline(always)]
    pub fn mass_product(&self, a: &VelMap, b: &VelMap) -> f64 {
        mass_product(&self.c, a, b)
    }

    /// M̂ alone at (stage, θ).
    pub fn reduced_mass(&self, stage: Stage, theta: f64) -> f64 {
        let (st, ct) = theta.sin_cos();
        let v = self.velmap(&self.kin(stage, st, ct));
        self.mass_product(&v, &v)
    }

    /// M̂, M̂' and V' at (stage, sin θ, cos θ) (see [`reduced`]).
    #[inline(always)]
    pub fn reduced(&self, stage: Stage, st: f64, ct: f64) -> Reduced {
        reduced(&self.c, self.cylinder, stage as f64, st, ct)
    }

    /// Potential energy V(θ) [J] (eq. 29 plus V_k), heights from the centres.
    pub fn potential(&self, stage: Stage, st: f64, k: &Kin) -> f64 {
        let c = &self.c;
        let p = c;
        let y1 = 0.5 * p.l1 * st;
        let y2 = (c.a2 + p.l3 + k.x) * k.sphi;
        let ys = (p.l3 + 0.5 * k.x) * k.sphi;
        let y3 = c.a3 * k.sphi;
        let ls = p.ls;
        let kk = p.k;
        let vk = match (self.cylinder, stage) {
            (Cylinder::Pneumatic, _) | (_, 3) => 0.0,
            (Cylinder::Spring, 1) => 0.5 * kk * (ls * ls - k.x * k.x),
            (Cylinder::Spring, _) => 0.5 * kk * (k.x * k.x - ls * ls),
            (Cylinder::Hooke, _) => 0.5 * kk * (k.x - ls) * (k.x - ls),
            (Cylinder::Pressure, 1) => p.pa * (ls - k.x),
            (Cylinder::Pressure, _) => p.pa * (k.x - ls),
        };
        p.g * (p.m1 * y1 + p.m2 * y2 + p.ms * ys + p.m3 * y3) + vk
    }

    /// Generalized friction force on θ [N m] (see [`friction`]).
    #[inline(always)]
    pub fn friction(&self, k: &Kin, omega: f64) -> f64 {
        friction(&self.c, k, omega)
    }
}
