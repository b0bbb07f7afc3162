//! The full time series of a run (what `simulate()` returns): the table
//! of the channels, the channels' values at a node, and the sink that
//! keeps them with the energy ledger and the events (docs/metrics.md).

use crate::dynamics::Model;
use crate::stepping::{ix, time_derivatives, Event, Point, Sink};
use crate::vocab::Entry;
use std::ops::Deref;

macro_rules! channel_table {
    (|$pt:ident, $k:ident, $d:ident| $( $name:ident : $unit:literal, $long:literal = $value:expr; )*) => {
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
        #[derive(Clone, Debug, Default)]
        pub struct Channels { $( pub $name: Vec<f64>, )* }

        impl Channels {
            fn push(&mut self, v: &[f64; N_CHANNELS]) {
                $( self.$name.push(v[Ch::$name as usize]); )*
            }

            /// (name, column) for every channel, in the order of [`CHANNELS`].
            pub fn into_columns(self) -> Vec<(&'static str, Vec<f64>)> {
                vec![ $( (stringify!($name), self.$name), )* ]
            }
        }

        /// The time-series values of a node, in the order of [`CHANNELS`].
        #[inline]
        pub fn channels($pt: &Point) -> [f64; N_CHANNELS] {
            let $k = &$pt.aux.red.kin;
            let $d = time_derivatives($pt);
            [ $( $value, )* ]
        }
    };
}

// each channel: name: unit, long name = its value at a node `pt` (with `k`
// its kinematics and `d` the time derivatives [ẋ, ẍ, φ̇, φ̈, ẋ_D, ẍ_D])
channel_table! {
    |pt, k, d|
    t: "s", "time" = pt.t;
    theta: "rad", "crank angle θ" = pt.y[ix::THETA];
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
}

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

/// Keeps the full time series of a run.
pub struct SeriesSink<'a> {
    pub model: &'a Model,
    pub ts: TimeSeries,
}

impl<'a> SeriesSink<'a> {
    pub fn new(model: &'a Model, capacity: usize) -> Self {
        let mut ts = TimeSeries::default();
        ts.channels.t.reserve(capacity);
        SeriesSink { model, ts }
    }
}

impl Sink for SeriesSink<'_> {
    fn sample(&mut self, pt: &Point) {
        let potential = self
            .model
            .potential(pt.stage, pt.y[ix::THETA].sin(), &pt.aux.red.kin);
        let ts = &mut self.ts;
        let w = pt.y[ix::OMEGA];
        ts.channels.push(&channels(pt));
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
