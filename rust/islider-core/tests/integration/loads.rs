//! The loads (docs/model.md §10) obey Newton–Euler: for each body and for
//! the whole mechanism, at every node of a run (grid samples and both
//! sides of every stage change), under every drive, every cylinder model,
//! both impact laws and both mechanisms, the forces the core reports and the
//! accelerations of the bodies balance to 1e-9 of the largest force. The
//! accelerations here come from our own loop closure, differentiated
//! exactly (second-order jets in θ), not from the crate's kinematics; the
//! crank's moment balance is checked against the drive torque τa the run
//! reports. A static case (ω = 0) is checked against the equilibrium worked
//! by hand.

use crate::common::*;
use islider_core::model::loads::Loads;
use islider_core::solver::state::ix;
use islider_core::{Cylinder, Drive, Impact, Mechanism, Model, Params, PmControl, RunOptions};
use std::ops::{Add, Div, Mul, Neg, Sub};

/// A value with its first and second derivative in θ.
#[derive(Clone, Copy, Debug)]
struct J {
    v: f64,
    d: f64,
    dd: f64,
}

fn k(v: f64) -> J {
    J { v, d: 0.0, dd: 0.0 }
}

impl Add for J {
    type Output = J;
    fn add(self, o: J) -> J {
        J {
            v: self.v + o.v,
            d: self.d + o.d,
            dd: self.dd + o.dd,
        }
    }
}
impl Sub for J {
    type Output = J;
    fn sub(self, o: J) -> J {
        J {
            v: self.v - o.v,
            d: self.d - o.d,
            dd: self.dd - o.dd,
        }
    }
}
impl Neg for J {
    type Output = J;
    fn neg(self) -> J {
        J {
            v: -self.v,
            d: -self.d,
            dd: -self.dd,
        }
    }
}
impl Mul for J {
    type Output = J;
    fn mul(self, o: J) -> J {
        J {
            v: self.v * o.v,
            d: self.d * o.v + self.v * o.d,
            dd: self.dd * o.v + 2.0 * self.d * o.d + self.v * o.dd,
        }
    }
}
impl Div for J {
    type Output = J;
    fn div(self, o: J) -> J {
        let inv = J {
            v: 1.0 / o.v,
            d: -o.d / (o.v * o.v),
            dd: 2.0 * o.d * o.d / (o.v * o.v * o.v) - o.dd / (o.v * o.v),
        };
        self * inv
    }
}
impl J {
    fn sqrt(self) -> J {
        let s = self.v.sqrt();
        J {
            v: s,
            d: self.d / (2.0 * s),
            dd: self.dd / (2.0 * s) - self.d * self.d / (4.0 * s * s * s),
        }
    }
    /// Time derivatives along θ(t): (q̇, q̈) at θ̇ = w, θ̈ = a.
    fn rate(self, w: f64, a: f64) -> (f64, f64) {
        (self.d * w, self.d * a + self.dd * w * w)
    }
}

type P = [J; 2];

fn lin(a: P, s: J, u: P) -> P {
    [a[0] + s * u[0], a[1] + s * u[1]]
}

/// Every body's centre, the joints, the rod axis and angle, as jets in θ,
/// from the loop closure of docs/model.md §2 (D held at a stop, or |AD| = L).
struct Geo {
    a: P,
    b: P,
    c: P,
    d: P,
    g1: P,
    g2: P,
    gs: P,
    g3: P,
    u: P,
    /// Rod angle φ (clockwise from +x): its value is not used, its
    /// derivatives are.
    phi: J,
    x: J,
}

fn geo(p: &Params, stage: u8, theta: f64) -> Geo {
    let th = J {
        v: theta,
        d: 1.0,
        dd: 0.0,
    };
    let (s, c) = theta.sin_cos();
    let sin = J {
        v: s,
        d: th.d * c,
        dd: -s,
    };
    let cos = J {
        v: c,
        d: -s,
        dd: -c,
    };
    let l1 = k(p.l1);
    let a = [l1 * cos, l1 * sin];
    let big_l = p.l2 + p.l3 + p.ls;
    let (xd, r) = match stage {
        1 | 2 => {
            let cs = k(p.l1 + if stage == 1 { p.d } else { p.e });
            let dx = cs - a[0];
            (cs, (dx * dx + a[1] * a[1]).sqrt())
        }
        _ => (a[0] + (k(big_l * big_l) - a[1] * a[1]).sqrt(), k(big_l)),
    };
    let u = [(xd - a[0]) / r, -a[1] / r];
    let x = r - k(p.l2 + p.l3);
    let d = [xd, k(0.0)];
    let half = k(0.5);
    // u = (cos φ, −sin φ): φ' = cos φ (sin φ)' − sin φ (cos φ)', likewise φ''
    let (cp, sp) = (u[0], -u[1]);
    let phi = J {
        v: sp.v.atan2(cp.v),
        d: cp.v * sp.d - sp.v * cp.d,
        dd: cp.v * sp.dd - sp.v * cp.dd,
    };
    Geo {
        a,
        b: lin(a, k(p.l2), u),
        c: lin(a, k(p.l2) + x, u),
        d,
        g1: [half * a[0], half * a[1]],
        g2: lin(a, k(0.5 * p.l2), u),
        gs: lin(a, k(p.l2) + half * x, u),
        g3: lin(d, k(-0.5 * p.l3), u),
        u,
        phi,
        x,
    }
}

fn val(q: P) -> [f64; 2] {
    [q[0].v, q[1].v]
}
fn acc(q: P, w: f64, a: f64) -> [f64; 2] {
    [q[0].rate(w, a).1, q[1].rate(w, a).1]
}
fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}
fn cross(r: [f64; 2], f: [f64; 2]) -> f64 {
    r[0] * f[1] - r[1] * f[0]
}
fn neg(f: [f64; 2]) -> [f64; 2] {
    [-f[0], -f[1]]
}
fn norm(f: [f64; 2]) -> f64 {
    f[0].hypot(f[1])
}

/// The largest residual of every Newton–Euler equation at one node, over
/// the largest force (moments over the largest force times the
/// mechanism's length).
#[allow(clippy::too_many_arguments)]
fn residual(
    p: &Params,
    jm: f64,
    stage: u8,
    theta: f64,
    w: f64,
    a: f64,
    torque: f64,
    ld: &Loads,
    cyl: Cylinder,
) -> f64 {
    let g = geo(p, stage, theta);
    let grav = |m: f64| [0.0, -m * p.g];
    let (phi_d, phi_dd) = g.phi.rate(w, a);
    // counter-clockwise rates of the rods (φ is clockwise)
    let (wr, ar) = (-phi_d, -phi_dd);
    let x = g.x.v;
    let (x_d, _) = g.x.rate(w, a);
    let u = val(g.u);
    let nu = [-u[1], u[0]]; // u turned 90° counter-clockwise
    let side = [ld.f_cyl_side * nu[0], ld.f_cyl_side * nu[1]];
    let along = match stage {
        1 => ld.f_friction - ld.f_stop,
        2 => ld.f_friction + ld.f_stop,
        _ => ld.f_friction,
    };
    let contact = [along, ld.f_guide];
    let (i1, i2, i3) = (
        p.m1 * p.l1 * p.l1 / 12.0 + jm * p.gr * p.gr,
        p.m2 * p.l2 * p.l2 / 12.0,
        p.m3 * p.l3 * p.l3 / 12.0,
    );
    let is = p.ms * x * x / 12.0;
    // d/dt of the cylinder's angular momentum about its centre
    let hs = is * ar + p.ms * x * x_d / 6.0 * wr;
    let (a1, a2, as_, a3, ad) = (
        acc(g.g1, w, a),
        acc(g.g2, w, a),
        acc(g.gs, w, a),
        acc(g.g3, w, a),
        acc(g.d, w, a),
    );
    let (pa, pb, pc, pd) = (val(g.a), val(g.b), val(g.c), val(g.d));
    let (p1, p2, ps, p3) = (val(g.g1), val(g.g2), val(g.gs), val(g.g3));
    let mut f = Vec::new(); // force residuals
    let mut m = Vec::new(); // moment residuals
    let sum = |fs: &[[f64; 2]]| {
        fs.iter()
            .fold([0.0, 0.0], |s, v| [s[0] + v[0], s[1] + v[1]])
    };
    let inertia = |mass: f64, acc: [f64; 2]| [-mass * acc[0], -mass * acc[1]];
    // crank, about O; the drive torque τa acts on crank and rotor
    f.push(sum(&[ld.f_o, neg(ld.f_a), grav(p.m1), inertia(p.m1, a1)]));
    m.push(
        torque + cross(pa, neg(ld.f_a)) + cross(p1, grav(p.m1))
            - i1 * a
            - cross(p1, [p.m1 * a1[0], p.m1 * a1[1]]),
    );
    // rod AB, about its centre
    f.push(sum(&[
        ld.f_a,
        neg(ld.f_b),
        neg(side),
        grav(p.m2),
        inertia(p.m2, a2),
    ]));
    m.push(
        cross(sub(pa, p2), ld.f_a)
            + cross(sub(pb, p2), neg(ld.f_b))
            + cross(sub(ps, p2), neg(side))
            - ld.m_cyl
            - i2 * ar,
    );
    // the cylinder: translation, rotation about G_s, and its axial balance
    f.push(sum(&[ld.f_b, ld.f_c, grav(p.ms), inertia(p.ms, as_)]));
    m.push(cross(sub(pb, ps), ld.f_b) + cross(sub(pc, ps), ld.f_c) - hs);
    let stretch = 0.5 * ((ld.f_c[0] - ld.f_b[0]) * u[0] + (ld.f_c[1] - ld.f_b[1]) * u[1])
        + ld.f_cyl
        + p.ms * x / 12.0 * phi_d * phi_d;
    f.push([stretch, 0.0]);
    // rod CD, about its centre
    f.push(sum(&[
        neg(ld.f_c),
        side,
        neg(ld.f_d),
        grav(p.m3),
        inertia(p.m3, a3),
    ]));
    m.push(
        cross(sub(pc, p3), neg(ld.f_c))
            + cross(sub(ps, p3), side)
            + cross(sub(pd, p3), neg(ld.f_d))
            + ld.m_cyl
            - i3 * ar,
    );
    // the slider
    f.push(sum(&[ld.f_d, contact, grav(p.m4), inertia(p.m4, ad)]));
    // the whole mechanism, about O: only the ground, the guide, the stop,
    // gravity and the drive act on it
    let bodies = [
        (p.m1, p1, a1),
        (p.m2, p2, a2),
        (p.ms, ps, as_),
        (p.m3, p3, a3),
        (p.m4, pd, ad),
    ];
    let mut tot = sum(&[ld.f_o, contact]);
    let mut mom = torque + cross(pd, contact) - i1 * a - (i2 + i3) * ar - hs;
    for (mass, at, ac) in bodies {
        tot = sum(&[tot, grav(mass), inertia(mass, ac)]);
        mom += cross(at, grav(mass)) - cross(at, [mass * ac[0], mass * ac[1]]);
    }
    f.push(tot);
    m.push(mom);
    // the crank's moment balance the core solved for is the drive's torque
    m.push(ld.torque - torque);
    // the stage's constraints: the free slide has no stop force; a held
    // slider has no friction and the cylinder follows its force law
    let law = match (cyl, stage) {
        (_, 3) => ld.f_cyl,
        (Cylinder::Pneumatic, _) => 0.0,
        (Cylinder::Spring, 1) => p.k * x,
        (Cylinder::Spring, _) => -p.k * x,
        (Cylinder::Hooke, _) => -p.k * (x - p.ls),
        (Cylinder::Pressure, 1) => p.pc * std::f64::consts::PI * p.bore * p.bore / 4.0,
        (Cylinder::Pressure, _) => -p.pc * std::f64::consts::PI * p.bore * p.bore / 4.0,
    };
    // and the friction is the model's, −μ m4 g tanh(ẋ_D / v_ε) (docs/model.md §4)
    let xd_dot = g.d[0].rate(w, a).0;
    let fric = -p.mu * p.m4 * p.g * (xd_dot / islider_core::model::dynamics::V_EPS).tanh();
    f.push([
        ld.f_cyl - law,
        if stage == 3 { ld.f_stop } else { ld.f_friction },
    ]);
    f.push([ld.f_friction - fric, 0.0]);
    let fmax = [
        norm(ld.f_o),
        norm(ld.f_a),
        norm(ld.f_b),
        norm(ld.f_c),
        norm(ld.f_d),
        ld.f_cyl.abs(),
        ld.f_cyl_side.abs(),
        ld.f_guide.abs(),
        ld.f_stop.abs(),
        ld.f_friction.abs(),
    ]
    .into_iter()
    .fold(0.0, f64::max);
    let len = p.l1 + p.l2 + p.l3 + x;
    let rf = f.iter().map(|v| norm(*v)).fold(0.0, f64::max);
    let rm = m.iter().map(|v| v.abs()).fold(0.0, f64::max) / len;
    rf.max(rm) / fmax
}

fn drives() -> Vec<(&'static str, Drive)> {
    vec![
        (
            "constant speed",
            Drive::ConstantSpeed {
                omega: 25.0,
                kt: 0.678,
                bm: 0.226,
            },
        ),
        ("dc", Drive::default()),
        (
            "pm iq",
            Drive::PmServo {
                kt: 0.678,
                bm: 0.226,
                jm: 0.0565,
                control: PmControl::Current { iq: 30.0 },
            },
        ),
        (
            "pm pi",
            Drive::PmServo {
                kt: 0.678,
                bm: 0.226,
                jm: 0.0565,
                control: PmControl::Speed {
                    speed_ref: 40.0,
                    kp: 2.0,
                    ki: 20.0,
                    iq_max: 40.0,
                },
            },
        ),
    ]
}

const CYLINDERS: [Cylinder; 4] = [
    Cylinder::Pneumatic,
    Cylinder::Spring,
    Cylinder::Hooke,
    Cylinder::Pressure,
];

/// Newton–Euler at every node of one run; returns the nodes seen per stage.
fn check_run(p: &Params, drive: Drive, opts: &RunOptions, what: &str) -> [usize; 3] {
    let model = Model::new(p, drive.jm(), opts.cylinder, opts.mechanism).unwrap();
    let mut seen = [0; 3];
    let mut worst = (0.0, 0.0);
    let mut check = |pt: &islider_core::Point| {
        let ld = pt.loads(&model);
        let jm = if drive.is_constant_speed() {
            0.0
        } else {
            drive.jm()
        };
        let r = residual(
            p,
            jm,
            pt.stage,
            pt.y[ix::THETA],
            pt.y[ix::OMEGA],
            pt.aux.alpha,
            pt.aux.torque,
            &ld,
            opts.cylinder,
        );
        if r > worst.0 {
            worst = (r, pt.t);
        }
        seen[pt.stage as usize - 1] += 1;
    };
    for node in record(&model, drive, opts) {
        match node {
            Node::Sample(pt) => check(&pt),
            Node::Event(b, _, a) => {
                check(&b);
                check(&a);
            }
        }
    }
    assert!(
        worst.0 <= 1e-9,
        "{what}: Newton–Euler residual {:e} of the largest force at t = {}",
        worst.0,
        worst.1
    );
    seen
}

/// The check can fail: a node's loads with any one force moved by 1e-7 of
/// the largest force leave a residual far above the tolerance.
#[test]
fn the_newton_euler_residual_sees_any_one_force_moved() {
    let p = Params {
        k: 300.0,
        ..Params::default()
    };
    let drive = Drive::default();
    let opts = RunOptions {
        t_end: 0.3,
        dt: 2e-4,
        cylinder: Cylinder::Hooke,
        ..Default::default()
    };
    let model = Model::new(&p, drive.jm(), opts.cylinder, opts.mechanism).unwrap();
    let mut tried = [0; 3];
    for node in record(&model, drive, &opts).iter().step_by(97) {
        let Node::Sample(pt) = node else { continue };
        let ld = pt.loads(&model);
        let (th, w, a, tq) = (
            pt.y[ix::THETA],
            pt.y[ix::OMEGA],
            pt.aux.alpha,
            pt.aux.torque,
        );
        let r0 = residual(&p, drive.jm(), pt.stage, th, w, a, tq, &ld, opts.cylinder);
        assert!(r0 <= 1e-9, "unperturbed residual {r0:e}");
        let big = [
            ld.f_o[0], ld.f_o[1], ld.f_a[0], ld.f_a[1], ld.f_d[0], ld.f_d[1],
        ]
        .into_iter()
        .map(f64::abs)
        .fold(ld.f_guide.abs(), f64::max);
        let dv = 1e-7 * big;
        let moves: [fn(&mut Loads, f64); 16] = [
            |l, d| l.f_o[0] += d,
            |l, d| l.f_o[1] += d,
            |l, d| l.f_a[0] += d,
            |l, d| l.f_a[1] += d,
            |l, d| l.f_b[0] += d,
            |l, d| l.f_b[1] += d,
            |l, d| l.f_c[0] += d,
            |l, d| l.f_c[1] += d,
            |l, d| l.f_d[0] += d,
            |l, d| l.f_d[1] += d,
            |l, d| l.f_cyl += d,
            |l, d| l.f_cyl_side += d,
            |l, d| l.m_cyl += d * 0.1,
            |l, d| l.f_guide += d,
            |l, d| {
                if l.f_stop != 0.0 {
                    l.f_stop += d
                } else {
                    l.f_friction += d
                }
            },
            |l, d| l.torque += d * 0.1,
        ];
        for (i, mv) in moves.iter().enumerate() {
            let mut bad = ld;
            mv(&mut bad, dv);
            let r = residual(&p, drive.jm(), pt.stage, th, w, a, tq, &bad, opts.cylinder);
            assert!(
                r > 1e-8,
                "stage {} move {i}: residual {r:e} does not see it",
                pt.stage
            );
        }
        tried[pt.stage as usize - 1] += 1;
    }
    assert!(tried.iter().all(|&n| n > 0), "stages tried {tried:?}");
}

/// Every drive, cylinder model and impact law, the paper's design, every
/// stage visited, each side of every impact included.
#[test]
fn loads_satisfy_newton_euler_at_every_node() {
    let p = Params::default();
    for (name, drive) in drives() {
        for cyl in CYLINDERS {
            for impact in [Impact::Plastic, Impact::Continuous] {
                let opts = RunOptions {
                    t_end: 0.4,
                    dt: 2e-4,
                    cylinder: cyl,
                    impact,
                    ..Default::default()
                };
                let what = format!("{name} {cyl:?} {impact:?}");
                let seen = check_run(&p, drive, &opts, &what);
                assert!(
                    seen.iter().all(|&n| n > 10),
                    "{what}: nodes per stage {seen:?}"
                );
            }
        }
    }
}

/// The conventional mechanism (stage 3 everywhere) and random designs
/// (masses, lengths, gravity, friction and gear ratio all varied).
#[test]
fn loads_satisfy_newton_euler_on_random_designs_and_the_conventional_mechanism() {
    let drive = Drive::default();
    let opts = RunOptions {
        t_end: 0.3,
        dt: 2e-4,
        mechanism: Mechanism::Conventional,
        ..Default::default()
    };
    let seen = check_run(&Params::default(), drive, &opts, "conventional");
    assert!(seen[2] > 1000 && seen[0] == 0 && seen[1] == 0);
    let mut r = rng(28);
    for (i, p) in random_feasible(&mut r, 12).iter().enumerate() {
        let cyl = CYLINDERS[i % 4];
        let (name, drive) = drives()[i % 4];
        let opts = RunOptions {
            t_end: 0.25,
            dt: 1e-4,
            cylinder: cyl,
            ..Default::default()
        };
        check_run(
            p,
            drive,
            &opts,
            &format!("random design {i} {name} {cyl:?}"),
        );
    }
}

/// ω = 0 (constant speed, θ held): the loads are the static equilibrium,
/// worked by hand for the rods lying on the X axis, the slider at the right
/// stop (θ = 0, the cylinder compressed) or the left one (θ = π, stretched),
/// with a Hooke cylinder: each weight shared by moments about A, the axial
/// force k (ls − x) carried straight through to the stop.
#[test]
fn static_loads_match_the_equilibrium_worked_by_hand() {
    let p = Params {
        k: 800.0,
        ..Params::default()
    };
    let g = p.g;
    for (stage, theta) in [(1u8, 0.0), (2u8, std::f64::consts::PI)] {
        let model = Model::new(&p, 0.0, Cylinder::Hooke, Mechanism::Intermittent).unwrap();
        let (st, ct) = islider_core::simd::maths::sin_cos(theta);
        let kin = model.kin(stage, st, ct);
        let ld = model.loads(stage, theta, &kin, 0.0, 0.0, 0.0);
        // the rods from A = (l1 cos θ, 0) to D = (l1 + d or e, 0)
        let ax = p.l1 * ct;
        let r = p.l1 + if stage == 1 { p.d } else { p.e } - ax;
        let x = r - p.l2 - p.l3;
        let f = -p.k * (x - p.ls); // + pushes B and C apart
                                   // moments about A of the rods' weights, carried at D and at A
        let w_rods = g * (p.m2 * p.l2 / 2.0 + p.ms * (p.l2 + x / 2.0) + p.m3 * (r - p.l3 / 2.0));
        let guide = p.m4 * g + w_rods / r;
        // CD across the axis: C takes half the cylinder, D its share w_rods/r
        let side = p.m3 * g + p.ms * g / 2.0 - w_rods / r;
        let moment = x / 2.0 * (p.ms * g / 2.0) - (x / 2.0 + p.l3) * w_rods / r
            + (x / 2.0 + p.l3 / 2.0) * p.m3 * g;
        let fa = [f, p.ms * g / 2.0 + side + p.m2 * g];
        let fo = [f, fa[1] + p.m1 * g];
        let torque = p.m1 * g * p.l1 / 2.0 * ct + ax * fa[1];
        let stop = if stage == 1 { f } else { -f };
        let cases = [
            ("f_cyl", ld.f_cyl, f),
            ("f_stop", ld.f_stop, stop),
            ("f_guide", ld.f_guide, guide),
            ("f_friction", ld.f_friction, 0.0),
            ("f_cyl_side", ld.f_cyl_side, side),
            ("m_cyl", ld.m_cyl, moment),
            ("f_D x", ld.f_d[0], f),
            ("f_D y", ld.f_d[1], p.m4 * g - guide),
            ("f_B x", ld.f_b[0], f),
            ("f_B y", ld.f_b[1], p.ms * g / 2.0),
            ("f_C x", ld.f_c[0], -f),
            ("f_C y", ld.f_c[1], p.ms * g / 2.0),
            ("f_A x", ld.f_a[0], fa[0]),
            ("f_A y", ld.f_a[1], fa[1]),
            ("f_O x", ld.f_o[0], fo[0]),
            ("f_O y", ld.f_o[1], fo[1]),
            ("torque", ld.torque, torque),
        ];
        assert!(stop > 1.0, "the case must load the stop: {stop}");
        for (what, got, want) in cases {
            assert_close(&format!("stage {stage} {what}"), got, want, 1e-12, 50.0);
        }
        // and the inverse-dynamics torque at ω = 0 is V'
        let red = model.reduced(stage, st, ct);
        assert_close(
            &format!("stage {stage} V'"),
            ld.torque,
            red.v_p,
            1e-12,
            10.0,
        );
    }
}

/// The load metrics' list names metrics of the table, and without the run
/// option `loads` they are NaN while with it they are numbers (a dwell at
/// each stop in the paper's run).
#[test]
fn load_metrics_are_nan_unless_asked_for() {
    use islider_core::metrics::loads::LOAD_METRICS;
    use islider_core::metrics::table::column_index;
    let model = Model::new(
        &Params::default(),
        0.0565,
        Cylinder::Pneumatic,
        Mechanism::Intermittent,
    )
    .unwrap();
    for loads in [false, true] {
        let opts = RunOptions {
            t_end: 1.0,
            loads,
            ..Default::default()
        };
        let m = islider_core::run::simulate::simulate_metrics(&model, &Drive::default(), &opts)
            .unwrap()
            .to_array();
        for name in LOAD_METRICS {
            let j = column_index(name).unwrap_or_else(|| panic!("{name} is not a metric"));
            assert_eq!(
                m[j].is_finite(),
                loads,
                "{name} with loads={loads}: {}",
                m[j]
            );
        }
    }
}
