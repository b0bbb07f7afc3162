//! The reduced dynamics of eq. (43): M̂(θ) θ̈ + ½ M̂'(θ) θ̇² + V'(θ) = Q_θ.
//!
//! This file is where the reduced mass lives (MODEL.md section 4). The fast
//! closed form here writes every body's centre velocity per unit θ̇, G', in
//! the rod's own frame (u along A→D, n = u'/φ'), so
//!
//!   M̂ = m1 l1²/3 + Jm gr² + Σ_{AB,BC,CD} (m |G'|² + I_G φ'²) + m4 x_D'²
//!
//! and M̂' = 2 Σ m G'·G'' + 2 I φ'φ'' + I_s' φ'² + 2 m4 x_D' x_D''.
//! The coordinate-partitioning route of the paper (eqs. 40–43, nalgebra) is
//! in [`crate::partition`]; the tests check one against the other, and both
//! against the energy 2T/θ̇² and finite differences.
//!
//! Two of the paper's printed energies are wrong and are *not* followed:
//! eq. (26) keeps only rod CD's rotation about its centre and drops the
//! translation of its centre (m3 l3² φ̇²/8 when D is held); and one cross
//! term of eq. (27) (the cylinder) has a sign that does not follow from its
//! centre G_s. The body table of MODEL.md section 4 is used instead.

use crate::error::{Error, Result, Rule};
use crate::kinematics::{Geometry, Kin, Mechanism, Stage};
use crate::params::Params;

/// The cylinder models of sections 3.1 and 3.2.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cylinder {
    /// Constant pressure through the regulating valve: no elastic force.
    Pneumatic,
    /// The paper's law, eq. (39): V = ½k(ls² − x²) in stage 1, ½k(x² − ls²) in stage 2.
    Spring,
    /// Hooke's law (beyond the paper): V = ½k(x − ls)² in stages 1 and 2.
    Hooke,
}

/// Smoothing speed of the Coulomb friction, v_ε [m/s] (MODEL.md section 4).
pub const V_EPS: f64 = 1e-3;

/// Body velocities per unit θ̇ (the velocity map J of MODEL.md section 6),
/// for the three rod bodies in the (u, n) frame, plus φ' and x_D'.
/// The crank and rotor terms are the same in every stage and are kept in
/// [`Model::i0`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VelMap {
    pub g2u: f64,
    pub g2n: f64,
    pub gsu: f64,
    pub gsn: f64,
    pub g3u: f64,
    pub g3n: f64,
    pub phi_p: f64,
    pub xd_p: f64,
    /// Cylinder length (its inertia is ms x²/12).
    pub x: f64,
}

/// One evaluation of the reduced model at (stage, θ).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Reduced {
    pub kin: Kin,
    /// M̂ [kg m²].
    pub m: f64,
    /// M̂' = dM̂/dθ [kg m²/rad].
    pub m_p: f64,
    /// V' = dV/dθ [N m].
    pub v_p: f64,
}

/// The mechanical model of one design: geometry, inertias, cylinder model.
#[derive(Clone, Copy, Debug)]
pub struct Model {
    pub geom: Geometry,
    pub params: Params,
    pub cylinder: Cylinder,
    /// Rotor inertia Jm [kg m²] (on the motor shaft).
    pub jm: f64,
    /// m1 l1²/3 + Jm gr²: crank and rotor, the same in every stage.
    pub i0: f64,
    /// Centroidal inertias of AB and CD, m l²/12.
    i2: f64,
    i3: f64,
    /// ms/12 (the cylinder's inertia is ms x²/12).
    is12: f64,
    /// Half lengths l2/2, l3/2.
    a2: f64,
    a3: f64,
    /// g m1 l1/2.
    gm1h: f64,
    /// μ m4 g.
    fric: f64,
}

impl Model {
    /// Build and validate the model (MODEL.md section 3, M̂ > 0 included).
    pub fn new(p: &Params, jm: f64, cylinder: Cylinder, mechanism: Mechanism) -> Result<Self> {
        let geom = Geometry::new(p, mechanism)?;
        crate::params::check_nonnegative("jm", jm)?;
        let model = Model {
            geom,
            params: *p,
            cylinder,
            jm,
            i0: p.m1 * p.l1 * p.l1 / 3.0 + jm * p.gr * p.gr,
            i2: p.m2 * p.l2 * p.l2 / 12.0,
            i3: p.m3 * p.l3 * p.l3 / 12.0,
            is12: p.ms / 12.0,
            a2: 0.5 * p.l2,
            a3: 0.5 * p.l3,
            gm1h: p.g * p.m1 * p.l1 * 0.5,
            fric: p.mu * p.m4 * p.g,
        };
        if model.i0 <= 0.0 {
            // Without crank or rotor inertia M̂ vanishes where every rod
            // body momentarily stops; require one of them.
            return Err(Error::new(
                "m1",
                Rule::ReducedMassNotPositive,
                "the reduced mass M̂ must be > 0: give the crank (m1) or the rotor (jm) a mass"
                    .to_string(),
            ));
        }
        Ok(model)
    }

    /// The stage's kinematics at (sin θ, cos θ).
    #[inline(always)]
    pub fn kin(&self, stage: Stage, st: f64, ct: f64) -> Kin {
        self.geom.kin(stage, st, ct)
    }

    /// Velocity map: body centre velocities per unit θ̇ in the (u, n) frame.
    ///
    /// With A' = l1(−sin θ, cos θ): A'·u = −l1 sin(θ+φ), A'·n = −l1 cos(θ+φ);
    /// G2 = A + (l2/2)u, Gs = A + (l2 + x/2)u, G3 = D − (l3/2)u, D = (x_D, 0).
    #[inline(always)]
    pub fn velmap(&self, k: &Kin) -> VelMap {
        let l1 = self.geom.l1;
        let au = -l1 * k.s_tp;
        let an = -l1 * k.c_tp;
        let bs = self.geom.l2 + 0.5 * k.x;
        VelMap {
            g2u: au,
            g2n: an + self.a2 * k.phi_p,
            gsu: au + 0.5 * k.x_p,
            gsn: an + bs * k.phi_p,
            g3u: k.xd_p * k.cphi,
            g3n: -k.xd_p * k.sphi - self.a3 * k.phi_p,
            phi_p: k.phi_p,
            xd_p: k.xd_p,
            x: k.x,
        }
    }

    /// J_bᵀ 𝕄 J_a: the mass-weighted product of two velocity maps at the
    /// same angle (M̂ when a = b).
    #[inline(always)]
    pub fn mass_product(&self, a: &VelMap, b: &VelMap) -> f64 {
        let p = &self.params;
        self.i0
            + p.m2 * (a.g2u * b.g2u + a.g2n * b.g2n)
            + p.ms * (a.gsu * b.gsu + a.gsn * b.gsn)
            + p.m3 * (a.g3u * b.g3u + a.g3n * b.g3n)
            + (self.i2 + self.i3 + self.is12 * a.x * b.x) * a.phi_p * b.phi_p
            + p.m4 * a.xd_p * b.xd_p
    }

    /// M̂ alone at (stage, θ).
    pub fn reduced_mass(&self, stage: Stage, theta: f64) -> f64 {
        let (st, ct) = theta.sin_cos();
        let v = self.velmap(&self.kin(stage, st, ct));
        self.mass_product(&v, &v)
    }

    /// M̂, M̂' and V' at (stage, sin θ, cos θ): the hot path of the integrator.
    #[inline(always)]
    pub fn reduced(&self, stage: Stage, st: f64, ct: f64) -> Reduced {
        let k = self.kin(stage, st, ct);
        let p = &self.params;
        let l1 = self.geom.l1;
        let v = self.velmap(&k);
        // accelerations per unit θ̇², G'' in the (u, n) frame
        // A''·u = −l1 cos(θ+φ), A''·n = l1 sin(θ+φ); u' = φ' n, n' = −φ' u.
        let pp2 = k.phi_p * k.phi_p;
        let bs = self.geom.l2 + 0.5 * k.x;
        let a2u = -l1 * k.c_tp - self.a2 * pp2;
        let a2n = l1 * k.s_tp + self.a2 * k.phi_pp;
        let asu = -l1 * k.c_tp + 0.5 * k.x_pp - bs * pp2;
        let asn = l1 * k.s_tp + k.x_p * k.phi_p + bs * k.phi_pp;
        let a3u = k.xd_pp * k.cphi + self.a3 * pp2;
        let a3n = -k.xd_pp * k.sphi - self.a3 * k.phi_pp;
        let irod = self.i2 + self.i3 + self.is12 * k.x * k.x;
        let m = self.mass_product(&v, &v);
        let m_p = 2.0
            * (p.m2 * (v.g2u * a2u + v.g2n * a2n)
                + p.ms * (v.gsu * asu + v.gsn * asn)
                + p.m3 * (v.g3u * a3u + v.g3n * a3n)
                + irod * k.phi_p * k.phi_pp
                + p.m4 * k.xd_p * k.xd_pp)
            + 2.0 * self.is12 * k.x * k.x_p * pp2;
        // V' = g Σ m G'_y + V_k'; u_y = −sin φ, n_y = −cos φ.
        let gy = |gu: f64, gn: f64| -(gu * k.sphi + gn * k.cphi);
        let v_p = self.gm1h * ct
            + p.g * (p.m2 * gy(v.g2u, v.g2n) + p.ms * gy(v.gsu, v.gsn) + p.m3 * gy(v.g3u, v.g3n))
            + self.spring_force_p(stage, &k);
        Reduced { kin: k, m, m_p, v_p }
    }

    /// dV_k/dθ of the cylinder model.
    #[inline(always)]
    fn spring_force_p(&self, stage: Stage, k: &Kin) -> f64 {
        let kk = self.params.k;
        match (self.cylinder, stage) {
            (Cylinder::Pneumatic, _) | (_, 3) => 0.0,
            (Cylinder::Spring, 1) => -kk * k.x * k.x_p,
            (Cylinder::Spring, _) => kk * k.x * k.x_p,
            (Cylinder::Hooke, _) => kk * (k.x - self.geom.ls) * k.x_p,
        }
    }

    /// Potential energy V(θ) [J] (eq. 29 plus V_k), heights from the centres.
    pub fn potential(&self, stage: Stage, st: f64, k: &Kin) -> f64 {
        let p = &self.params;
        let y1 = 0.5 * self.geom.l1 * st;
        let y2 = (self.a2 + self.geom.l3 + k.x) * k.sphi;
        let ys = (self.geom.l3 + 0.5 * k.x) * k.sphi;
        let y3 = self.a3 * k.sphi;
        let ls = self.geom.ls;
        let kk = p.k;
        let vk = match (self.cylinder, stage) {
            (Cylinder::Pneumatic, _) | (_, 3) => 0.0,
            (Cylinder::Spring, 1) => 0.5 * kk * (ls * ls - k.x * k.x),
            (Cylinder::Spring, _) => 0.5 * kk * (k.x * k.x - ls * ls),
            (Cylinder::Hooke, _) => 0.5 * kk * (k.x - ls) * (k.x - ls),
        };
        p.g * (p.m1 * y1 + p.m2 * y2 + p.ms * ys + p.m3 * y3) + vk
    }

    /// Generalized friction force on θ in the free slide [N m]:
    /// −μ m4 g tanh(x_D' θ̇ / v_ε) x_D' (zero while the slider is held).
    #[inline(always)]
    pub fn friction(&self, stage: Stage, k: &Kin, omega: f64) -> f64 {
        if stage != 3 || self.fric == 0.0 {
            return 0.0;
        }
        -self.fric * (k.xd_p * omega / V_EPS).tanh() * k.xd_p
    }
}
