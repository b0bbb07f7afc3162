//! Fixed-step RK4 on eq. (43) that locates every stage change
//! (MODEL.md section 6).
//!
//! The state is y = [θ, θ̇, s, ∫τ² dt, ∫i² dt, W_motor, W_damping, W_friction],
//! s being the drive's own state (DC armature current ia, or the PI
//! integral of the servo's speed loop). The energy ledger and the RMS
//! integrals ride in the same RK4 as the motion, so they are as accurate.
//!
//! Each step of the fixed grid t_k = k dt is integrated with the current
//! stage's right-hand side (every stage's formulas extend smoothly past its
//! bounds). If θ left the current segment of the revolution, the crossing
//! is located on the step's own cubic Hermite interpolant in θ, the partial
//! step is redone with RK4 (and refined by Newton on that RK4 map until θ
//! lands on θb to rounding), θ is snapped to θb, the impact law is applied,
//! and the rest of the step is integrated in the new stage.

use crate::drives::Drive;
use crate::dynamics::{friction, reduced, Consts, Cylinder, Model, ReducedT};
use crate::lanes::{sin_cos, Real};
use crate::error::{Error, Result, Rule};
use crate::kinematics::{Mechanism, Stage};
use crate::params::{check_finite, check_positive};
use std::f64::consts::TAU;

/// Length of the integrated state.
pub const NY: usize = 8;
/// State vector.
pub type State = [f64; NY];

/// Index of each state component.
pub mod ix {
    pub const THETA: usize = 0;
    pub const OMEGA: usize = 1;
    pub const DRIVE: usize = 2;
    pub const TORQUE2: usize = 3;
    pub const CURRENT2: usize = 4;
    pub const W_MOTOR: usize = 5;
    pub const W_DAMPING: usize = 6;
    pub const W_FRICTION: usize = 7;
    /// The leading components the metrics need (θ, θ̇, s, ∫τ², ∫i²): a batch
    /// carries only these; each component's RK4 update is its own, so the
    /// values are the same as in the full state.
    pub const METRIC_STATE: usize = 5;
}

/// The velocity map applied at a stage change.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Impact {
    /// Perfectly inelastic impact of the 1-DOF system (never adds energy).
    Plastic,
    /// θ̇⁺ = θ̇⁻: what a naive switch of equations does.
    Continuous,
}

/// Run options.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// End time [s].
    pub t_end: f64,
    /// Fixed RK4 step [s].
    pub dt: f64,
    pub impact: Impact,
    /// Initial crank angle [rad].
    pub theta0: f64,
    /// Initial crank speed [rad/s] (ignored at constant speed).
    pub omega0: f64,
    /// Locate each stage change (true, the default). false switches the
    /// stage at the end of the step that crossed it, without landing on θb:
    /// only for showing what that costs (RK4 falls to first order).
    pub locate_events: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            t_end: 1.0,
            dt: 1e-4,
            impact: Impact::Plastic,
            theta0: 0.0,
            omega0: 0.0,
            locate_events: true,
        }
    }
}

/// Most stage changes located inside one step before the run is declared
/// Zeno-like and stopped.
pub const MAX_EVENTS_PER_STEP: usize = 16;
/// Most steps in one run (guards memory and time against absurd t_end/dt).
pub const MAX_STEPS: f64 = 2.0e9;
/// Most grid steps of a run that keeps its full time series (~4 GB).
pub const MAX_SERIES: usize = 20_000_000;

impl Options {
    pub fn validate(&self) -> Result<()> {
        check_positive("t_end", self.t_end)?;
        check_positive("dt", self.dt)?;
        check_finite("theta0", self.theta0)?;
        check_finite("omega0", self.omega0)?;
        if self.t_end / self.dt > MAX_STEPS {
            return Err(Error::new(
                "dt",
                Rule::BadOption,
                format!(
                    "dt={} gives {:.3e} steps for t_end={}: at most {MAX_STEPS:e}",
                    self.dt,
                    self.t_end / self.dt,
                    self.t_end
                ),
            ));
        }
        Ok(())
    }

    /// Number of steps of the grid; the last step ends exactly at t_end.
    pub fn n_steps(&self) -> usize {
        let r = self.t_end / self.dt;
        let n = r.round();
        if (r - n).abs() <= 1e-9 * r.max(1.0) {
            (n as usize).max(1)
        } else {
            r.ceil() as usize
        }
    }

    /// Grid time k (k = n_steps gives t_end exactly).
    #[inline]
    pub fn grid_time(&self, k: usize, n_steps: usize) -> f64 {
        if k >= n_steps {
            self.t_end
        } else {
            k as f64 * self.dt
        }
    }
}

/// Everything evaluated with the right-hand side at one state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AuxT<R> {
    pub red: ReducedT<R>,
    /// θ̈ [rad/s²] (0 at constant speed).
    pub alpha: R,
    /// Drive torque on the crank τa [N m].
    pub torque: R,
    /// Motor current [A].
    pub current: R,
    /// Generalized friction force on θ [N m].
    pub q_fric: R,
}
pub type Aux = AuxT<f64>;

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
        Shared { drive, cylinder, kt, bm, constant_speed: drive.is_constant_speed() }
    }
}

/// Right-hand side of the state equation (eq. 43 with the drive), lane-wise:
/// θ̈ = (τa + Q_friction − ½ M̂' θ̇² − V') / M̂, or, at constant speed, the
/// torque that keeps θ̈ = 0.
#[inline(always)]
pub fn rhs<R: Real, const M: usize>(c: &Consts<R>, sh: &Shared, stage: R, y: &[R; M]) -> ([R; NY], AuxT<R>) {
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
    (dy, AuxT { red, alpha, torque, current, q_fric })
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

/// One node of the solution: a grid time, or one side of a stage change.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point {
    pub t: f64,
    pub y: State,
    pub stage: Stage,
    pub aux: Aux,
}

/// One crossing of a critical angle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Event {
    /// Time [s] and (unwrapped) crank angle [rad] of the crossing.
    pub t: f64,
    pub theta: f64,
    pub from_stage: Stage,
    pub to_stage: Stage,
    /// θ̇ before and after the velocity map [rad/s].
    pub omega_before: f64,
    pub omega_after: f64,
    /// Mechanical energy removed by the map [J] (negative: created).
    pub energy_lost: f64,
    /// Angular impulse the constant-speed drive supplies [N m s] (0 else).
    pub impulse: f64,
    /// Crossed with θ increasing.
    pub forward: bool,
    /// A forward crossing of θ4 (entry into stage 1): a revolution starts.
    pub revolution_start: bool,
    /// A real stage change (false for the conventional mechanism's θ4 marker).
    pub stage_change: bool,
}

/// Receives the solution as it is computed.
pub trait Sink {
    /// A grid time t_k (k = 0 ..= n_steps).
    fn sample(&mut self, pt: &Point);
    /// A crossing, with the one-sided nodes before and after the map.
    fn event(&mut self, before: &Point, ev: &Event, after: &Point);
}

/// A sink that keeps nothing.
pub struct NullSink;
impl Sink for NullSink {
    fn sample(&mut self, _: &Point) {}
    fn event(&mut self, _: &Point, _: &Event, _: &Point) {}
}

/// Two sinks fed together.
impl<A: Sink, B: Sink> Sink for (A, B) {
    #[inline]
    fn sample(&mut self, pt: &Point) {
        self.0.sample(pt);
        self.1.sample(pt);
    }
    #[inline]
    fn event(&mut self, before: &Point, ev: &Event, after: &Point) {
        self.0.event(before, ev, after);
        self.1.event(before, ev, after);
    }
}

/// The segments of one revolution on the unwrapped angle: seg 0 = stage 1
/// on [θ4 − 2π, θ1], seg 1 = stage 3 on (θ1, θ2), seg 2 = stage 2 on
/// [θ2, θ3], seg 3 = stage 3 on (θ3, θ4); revolution n shifts by 2πn.
/// The conventional mechanism has one segment [θ4 − 2π, θ4].
#[derive(Clone, Copy, Debug)]
struct Segments {
    b: [f64; 5],
    stage: [Stage; 4],
    n: usize,
}

impl Segments {
    fn new(model: &Model) -> Self {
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

    /// Segment and revolution holding θ (closed bounds go to the stops).
    fn locate(&self, theta: f64) -> (usize, i64) {
        let rev = ((theta - self.b[0]) / TAU).floor();
        let local = theta - rev * TAU;
        let seg = if self.n == 1 || local <= self.b[1] {
            0
        } else if local < self.b[2] {
            1
        } else if local <= self.b[3] {
            2
        } else {
            3
        };
        (seg, rev as i64)
    }

    #[inline]
    fn bounds(&self, seg: usize, rev: i64) -> (f64, f64) {
        let shift = rev as f64 * TAU;
        (self.b[seg] + shift, self.b[seg + 1] + shift)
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
fn locate_on_hermite(thb: f64, th0: f64, w0: f64, th1: f64, w1: f64, h: f64) -> f64 {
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

/// The integrator for one design and drive.
pub struct Stepper<'a> {
    pub model: &'a Model,
    pub drive: Drive,
    pub impact: Impact,
    sh: Shared,
    segs: Segments,
    constant_speed: bool,
}

impl<'a> Stepper<'a> {
    pub fn new(model: &'a Model, drive: Drive, impact: Impact) -> Self {
        Stepper {
            model,
            drive,
            impact,
            sh: Shared::new(drive, model.cylinder),
            segs: Segments::new(model),
            constant_speed: drive.is_constant_speed(),
        }
    }

    /// Right-hand side of the state equation in `stage` (see [`rhs`]).
    #[inline(always)]
    pub fn rhs(&self, stage: Stage, y: &State) -> (State, Aux) {
        rhs(&self.model.c, &self.sh, stage as f64, y)
    }

    #[inline(always)]
    fn rk4(&self, stage: Stage, y: &State, comp: &State, k1: &State, h: f64) -> (State, State) {
        rk4(&self.model.c, &self.sh, stage as f64, y, comp, k1, h)
    }

    /// The velocity map at a crossing: (θ̇⁺, energy lost, drive impulse).
    pub fn transition(&self, from: Stage, to: Stage, thb: f64, w: f64) -> (f64, f64, f64) {
        let (st, ct) = thb.sin_cos();
        let va = self.model.velmap(&self.model.kin(from, st, ct));
        let vb = self.model.velmap(&self.model.kin(to, st, ct));
        let ma = self.model.mass_product(&va, &va);
        let mb = self.model.mass_product(&vb, &vb);
        let mab = self.model.mass_product(&va, &vb);
        match (self.impact, self.constant_speed) {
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
        }
    }

    /// The state at t = 0 (validates the options).
    pub fn start(&self, opts: &Options) -> Result<Lane> {
        opts.validate()?;
        Ok(self.initial(opts))
    }

    /// The state at t = 0 of options already validated.
    pub fn initial(&self, opts: &Options) -> Lane {
        let mut y: State = [0.0; NY];
        y[ix::THETA] = opts.theta0;
        y[ix::OMEGA] = match self.drive {
            Drive::ConstantSpeed { omega, .. } => omega,
            _ => opts.omega0,
        };
        let (seg, rev) = self.segs.locate(opts.theta0);
        let stage = self.segs.stage[seg];
        let (k1, aux) = self.rhs(stage, &y);
        Lane { t: 0.0, y, comp: [0.0; NY], seg, rev, top_rev: rev, stage, k1, aux }
    }

    /// Bounds (lo, hi) of the lane's current segment on the unwrapped angle.
    #[inline(always)]
    pub fn bounds(&self, lane: &Lane) -> (f64, f64) {
        self.segs.bounds(lane.seg, lane.rev)
    }

    /// Advance the lane over one grid interval, to `t_next`, locating and
    /// applying every crossing on the way.
    pub fn advance<S: Sink>(&self, lane: &mut Lane, t_next: f64, opts: &Options, sink: &mut S) -> Result<()> {
        let Lane { mut t, mut y, mut comp, mut seg, mut rev, mut top_rev, mut stage, mut k1, mut aux } = *lane;
        let mut n_events = 0;
        loop {
            let h = t_next - t;
            if h <= 0.0 {
                break;
            }
            let (y1, c1) = self.rk4(stage, &y, &comp, &k1, h);
            let (lo, hi) = self.segs.bounds(seg, rev);
            let th0 = y[ix::THETA];
            let th1 = y1[ix::THETA];
            let (up, down) = crossing(th0, th1, lo, hi);
            if !up && !down {
                if !th1.is_finite() || !y1[ix::OMEGA].is_finite() {
                    return Err(diverged(t, opts.dt));
                }
                y = y1;
                comp = c1;
                t = t_next;
                (k1, aux) = self.rhs(stage, &y);
                break;
            }
            n_events += 1;
            if n_events > MAX_EVENTS_PER_STEP {
                return Err(Error::new(
                    "dt",
                    Rule::IntegrationFailed,
                    format!(
                        "more than {MAX_EVENTS_PER_STEP} stage changes in one step at t={t}: \
                         the slider chatters at a stop (Zeno); reduce dt={} or change the design",
                        opts.dt
                    ),
                ));
            }
            let thb = if up { hi } else { lo };
            // locate on the interpolant, then land on θb with RK4
            let mut hs = if !opts.locate_events {
                h
            } else if th0 == thb {
                0.0
            } else {
                h * locate_on_hermite(thb, th0, y[ix::OMEGA], th1, y1[ix::OMEGA], h)
            };
            let (mut ys, mut cs) = if !opts.locate_events {
                (y1, c1)
            } else if hs > 0.0 {
                self.rk4(stage, &y, &comp, &k1, hs)
            } else {
                (y, comp)
            };
            for _ in 0..if opts.locate_events { 4 } else { 0 } {
                let err = thb - ys[ix::THETA];
                let w = ys[ix::OMEGA];
                if err.abs() <= 2.0 * f64::EPSILON * thb.abs().max(1.0) || w == 0.0 {
                    break;
                }
                let next = hs + err / w;
                if !(next >= 0.0 && next <= h) || next == hs {
                    break;
                }
                hs = next;
                (ys, cs) = self.rk4(stage, &y, &comp, &k1, hs);
            }
            if opts.locate_events {
                ys[ix::THETA] = thb;
                cs[ix::THETA] = 0.0;
            }
            let t_ev = if hs >= h { t_next } else { t + hs };
            let (_, aux_before) = self.rhs(stage, &ys);
            let before = Point { t: t_ev, y: ys, stage, aux: aux_before };
            let from_stage = stage;
            let from_seg = seg;
            if up {
                seg = (seg + 1) % self.segs.n;
                if seg == 0 {
                    rev += 1;
                }
            } else {
                if seg == 0 {
                    rev -= 1;
                }
                seg = (seg + self.segs.n - 1) % self.segs.n;
            }
            stage = self.segs.stage[seg];
            let stage_change = self.segs.n > 1;
            let w_before = ys[ix::OMEGA];
            let (w_after, energy_lost, impulse) = if stage_change {
                self.transition(from_stage, stage, thb, w_before)
            } else {
                (w_before, 0.0, 0.0)
            };
            ys[ix::OMEGA] = w_after;
            ys[ix::W_MOTOR] += impulse * w_before;
            let (k1n, auxn) = self.rhs(stage, &ys);
            let after = Point { t: t_ev, y: ys, stage, aux: auxn };
            // a revolution starts at a forward crossing of θ4 into a
            // revolution the crank has not been in before: rocking back and
            // forth across θ4 starts none
            let revolution_start = up && seg == 0 && from_seg == self.segs.n - 1 && rev > top_rev;
            if revolution_start {
                top_rev = rev;
            }
            let ev = Event {
                t: t_ev,
                theta: thb,
                from_stage,
                to_stage: stage,
                omega_before: w_before,
                omega_after: w_after,
                energy_lost,
                impulse,
                forward: up,
                revolution_start,
                stage_change,
            };
            sink.event(&before, &ev, &after);
            y = ys;
            comp = cs;
            t = t_ev;
            k1 = k1n;
            aux = auxn;
        }
        *lane = Lane { t, y, comp, seg, rev, top_rev, stage, k1, aux };
        Ok(())
    }

    /// Integrate from t = 0 to t_end, feeding `sink` (compiled with FMA
    /// instructions where the CPU has them: the results are the same).
    pub fn run<S: Sink>(&self, opts: &Options, sink: &mut S) -> Result<()> {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("fma") {
            // SAFETY: the CPU feature was detected at run time.
            return unsafe { self.run_fma(opts, sink) };
        }
        self.run_plain(opts, sink)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "fma")]
    unsafe fn run_fma<S: Sink>(&self, opts: &Options, sink: &mut S) -> Result<()> {
        self.run_plain(opts, sink)
    }

    #[inline(always)]
    fn run_plain<S: Sink>(&self, opts: &Options, sink: &mut S) -> Result<()> {
        let mut lane = self.start(opts)?;
        sink.sample(&lane.point());
        let n_steps = opts.n_steps();
        for k in 0..n_steps {
            self.advance(&mut lane, opts.grid_time(k + 1, n_steps), opts, sink)?;
            sink.sample(&lane.point());
        }
        Ok(())
    }
}

/// The integration state of one design between grid times.
#[derive(Clone, Copy, Debug)]
pub struct Lane {
    pub t: f64,
    pub y: State,
    /// Rounding compensation of y (see [`rk4`]).
    pub comp: State,
    /// Segment of the revolution and revolution number (see `Segments`).
    pub seg: usize,
    pub rev: i64,
    /// The highest revolution entered so far (revolution starts need a new one).
    pub top_rev: i64,
    pub stage: Stage,
    /// f(y) and what came with it, at (t, y).
    pub k1: State,
    pub aux: Aux,
}

impl Lane {
    #[inline(always)]
    pub fn point(&self) -> Point {
        Point { t: self.t, y: self.y, stage: self.stage, aux: self.aux }
    }
}

/// Did a step from θ0 to θ1 leave [lo, hi] upward or downward?
#[inline(always)]
pub fn crossing(th0: f64, th1: f64, lo: f64, hi: f64) -> (bool, bool) {
    let up = th1 > hi || (th1 == hi && th0 < hi);
    let down = !up && (th1 < lo || (th1 == lo && th0 > lo));
    (up, down)
}

/// The error of a run whose state stopped being finite.
pub fn diverged(t: f64, dt: f64) -> Error {
    Error::new(
        "dt",
        Rule::IntegrationFailed,
        format!("the integration diverged at t={t}: reduce dt={dt}"),
    )
}

/// Time series of a run on the grid t_k (MODEL.md section 7).
#[derive(Clone, Debug, Default)]
pub struct TimeSeries {
    pub t: Vec<f64>,
    pub theta: Vec<f64>,
    pub omega: Vec<f64>,
    pub alpha: Vec<f64>,
    pub stage: Vec<u8>,
    pub x: Vec<f64>,
    pub x_dot: Vec<f64>,
    pub x_ddot: Vec<f64>,
    pub phi: Vec<f64>,
    pub phi_dot: Vec<f64>,
    pub phi_ddot: Vec<f64>,
    pub xd: Vec<f64>,
    pub xd_dot: Vec<f64>,
    pub xd_ddot: Vec<f64>,
    pub torque: Vec<f64>,
    pub current: Vec<f64>,
    pub drive_state: Vec<f64>,
    pub kinetic: Vec<f64>,
    pub potential: Vec<f64>,
    pub w_motor: Vec<f64>,
    pub w_damping: Vec<f64>,
    pub w_friction: Vec<f64>,
    pub impact_loss: Vec<f64>,
    pub events: Vec<Event>,
    loss_sum: f64,
}

/// Time derivatives of a point's kinematics: (ẋ, ẍ, φ̇, φ̈, ẋ_D, ẍ_D).
#[inline]
pub fn time_derivatives(pt: &Point) -> [f64; 6] {
    let k = &pt.aux.red.kin;
    let w = pt.y[ix::OMEGA];
    let a = pt.aux.alpha;
    let w2 = w * w;
    [
        k.x_p * w,
        k.x_p * a + k.x_pp * w2,
        k.phi_p * w,
        k.phi_p * a + k.phi_pp * w2,
        k.xd_p * w,
        k.xd_p * a + k.xd_pp * w2,
    ]
}

pub struct SeriesSink<'a> {
    pub model: &'a Model,
    pub ts: TimeSeries,
}

impl<'a> SeriesSink<'a> {
    pub fn new(model: &'a Model, capacity: usize) -> Self {
        let mut ts = TimeSeries::default();
        ts.t.reserve(capacity);
        SeriesSink { model, ts }
    }
}

/// Names of the recordable channels, in the order of [`channels`].
pub const CHANNELS: [&str; 16] = [
    "t", "theta", "omega", "alpha", "stage", "x", "x_dot", "x_ddot", "phi", "phi_dot",
    "phi_ddot", "xd", "xd_dot", "xd_ddot", "torque", "current",
];

/// The time-series values of a node, in the order of [`CHANNELS`].
#[inline]
pub fn channels(pt: &Point) -> [f64; 16] {
    let k = &pt.aux.red.kin;
    let d = time_derivatives(pt);
    [
        pt.t,
        pt.y[ix::THETA],
        pt.y[ix::OMEGA],
        pt.aux.alpha,
        pt.stage as f64,
        k.x,
        d[0],
        d[1],
        k.phi(),
        d[2],
        d[3],
        k.xd,
        d[4],
        d[5],
        pt.aux.torque,
        pt.aux.current,
    ]
}

impl Sink for SeriesSink<'_> {
    fn sample(&mut self, pt: &Point) {
        let potential = self.model.potential(pt.stage, pt.y[ix::THETA].sin(), &pt.aux.red.kin);
        let ts = &mut self.ts;
        let c = channels(pt);
        let w = pt.y[ix::OMEGA];
        ts.t.push(c[0]);
        ts.theta.push(c[1]);
        ts.omega.push(c[2]);
        ts.alpha.push(c[3]);
        ts.stage.push(pt.stage);
        ts.x.push(c[5]);
        ts.x_dot.push(c[6]);
        ts.x_ddot.push(c[7]);
        ts.phi.push(c[8]);
        ts.phi_dot.push(c[9]);
        ts.phi_ddot.push(c[10]);
        ts.xd.push(c[11]);
        ts.xd_dot.push(c[12]);
        ts.xd_ddot.push(c[13]);
        ts.torque.push(c[14]);
        ts.current.push(c[15]);
        ts.drive_state.push(pt.y[ix::DRIVE]);
        ts.kinetic.push(0.5 * pt.aux.red.m * w * w);
        ts.potential.push(potential);
        ts.w_motor.push(pt.y[ix::W_MOTOR]);
        ts.w_damping.push(pt.y[ix::W_DAMPING]);
        ts.w_friction.push(pt.y[ix::W_FRICTION]);
        ts.impact_loss.push(ts.loss_sum);
    }

    fn event(&mut self, _: &Point, ev: &Event, _: &Point) {
        self.ts.loss_sum += ev.energy_lost;
        if ev.stage_change {
            self.ts.events.push(*ev);
        }
    }
}

impl TimeSeries {
    /// max |E − E0 − (W_motor − W_damping − W_friction − ΣΔE_impact)| over the grid [J].
    pub fn closure(&self) -> f64 {
        if self.t.is_empty() {
            return 0.0;
        }
        let e0 = self.kinetic[0] + self.potential[0];
        (0..self.t.len())
            .map(|i| {
                let e = self.kinetic[i] + self.potential[i];
                let flow = self.w_motor[i] - self.w_damping[i] - self.w_friction[i]
                    - self.impact_loss[i];
                (e - e0 - flow).abs()
            })
            .fold(0.0, f64::max)
    }
}

/// Result of one run.
#[derive(Clone, Debug)]
pub struct SimResult {
    pub series: TimeSeries,
    pub metrics: crate::metrics::Metrics,
}

/// Build the stepper for (model, drive) after validating the drive.
fn check_drive(drive: &Drive) -> Result<()> {
    drive.validate()
}

/// Simulate one design, keeping the full time series and events.
pub fn simulate(model: &Model, drive: &Drive, opts: &Options) -> Result<SimResult> {
    check_drive(drive)?;
    opts.validate()?;
    if opts.n_steps() > MAX_SERIES {
        return Err(Error::new(
            "dt",
            Rule::BadOption,
            format!(
                "t_end={} with dt={} keeps {} samples of ~23 series: at most {MAX_SERIES} \
                 (use a larger dt, or simulate_batch with record= and record_every=)",
                opts.t_end,
                opts.dt,
                opts.n_steps() + 1
            ),
        ));
    }
    let stepper = Stepper::new(model, *drive, opts.impact);
    let mut sink = (
        SeriesSink::new(model, opts.n_steps() + 1),
        crate::metrics::MetricsSink::default(),
    );
    stepper.run(opts, &mut sink)?;
    Ok(SimResult { series: sink.0.ts, metrics: sink.1.finish() })
}

/// Simulate one design, keeping only the metrics (the batch path).
pub fn simulate_metrics(model: &Model, drive: &Drive, opts: &Options) -> Result<crate::metrics::Metrics> {
    check_drive(drive)?;
    let stepper = Stepper::new(model, *drive, opts.impact);
    let mut sink = crate::metrics::MetricsSink::default();
    stepper.run(opts, &mut sink)?;
    Ok(sink.finish())
}
