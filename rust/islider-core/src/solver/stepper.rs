//! Fixed-step RK4 on eq. (43) that locates every stage change
//! (docs/model.md §6).
//!
//! Each step of the fixed grid t_k = k dt is integrated with the current
//! stage's right-hand side (every stage's formulas extend smoothly past its
//! bounds). If θ left the current segment of the revolution, the crossing
//! is located on the step's own quintic Hermite interpolant in θ (θ, θ̇, θ̈
//! at both nodes), the partial step is redone with RK4, θ is snapped to θb
//! (when RK4 landed within [`crate::solver::events::LANDING_TOL`] of the step's turn; otherwise
//! the landing is first refined by Newton on the RK4 map until θ lands on
//! θb to rounding), the impact law is applied, and the rest of the step is
//! integrated in the new stage. The lockstep kernel runs the same
//! algorithm on SIMD lanes (`batch::lockstep`), with the same bits.

use crate::drives::Drive;
use crate::error::{Error, Result, Rule};
use crate::model::dynamics::{Consts, Model};
use crate::model::kinematics::Constraint;
use crate::model::kinematics::Stage;
use crate::options::{Impact, RunOptions, MAX_EVENTS_PER_STEP};
use crate::simd::lanes::{Real, F};
use crate::solver::events::{
    crossing, landing_ok, landing_shift, locate_on_hermite, shift_landing, Impact1, Segments,
    Transition,
};
use crate::solver::rhs::{rhs, rk4, Shared};
use crate::solver::state::{ix, Aux, Event, Point, Sink, State, NY};

/// The integrator for one design and drive.
pub struct Stepper<'a> {
    pub model: &'a Model,
    pub drive: Drive,
    pub impact: Impact,
    sh: Shared,
    segs: Segments,
    constant_speed: bool,
    /// The velocity map's speed-independent part at each crossing:
    /// `maps[seg][up]` leaves segment seg upward (up = 1) or downward.
    maps: [[Transition; 2]; 4],
}

/// Where a step that crossed θb ends: the partial step hs and the state
/// (with its rounding compensation) there.
struct Landing {
    hs: f64,
    y: State,
    comp: State,
}

/// Where a step of length h from θ0 (rate w0, θ̈ a0) to θ1 (w1, a1) first
/// leaves the segment [lo, hi], if it does: the bound θb, the direction and
/// the located fraction's length hs (see [`Stepper::exit`]).
#[derive(Clone, Copy, Debug)]
pub struct Exit {
    pub up: bool,
    pub thb: f64,
    pub hs: f64,
}

/// The bookkeeping of one crossing between the map and the event (see
/// [`Stepper::enter`]).
#[derive(Clone, Copy, Debug)]
pub struct Entered {
    from_stage: Stage,
    from_seg: usize,
    from_rev: i64,
    theta_ev: f64,
    w_before: f64,
    map: Impact1,
}

impl<'a> Stepper<'a> {
    pub fn new(model: &'a Model, drive: Drive, impact: Impact) -> Self {
        let segs = Segments::new(model);
        let mut maps = [[Transition::default(); 2]; 4];
        if segs.n > 1 {
            let n = segs.n;
            for (seg, m) in maps.iter_mut().enumerate().take(n) {
                // down: from seg across b[seg] into seg − 1; up: across
                // b[seg + 1] into seg + 1
                let (down_to, up_to) = ((seg + n - 1) % n, (seg + 1) % n);
                let from = segs.stage[seg];
                m[0] = Transition::new(model, from, segs.stage[down_to], segs.b[seg]);
                m[1] = Transition::new(model, from, segs.stage[up_to], segs.b[seg + 1]);
            }
        }
        Stepper {
            model,
            drive,
            impact,
            sh: Shared::new(drive, model.cylinder),
            segs,
            constant_speed: drive.is_constant_speed(),
            maps,
        }
    }

    /// Right-hand side of the state equation in `stage` (see [`rhs`]).
    #[inline(always)]
    pub fn rhs(&self, stage: Stage, y: &State) -> (State, Aux) {
        rhs(&self.model.c, &self.sh, stage as f64, y)
    }

    /// θ̈ at N states of this design in `stage`, evaluated as the N lanes
    /// of one right-hand side: each lane's bits are what [`Stepper::rhs`]
    /// gives for its state (the lanes share the stage, so its class).
    #[inline(always)]
    pub fn alpha_lanes<const N: usize>(&self, stage: Stage, y: &[F<N>; NY]) -> F<N> {
        let c = Consts::splat(&self.model.c);
        rhs(&c, &self.sh, F::splat(stage as f64), y).1.alpha
    }

    #[inline(always)]
    fn rk4(&self, stage: Stage, y: &State, comp: &State, k1: &State, h: f64) -> (State, State) {
        rk4(&self.model.c, &self.sh, stage as f64, y, comp, k1, h)
    }

    /// The velocity map at a crossing (see [`crate::solver::events::impact_map`]).
    #[inline(always)]
    pub fn transition(&self, from: Stage, to: Stage, thb: f64, w: f64) -> Impact1 {
        crate::solver::events::impact_map(
            self.model,
            self.impact,
            self.constant_speed,
            from,
            to,
            thb,
            w,
        )
    }

    /// The state at t = 0 (validates the options).
    pub fn start(&self, opts: &RunOptions) -> Result<Lane> {
        opts.validate()?;
        Ok(self.initial(opts))
    }

    /// The state at t = 0 of options already validated.
    pub fn initial(&self, opts: &RunOptions) -> Lane {
        let (seg, rev, angle) = self.segs.locate(opts.theta0);
        let mut y: State = [0.0; NY];
        y[ix::THETA] = angle;
        y[ix::OMEGA] = match self.drive {
            Drive::ConstantSpeed { omega, .. } => omega,
            _ => opts.omega0,
        };
        let stage = self.segs.stage[seg];
        let (k1, aux) = self.rhs(stage, &y);
        Lane {
            t: 0.0,
            y,
            comp: [0.0; NY],
            seg,
            rev,
            top_rev: rev,
            stage,
            k1,
            aux,
        }
    }

    /// Bounds (lo, hi) of the lane's current segment on the angle within
    /// its revolution.
    #[inline(always)]
    pub fn bounds(&self, lane: &Lane) -> (f64, f64) {
        self.segs.bounds(lane.seg)
    }

    /// Where the step of length h from (θ0, w0, a0) to (θ1, w1, a1), which
    /// left the segment [lo, hi] upward (`up`) or downward (as
    /// [`crossing`] found), meets its bound: the fraction located on the
    /// step's quintic Hermite interpolant ([`locate_on_hermite`]). Scalar
    /// arithmetic, shared by every path (the lockstep kernel calls it per
    /// lane).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub fn exit(
        up: bool,
        th0: f64,
        w0: f64,
        a0: f64,
        th1: f64,
        w1: f64,
        a1: f64,
        h: f64,
        (lo, hi): (f64, f64),
    ) -> Exit {
        let thb = if up { hi } else { lo };
        let hs = if th0 == thb {
            0.0
        } else {
            h * locate_on_hermite(th0 - thb, w0, a0, th1 - thb, w1, a1, h)
        };
        Exit { up, thb, hs }
    }

    /// Land the crossing `ex` of the step of length h from `lane` (whose
    /// full step ended at θ1 = `th1` with right-hand side `k_end`): RK4
    /// over the located fraction, shifted onto θb to first order
    /// ([`shift_landing`]) when it missed by at most
    /// [`crate::solver::events::LANDING_TOL`] of the turn, else refined by
    /// Newton on the RK4 map until θ lands on θb to rounding; θ on θb.
    #[inline(always)]
    fn locate(&self, lane: &Lane, ex: Exit, h: f64, th1: f64, k_end: &State) -> Landing {
        let (y, comp, k1, stage) = (&lane.y, &lane.comp, &lane.k1, lane.stage);
        let Exit { thb, mut hs, .. } = ex;
        if hs == 0.0 {
            let mut ys = *y;
            let mut cs = *comp;
            ys[ix::THETA] = thb;
            cs[ix::THETA] = 0.0;
            return Landing {
                hs,
                y: ys,
                comp: cs,
            };
        }
        let (mut ys, mut cs) = self.rk4(stage, y, comp, k1, hs);
        let shift = landing_shift(thb, ys[ix::THETA], ys[ix::OMEGA]);
        if landing_ok(thb, ys[ix::THETA], y[ix::THETA], th1, hs, shift, h) {
            shift_landing(&mut ys, thb, shift, hs / h, k1, k_end);
            hs += shift;
        } else {
            for _ in 0..4 {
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
                (ys, cs) = self.rk4(stage, y, comp, k1, hs);
            }
        }
        ys[ix::THETA] = thb;
        cs[ix::THETA] = 0.0;
        Landing {
            hs,
            y: ys,
            comp: cs,
        }
    }

    /// Cross into the neighbouring segment from the landed state `ys` (θ
    /// on the bound θb, x_D' there `xd_before`): the segment and revolution
    /// bookkeeping of `lane`, θ onto the next revolution's angle where the
    /// crossing wraps, and the impact map applied to `ys` (θ̇ and the
    /// drive's work). What [`Stepper::finish`] needs is returned.
    #[inline(always)]
    pub fn enter(
        &self,
        lane: &mut Lane,
        up: bool,
        thb: f64,
        ys: &mut State,
        xd_before: f64,
    ) -> Entered {
        let from_stage = lane.stage;
        let from_seg = lane.seg;
        let from_rev = lane.rev;
        let theta_ev = crate::solver::state::unwrap(lane.rev, thb);
        let n = self.segs.n;
        if up {
            lane.seg = (lane.seg + 1) % n;
            if lane.seg == 0 {
                lane.rev += 1;
                // the same crank position, in the next revolution's angle
                // (exactly its start for a located crossing, where θ = θb)
                ys[ix::THETA] = self.segs.wrap(true) + (ys[ix::THETA] - thb);
            }
        } else {
            if lane.seg == 0 {
                lane.rev -= 1;
                ys[ix::THETA] = self.segs.wrap(false) + (ys[ix::THETA] - thb);
            }
            lane.seg = (lane.seg + n - 1) % n;
        }
        lane.stage = self.segs.stage[lane.seg];
        let w_before = ys[ix::OMEGA];
        let map = if n > 1 {
            self.maps[from_seg][up as usize].apply(self.impact, self.constant_speed, w_before)
        } else {
            let v = xd_before * w_before;
            Impact1 {
                omega_after: w_before,
                energy_lost: 0.0,
                drive_impulse: 0.0,
                constraint_impulse: 0.0,
                slider_speed_before: v,
                slider_speed_after: v,
            }
        };
        ys[ix::OMEGA] = map.omega_after;
        ys[ix::W_MOTOR] += map.drive_impulse * w_before;
        ys[ix::W_NET] += map.drive_impulse * w_before;
        Entered {
            from_stage,
            from_seg,
            from_rev,
            theta_ev,
            w_before,
            map,
        }
    }

    /// The crossing's event to the sink, from the one-sided nodes before
    /// (`before`: the landed state and its rhs's aux) and after (`ys`, `cs`
    /// after [`Stepper::enter`], with f and aux there); the lane continues
    /// from there at t_ev.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub fn finish<S: Sink>(
        &self,
        lane: &mut Lane,
        en: Entered,
        up: bool,
        t_ev: f64,
        before: (&State, Aux),
        (ys, cs): (&State, &State),
        (k1n, auxn): (State, Aux),
        sink: &mut S,
    ) {
        let n = self.segs.n;
        let before = Point {
            t: t_ev,
            y: *before.0,
            rev: en.from_rev,
            stage: en.from_stage,
            aux: before.1,
        };
        let after = Point {
            t: t_ev,
            y: *ys,
            rev: lane.rev,
            stage: lane.stage,
            aux: auxn,
        };
        let stage_change = n > 1;
        // a revolution starts at a forward crossing of θ4 into a revolution
        // the crank has not been in before: rocking back and forth across
        // θ4 starts none
        let revolution_start =
            up && lane.seg == 0 && en.from_seg == n - 1 && lane.rev > lane.top_rev;
        if revolution_start {
            lane.top_rev = lane.rev;
        }
        let ev = Event {
            t: t_ev,
            theta: en.theta_ev,
            from_stage: en.from_stage,
            to_stage: lane.stage,
            omega_before: en.w_before,
            omega_after: en.map.omega_after,
            energy_lost: en.map.energy_lost,
            impulse: en.map.drive_impulse,
            constraint: if stage_change {
                Constraint::entering(lane.stage)
            } else {
                Constraint::None
            },
            slider_speed_before: en.map.slider_speed_before,
            slider_speed_after: en.map.slider_speed_after,
            constraint_impulse: en.map.constraint_impulse,
            forward: up,
            revolution_start,
            stage_change,
        };
        sink.event(&before, &ev, &after);
        lane.y = *ys;
        lane.comp = *cs;
        lane.t = t_ev;
        lane.k1 = k1n;
        lane.aux = auxn;
    }

    /// Cross into the neighbouring segment at the end of `landing`: the
    /// segment and revolution bookkeeping, the impact map and its share of
    /// the ledger, the event to the sink; the lane continues from there.
    /// Inlined, so that it is compiled with the caller's instruction set
    /// (the lockstep kernel's FMA: `mul_add` an instruction, not a call).
    #[inline(always)]
    fn cross<S: Sink>(
        &self,
        lane: &mut Lane,
        up: bool,
        thb: f64,
        t_ev: f64,
        landing: Landing,
        sink: &mut S,
    ) {
        let Landing {
            y: y_land, comp, ..
        } = landing;
        let (_, aux_before) = self.rhs(lane.stage, &y_land);
        let mut ys = y_land;
        let en = self.enter(lane, up, thb, &mut ys, aux_before.red.kin.xd_p);
        let after = self.rhs(lane.stage, &ys);
        self.finish(
            lane,
            en,
            up,
            t_ev,
            (&y_land, aux_before),
            (&ys, &comp),
            after,
            sink,
        );
    }

    /// Advance the lane over one grid interval, to `t_next`, locating and
    /// applying every crossing on the way (or, with `locate_events = false`,
    /// switching the stage at the end of the step that crossed).
    #[inline(always)]
    pub fn advance<S: Sink>(
        &self,
        lane: &mut Lane,
        t_next: f64,
        opts: &RunOptions,
        sink: &mut S,
    ) -> Result<()> {
        self.advance_from(lane, t_next, opts, sink, None, 0)
    }

    /// [`Stepper::advance`], given the step from the lane's state to
    /// `t_next` where the caller has it already (the lockstep kernel's lane
    /// computed the same bits, so the step is not integrated twice), and
    /// the number of crossings already taken in this grid interval.
    #[inline(always)]
    pub fn advance_from<S: Sink>(
        &self,
        lane: &mut Lane,
        t_next: f64,
        opts: &RunOptions,
        sink: &mut S,
        mut full_step: Option<FullStep>,
        mut n_events: usize,
    ) -> Result<()> {
        loop {
            let h = t_next - lane.t;
            if h <= 0.0 {
                return Ok(());
            }
            let (y1, c1, k_end) = match full_step.take() {
                Some(f) => (f.y, f.comp, Some(f.k1)),
                None => {
                    let (y1, c1) = self.rk4(lane.stage, &lane.y, &lane.comp, &lane.k1, h);
                    (y1, c1, None)
                }
            };
            let bounds = self.segs.bounds(lane.seg);
            // a non-finite state fails the run, a step with a crossing too
            if !y1[ix::THETA].is_finite() || !y1[ix::OMEGA].is_finite() {
                return Err(diverged(lane.t, opts.dt));
            }
            let (th0, th1) = (lane.y[ix::THETA], y1[ix::THETA]);
            let (up, down) = crossing(th0, th1, bounds.0, bounds.1);
            if !up && !down {
                lane.y = y1;
                lane.comp = c1;
                lane.t = t_next;
                (lane.k1, lane.aux) = self.rhs(lane.stage, &lane.y);
                return Ok(());
            }
            n_events += 1;
            if n_events > MAX_EVENTS_PER_STEP {
                return Err(zeno(lane.t, opts.dt));
            }
            let (thb, landing) = if opts.locate_events {
                // f at the step's end, in the stage it was integrated in
                let k_end = match k_end {
                    Some(k) => k,
                    None => self.rhs(lane.stage, &y1).0,
                };
                let (w0, a0) = (lane.y[ix::OMEGA], lane.k1[ix::OMEGA]);
                let (w1, a1) = (y1[ix::OMEGA], k_end[ix::OMEGA]);
                let ex = Self::exit(up, th0, w0, a0, th1, w1, a1, h, bounds);
                (ex.thb, self.locate(lane, ex, h, th1, &k_end))
            } else {
                let thb = if up { bounds.1 } else { bounds.0 };
                (
                    thb,
                    Landing {
                        hs: h,
                        y: y1,
                        comp: c1,
                    },
                )
            };
            let t_ev = if landing.hs >= h {
                t_next
            } else {
                lane.t + landing.hs
            };
            self.cross(lane, up, thb, t_ev, landing, sink);
        }
    }

    /// Integrate from t = 0 to t_end, feeding `sink` (compiled with FMA
    /// instructions where the CPU has them: the results are the same).
    pub fn run<S: Sink>(&self, opts: &RunOptions, sink: &mut S) -> Result<()> {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("fma") {
            // SAFETY: the CPU feature was detected at run time.
            return unsafe { self.run_fma(opts, sink) };
        }
        self.run_plain(opts, sink)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "fma")]
    unsafe fn run_fma<S: Sink>(&self, opts: &RunOptions, sink: &mut S) -> Result<()> {
        self.run_plain(opts, sink)
    }

    #[inline(always)]
    fn run_plain<S: Sink>(&self, opts: &RunOptions, sink: &mut S) -> Result<()> {
        let mut lane = self.start(opts)?;
        sink.sample(&lane.point());
        let n_steps = opts.n_steps();
        for k in 0..n_steps {
            if crate::cancel::poll(k) {
                return Err(crate::cancel::interrupted(lane.t));
            }
            self.advance(&mut lane, opts.grid_time(k + 1, n_steps), opts, sink)?;
            sink.sample(&lane.point());
            if sink.done() {
                break;
            }
        }
        if lane.y.iter().any(|v| !v.is_finite()) {
            return Err(diverged(lane.t, opts.dt));
        }
        Ok(())
    }
}

/// One RK4 step of a lane computed elsewhere (the lockstep kernel's
/// vector): the state at its end with its rounding compensation, and the
/// right-hand side there in the stage the step was integrated in.
#[derive(Clone, Copy, Debug)]
pub struct FullStep {
    pub y: State,
    pub comp: State,
    pub k1: State,
}

/// The integration state of one design between grid times.
#[derive(Clone, Copy, Debug)]
pub struct Lane {
    pub t: f64,
    pub y: State,
    /// Rounding compensation of y (see [`rk4`]).
    pub comp: State,
    /// Segment of the revolution and revolution number (see `Segments`);
    /// `y[ix::THETA]` is the angle within revolution `rev`.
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
        Point {
            t: self.t,
            y: self.y,
            rev: self.rev,
            stage: self.stage,
            aux: self.aux,
        }
    }
}

/// The error of a run whose state stopped being finite.
pub fn diverged(t: f64, dt: f64) -> Error {
    Error::new(
        "dt",
        Rule::IntegrationFailed,
        format!(
            "the integration diverged at t={}: the state became infinite or NaN (reduce \
             dt={}, or check the design's and the drive's magnitudes)",
            crate::error::num(t),
            crate::error::val(dt)
        ),
    )
}

/// The error of a run that met more stage changes in one step than allowed.
fn zeno(t: f64, dt: f64) -> Error {
    Error::new(
        "dt",
        Rule::IntegrationFailed,
        format!(
            "more than {MAX_EVENTS_PER_STEP} stage changes in one step at t={}: \
             the slider chatters at a stop (Zeno), or the crank turns too far in a step; \
             reduce dt={} or change the design",
            crate::error::num(t),
            crate::error::val(dt)
        ),
    )
}
