//! Kinematics of the three stages and of the conventional slider–crank
//! (docs/model.md §2; the paper's eqs. 1–23).
//!
//! Everything is a function of the crank angle θ; primes are d/dθ. The hot
//! path takes sin θ and cos θ once and needs no inverse trigonometry: sin φ
//! and cos φ suffice.

use crate::error::Result;
use crate::model::params::Params;
pub use crate::options::Mechanism;
use crate::simd::lanes::{Real, F};
use crate::simd::maths::Acos;
use std::f64::consts::TAU;

/// Stage numbers as in the paper: 1 compression (right stop), 2 extension
/// (left stop), 3 free slide.
pub type Stage = u8;

/// The constraint that engages at a stage change (docs/model.md §6).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Constraint {
    /// No stage change (the conventional mechanism's revolution marker).
    None,
    /// The slider meets the right stop (entry into stage 1).
    RightStop,
    /// The slider meets the left stop (entry into stage 2).
    LeftStop,
    /// The cylinder reaches its free length as the slider leaves a stop
    /// (entry into stage 3).
    CylinderFreeLength,
}

/// Names of the constraints, in the order of [`Constraint::code`].
pub const CONSTRAINTS: &[&str] = &["none", "right_stop", "left_stop", "cylinder_free_length"];

impl Constraint {
    /// The constraint that engages on entering stage `to` (a real change).
    pub fn entering(to: Stage) -> Self {
        match to {
            1 => Constraint::RightStop,
            2 => Constraint::LeftStop,
            _ => Constraint::CylinderFreeLength,
        }
    }

    /// Index into [`CONSTRAINTS`].
    pub fn code(self) -> usize {
        self as usize
    }

    pub fn name(self) -> &'static str {
        CONSTRAINTS[self.code()]
    }
}

/// Per-design geometric constants, computed once.
#[derive(Clone, Copy, Debug)]
pub struct Geometry {
    pub l1: f64,
    pub l2: f64,
    pub l3: f64,
    pub ls: f64,
    /// L = l2 + l3 + ls.
    pub big_l: f64,
    /// l2 + l3.
    pub l23: f64,
    /// c_d = l1 + d: x_D at the right stop.
    pub cd: f64,
    /// c_e = l1 + e: x_D at the left stop.
    pub ce: f64,
    /// θ1..θ4 [rad] (eqs. 1 and 5); for the conventional mechanism only θ4
    /// is used, as the revolution marker (0 when the stops are not feasible).
    pub theta: [f64; 4],
    pub mechanism: Mechanism,
}

/// Critical angle of a stop at x_D = c (eqs. 1, 5): the crank angle at
/// which the cylinder, at its free length, just touches the stop.
/// On one design or on lanes of them (the same bits per lane).
#[inline(always)]
pub fn stop_angle<R: Acos>(l1: R, c: R, big_l: R) -> R {
    ((l1 * l1 + c * c - big_l * big_l) / (R::splat(2.0) * l1 * c)).acos()
}

/// θ1..θ4 of eqs. (1) and (5) (no validation).
#[inline(always)]
pub fn critical_angles_unchecked(p: &Params) -> [f64; 4] {
    let big_l = p.big_l();
    let t1 = stop_angle(p.l1, p.l1 + p.d, big_l);
    let t2 = stop_angle(p.l1, p.l1 + p.e, big_l);
    [t1, t2, TAU - t2, TAU - t1]
}

/// θ1..θ4 [rad] of a validated intermittent design.
pub fn critical_angles(p: &Params) -> Result<[f64; 4]> {
    p.validate(true)?;
    Ok(critical_angles_unchecked(p))
}

/// Dwell angles (right, left) = (2 θ1, θ3 − θ2) [rad].
pub fn dwell_angles(p: &Params) -> Result<(f64, f64)> {
    let t = critical_angles(p)?;
    Ok((2.0 * t[0], t[2] - t[1]))
}

impl Geometry {
    /// Geometry of a design; validates the rules of the chosen mechanism.
    pub fn new(p: &Params, mechanism: Mechanism) -> Result<Self> {
        p.validate(mechanism == Mechanism::Intermittent)?;
        let theta = match mechanism {
            Mechanism::Intermittent => critical_angles_unchecked(p),
            Mechanism::Conventional => {
                let t = critical_angles_unchecked(p);
                if t[3].is_finite() {
                    t
                } else {
                    [0.0, 0.0, 0.0, 0.0]
                }
            }
        };
        Ok(Geometry {
            l1: p.l1,
            l2: p.l2,
            l3: p.l3,
            ls: p.ls,
            big_l: p.big_l(),
            l23: p.l2 + p.l3,
            cd: p.l1 + p.d,
            ce: p.l1 + p.e,
            theta,
            mechanism,
        })
    }

    /// The stage at crank angle θ (any real θ; docs/model.md §2 table).
    pub fn stage_at(&self, theta: f64) -> Stage {
        if self.mechanism == Mechanism::Conventional {
            return 3;
        }
        let t = theta.rem_euclid(TAU);
        let [t1, t2, t3, t4] = self.theta;
        if t <= t1 || t >= t4 {
            1
        } else if t >= t2 && t <= t3 {
            2
        } else {
            3
        }
    }

    /// Kinematics of stage `stage` at the angle with sine `st`, cosine `ct`.
    #[inline(always)]
    pub fn kin(&self, stage: Stage, st: f64, ct: f64) -> Kin {
        match stage {
            1 => self.kin_stop(self.cd, st, ct),
            2 => self.kin_stop(self.ce, st, ct),
            _ => self.kin_free(st, ct),
        }
    }

    /// Stages 1 and 2: the slider held at x_D = c (eqs. 3, 4, 7, 8, 17–20).
    #[inline(always)]
    pub fn kin_stop(&self, c: f64, st: f64, ct: f64) -> Kin {
        kin_stop(self.l1, self.l23, c, st, ct)
    }

    /// Stage 3 and the conventional mechanism: rigid cylinder x = ls.
    #[inline(always)]
    pub fn kin_free(&self, st: f64, ct: f64) -> Kin {
        kin_free(self.l1, self.big_l, self.l1 / self.big_l, self.ls, st, ct)
    }
}

/// Stages 1 and 2: the slider held at x_D = c (eqs. 3, 4, 7, 8, 17–20):
///
///   r = sqrt(l1² + c² − 2 l1 c cos θ), x = r − (l2 + l3),
///   sin φ = l1 sin θ / r, cos φ = (c − l1 cos θ)/r,
///   x' = l1 sin(θ+φ), φ' = l1 cos(θ+φ)/r,
///   x'' = l1 cos(θ+φ)(1 + φ'), φ'' = −x'(1 + 2φ')/r.
#[inline(always)]
pub fn kin_stop<R: Real>(l1: R, l23: R, c: R, st: R, ct: R) -> KinT<R> {
    let one = R::splat(1.0);
    // r² as a sum of squares: no cancellation when r ≪ c
    let dx = c - l1 * ct;
    let dy = l1 * st;
    let q = dx * dx + dy * dy;
    // r = √q and 1/r = √q · (1/q): the root and the division run side by
    // side (1/√q would wait for the root): a shorter critical path
    let r = q.sqrt();
    let inv_r = r * (one / q);
    let sphi = dy * inv_r;
    let cphi = dx * inv_r;
    // sin(θ+φ), cos(θ+φ) without trigonometry
    let s_tp = c * st * inv_r;
    let c_tp = (c * ct - l1) * inv_r;
    let x_p = l1 * s_tp;
    let phi_p = l1 * c_tp * inv_r;
    let x_pp = l1 * c_tp * (one + phi_p);
    let phi_pp = -x_p * (one + R::splat(2.0) * phi_p) * inv_r;
    let zero = R::splat(0.0);
    KinT {
        x: r - l23,
        x_p,
        x_pp,
        sphi,
        cphi,
        phi_p,
        phi_pp,
        xd: c,
        xd_p: zero,
        xd_pp: zero,
        s_tp,
        c_tp,
    }
}

/// Stage 3 and the conventional mechanism: rigid cylinder x = ls
/// (eqs. 9, 10, 17, 19, 21–23):
///
///   sin φ = l1 sin θ / L, φ' = l1 cos θ/(L cos φ),
///   φ'' = (L sin φ φ'² − l1 sin θ)/(L cos φ), x_D = l1 cos θ + L cos φ,
///   x_D' = −l1 sin θ − L sin φ φ', x_D'' = −l1 cos θ − L cos φ φ'² − L sin φ φ''.
#[inline(always)]
pub fn kin_free<R: Real>(l1: R, big_l: R, l1_over_l: R, ls: R, st: R, ct: R) -> KinT<R> {
    let sphi = l1_over_l * st;
    let q = R::splat(1.0) - sphi * sphi;
    // cos φ = √q and 1/(L cos φ) = √q · 1/(L q): the root and the division
    // run side by side (a shorter critical path than 1/(L √q))
    let cphi = q.sqrt();
    let lc = big_l * cphi;
    let inv_lc = cphi * (R::splat(1.0) / (big_l * q));
    let lsn = big_l * sphi; // = l1 sin θ
    let phi_p = l1 * ct * inv_lc;
    let phi_pp = (lsn * phi_p * phi_p - l1 * st) * inv_lc;
    let xd = l1 * ct + lc;
    let xd_p = -l1 * st - lsn * phi_p;
    let xd_pp = -l1 * ct - lc * phi_p * phi_p - lsn * phi_pp;
    let zero = R::splat(0.0);
    KinT {
        x: ls,
        x_p: zero,
        x_pp: zero,
        sphi,
        cphi,
        phi_p,
        phi_pp,
        xd,
        xd_p,
        xd_pp,
        s_tp: st * cphi + ct * sphi,
        c_tp: ct * cphi - st * sphi,
    }
}

/// Third θ-derivatives (x''', φ''', x_D''') of stage `stage` at the angle
/// with sine `st`, cosine `ct`, from that stage's kinematics `k` (docs/model.md
/// §2). Not part of [`KinT`]: the integrator never needs them (only the
/// slider's jerk in the time series and the kinematics table do).
///
/// Stages 1 and 2 (r = l2 + l3 + x, ψ = θ + φ; differentiate x'' = l1 cos ψ
/// (1 + φ') and r φ'' = −x'(1 + 2φ'), using r' = x'):
///
///   x''' = −l1 sin ψ (1 + φ')² + l1 cos ψ φ'',
///   φ''' = −[x''(1 + 2φ') + 3 x' φ''] / r,   x_D''' = 0.
///
/// Stage 3 and the conventional mechanism (differentiate L sin φ = l1 sin θ
/// three times, and x_D''):
///
///   φ''' = (L cos φ φ'³ + 3 L sin φ φ' φ'' − l1 cos θ) / (L cos φ),
///   x_D''' = l1 sin θ + L sin φ φ'³ − 3 L cos φ φ' φ'' − L sin φ φ''',  x''' = 0.
pub fn third(g: &Geometry, stage: Stage, st: f64, ct: f64, k: &Kin) -> Third {
    let l1 = g.l1;
    match stage {
        1 | 2 => {
            let r = g.l23 + k.x;
            let one_p = 1.0 + k.phi_p;
            Third {
                x_ppp: -l1 * k.s_tp * one_p * one_p + l1 * k.c_tp * k.phi_pp,
                phi_ppp: -(k.x_pp * (1.0 + 2.0 * k.phi_p) + 3.0 * k.x_p * k.phi_pp) / r,
                xd_ppp: 0.0,
            }
        }
        _ => {
            let lc = g.big_l * k.cphi;
            let lsn = g.big_l * k.sphi;
            let (w, a) = (k.phi_p, k.phi_pp);
            let phi_ppp = (lc * w * w * w + 3.0 * lsn * w * a - l1 * ct) / lc;
            Third {
                x_ppp: 0.0,
                phi_ppp,
                xd_ppp: l1 * st + lsn * w * w * w - 3.0 * lc * w * a - lsn * phi_ppp,
            }
        }
    }
}

/// Third θ-derivatives of one stage at one angle (see [`third`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Third {
    /// x''' [m/rad³].
    pub x_ppp: f64,
    /// φ''' [1/rad²].
    pub phi_ppp: f64,
    /// x_D''' [m/rad³].
    pub xd_ppp: f64,
}

/// Kinematic state of one stage at one angle (or of N lanes). Primes are d/dθ.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct KinT<R> {
    /// Cylinder length x [m] and its θ-derivatives.
    pub x: R,
    pub x_p: R,
    pub x_pp: R,
    /// sin φ, cos φ of the rod angle φ (l1 sin θ = (l2+l3+x) sin φ).
    pub sphi: R,
    pub cphi: R,
    /// φ' [1], φ'' [1].
    pub phi_p: R,
    pub phi_pp: R,
    /// Slider position x_D [m] and its θ-derivatives.
    pub xd: R,
    pub xd_p: R,
    pub xd_pp: R,
    /// sin(θ+φ), cos(θ+φ).
    pub s_tp: R,
    pub c_tp: R,
}

/// Kinematics of one design at one angle.
pub type Kin = KinT<f64>;

impl<const N: usize> KinT<F<N>> {
    /// The kinematics of lane i.
    #[inline(always)]
    pub fn lane(&self, i: usize) -> Kin {
        KinT {
            x: self.x.0[i],
            x_p: self.x_p.0[i],
            x_pp: self.x_pp.0[i],
            sphi: self.sphi.0[i],
            cphi: self.cphi.0[i],
            phi_p: self.phi_p.0[i],
            phi_pp: self.phi_pp.0[i],
            xd: self.xd.0[i],
            xd_p: self.xd_p.0[i],
            xd_pp: self.xd_pp.0[i],
            s_tp: self.s_tp.0[i],
            c_tp: self.c_tp.0[i],
        }
    }
}

impl<R: Real> KinT<R> {
    /// Field-wise select: a where m, else b.
    #[inline(always)]
    pub fn select(m: R::Mask, a: Self, b: Self) -> Self {
        KinT {
            x: R::select(m, a.x, b.x),
            x_p: R::select(m, a.x_p, b.x_p),
            x_pp: R::select(m, a.x_pp, b.x_pp),
            sphi: R::select(m, a.sphi, b.sphi),
            cphi: R::select(m, a.cphi, b.cphi),
            phi_p: R::select(m, a.phi_p, b.phi_p),
            phi_pp: R::select(m, a.phi_pp, b.phi_pp),
            xd: R::select(m, a.xd, b.xd),
            xd_p: R::select(m, a.xd_p, b.xd_p),
            xd_pp: R::select(m, a.xd_pp, b.xd_pp),
            s_tp: R::select(m, a.s_tp, b.s_tp),
            c_tp: R::select(m, a.c_tp, b.c_tp),
        }
    }
}

impl Kin {
    /// The rod angle φ [rad].
    pub fn phi(&self) -> f64 {
        self.sphi.atan2(self.cphi)
    }
}

/// Kinematics at any angle θ, the stage chosen by θ (for the conventional
/// mechanism always stage 3).
pub fn kinematics_at(g: &Geometry, theta: f64) -> (Stage, Kin) {
    let stage = g.stage_at(theta);
    let (st, ct) = theta.sin_cos();
    (stage, g.kin(stage, st, ct))
}

/// Kinematics of many angles, column by column (the vectorised
/// `kinematics()` of the Python API), third derivatives included.
#[derive(Clone, Debug, Default)]
pub struct KinTable {
    pub stage: Vec<u8>,
    pub x: Vec<f64>,
    pub x_p: Vec<f64>,
    pub x_pp: Vec<f64>,
    pub phi: Vec<f64>,
    pub phi_p: Vec<f64>,
    pub phi_pp: Vec<f64>,
    pub xd: Vec<f64>,
    pub xd_p: Vec<f64>,
    pub xd_pp: Vec<f64>,
    pub x_ppp: Vec<f64>,
    pub phi_ppp: Vec<f64>,
    pub xd_ppp: Vec<f64>,
}

/// Evaluate [`kinematics_at`] at every angle of `theta`.
pub fn kinematics_table(g: &Geometry, theta: &[f64]) -> KinTable {
    let n = theta.len();
    let mut t = KinTable {
        stage: Vec::with_capacity(n),
        x: Vec::with_capacity(n),
        x_p: Vec::with_capacity(n),
        x_pp: Vec::with_capacity(n),
        phi: Vec::with_capacity(n),
        phi_p: Vec::with_capacity(n),
        phi_pp: Vec::with_capacity(n),
        xd: Vec::with_capacity(n),
        xd_p: Vec::with_capacity(n),
        xd_pp: Vec::with_capacity(n),
        x_ppp: Vec::with_capacity(n),
        phi_ppp: Vec::with_capacity(n),
        xd_ppp: Vec::with_capacity(n),
    };
    for &th in theta {
        let (s, k) = kinematics_at(g, th);
        let (st, ct) = th.sin_cos();
        let k3 = third(g, s, st, ct, &k);
        t.stage.push(s);
        t.x.push(k.x);
        t.x_p.push(k.x_p);
        t.x_pp.push(k.x_pp);
        t.phi.push(k.phi());
        t.phi_p.push(k.phi_p);
        t.phi_pp.push(k.phi_pp);
        t.xd.push(k.xd);
        t.xd_p.push(k.xd_p);
        t.xd_pp.push(k.xd_pp);
        t.x_ppp.push(k3.x_ppp);
        t.phi_ppp.push(k3.phi_ppp);
        t.xd_ppp.push(k3.xd_ppp);
    }
    t
}

/// A stage number given by a user (1, 2 or 3), or an error naming `stage`.
pub fn check_stage(s: i64) -> Result<Stage> {
    match s {
        1..=3 => Ok(s as Stage),
        _ => Err(crate::error::Error::new(
            "stage",
            crate::error::Rule::BadOption,
            format!("stage={s} must be 1, 2 or 3 (or None: the stage of each θ)"),
        )),
    }
}

/// Every angle finite, or an error naming `theta`.
pub fn check_angles(theta: &[f64]) -> Result<()> {
    match theta.iter().find(|v| !v.is_finite()) {
        None => Ok(()),
        Some(bad) => Err(crate::error::Error::new(
            "theta",
            crate::error::Rule::NotFinite,
            format!("theta={bad} must be finite"),
        )),
    }
}
