//! Fixed-step RK4 on eq. (43) that locates every stage change
//! (docs/model.md §6).
//!
//! Each step of the fixed grid t_k = k dt is integrated with the current
//! stage's right-hand side (every stage's formulas extend smoothly past its
//! bounds). If θ left the current segment of the revolution, the crossing
//! is located on the step's own cubic Hermite interpolant in θ, the partial
//! step is redone with RK4 (and refined by Newton on that RK4 map until θ
//! lands on θb to rounding), θ is snapped to θb, the impact law is applied,
//! and the rest of the step is integrated in the new stage.

use crate::drives::Drive;
use crate::error::{Error, Result, Rule};
use crate::model::dynamics::{Consts, Model};
use crate::model::kinematics::Constraint;
use crate::model::kinematics::Stage;
use crate::options::{Impact, RunOptions, MAX_EVENTS_PER_STEP};
use crate::simd::lanes::{Real, F};
use crate::solver::events::{crossing, locate_on_hermite, Impact1, Segments};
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
}

/// Where a step that crossed θb ends: the partial step hs and the state
/// (with its rounding compensation) there.
struct Landing {
    hs: f64,
    y: State,
    comp: State,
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

    /// Locate the crossing of θb inside the step of length h from `lane`
    /// (whose full step ended at y1): on the step's Hermite interpolant,
    /// then Newton on the RK4 map until θ lands on θb to rounding, and θ
    /// snapped to θb.
    #[inline(always)]
    fn locate(&self, lane: &Lane, thb: f64, h: f64, y1: &State) -> Landing {
        let (y, comp, k1, stage) = (&lane.y, &lane.comp, &lane.k1, lane.stage);
        let th0 = y[ix::THETA];
        let mut hs = if th0 == thb {
            0.0
        } else {
            h * locate_on_hermite(thb, th0, y[ix::OMEGA], y1[ix::THETA], y1[ix::OMEGA], h)
        };
        let (mut ys, mut cs) = if hs > 0.0 {
            self.rk4(stage, y, comp, k1, hs)
        } else {
            (*y, *comp)
        };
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
        ys[ix::THETA] = thb;
        cs[ix::THETA] = 0.0;
        Landing {
            hs,
            y: ys,
            comp: cs,
        }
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
            y: mut ys,
            comp: cs,
            ..
        } = landing;
        let (_, aux_before) = self.rhs(lane.stage, &ys);
        let before = Point {
            t: t_ev,
            y: ys,
            rev: lane.rev,
            stage: lane.stage,
            aux: aux_before,
        };
        let from_stage = lane.stage;
        let from_seg = lane.seg;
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
        let stage_change = n > 1;
        let w_before = ys[ix::OMEGA];
        let map = if stage_change {
            self.transition(from_stage, lane.stage, thb, w_before)
        } else {
            let v = aux_before.red.kin.xd_p * w_before;
            Impact1 {
                omega_after: w_before,
                energy_lost: 0.0,
                drive_impulse: 0.0,
                constraint_impulse: 0.0,
                slider_speed_before: v,
                slider_speed_after: v,
            }
        };
        let w_after = map.omega_after;
        ys[ix::OMEGA] = w_after;
        ys[ix::W_MOTOR] += map.drive_impulse * w_before;
        ys[ix::W_NET] += map.drive_impulse * w_before;
        let (k1n, auxn) = self.rhs(lane.stage, &ys);
        let after = Point {
            t: t_ev,
            y: ys,
            rev: lane.rev,
            stage: lane.stage,
            aux: auxn,
        };
        // a revolution starts at a forward crossing of θ4 into a revolution
        // the crank has not been in before: rocking back and forth across
        // θ4 starts none
        let revolution_start = up && lane.seg == 0 && from_seg == n - 1 && lane.rev > lane.top_rev;
        if revolution_start {
            lane.top_rev = lane.rev;
        }
        let ev = Event {
            t: t_ev,
            theta: theta_ev,
            from_stage,
            to_stage: lane.stage,
            omega_before: w_before,
            omega_after: w_after,
            energy_lost: map.energy_lost,
            impulse: map.drive_impulse,
            constraint: if stage_change {
                Constraint::entering(lane.stage)
            } else {
                Constraint::None
            },
            slider_speed_before: map.slider_speed_before,
            slider_speed_after: map.slider_speed_after,
            constraint_impulse: map.constraint_impulse,
            forward: up,
            revolution_start,
            stage_change,
        };
        sink.event(&before, &ev, &after);
        lane.y = ys;
        lane.comp = cs;
        lane.t = t_ev;
        lane.k1 = k1n;
        lane.aux = auxn;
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
        self.advance_from(lane, t_next, opts, sink, None)
    }

    /// [`Stepper::advance`], given the full step's RK4 result (y, comp)
    /// where the caller has it already: the lockstep kernel's lane computed
    /// the same bits, so the step is not integrated twice.
    #[inline(always)]
    pub fn advance_from<S: Sink>(
        &self,
        lane: &mut Lane,
        t_next: f64,
        opts: &RunOptions,
        sink: &mut S,
        mut full_step: Option<(State, State)>,
    ) -> Result<()> {
        let mut n_events = 0;
        loop {
            let h = t_next - lane.t;
            if h <= 0.0 {
                return Ok(());
            }
            let (y1, c1) = match full_step.take() {
                Some(step) => step,
                None => self.rk4(lane.stage, &lane.y, &lane.comp, &lane.k1, h),
            };
            let (lo, hi) = self.segs.bounds(lane.seg);
            // a non-finite state fails the run, a step with a crossing too
            if !y1[ix::THETA].is_finite() || !y1[ix::OMEGA].is_finite() {
                return Err(diverged(lane.t, opts.dt));
            }
            let (up, down) = crossing(lane.y[ix::THETA], y1[ix::THETA], lo, hi);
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
            let thb = if up { hi } else { lo };
            let landing = if opts.locate_events {
                self.locate(lane, thb, h, &y1)
            } else {
                Landing {
                    hs: h,
                    y: y1,
                    comp: c1,
                }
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
