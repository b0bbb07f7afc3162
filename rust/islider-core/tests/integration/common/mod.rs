//! Helpers shared by the integration tests, written from docs/model.md alone:
//! random designs, docs/model.md §3 as a predicate, Richardson-extrapolated
//! finite differences, and the body positions of the section 4 table built
//! directly from θ with our own loop closure (no physics of the crate is
//! used here: only `Params`, its `validate`, and a recording `Sink`).
#![allow(dead_code)]

use islider_core::batch::parallel::Designs;
use islider_core::model::params::FIELDS;
use islider_core::{Drive, Model, Params};
use islider_core::{Event, Point, RunOptions, Sink, Stepper};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::f64::consts::{PI, TAU};

pub fn rng(seed: u64) -> StdRng {
    StdRng::seed_from_u64(seed)
}

/// L = l2 + l3 + ls.
pub fn big_l(p: &Params) -> f64 {
    p.l2 + p.l3 + p.ls
}

/// docs/model.md §3 for the intermittent mechanism, written out again.
pub fn model_feasible(p: &Params) -> bool {
    let a = p.to_array();
    if a.iter().any(|v| !v.is_finite()) {
        return false;
    }
    let lengths = [p.l1, p.l2, p.l3, p.ls, p.d, p.e, p.gr];
    let nonneg = [p.m1, p.m2, p.m3, p.m4, p.ms, p.mu, p.k];
    if lengths.iter().any(|&v| v <= 0.0) || nonneg.iter().any(|&v| v < 0.0) {
        return false;
    }
    let l = big_l(p);
    p.d < l
        && l < 2.0 * p.l1 + p.d
        && p.e < l
        && l < 2.0 * p.l1 + p.e
        && p.e < p.d
        && p.d > p.l2 + p.l3
}

/// A random design, feasible or not (lengths around the paper's scale).
pub fn random_params(r: &mut StdRng) -> Params {
    let l1 = r.gen_range(0.02..0.2);
    let l2 = r.gen_range(0.02..0.15);
    let l3 = r.gen_range(0.02..0.15);
    let ls = r.gen_range(0.02..0.2);
    let l = l2 + l3 + ls;
    Params {
        l1,
        l2,
        l3,
        ls,
        d: r.gen_range(0.0..1.2 * l),
        e: r.gen_range(0.0..1.2 * l),
        m1: r.gen_range(0.05..3.0),
        m2: r.gen_range(0.0..1.0),
        m3: r.gen_range(0.0..1.0),
        m4: r.gen_range(0.0..5.0),
        ms: r.gen_range(0.0..1.0),
        g: r.gen_range(0.0..20.0),
        mu: r.gen_range(0.0..0.3),
        k: r.gen_range(0.0..500.0),
        gr: r.gen_range(0.5..3.0),
        // the pressure cylinder's fields are not drawn: the rng's sequence,
        // and so every other test's designs, stay as they were
        ..Params::default()
    }
}

/// Critical angles from eqs. (1), (5), written again.
pub fn crit(p: &Params) -> [f64; 4] {
    let l = big_l(p);
    let ang = |c: f64| ((p.l1 * p.l1 + c * c - l * l) / (2.0 * p.l1 * c)).acos();
    let t1 = ang(p.l1 + p.d);
    let t2 = ang(p.l1 + p.e);
    [t1, t2, TAU - t2, TAU - t1]
}

/// The four stage intervals of a revolution: (stage, start, end).
pub fn stage_ranges(t: [f64; 4]) -> [(u8, f64, f64); 4] {
    [
        (1, t[3] - TAU, t[0]),
        (3, t[0], t[1]),
        (2, t[1], t[2]),
        (3, t[2], t[3]),
    ]
}

/// A feasible design that is also well conditioned for finite differences:
/// every stage spans at least 0.05 rad, and the rigid rod of stage 3 stays
/// clear of the vertical (|l1 sin θ / L| < 0.99) 0.05 rad beyond stage 3.
pub fn well_conditioned(p: &Params) -> bool {
    let t = crit(p);
    if !(t[0] > 0.05 && t[1] - t[0] > 0.05 && PI - t[1] > 0.05) {
        return false;
    }
    let l = big_l(p);
    for (s, a, b) in stage_ranges(t) {
        if s != 3 {
            continue;
        }
        for i in 0..=100 {
            let th = a - 0.05 + (b - a + 0.1) * i as f64 / 100.0;
            if (p.l1 * th.sin() / l).abs() >= 0.99 {
                return false;
            }
        }
    }
    true
}

/// `n` random designs accepted by `Params::validate(true)` (and well
/// conditioned, see [`well_conditioned`]).
pub fn random_feasible(r: &mut StdRng, n: usize) -> Vec<Params> {
    let mut out = Vec::with_capacity(n);
    let mut tries = 0;
    while out.len() < n {
        tries += 1;
        assert!(
            tries < 1000 * n,
            "random design generator accepts too few designs"
        );
        let p = random_params(r);
        if p.validate(true).is_ok() && well_conditioned(&p) {
            out.push(p);
        }
    }
    out
}

/// Sample angles of a stage interval, both ends included.
pub fn grid(a: f64, b: f64, n: usize) -> impl Iterator<Item = f64> {
    (0..=n).map(move |i| a + (b - a) * i as f64 / n as f64)
}

/// Richardson-extrapolated central first difference: steps h, h/2, h/4,
/// h/8, full Neville table (truncation error O(h^8)).
pub fn d1<F: Fn(f64) -> f64>(f: F, x: f64, h: f64) -> f64 {
    let mut t = [[0.0f64; 4]; 4];
    for i in 0..4 {
        let hi = h / (1u32 << i) as f64;
        t[i][0] = (f(x + hi) - f(x - hi)) / (2.0 * hi);
        let mut fac = 1.0;
        for j in 1..=i {
            fac *= 4.0;
            t[i][j] = (fac * t[i][j - 1] - t[i - 1][j - 1]) / (fac - 1.0);
        }
    }
    t[3][3]
}

/// Richardson-extrapolated central second difference (O(h^8)).
pub fn d2<F: Fn(f64) -> f64>(f: F, x: f64, h: f64) -> f64 {
    let f0 = f(x);
    let mut t = [[0.0f64; 4]; 4];
    for i in 0..4 {
        let hi = h / (1u32 << i) as f64;
        t[i][0] = (f(x + hi) - 2.0 * f0 + f(x - hi)) / (hi * hi);
        let mut fac = 1.0;
        for j in 1..=i {
            fac *= 4.0;
            t[i][j] = (fac * t[i][j - 1] - t[i - 1][j - 1]) / (fac - 1.0);
        }
    }
    t[3][3]
}

/// Positions of every body of the docs/model.md §4 table in `stage`, built
/// directly from θ: stages 1–2 hold D at the stop, stage 3 keeps |AD| = L
/// (D on the X axis right of A).
#[derive(Clone, Copy, Debug)]
pub struct Bodies {
    pub a: [f64; 2],
    pub g1: [f64; 2],
    pub g2: [f64; 2],
    pub gs: [f64; 2],
    pub g3: [f64; 2],
    pub d: [f64; 2],
    /// Rod angle: unit vector A→D = (cos φ, −sin φ).
    pub phi: f64,
    /// Cylinder length.
    pub x: f64,
}

pub fn bodies(p: &Params, stage: u8, theta: f64) -> Bodies {
    let a = [p.l1 * theta.cos(), p.l1 * theta.sin()];
    let (xd, r) = match stage {
        1 | 2 => {
            let c = p.l1 + if stage == 1 { p.d } else { p.e };
            (c, ((c - a[0]).powi(2) + a[1] * a[1]).sqrt())
        }
        _ => {
            let l = big_l(p);
            (a[0] + (l * l - a[1] * a[1]).sqrt(), l)
        }
    };
    let u = [(xd - a[0]) / r, -a[1] / r];
    let x = r - p.l2 - p.l3;
    let at = |s: f64| [a[0] + s * u[0], a[1] + s * u[1]];
    Bodies {
        a,
        g1: [0.5 * a[0], 0.5 * a[1]],
        g2: at(0.5 * p.l2),
        gs: at(p.l2 + 0.5 * x),
        g3: [xd - 0.5 * p.l3 * u[0], -0.5 * p.l3 * u[1]],
        d: [xd, 0.0],
        phi: (-u[1]).atan2(u[0]),
        x,
    }
}

/// Velocity map of a stage by finite differences of [`bodies`]: the centre
/// velocities per unit θ̇ (crank, AB, BC, CD, slider), φ', and x.
#[derive(Clone, Copy, Debug)]
pub struct FdMap {
    pub g1: [f64; 2],
    pub g2: [f64; 2],
    pub gs: [f64; 2],
    pub g3: [f64; 2],
    pub d: [f64; 2],
    pub phi_p: f64,
    pub x: f64,
}

pub fn fd_map(p: &Params, stage: u8, theta: f64) -> FdMap {
    let h = 1e-2;
    let v = |sel: fn(&Bodies) -> [f64; 2]| {
        [
            d1(|t| sel(&bodies(p, stage, t))[0], theta, h),
            d1(|t| sel(&bodies(p, stage, t))[1], theta, h),
        ]
    };
    FdMap {
        g1: v(|b| b.g1),
        g2: v(|b| b.g2),
        gs: v(|b| b.gs),
        g3: v(|b| b.g3),
        d: v(|b| b.d),
        phi_p: d1(|t| bodies(p, stage, t).phi, theta, h),
        x: bodies(p, stage, theta).x,
    }
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// J_bᵀ 𝕄 J_a of two finite-difference velocity maps at one angle (the
/// reduced mass when a = b), with rotor inertia `jm` on gear ratio gr.
pub fn fd_mass_product(p: &Params, jm: f64, a: &FdMap, b: &FdMap) -> f64 {
    let i_crank = p.m1 * p.l1 * p.l1 / 12.0;
    let i_rod = p.m2 * p.l2 * p.l2 / 12.0 + p.m3 * p.l3 * p.l3 / 12.0 + p.ms * a.x * b.x / 12.0;
    p.m1 * dot(a.g1, b.g1)
        + i_crank
        + jm * p.gr * p.gr
        + p.m2 * dot(a.g2, b.g2)
        + p.ms * dot(a.gs, b.gs)
        + p.m3 * dot(a.g3, b.g3)
        + i_rod * a.phi_p * b.phi_p
        + p.m4 * dot(a.d, b.d)
}

/// The energy route to M̂: kinetic energy T of every body at crank speed
/// `omega` from finite-difference velocities, M̂ = 2T/θ̇².
pub fn energy_reduced_mass(p: &Params, jm: f64, stage: u8, theta: f64) -> f64 {
    let omega = 7.3;
    let m = fd_map(p, stage, theta);
    let v = |g: [f64; 2]| [g[0] * omega, g[1] * omega];
    let w_rod = m.phi_p * omega;
    let t = 0.5 * p.m1 * dot(v(m.g1), v(m.g1))
        + 0.5 * (p.m1 * p.l1 * p.l1 / 12.0) * omega * omega
        + 0.5 * jm * (p.gr * omega).powi(2)
        + 0.5 * p.m2 * dot(v(m.g2), v(m.g2))
        + 0.5 * (p.m2 * p.l2 * p.l2 / 12.0) * w_rod * w_rod
        + 0.5 * p.ms * dot(v(m.gs), v(m.gs))
        + 0.5 * (p.ms * m.x * m.x / 12.0) * w_rod * w_rod
        + 0.5 * p.m3 * dot(v(m.g3), v(m.g3))
        + 0.5 * (p.m3 * p.l3 * p.l3 / 12.0) * w_rod * w_rod
        + 0.5 * p.m4 * dot(v(m.d), v(m.d));
    2.0 * t / (omega * omega)
}

/// Potential energy from the body heights (gravity along −Y) plus the
/// cylinder model's V_k (docs/model.md §4), `cyl` = 0 pneumatic, 1 the
/// paper's spring law (eq. 39), 2 Hooke.
pub fn potential_from_bodies(p: &Params, cyl: u8, stage: u8, theta: f64) -> f64 {
    let b = bodies(p, stage, theta);
    let grav = p.g * (p.m1 * b.g1[1] + p.m2 * b.g2[1] + p.ms * b.gs[1] + p.m3 * b.g3[1]);
    let (x, ls, k) = (b.x, p.ls, p.k);
    let vk = match (cyl, stage) {
        (0, _) | (_, 3) => 0.0,
        (1, 1) => 0.5 * k * (ls * ls - x * x),
        (1, _) => 0.5 * k * (x * x - ls * ls),
        // the pressure cylinder: p·A |x − ls|, A = π bore²/4
        (3, 1) => p.pc * std::f64::consts::PI * p.bore * p.bore / 4.0 * (ls - x),
        (3, _) => p.pc * std::f64::consts::PI * p.bore * p.bore / 4.0 * (x - ls),
        _ => 0.5 * k * (x - ls) * (x - ls),
    };
    grav + vk
}

/// |a − b| ≤ tol · scale, with a readable panic.
#[track_caller]
pub fn assert_close(what: &str, a: f64, b: f64, tol: f64, scale: f64) {
    let err = (a - b).abs();
    assert!(
        err <= tol * scale,
        "{what}: {a:e} vs {b:e}, |diff| = {err:e} > {tol:e} * {scale:e} (rel {:e})",
        err / scale
    );
}

/// Everything the stepper emits, in order.
#[allow(clippy::large_enum_variant)] // a test recorder: simplicity over size
#[derive(Clone, Debug)]
pub enum Node {
    Sample(Point),
    Event(Point, Event, Point),
}

#[derive(Default)]
pub struct Rec(pub Vec<Node>);

impl Sink for Rec {
    fn sample(&mut self, pt: &Point) {
        self.0.push(Node::Sample(*pt));
    }
    fn event(&mut self, before: &Point, ev: &Event, after: &Point) {
        self.0.push(Node::Event(*before, *ev, *after));
    }
}

pub fn record(model: &Model, drive: Drive, opts: &RunOptions) -> Vec<Node> {
    let mut rec = Rec::default();
    Stepper::new(model, drive, opts.impact)
        .run(opts, &mut rec)
        .unwrap();
    rec.0
}

pub fn events(nodes: &[Node]) -> Vec<(Point, Event, Point)> {
    nodes
        .iter()
        .filter_map(|n| match n {
            Node::Event(b, e, a) => Some((*b, *e, *a)),
            _ => None,
        })
        .collect()
}

/// Columns of every field (in the order of FIELDS) for a list of designs.
pub fn columns(designs: &[Params]) -> Vec<Vec<f64>> {
    (0..FIELDS.len())
        .map(|f| designs.iter().map(|p| p.to_array()[f]).collect())
        .collect()
}

/// A batch over the default params whose every field comes from `cols`
/// (as [`columns`] gives them).
pub fn designs_over(cols: &[Vec<f64>]) -> Designs<'_> {
    Designs {
        base: Params::default(),
        columns: cols
            .iter()
            .enumerate()
            .map(|(i, c)| (i, c.as_slice()))
            .collect(),
        len: cols[0].len(),
    }
}
