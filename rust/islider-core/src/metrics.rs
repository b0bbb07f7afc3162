//! Summary metrics per revolution (docs/metrics.md), computed while the
//! run streams past, so the batch path stores nothing per step.
//!
//! A revolution runs from one forward crossing of θ4 (entry into stage 1)
//! to the next, 2π further on (a crank rocking back and forth across θ4
//! starts no new revolution); it includes the impact at the crossing that starts it, not
//! the one that ends it. Peaks are max |q| over the nodes of the revolution
//! (grid times and the one-sided values at each stage change); RMS values
//! come from the integrals ∫q² dt carried in the RK4 state.

use crate::stepping::{ix, time_derivatives, Event, Point, Sink};
use crate::vocab::Entry;
use std::f64::consts::TAU;

macro_rules! metric_table {
    ($( $name:ident : $unit:literal, $long:literal, $def:literal; )*) => {
        /// Metrics of one revolution (or their average over revolutions).
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct RevStats {
            $( #[doc = $def] pub $name: f64, )*
        }

        /// The per-revolution metrics: name, unit, long name, definition.
        pub const REV_METRICS: &[Entry] = &[
            $( Entry { name: stringify!($name), unit: $unit, long_name: $long, definition: $def }, )*
        ];

        /// Number of per-revolution metrics.
        pub const N_REV: usize = [$( stringify!($name), )*].len();

        impl RevStats {
            pub const NAN: RevStats = RevStats { $( $name: f64::NAN, )* };

            pub fn to_array(&self) -> [f64; N_REV] {
                [$( self.$name, )*]
            }

            fn from_array(a: &[f64; N_REV]) -> Self {
                let mut it = a.iter().copied();
                RevStats { $( $name: it.next().unwrap_or(f64::NAN), )* }
            }
        }
    };
}

metric_table! {
    dwell_right: "s", "dwell time at the right stop", "time in stage 1 (held at the right stop) during the revolution";
    dwell_left: "s", "dwell time at the left stop", "time in stage 2 (held at the left stop) during the revolution";
    period: "s", "cycle period", "duration of the revolution, from a forward crossing of θ4 to the next one 2π later";
    omega_mean: "rad/s", "mean crank speed", "2π / period";
    omega_fluctuation: "1", "crank speed fluctuation (max-min)/mean", "(max θ̇ − min θ̇) / omega_mean over the revolution";
    torque_peak: "N m", "peak drive torque", "max |τa| over the revolution's nodes";
    torque_rms: "N m", "RMS drive torque", "sqrt(∫τa² dt / period) over the revolution";
    current_peak: "A", "peak motor current", "max |i| over the revolution's nodes";
    current_rms: "A", "RMS motor current", "sqrt(∫i² dt / period) over the revolution";
    accel_peak: "m/s^2", "peak slider acceleration", "max |ẍ_D| over the revolution's nodes";
    x_min: "m", "minimum cylinder length", "min x over the revolution's nodes";
    x_max: "m", "maximum cylinder length", "max x over the revolution's nodes";
    impact_loss: "J", "energy lost at impacts per revolution", "sum of the energy the impact law removes at the revolution's stage changes (the one that starts it included)";
}

/// Names of the per-revolution metrics in output order (the `_avg`
/// versions follow, then `revolutions`: see [`columns`]).
pub const METRIC_NAMES: [&str; N_REV] = {
    let mut n = [""; N_REV];
    let mut i = 0;
    while i < N_REV {
        n[i] = REV_METRICS[i].name;
        i += 1;
    }
    n
};

/// Number of values [`Metrics::to_array`] gives: the last revolution's,
/// their averages, and the count of revolutions.
pub const N_METRICS: usize = 2 * N_REV + 1;

/// One metric column of a batch or a run: name, unit, long name, definition.
#[derive(Clone, Debug, PartialEq)]
pub struct Column {
    pub name: String,
    pub unit: &'static str,
    pub long_name: String,
    pub definition: String,
}

/// The metric columns in the order of [`Metrics::to_array`]: each metric
/// of the last complete revolution, each `_avg` over all complete
/// revolutions, then `revolutions`.
pub fn columns() -> Vec<Column> {
    let last = REV_METRICS.iter().map(|e| Column {
        name: e.name.to_string(),
        unit: e.unit,
        long_name: e.long_name.to_string(),
        definition: format!(
            "{}; of the last complete revolution before t_end",
            e.definition
        ),
    });
    let avg = REV_METRICS.iter().map(|e| Column {
        name: format!("{}_avg", e.name),
        unit: e.unit,
        long_name: format!("{} (mean over revolutions)", e.long_name),
        definition: format!("{}; mean over all complete revolutions", e.definition),
    });
    let count = std::iter::once(Column {
        name: "revolutions".to_string(),
        unit: "1",
        long_name: "complete revolutions".to_string(),
        definition: "number of complete revolutions before t_end".to_string(),
    });
    last.chain(avg).chain(count).collect()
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
    pub const NAN: Metrics = Metrics {
        last: RevStats::NAN,
        avg: RevStats::NAN,
        revolutions: 0,
    };

    /// [last (N_REV), avg (N_REV), revolutions]: the order of [`columns`].
    pub fn to_array(&self) -> [f64; N_METRICS] {
        let mut out = [0.0; N_METRICS];
        out[..N_REV].copy_from_slice(&self.last.to_array());
        out[N_REV..2 * N_REV].copy_from_slice(&self.avg.to_array());
        out[2 * N_REV] = self.revolutions as f64;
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
        self.observe_values(
            pt.y[ix::OMEGA],
            pt.aux.torque,
            pt.aux.current,
            d[5],
            pt.aux.red.kin.x,
        );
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
    sum: [f64; N_REV],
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
                let mut avg = [0.0; N_REV];
                for (a, s) in avg.iter_mut().zip(self.sum.iter()) {
                    *a = s / n;
                }
                Metrics {
                    last,
                    avg: RevStats::from_array(&avg),
                    revolutions: self.count,
                }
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
