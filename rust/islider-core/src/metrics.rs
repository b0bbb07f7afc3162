//! Summary metrics per revolution (MODEL.md section 7), computed while the
//! run streams past, so the batch path stores nothing per step.
//!
//! A revolution runs from one forward crossing of θ4 (entry into stage 1)
//! to the next, 2π further on (a crank rocking back and forth across θ4
//! starts no new revolution); it includes the impact at the crossing that starts it, not
//! the one that ends it. Peaks are max |q| over the nodes of the revolution
//! (grid times and the one-sided values at each stage change); RMS values
//! come from the integrals ∫q² dt carried in the RK4 state.

use crate::integrator::{ix, time_derivatives, Event, Point, Sink};
use std::f64::consts::TAU;

/// Metrics of one revolution (or their average over revolutions).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RevStats {
    /// Time in stage 1, at the right stop [s].
    pub dwell_right: f64,
    /// Time in stage 2, at the left stop [s].
    pub dwell_left: f64,
    /// Revolution period [s].
    pub period: f64,
    /// Mean crank speed 2π/period [rad/s].
    pub omega_mean: f64,
    /// (max θ̇ − min θ̇)/omega_mean [-].
    pub omega_fluctuation: f64,
    /// max |τa| [N m].
    pub torque_peak: f64,
    /// sqrt(∫τa² dt / period) [N m].
    pub torque_rms: f64,
    /// max |i| [A].
    pub current_peak: f64,
    /// sqrt(∫i² dt / period) [A].
    pub current_rms: f64,
    /// max |ẍ_D| [m/s²].
    pub accel_peak: f64,
    /// Cylinder length range [m].
    pub x_min: f64,
    pub x_max: f64,
    /// Energy lost at the impacts of the revolution [J].
    pub impact_loss: f64,
}

/// Metric names in output order (the `_avg` versions follow, then
/// `revolutions`).
pub const METRIC_NAMES: [&str; 13] = [
    "dwell_right",
    "dwell_left",
    "period",
    "omega_mean",
    "omega_fluctuation",
    "torque_peak",
    "torque_rms",
    "current_peak",
    "current_rms",
    "accel_peak",
    "x_min",
    "x_max",
    "impact_loss",
];

/// Units of [`METRIC_NAMES`].
pub const METRIC_UNITS: [&str; 13] =
    ["s", "s", "s", "rad/s", "1", "N m", "N m", "A", "A", "m/s^2", "m", "m", "J"];

/// Number of values [`Metrics::to_array`] gives: 13 last, 13 averages, revolutions.
pub const N_METRICS: usize = 27;

impl RevStats {
    pub const NAN: RevStats = RevStats {
        dwell_right: f64::NAN,
        dwell_left: f64::NAN,
        period: f64::NAN,
        omega_mean: f64::NAN,
        omega_fluctuation: f64::NAN,
        torque_peak: f64::NAN,
        torque_rms: f64::NAN,
        current_peak: f64::NAN,
        current_rms: f64::NAN,
        accel_peak: f64::NAN,
        x_min: f64::NAN,
        x_max: f64::NAN,
        impact_loss: f64::NAN,
    };

    pub fn to_array(&self) -> [f64; 13] {
        [
            self.dwell_right,
            self.dwell_left,
            self.period,
            self.omega_mean,
            self.omega_fluctuation,
            self.torque_peak,
            self.torque_rms,
            self.current_peak,
            self.current_rms,
            self.accel_peak,
            self.x_min,
            self.x_max,
            self.impact_loss,
        ]
    }

    fn from_array(a: &[f64; 13]) -> Self {
        RevStats {
            dwell_right: a[0],
            dwell_left: a[1],
            period: a[2],
            omega_mean: a[3],
            omega_fluctuation: a[4],
            torque_peak: a[5],
            torque_rms: a[6],
            current_peak: a[7],
            current_rms: a[8],
            accel_peak: a[9],
            x_min: a[10],
            x_max: a[11],
            impact_loss: a[12],
        }
    }
}

/// Metrics of a run: the last complete revolution, the mean over all
/// complete revolutions, and their number.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Metrics {
    pub last: RevStats,
    pub avg: RevStats,
    pub revolutions: usize,
}

impl Metrics {
    /// All metrics, no complete revolution: NaN everywhere.
    pub const NAN: Metrics = Metrics { last: RevStats::NAN, avg: RevStats::NAN, revolutions: 0 };

    /// [last (13), avg (13), revolutions].
    pub fn to_array(&self) -> [f64; N_METRICS] {
        let mut out = [0.0; N_METRICS];
        out[..13].copy_from_slice(&self.last.to_array());
        out[13..26].copy_from_slice(&self.avg.to_array());
        out[26] = self.revolutions as f64;
        out
    }
}

/// The revolution being accumulated.
#[derive(Clone, Copy, Debug)]
struct Open {
    t_start: f64,
    torque2_start: f64,
    current2_start: f64,
    dwell: [f64; 2],
    seg_t0: f64,
    w_min: f64,
    w_max: f64,
    torque_peak: f64,
    current_peak: f64,
    accel_peak: f64,
    x_min: f64,
    x_max: f64,
    loss: f64,
}

impl Open {
    fn start(pt: &Point) -> Self {
        Open {
            t_start: pt.t,
            torque2_start: pt.y[ix::TORQUE2],
            current2_start: pt.y[ix::CURRENT2],
            dwell: [0.0; 2],
            seg_t0: pt.t,
            w_min: f64::INFINITY,
            w_max: f64::NEG_INFINITY,
            torque_peak: 0.0,
            current_peak: 0.0,
            accel_peak: 0.0,
            x_min: f64::INFINITY,
            x_max: f64::NEG_INFINITY,
            loss: 0.0,
        }
    }

    #[inline]
    fn observe(&mut self, pt: &Point) {
        let d = time_derivatives(pt);
        self.observe_values(pt.y[ix::OMEGA], pt.aux.torque, pt.aux.current, d[5], pt.aux.red.kin.x);
    }

    #[inline(always)]
    fn observe_values(&mut self, w: f64, torque: f64, current: f64, accel: f64, x: f64) {
        self.w_min = self.w_min.min(w);
        self.w_max = self.w_max.max(w);
        self.torque_peak = self.torque_peak.max(torque.abs());
        self.current_peak = self.current_peak.max(current.abs());
        self.accel_peak = self.accel_peak.max(accel.abs());
        self.x_min = self.x_min.min(x);
        self.x_max = self.x_max.max(x);
    }

    fn close(&self, end: &Point, theta_span: f64) -> RevStats {
        let period = end.t - self.t_start;
        let omega_mean = theta_span / period;
        RevStats {
            dwell_right: self.dwell[0],
            dwell_left: self.dwell[1],
            period,
            omega_mean,
            omega_fluctuation: (self.w_max - self.w_min) / omega_mean,
            torque_peak: self.torque_peak,
            torque_rms: ((end.y[ix::TORQUE2] - self.torque2_start) / period).sqrt(),
            current_peak: self.current_peak,
            current_rms: ((end.y[ix::CURRENT2] - self.current2_start) / period).sqrt(),
            accel_peak: self.accel_peak,
            x_min: self.x_min,
            x_max: self.x_max,
            impact_loss: self.loss,
        }
    }
}

/// Streams a run into [`Metrics`].
#[derive(Clone, Debug, Default)]
pub struct MetricsSink {
    open: Option<Open>,
    last: Option<RevStats>,
    sum: [f64; 13],
    count: usize,
}

impl MetricsSink {
    /// A grid sample given by its values: θ̇, τa, i, ẍ_D (computed as
    /// x_D' θ̈ + x_D'' θ̇², as [`time_derivatives`] does) and x.
    #[inline(always)]
    pub fn sample_values(&mut self, w: f64, torque: f64, current: f64, accel: f64, x: f64) {
        if let Some(open) = self.open.as_mut() {
            open.observe_values(w, torque, current, accel, x);
        }
    }

    pub fn finish(&self) -> Metrics {
        match self.last {
            None => Metrics::NAN,
            Some(last) => {
                let n = self.count as f64;
                let mut avg = [0.0; 13];
                for (a, s) in avg.iter_mut().zip(self.sum.iter()) {
                    *a = s / n;
                }
                Metrics { last, avg: RevStats::from_array(&avg), revolutions: self.count }
            }
        }
    }
}

impl Sink for MetricsSink {
    #[inline]
    fn sample(&mut self, pt: &Point) {
        if let Some(open) = self.open.as_mut() {
            open.observe(pt);
        }
    }

    fn event(&mut self, before: &Point, ev: &Event, after: &Point) {
        if let Some(open) = self.open.as_mut() {
            open.observe(before);
            if ev.from_stage == 1 || ev.from_stage == 2 {
                open.dwell[(ev.from_stage - 1) as usize] += ev.t - open.seg_t0;
            }
            open.seg_t0 = ev.t;
            if ev.revolution_start {
                let stats = open.close(before, TAU);
                for (s, v) in self.sum.iter_mut().zip(stats.to_array().iter()) {
                    *s += v;
                }
                self.count += 1;
                self.last = Some(stats);
            }
        }
        if ev.revolution_start {
            self.open = Some(Open::start(after));
        }
        if let Some(open) = self.open.as_mut() {
            open.observe(after);
            open.loss += ev.energy_lost;
        }
    }
}
