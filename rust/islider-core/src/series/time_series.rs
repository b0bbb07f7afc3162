//! The full time series of a run (what `simulate()` returns): the table
//! of the channels, the channels' values at a node, the higher derivatives
//! only the series needs (θ⃛ and x_D''', for the slider's jerk), and the
//! sink that keeps them with the energy ledger and the events
//! (docs/metrics.md; docs/model.md §7).

use crate::model::dynamics::Model;
use crate::model::kinematics::third;
use crate::model::loads::Loads;
use crate::simd::lanes::{Real, F};
use crate::solver::state::{ix, time_derivatives, Event, Point, Sink, NY};
use crate::solver::stepper::Stepper;
use crate::vocab::Entry;
use std::ops::Deref;

/// What the jerk channel needs beyond a node: the crank's jerk θ⃛ = dθ̈/dt
/// [rad/s³] and the slider's x_D''' [m/rad³]. Computed here, for the time
/// series and for a batch record that asks for the jerk, never in the
/// integrator (docs/model.md §7).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Higher {
    pub alpha_dot: f64,
    pub xd_ppp: f64,
}

/// Relative size of the time step of θ⃛'s difference: the crank turns at
/// most `JERK_STEP` rad over one step h (see [`Higher::at`]).
pub const JERK_STEP: f64 = 1e-3;

impl Higher {
    /// Not computed (a batch record without the jerk channel).
    pub const NONE: Higher = Higher {
        alpha_dot: f64::NAN,
        xd_ppp: f64::NAN,
    };

    /// θ⃛ and x_D''' at a node of `stepper`'s run.
    ///
    /// θ⃛ is 0 at constant speed. Otherwise θ̈ = f(y) is a function of the
    /// state alone (θ, θ̇ and the drive's s; the stage is the node's), so
    /// θ⃛ = ∇f·ẏ is the derivative of g(h) = f(y + h ẏ) at h = 0, with ẏ
    /// the right-hand side at the node. It is taken as the fourth-order
    /// central difference
    ///
    ///   θ⃛ ≈ [g(−2h) − 8 g(−h) + 8 g(h) − g(2h)] / (12 h),
    ///   h = JERK_STEP / max(|θ̇|, √|θ̈|, 1 s⁻¹),
    ///
    /// (the crank turns at most 10⁻³ rad over h), whose truncation error is
    /// h⁴ g⁽⁵⁾/30 ≈ 10⁻¹³ relative and whose rounding error is about
    /// ε |θ̈| / h, ≈ 10⁻¹² relative to |θ̈| |θ̇|. Each stage's formulas extend
    /// smoothly past its bounds, so the difference is one-sided-smooth at
    /// nodes next to a stage change. Where θ̈ itself is not smooth within
    /// ±2h (the servo's current limit switching in, the friction's tanh over
    /// 10⁻³ m/s of slider speed while the slider nearly stands), the
    /// difference is an average over that interval.
    /// What the slider's jerk channel needs: [`Higher::at`], except that θ⃛
    /// is not computed (left 0) where the slider is held (x_D' = 0): the
    /// jerk x_D''' θ̇³ + 3 x_D'' θ̇ θ̈ + x_D' θ⃛ is 0 there whatever θ⃛ is,
    /// and the difference's four right-hand sides are half a series' cost.
    #[inline(always)]
    pub fn for_slider(stepper: &Stepper, pt: &Point) -> Higher {
        if pt.aux.red.kin.xd_p == 0.0 {
            let (st, ct) = crate::simd::maths::sin_cos(pt.y[ix::THETA]);
            let g = &stepper.model.geom;
            Higher {
                alpha_dot: 0.0,
                xd_ppp: third(g, pt.stage, st, ct, &pt.aux.red.kin).xd_ppp,
            }
        } else {
            Self::at(stepper, pt)
        }
    }

    #[inline(always)]
    pub fn at(stepper: &Stepper, pt: &Point) -> Higher {
        let g = &stepper.model.geom;
        // the same sin θ, cos θ as the node's kinematics (the rhs's)
        let (st, ct) = crate::simd::maths::sin_cos(pt.y[ix::THETA]);
        let xd_ppp = third(g, pt.stage, st, ct, &pt.aux.red.kin).xd_ppp;
        if stepper.drive.is_constant_speed() {
            return Higher {
                alpha_dot: 0.0,
                xd_ppp,
            };
        }
        // ẏ = (θ̇, θ̈, ṡ) at the node: θ̈ is the node's, ṡ the drive's
        let w = pt.y[ix::OMEGA];
        let alpha = pt.aux.alpha;
        let ds = stepper
            .drive
            .eval(stepper.model.c.gr, w, pt.y[ix::DRIVE])
            .ds;
        let dy = [w, alpha, ds];
        let h = JERK_STEP / w.abs().max(alpha.abs().sqrt()).max(1.0);
        // θ̈ at y + j h ẏ for j = −2, −1, 1, 2 (only θ, θ̇ and s enter the
        // right-hand side): four independent evaluations, taken as the four
        // lanes of one with the scalar's bits (tests/integration/jerk.rs; a
        // series sample costs 925 instructions so, 1,190 as four scalar
        // evaluations)
        const J: [f64; 4] = [-2.0, -1.0, 1.0, 2.0];
        let mut y: [F<4>; NY] = std::array::from_fn(|i| F::splat(pt.y[i]));
        for (i, d) in [ix::THETA, ix::OMEGA, ix::DRIVE].into_iter().zip(dy) {
            y[i] = F(std::array::from_fn(|l| pt.y[i] + (J[l] * h) * d));
        }
        let F([m2, m1, p1, p2]) = stepper.alpha_lanes(pt.stage, &y);
        let alpha_dot = (m2 - 8.0 * m1 + 8.0 * p1 - p2) / (12.0 * h);
        Higher { alpha_dot, xd_ppp }
    }
}

macro_rules! channel_table {
    (|$pt:ident, $k:ident, $d:ident, $hi:ident, $ld:ident| $( $name:ident : $unit:literal, $long:literal = $value:expr; )*) => {
        /// The time-series channels: name, unit, long name (in output order).
        pub const CHANNELS: &[Entry] = &[
            $( Entry { name: stringify!($name), unit: $unit, long_name: $long, definition: "" }, )*
        ];

        /// Number of channels.
        pub const N_CHANNELS: usize = [$( stringify!($name), )*].len();

        /// Index of each channel in [`CHANNELS`].
        #[allow(non_camel_case_types)]
        #[repr(usize)]
        #[derive(Clone, Copy, Debug)]
        pub enum Ch { $( $name, )* }

        /// The channels of a run, one column each, on the grid t_k.
        #[allow(non_snake_case)]
        #[derive(Clone, Debug, Default)]
        pub struct Channels { $( pub $name: Vec<f64>, )* }

        impl Channels {
            #[inline(always)]
            fn push(&mut self, v: &[f64; N_CHANNELS]) {
                $( self.$name.push(v[Ch::$name as usize]); )*
            }

            /// Room for `n` more nodes in every channel.
            fn reserve(&mut self, n: usize) {
                $( self.$name.reserve(n); )*
            }

            /// (name, column) for every channel, in the order of [`CHANNELS`].
            pub fn into_columns(self) -> Vec<(&'static str, Vec<f64>)> {
                vec![ $( (stringify!($name), self.$name), )* ]
            }
        }

        /// The time-series values of a node, in the order of [`CHANNELS`]
        /// (`hi`: the node's [`Higher`] derivatives, or [`Higher::NONE`];
        /// `ld`: its loads, [`Point::loads`], or [`Loads::default`] when no
        /// load channel is wanted).
        #[inline(always)]
        pub fn channels($pt: &Point, $hi: &Higher, $ld: &Loads) -> [f64; N_CHANNELS] {
            let $k = &$pt.aux.red.kin;
            let $d = time_derivatives($pt);
            [ $( $value, )* ]
        }
    };
}

// each channel: name: unit, long name = its value at a node `pt` (with `k`
// its kinematics, `d` the time derivatives [ẋ, ẍ, φ̇, φ̈, ẋ_D, ẍ_D] and `hi`
// θ⃛ and x_D''', `ld` the loads, docs/model.md §10)
channel_table! {
    |pt, k, d, hi, ld|
    t: "s", "time" = pt.t;
    theta: "rad", "crank angle θ (unwrapped)" = pt.theta();
    omega: "rad/s", "crank speed θ̇" = pt.y[ix::OMEGA];
    alpha: "rad/s^2", "crank acceleration θ̈" = pt.aux.alpha;
    stage: "1", "stage (1 right stop, 2 left stop, 3 free slide)" = pt.stage as f64;
    x: "m", "cylinder length x" = k.x;
    x_dot: "m/s", "cylinder length rate ẋ" = d[0];
    x_ddot: "m/s^2", "cylinder length acceleration ẍ" = d[1];
    phi: "rad", "rod angle φ" = k.phi();
    phi_dot: "rad/s", "rod angular speed φ̇" = d[2];
    phi_ddot: "rad/s^2", "rod angular acceleration φ̈" = d[3];
    xd: "m", "slider position x_D" = k.xd;
    xd_dot: "m/s", "slider speed ẋ_D" = d[4];
    xd_ddot: "m/s^2", "slider acceleration ẍ_D" = d[5];
    torque: "N m", "drive torque on the crank τa" = pt.aux.torque;
    current: "A", "motor current" = pt.aux.current;
    // x⃛_D = x_D''' θ̇³ + 3 x_D'' θ̇ θ̈ + x_D' θ⃛ (θ⃛: Higher::at)
    xd_dddot: "m/s^3", "slider jerk d³x_D/dt³" = {
        let (w, a) = (pt.y[ix::OMEGA], pt.aux.alpha);
        hi.xd_ppp * w * w * w + 3.0 * k.xd_pp * w * a + k.xd_p * hi.alpha_dot
    };
    // the loads (frame: x along the slide towards the stops, y up, origin O)
    f_O_x: "N", "force of the ground on the crank at O, x" = ld.f_o[0];
    f_O_y: "N", "force of the ground on the crank at O, y" = ld.f_o[1];
    f_A_x: "N", "force of the crank on rod AB at A, x" = ld.f_a[0];
    f_A_y: "N", "force of the crank on rod AB at A, y" = ld.f_a[1];
    f_D_x: "N", "force of rod CD on the slider at D, x" = ld.f_d[0];
    f_D_y: "N", "force of rod CD on the slider at D, y" = ld.f_d[1];
    f_cyl: "N", "cylinder axial force (+ compression)" = ld.f_cyl;
    f_cyl_side: "N", "force across the cylinder's axis at its telescopic joint" = ld.f_cyl_side;
    m_cyl: "N m", "bending moment at the cylinder's telescopic joint" = ld.m_cyl;
    f_guide: "N", "guide normal force on the slider (+ up)" = ld.f_guide;
    f_friction: "N", "guide friction force on the slider, along x" = ld.f_friction;
    f_stop: "N", "active stop's force on the slider (+ pushing)" = ld.f_stop;
}

/// The first load channel: channels from here on need [`Point::loads`].
pub const FIRST_LOAD_CHANNEL: usize = Ch::f_O_x as usize;

/// Time series of a run on the grid t_k: the channels (reached as fields
/// through `Deref`: `ts.omega`), the drive's state, the energy ledger and
/// the events.
#[derive(Clone, Debug, Default)]
pub struct TimeSeries {
    pub channels: Channels,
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

impl Deref for TimeSeries {
    type Target = Channels;
    fn deref(&self) -> &Channels {
        &self.channels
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
                let flow =
                    self.w_motor[i] - self.w_damping[i] - self.w_friction[i] - self.impact_loss[i];
                (e - e0 - flow).abs()
            })
            .fold(0.0, f64::max)
    }
}

/// Keeps the full time series of a run (of `stepper`, which also gives θ⃛).
pub struct SeriesSink<'a> {
    pub stepper: &'a Stepper<'a>,
    pub ts: TimeSeries,
}

impl<'a> SeriesSink<'a> {
    pub fn new(stepper: &'a Stepper<'a>, capacity: usize) -> Self {
        let mut ts = TimeSeries::default();
        ts.channels.reserve(capacity);
        for v in [
            &mut ts.drive_state,
            &mut ts.kinetic,
            &mut ts.potential,
            &mut ts.w_motor,
            &mut ts.w_damping,
            &mut ts.w_friction,
            &mut ts.impact_loss,
        ] {
            v.reserve(capacity);
        }
        SeriesSink { stepper, ts }
    }

    fn model(&self) -> &Model {
        self.stepper.model
    }
}

impl Sink for SeriesSink<'_> {
    #[inline(always)]
    fn sample(&mut self, pt: &Point) {
        let potential = self
            .model()
            .potential(pt.stage, pt.y[ix::THETA].sin(), &pt.aux.red.kin);
        let hi = Higher::for_slider(self.stepper, pt);
        let ld = pt.loads(self.model());
        let ts = &mut self.ts;
        let w = pt.y[ix::OMEGA];
        ts.channels.push(&channels(pt, &hi, &ld));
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
