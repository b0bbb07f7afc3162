//! The run's own check on its numbers (docs/reliability.md): the energy
//! ledger between the run's first and last node, and the crank angle the
//! realised motion turned per step. A run that breaks either is refused
//! with a rule of its own, naming the likely cause, however finite its
//! numbers look.
//!
//! The ledger: E − E0 = W_net − ΣΔE_impact, W_net = W_motor − W_damping −
//! W_friction integrated in the same RK4 as the motion (docs/model.md §6).
//! Its closure error is compared with the energy that flowed,
//! S = |E0| + |E| + |W_net| + Σ|ΔE_impact| + τ_peak |θ − θ0| (the last
//! term bounds the drive's work: its peak torque over the angle turned),
//! and must stay within what RK4 achieves at the step: the error of a
//! fourth-order step on motion turning the crank ω dt per step scales as
//! (ω dt)⁴, and the bound is [`LEDGER_K`] (ω dt)⁴ S, at least
//! [`LEDGER_FLOOR`] S (rounding), ω being the faster of the drive's top
//! speed (the one the step rule is made for: a run may turn the crank up
//! to 0.5 rad a step at it) and the fastest speed the run reached. A design whose own dynamics are much
//! faster than the crank's turn (stiff friction, a drive far outside its
//! range) breaks it; a design the step resolves stays hundreds of times
//! below it.

use crate::drives::Drive;
use crate::error::{num, val, Error, Result, Rule};
use crate::model::dynamics::Model;
use crate::options::RunOptions;
use crate::solver::state::{ix, Event, Point};
use crate::solver::step_limits::{top_speed, MAX_STEP_ANGLE};

/// Factor of the ledger bound on (ω_max dt)⁴ (the canonical designs close
/// about 3e-4 (ω dt)⁴ S: a margin of about 300).
pub const LEDGER_K: f64 = 0.1;
/// Least ledger bound, relative to the energy that flowed (rounding).
pub const LEDGER_FLOOR: f64 = 1e-8;

/// Ratio of the longest to the shortest link beyond which a ledger error
/// is put down to rounding rather than the step.
const LENGTH_SPREAD: f64 = 1e6;

/// Ratio of the design's longest to its shortest link (l1, l2, l3, ls).
fn spread(model: &Model) -> f64 {
    let c = &model.c;
    let l = [c.l1, c.l2, c.l3, c.ls];
    let hi = l.iter().fold(0.0f64, |a, &v| a.max(v));
    let lo = l.iter().fold(f64::INFINITY, |a, &v| a.min(v));
    hi / lo
}

/// What the check needs of a run, gathered as it streams past: its first
/// and last node, the impact losses, and the fastest crank speed reached.
#[derive(Clone, Copy, Debug, Default)]
pub struct LedgerTrack {
    first: Option<Point>,
    end: Option<Point>,
    /// ΣΔE_impact and Σ|ΔE_impact| [J].
    loss: f64,
    loss_abs: f64,
    /// max |θ̇| and max |τa| over every node seen [rad/s], [N m].
    w_max: f64,
    torque_max: f64,
}

impl LedgerTrack {
    /// A node of the run (grid sample or one side of a stage change).
    #[inline(always)]
    pub fn node(&mut self, pt: &Point) {
        if self.first.is_none() {
            self.first = Some(*pt);
        }
        self.end = Some(*pt);
        self.values(pt.y[ix::OMEGA], pt.aux.torque);
    }

    /// A crank speed and drive torque seen at a node that is not handed
    /// over (a batch's vector path).
    #[inline(always)]
    pub fn values(&mut self, w: f64, torque: f64) {
        // NaN-propagating: a NaN speed makes the check fail
        let a = w.abs();
        if a > self.w_max || a.is_nan() {
            self.w_max = a;
        }
        self.torque_max = self.torque_max.max(torque.abs());
    }

    /// A stage change's energy loss.
    pub fn event(&mut self, ev: &Event) {
        self.loss += ev.energy_lost;
        self.loss_abs += ev.energy_lost.abs();
    }

    /// The fastest crank speed reached [rad/s].
    pub fn w_max(&self) -> f64 {
        self.w_max
    }
}

/// The run's ledger in numbers (J): closure error and the energy that flowed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ledger {
    pub closure: f64,
    pub flowed: f64,
    /// The friction's largest torque on the crank, μ m4 g l1, over the
    /// drive's peak torque.
    pub friction_share: f64,
}

/// The ledger of a tracked run of `model` (None before any node).
pub fn ledger(model: &Model, t: &LedgerTrack) -> Option<Ledger> {
    let (a, b) = (t.first?, t.end?);
    let energy = |p: &Point| {
        let w = p.y[ix::OMEGA];
        0.5 * p.aux.red.m * w * w + model.potential(p.stage, p.y[ix::THETA].sin(), &p.aux.red.kin)
    };
    let (e0, e1) = (energy(&a), energy(&b));
    let w_net = b.y[ix::W_NET] - a.y[ix::W_NET];
    let drive_work = t.torque_max * (b.theta() - a.theta()).abs();
    let friction = model.c.fric * model.c.l1;
    Some(Ledger {
        closure: (e1 - e0 - (w_net - t.loss)).abs(),
        flowed: e0.abs() + e1.abs() + w_net.abs() + t.loss_abs + drive_work,
        friction_share: if t.torque_max > 0.0 {
            friction / t.torque_max
        } else {
            0.0
        },
    })
}

/// The relative closure a run at step `dt` and crank speed `w` (the
/// faster of the top speed and the speed reached) must stay within;
/// `located` false (stage changes stepped across, not located: RK4 falls
/// to first order) allows ω dt.
pub fn bound(w: f64, dt: f64, located: bool) -> f64 {
    let a = w * dt;
    LEDGER_FLOOR.max(if located { LEDGER_K * a.powi(4) } else { a })
}

/// Check a finished run of `model` under `drive` with `opts`: the crank
/// turned at most [`MAX_STEP_ANGLE`] per step at the speeds it reached
/// (rule 19; a constant speed is the one checked before the run, and its
/// θ is exact at any step), and its ledger closes within [`bound`]
/// (rule 20). `Err` names dt and the likely cause.
pub fn check(model: &Model, drive: &Drive, opts: &RunOptions, t: &LedgerTrack) -> Result<()> {
    let (dt, w_max) = (opts.dt, t.w_max);
    let assumed = top_speed(drive, model.c.gr);
    let turned = w_max * dt;
    if !drive.is_constant_speed() && (turned > MAX_STEP_ANGLE || turned.is_nan()) {
        return Err(Error::new(
            "dt",
            Rule::StepTooLong,
            format!(
                "dt={}: the crank reached {} rad/s{}, so a step turned it {} rad (at most \
                 {MAX_STEP_ANGLE}); use dt <= {} s",
                val(dt),
                num(w_max),
                if w_max > assumed {
                    format!(" (the step rule assumed at most {})", num(assumed))
                } else {
                    String::new()
                },
                num(w_max * dt),
                num(MAX_STEP_ANGLE / w_max)
            ),
        ));
    }
    let Some(l) = ledger(model, t) else {
        return Ok(());
    };
    // the speed the step rule let the run reach, or the faster one it did
    let w_ref = if assumed.is_finite() {
        w_max.max(assumed)
    } else {
        w_max
    };
    let allowed = bound(w_ref, dt, opts.locate_events);
    if l.closure <= allowed * l.flowed {
        return Ok(());
    }
    let rel = l.closure / l.flowed;
    // the likely cause, and whether a shorter step is the fix
    let (cause, by_step) = if w_max > 1.5 * assumed {
        let c = format!(
            "the drive ran far outside its range (the crank reached {} rad/s, the step rule \
             assumed at most {})",
            num(w_max),
            num(assumed)
        );
        (c, true)
    } else if l.friction_share > 0.3 {
        let c = format!(
            "stiff friction (mu m4 g l1 = {} N m against a peak drive torque of {} N m)",
            num(model.c.fric * model.c.l1),
            num(t.torque_max)
        );
        (c, true)
    } else if spread(model) > LENGTH_SPREAD {
        let c = format!(
            "the design's lengths span a factor {} (rounding dominates: check their units)",
            num(spread(model))
        );
        (c, false)
    } else {
        (
            "the step is too long for this design's dynamics".to_string(),
            true,
        )
    };
    // RK4's error falls as dt⁴: the step that would bring it inside, halved
    let dt_ok = 0.5 * dt * (allowed / rel).powf(0.25);
    let fix = if by_step && dt_ok.is_finite() && dt_ok > 0.0 {
        format!("; try dt <= {} s", num(dt_ok))
    } else {
        String::new()
    };
    Err(Error::new(
        "dt",
        Rule::LedgerOpen,
        format!(
            "the energy ledger is open by {} of the energy that flowed (at most {} at dt={}): \
             likely cause: {cause}{fix}",
            num(rel),
            num(allowed),
            val(dt)
        ),
    ))
}
