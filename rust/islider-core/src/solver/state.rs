//! The stepping vocabulary shared by the stepper, the metrics and the time
//! series: the integrated state, a node of the solution, a stage change,
//! and the sink that receives them (docs/model.md §6).
//!
//! The state is y = [θ, θ̇, s, ∫τ² dt, ∫i² dt, W_net, W_motor, W_damping,
//! W_friction], s being the drive's own state (DC armature current ia, or
//! the PI integral of the servo's speed loop), W_net = W_motor − W_damping
//! − W_friction the net work the run's own check needs. The energy ledger
//! and the RMS integrals ride in the same RK4 as the motion, so they are
//! as accurate.

use crate::model::dynamics::{Model, ReducedT};
use crate::model::kinematics::{Constraint, Stage};
use crate::model::loads::Loads;
use crate::simd::lanes::F;

/// Length of the integrated state.
pub const NY: usize = 9;
/// State vector.
pub type State = [f64; NY];

/// Index of each state component.
pub mod ix {
    pub const THETA: usize = 0;
    pub const OMEGA: usize = 1;
    pub const DRIVE: usize = 2;
    pub const TORQUE2: usize = 3;
    pub const CURRENT2: usize = 4;
    pub const W_NET: usize = 5;
    pub const W_MOTOR: usize = 6;
    pub const W_DAMPING: usize = 7;
    pub const W_FRICTION: usize = 8;
    /// The leading components the metrics and the run's own check need
    /// (θ, θ̇, s, ∫τ², ∫i², W_net): a batch carries only these; each
    /// component's RK4 update is its own, so the values are the same as in
    /// the full state.
    pub const CHECK_STATE: usize = 6;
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
    /// The guide's friction force on the slider along x [N] (q_fric = f_fric x_D';
    /// ±μ m4 g where x_D' = 0 exactly, and not 0 for a held lane of a mixed SIMD
    /// group: only q_fric and the loads' free slide, which mask those, use it).
    pub f_fric: R,
}
pub type Aux = AuxT<f64>;

impl<const N: usize> AuxT<F<N>> {
    /// What came with lane i's right-hand side.
    #[inline(always)]
    pub fn lane(&self, i: usize) -> Aux {
        AuxT {
            red: self.red.lane(i),
            alpha: self.alpha.0[i],
            torque: self.torque.0[i],
            current: self.current.0[i],
            q_fric: self.q_fric.0[i],
            f_fric: self.f_fric.0[i],
        }
    }
}

/// Lane i of a vector state, as a full state (the components past the
/// vector's zero).
#[inline(always)]
pub fn lane_state<const N: usize, const M: usize>(v: &[F<N>; M], i: usize) -> State {
    std::array::from_fn(|j| if j < M { v[j].0[i] } else { 0.0 })
}

/// One node of the solution: a grid time, or one side of a stage change.
///
/// The crank angle is carried as revolutions + angle: `y[ix::THETA]` is the
/// angle within revolution `rev` (on that revolution's segments, about
/// −1…2π rad), so that its sine, cosine and increments keep full precision
/// however long the run; [`Point::theta`] is the unwrapped angle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point {
    pub t: f64,
    pub y: State,
    /// Revolution number (see `events::Segments`).
    pub rev: i64,
    pub stage: Stage,
    pub aux: Aux,
}

impl Point {
    /// The unwrapped crank angle θ = 2π rev + y[θ] [rad].
    #[inline]
    pub fn theta(&self) -> f64 {
        unwrap(self.rev, self.y[ix::THETA])
    }

    /// Every joint and contact force at this node (docs/model.md §10).
    #[inline(always)]
    pub fn loads(&self, model: &Model) -> Loads {
        model.loads(
            self.stage,
            self.y[ix::THETA],
            &self.aux.red.kin,
            self.y[ix::OMEGA],
            self.aux.alpha,
            self.aux.f_fric,
        )
    }
}

/// The unwrapped crank angle 2π rev + angle [rad].
#[inline]
pub fn unwrap(rev: i64, angle: f64) -> f64 {
    angle + rev as f64 * std::f64::consts::TAU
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
    /// The constraint that engages (docs/model.md §6).
    pub constraint: Constraint,
    /// Slider speed ẋ_D just before and just after the map [m/s].
    pub slider_speed_before: f64,
    pub slider_speed_after: f64,
    /// Magnitude of the impulse the engaging constraint takes [N s]: along
    /// the slide for a stop, along the cylinder for its free length.
    pub constraint_impulse: f64,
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
    /// Whether the run may stop here (after the grid step just sampled).
    fn done(&self) -> bool {
        false
    }
}

/// Two sinks fed together.
impl<A: Sink, B: Sink> Sink for (A, B) {
    #[inline(always)]
    fn sample(&mut self, pt: &Point) {
        self.0.sample(pt);
        self.1.sample(pt);
    }
    #[inline(always)]
    fn event(&mut self, before: &Point, ev: &Event, after: &Point) {
        self.0.event(before, ev, after);
        self.1.event(before, ev, after);
    }
    #[inline(always)]
    fn done(&self) -> bool {
        self.0.done() || self.1.done()
    }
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

/// The power the crank returns to the drive, max(0, −τa θ̇) [W] (the
/// integrand of the regen metric; one expression for every path).
#[inline(always)]
pub fn power_back<R: crate::simd::lanes::Real>(torque: R, omega: R) -> R {
    R::splat(0.0).max(-(torque * omega))
}
