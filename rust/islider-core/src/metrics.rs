//! Summary metrics per revolution (docs/metrics.md), computed while the
//! run streams past, so the batch path stores nothing per step.
//!
//! A revolution runs from one forward crossing of θ4 (entry into stage 1)
//! to the next, 2π further on (a crank rocking back and forth across θ4
//! starts no new revolution); it includes the impact at the crossing that starts it, not
//! the one that ends it. Peaks are max |q| over the nodes of the revolution
//! (grid times and the one-sided values at each stage change); RMS values
//! come from the integrals ∫q² dt carried in the RK4 state.

use crate::drives::{Drive, PmControl};
use crate::error::{Error, Result, Rule};
use crate::model::kinematics::Constraint;
use crate::options::{RunOptions, Until, SETTLE_BAND, SETTLE_NOISE};
use crate::solver::state::{ix, power_back, time_derivatives, Event, Point, Sink};
use crate::vocab::{lookup, Entry};
use std::f64::consts::TAU;

crate::options::choice!(
    /// How a metric converges as the step h shrinks (docs/accuracy.md): the
    /// classification `tol` relies on, one per metric in its table.
    Accuracy, "accuracy", {
        /// From the located events and the integrals carried in the RK4
        /// state (times, mean speed, RMS values, impact speeds, impulses and
        /// losses): error O(h⁴). These are what `tol` covers.
        Events = "events",
        /// Sampled at the grid nodes (an extreme, or the time it is reached)
        /// or summed by trapezoids over them: error O(h²) (a node's time
        /// O(h)). Not covered by `tol`.
        Grid = "grid",
        /// A count, a flag or a revolution picked by a threshold
        /// (revolutions, settled, t_settle): exact, or off by a whole
        /// revolution where the threshold is met differently. Not covered.
        Discrete = "discrete",
        /// No discretization error: from the kinematics alone (the load
        /// inertia) or the run's own step and error estimate.
        Exact = "exact",
    }
);

impl Accuracy {
    /// What the class means, in words (exported with the metric table).
    pub fn text(self) -> &'static str {
        match self {
            Accuracy::Events => "from located events and the integrals in the RK4 state: error O(h^4); covered by tol",
            Accuracy::Grid => "sampled at the grid nodes or summed by trapezoids over them: error O(h^2) (a node's time O(h)); not covered by tol",
            Accuracy::Discrete => "a count, a flag or a revolution picked by a threshold: exact, or off by a whole revolution; not covered by tol",
            Accuracy::Exact => "no discretization error: kinematic, or the run's own step and error estimate",
        }
    }
}

macro_rules! metric_table {
    ($( $name:ident : $unit:literal, $acc:ident, $long:literal, $def:literal; )*) => {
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

        /// How each per-revolution metric converges with the step, in the
        /// order of [`REV_METRICS`] (its `_avg` version the same way).
        pub const REV_ACCURACY: [Accuracy; N_REV] = [$( Accuracy::$acc, )*];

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
    dwell_right: "s", Events, "dwell time at the right stop", "time in stage 1 (held at the right stop) during the revolution";
    dwell_left: "s", Events, "dwell time at the left stop", "time in stage 2 (held at the left stop) during the revolution";
    period: "s", Events, "cycle period", "duration of the revolution, from a forward crossing of θ4 to the next one 2π later";
    omega_mean: "rad/s", Events, "mean crank speed", "2π / period";
    omega_fluctuation: "1", Grid, "crank speed fluctuation (max-min)/mean", "(max θ̇ − min θ̇) / omega_mean over the revolution";
    torque_peak: "N m", Grid, "peak drive torque", "max |τa| over the revolution's nodes";
    torque_rms: "N m", Events, "RMS drive torque", "sqrt(∫τa² dt / period) over the revolution";
    current_peak: "A", Grid, "peak motor current", "max |i| over the revolution's nodes";
    current_rms: "A", Events, "RMS motor current", "sqrt(∫i² dt / period) over the revolution";
    accel_peak: "m/s^2", Grid, "peak slider acceleration", "max |ẍ_D| over the revolution's nodes";
    x_min: "m", Grid, "minimum cylinder length", "min x over the revolution's nodes";
    x_max: "m", Grid, "maximum cylinder length", "max x over the revolution's nodes";
    impact_loss: "J", Events, "energy lost at impacts per revolution", "sum of the energy the impact law removes at the revolution's stage changes (the one that starts it included)";
    speed_peak: "rad/s", Grid, "peak crank speed", "max |θ̇| over the revolution's nodes (the motor shaft turns gr times faster)";
    regen_energy: "J", Grid, "energy returned to the drive per revolution", "∫ max(0, −τa θ̇) dt over the revolution (trapezoids over its nodes): the mechanical energy the crank drives back into the motor (what a braking resistor must take, less the winding losses)";
    hit_speed_right: "m/s", Events, "slider speed arriving at the right stop", "max |ẋ_D| just before the slider meets the right stop during the revolution (NaN if it does not)";
    hit_speed_left: "m/s", Events, "slider speed arriving at the left stop", "max |ẋ_D| just before the slider meets the left stop during the revolution (NaN if it does not)";
    hit_impulse_right: "N s", Events, "impulse the right stop takes", "max over the revolution's arrivals at the right stop of the impulse the stop takes (docs/model.md §6)";
    hit_impulse_left: "N s", Events, "impulse the left stop takes", "max over the revolution's arrivals at the left stop of the impulse the stop takes (docs/model.md §6)";
    hit_loss_right: "J", Events, "energy lost arriving at the right stop", "sum of the energy lost at the revolution's arrivals at the right stop (entries into stage 1)";
    hit_loss_left: "J", Events, "energy lost arriving at the left stop", "sum of the energy lost at the revolution's arrivals at the left stop (entries into stage 2)";
    leave_loss_right: "J", Events, "energy lost leaving the right stop", "sum of the energy lost where the cylinder reaches its free length as the slider leaves the right stop (stage 1 to 3)";
    leave_loss_left: "J", Events, "energy lost leaving the left stop", "sum of the energy lost where the cylinder reaches its free length as the slider leaves the left stop (stage 2 to 3)";
}

macro_rules! run_table {
    ($( $name:ident : $unit:literal, $acc:ident, $long:literal, $def:literal; )*) => {
        /// Metrics of the whole run (not per revolution).
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct RunStats {
            $( #[doc = $def] pub $name: f64, )*
        }

        /// The run-level metrics: name, unit, long name, definition.
        pub const RUN_METRICS: &[Entry] = &[
            $( Entry { name: stringify!($name), unit: $unit, long_name: $long, definition: $def }, )*
        ];

        /// Number of run-level metrics.
        pub const N_RUN: usize = [$( stringify!($name), )*].len();

        /// How each run-level metric converges with the step, in the order
        /// of [`RUN_METRICS`].
        pub const RUN_ACCURACY: [Accuracy; N_RUN] = [$( Accuracy::$acc, )*];

        impl RunStats {
            pub const NAN: RunStats = RunStats { $( $name: f64::NAN, )* };

            pub fn to_array(&self) -> [f64; N_RUN] {
                [$( self.$name, )*]
            }
        }
    };
}

run_table! {
    revolutions: "1", Discrete, "complete revolutions", "number of complete revolutions before the run stopped (at t_end, or once settled)";
    settled: "1", Discrete, "settled (1) or not (0)", "1 if the start state (θ̇ and the drive's state) of the reported revolution is within settle_tol of the periodic orbit, by the geometric extrapolation of docs/metrics.md; 0 if not";
    t_settle: "s", Discrete, "settling time", "middle of the first revolution from which every one-revolution mean crank speed stays within ±2 % of the reported revolution's";
    torque_peak_run: "N m", Grid, "peak drive torque of the run", "max |τa| over every node of the run, start-up included";
    t_torque_peak_run: "s", Grid, "time of the run's peak torque", "the first time |τa| reaches torque_peak_run";
    current_peak_run: "A", Grid, "peak motor current of the run", "max |i| over every node of the run, start-up included";
    t_current_peak_run: "s", Grid, "time of the run's peak current", "the first time |i| reaches current_peak_run";
    j_load_min: "kg m^2", Exact, "minimum load inertia at the motor shaft", "min over θ of (M̂(θ) − Jm gr²)/gr²: the mechanism's reduced mass without the rotor, reflected to the motor shaft";
    j_load_max: "kg m^2", Exact, "maximum load inertia at the motor shaft", "max over θ of (M̂(θ) − Jm gr²)/gr²";
    inertia_ratio: "1", Exact, "load-to-rotor inertia ratio", "j_load_max / Jm (NaN at constant speed, where there is no rotor)";
    dt: "s", Exact, "step of the run", "the RK4 grid step the run used: the option dt, or with tol the step chosen for this design (docs/accuracy.md)";
    error_estimate: "1", Exact, "estimated relative error", "with tol, the estimated relative error of the metrics of accuracy class events at the step used, from two runs at h and 2h (Richardson, order 4; docs/accuracy.md); NaN without tol";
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

/// Number of values [`Metrics::to_array`] gives: the reported revolution's,
/// their averages, and the run-level metrics.
pub const N_METRICS: usize = 2 * N_REV + N_RUN;

/// One metric column of a batch or a run: name, unit, long name, definition.
#[derive(Clone, Debug, PartialEq)]
pub struct Column {
    pub name: String,
    pub unit: &'static str,
    pub long_name: String,
    pub definition: String,
    /// How it converges with the step (which metrics `tol` covers).
    pub accuracy: Accuracy,
}

/// The metric columns in the order of [`Metrics::to_array`]: each metric
/// of the reported revolution (the last complete one; with
/// `until="settled"` the settled one), each `_avg` over all complete
/// revolutions, then the run-level metrics ([`RUN_METRICS`]).
pub fn columns() -> Vec<Column> {
    let last = REV_METRICS
        .iter()
        .zip(REV_ACCURACY)
        .map(|(e, accuracy)| Column {
            name: e.name.to_string(),
            unit: e.unit,
            long_name: e.long_name.to_string(),
            definition: format!(
                "{}; of the last complete revolution (with until=\"settled\", the settled one)",
                e.definition
            ),
            accuracy,
        });
    let avg = REV_METRICS
        .iter()
        .zip(REV_ACCURACY)
        .map(|(e, accuracy)| Column {
            name: format!("{}_avg", e.name),
            unit: e.unit,
            long_name: format!("{} (mean over revolutions)", e.long_name),
            definition: format!("{}; mean over all complete revolutions", e.definition),
            accuracy,
        });
    let run = RUN_METRICS
        .iter()
        .zip(RUN_ACCURACY)
        .map(|(e, accuracy)| Column {
            name: e.name.to_string(),
            unit: e.unit,
            long_name: e.long_name.to_string(),
            definition: e.definition.to_string(),
            accuracy,
        });
    last.chain(avg).chain(run).collect()
}

/// Index of a metric column by name (see [`columns`]).
pub fn column_index(name: &str) -> Option<usize> {
    if let Some(i) = REV_METRICS.iter().position(|e| e.name == name) {
        return Some(i);
    }
    if let Some(base) = name.strip_suffix("_avg") {
        if let Some(i) = REV_METRICS.iter().position(|e| e.name == base) {
            return Some(N_REV + i);
        }
    }
    RUN_METRICS
        .iter()
        .position(|e| e.name == name)
        .map(|i| 2 * N_REV + i)
}

/// Metrics of a run: the reported revolution, the mean over all complete
/// revolutions, and the run-level metrics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Metrics {
    pub last: RevStats,
    pub avg: RevStats,
    pub run: RunStats,
}

impl Metrics {
    /// All metrics, no complete revolution: NaN everywhere, 0 revolutions.
    pub const NAN: Metrics = Metrics {
        last: RevStats::NAN,
        avg: RevStats::NAN,
        run: RunStats {
            revolutions: 0.0,
            ..RunStats::NAN
        },
    };

    /// The metrics of a design that broke a rule: none at all, NaN
    /// everywhere (revolutions included: it did not run 0 of them).
    pub const INVALID: Metrics = Metrics {
        last: RevStats::NAN,
        avg: RevStats::NAN,
        run: RunStats::NAN,
    };

    /// Number of complete revolutions.
    pub fn revolutions(&self) -> usize {
        self.run.revolutions as usize
    }

    /// [last (N_REV), avg (N_REV), run (N_RUN)]: the order of [`columns`].
    pub fn to_array(&self) -> [f64; N_METRICS] {
        let mut out = [0.0; N_METRICS];
        out[..N_REV].copy_from_slice(&self.last.to_array());
        out[N_REV..2 * N_REV].copy_from_slice(&self.avg.to_array());
        out[2 * N_REV..].copy_from_slice(&self.run.to_array());
        out
    }
}

/// The revolution being accumulated.
#[derive(Clone, Copy, Debug)]
struct Open {
    t_start: f64,
    torque2_start: f64,
    current2_start: f64,
    regen_start: f64,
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
    /// Per stop (right, left): arrival speed, impulse, loss; leaving loss.
    hit_speed: [f64; 2],
    hit_impulse: [f64; 2],
    hit_loss: [f64; 2],
    leave_loss: [f64; 2],
}

impl Open {
    /// A revolution starting at `pt`, the regen sum standing at `regen`.
    fn start(pt: &Point, regen: f64) -> Self {
        Open {
            t_start: pt.t,
            torque2_start: pt.y[ix::TORQUE2],
            current2_start: pt.y[ix::CURRENT2],
            regen_start: regen,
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
            hit_speed: [f64::NAN; 2],
            hit_impulse: [f64::NAN; 2],
            hit_loss: [0.0; 2],
            leave_loss: [0.0; 2],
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

    /// What a stage change gives the stop metrics.
    fn take_event(&mut self, ev: &Event) {
        self.loss += ev.energy_lost;
        let side = match ev.constraint {
            Constraint::RightStop => Some((0, true)),
            Constraint::LeftStop => Some((1, true)),
            Constraint::CylinderFreeLength => Some((if ev.from_stage == 1 { 0 } else { 1 }, false)),
            Constraint::None => None,
        };
        match side {
            Some((i, true)) => {
                self.hit_speed[i] = self.hit_speed[i].max(ev.slider_speed_before.abs());
                self.hit_impulse[i] = self.hit_impulse[i].max(ev.constraint_impulse);
                self.hit_loss[i] += ev.energy_lost;
            }
            Some((i, false)) => self.leave_loss[i] += ev.energy_lost,
            None => {}
        }
    }

    /// The revolution's metrics, ending at `end` with the regen sum at `regen`.
    fn close(&self, end: &Point, theta_span: f64, regen: f64) -> RevStats {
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
            speed_peak: self.w_min.abs().max(self.w_max.abs()),
            regen_energy: regen - self.regen_start,
            hit_speed_right: self.hit_speed[0],
            hit_speed_left: self.hit_speed[1],
            hit_impulse_right: self.hit_impulse[0],
            hit_impulse_left: self.hit_impulse[1],
            hit_loss_right: self.hit_loss[0],
            hit_loss_left: self.hit_loss[1],
            leave_loss_right: self.leave_loss[0],
            leave_loss_left: self.leave_loss[1],
        }
    }
}

/// When a run counts as settled, and whether it stops there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SettleRule {
    /// Relative tolerance on the distance from the periodic orbit.
    pub tol: f64,
    /// Stop the run once settled (`until = "settled"`).
    pub stop: bool,
    /// Amperes per unit of the drive's own state (1 for the DC armature
    /// current, ki for the servo's PI integral, 0 where it has none or
    /// it feeds nothing back).
    pub drive_gain: f64,
}

impl SettleRule {
    pub fn new(drive: &Drive, opts: &RunOptions) -> Self {
        let drive_gain = match *drive {
            Drive::DcMotor { .. } => 1.0,
            Drive::PmServo {
                control: PmControl::Speed { ki, .. },
                ..
            } => ki.abs(),
            _ => 0.0,
        };
        SettleRule {
            tol: opts.settle_tol,
            stop: opts.until == Until::Settled,
            drive_gain,
        }
    }
}

impl Default for SettleRule {
    fn default() -> Self {
        SettleRule {
            tol: crate::options::SETTLE_TOL,
            stop: false,
            drive_gain: 0.0,
        }
    }
}

/// The first node at which |q| reaches its maximum so far.
#[derive(Clone, Copy, Debug)]
pub struct RunPeak {
    pub value: f64,
    pub t: f64,
}

impl RunPeak {
    const NONE: RunPeak = RunPeak {
        value: f64::NEG_INFINITY,
        t: f64::NAN,
    };

    #[inline(always)]
    fn observe(&mut self, v: f64, t: f64) {
        if v > self.value {
            self.value = v;
            self.t = t;
        }
    }

    /// Merge a peak found elsewhere: the larger, the earlier on a tie.
    pub fn merge(&mut self, other: RunPeak) {
        if other.value > self.value || (other.value == self.value && other.t < self.t) {
            *self = other;
        }
    }

    fn value_or_nan(&self) -> f64 {
        if self.value.is_finite() {
            self.value
        } else {
            f64::NAN
        }
    }
}

/// Streams a run into [`Metrics`].
#[derive(Clone, Debug)]
pub struct MetricsSink {
    rule: SettleRule,
    open: Option<Open>,
    last: Option<RevStats>,
    sum: [f64; N_REV],
    count: usize,
    /// (middle time, mean crank speed) of each complete revolution.
    means: Vec<(f64, f64)>,
    /// Start state (θ̇, drive state) of the latest revolution, and the
    /// distances between the last three start states.
    start: Option<(f64, f64)>,
    deltas: [f64; 2],
    settled: bool,
    stopped: bool,
    torque_run: RunPeak,
    current_run: RunPeak,
    regen: Regen,
}

/// The running trapezoid sum of max(0, −τa θ̇) over the nodes of the run
/// (grid samples and both sides of each stage change), in time order; a
/// batch hands it to and from its vector path so the sums are the same.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Regen {
    pub total: f64,
    /// The last node: time and power.
    pub t: f64,
    pub p: f64,
    pub started: bool,
}

impl Regen {
    #[inline(always)]
    pub fn node(&mut self, t: f64, p: f64) {
        if self.started {
            self.total += 0.5 * (self.p + p) * (t - self.t);
        }
        self.t = t;
        self.p = p;
        self.started = true;
    }
}

impl Default for MetricsSink {
    fn default() -> Self {
        MetricsSink::new(SettleRule::default())
    }
}

impl MetricsSink {
    pub fn new(rule: SettleRule) -> Self {
        MetricsSink {
            rule,
            open: None,
            last: None,
            sum: [0.0; N_REV],
            count: 0,
            means: Vec::new(),
            start: None,
            deltas: [f64::NAN; 2],
            settled: false,
            stopped: false,
            torque_run: RunPeak::NONE,
            current_run: RunPeak::NONE,
            regen: Regen::default(),
        }
    }

    /// The regen sum's state (for a batch's vector path).
    pub fn regen(&self) -> Regen {
        self.regen
    }

    /// Continue the regen sum from `r` (the vector path's state).
    pub fn set_regen(&mut self, r: Regen) {
        self.regen = r;
    }

    /// A grid sample given by its values: θ̇, τa, i, ẍ_D (computed as
    /// x_D' θ̈ + x_D'' θ̇², as [`time_derivatives`] does) and x.
    #[inline(always)]
    pub fn sample_values(&mut self, w: f64, torque: f64, current: f64, accel: f64, x: f64) {
        if self.stopped {
            return;
        }
        if let Some(open) = self.open.as_mut() {
            open.observe_values(w, torque, current, accel, x);
        }
    }

    /// Merge the run peaks (|τa|, |i|) of samples taken elsewhere (the
    /// vector path of a batch).
    pub fn merge_run_peaks(&mut self, torque: RunPeak, current: RunPeak) {
        self.torque_run.merge(torque);
        self.current_run.merge(current);
    }

    #[inline(always)]
    fn observe_run(&mut self, pt: &Point) {
        self.torque_run.observe(pt.aux.torque.abs(), pt.t);
        self.current_run.observe(pt.aux.current.abs(), pt.t);
        self.regen
            .node(pt.t, power_back(pt.aux.torque, pt.y[ix::OMEGA]));
    }

    /// A revolution starts at `pt` (after `closed`, if one closed): the
    /// settling test on the start states.
    fn settle_test(&mut self, pt: &Point, closed: Option<&RevStats>) {
        let z = (pt.y[ix::OMEGA], pt.y[ix::DRIVE]);
        if let (Some(prev), Some(rev)) = (self.start, closed) {
            let tiny = f64::MIN_POSITIVE;
            let dw = (z.0 - prev.0).abs() / z.0.abs().max(tiny);
            let ds = if self.rule.drive_gain > 0.0 {
                self.rule.drive_gain * (z.1 - prev.1).abs() / rev.current_peak.max(tiny)
            } else {
                0.0
            };
            let delta = dw.max(ds);
            // the slower of the last two contraction ratios, if both known
            let rho = {
                let r1 = delta / self.deltas[0];
                let r2 = self.deltas[0] / self.deltas[1];
                if r2.is_finite() {
                    r1.max(r2)
                } else {
                    r1
                }
            };
            // distance of the closed revolution's start from the fixed
            // point: Δ (1 + ρ + ρ² + …) = Δ / (1 − ρ)
            self.settled =
                delta <= SETTLE_NOISE || (rho < 1.0 && delta / (1.0 - rho) <= self.rule.tol);
            self.deltas = [delta, self.deltas[0]];
        }
        self.start = Some(z);
        if self.settled && self.rule.stop {
            self.stopped = true;
        }
    }

    /// The settling time: the middle of the first revolution from which
    /// every one-revolution mean stays within ±SETTLE_BAND of the last.
    fn t_settle(&self) -> f64 {
        let Some(&(_, last)) = self.means.last() else {
            return f64::NAN;
        };
        let band = SETTLE_BAND * last.abs();
        let mut first = self.means.len() - 1;
        while first > 0 && (self.means[first - 1].1 - last).abs() <= band {
            first -= 1;
        }
        self.means[first].0
    }

    pub fn finish(&self) -> Metrics {
        let mut m = Metrics::NAN;
        m.run.torque_peak_run = self.torque_run.value_or_nan();
        m.run.t_torque_peak_run = self.torque_run.t;
        m.run.current_peak_run = self.current_run.value_or_nan();
        m.run.t_current_peak_run = self.current_run.t;
        if let Some(last) = self.last {
            let n = self.count as f64;
            let mut avg = [0.0; N_REV];
            for (a, s) in avg.iter_mut().zip(self.sum.iter()) {
                *a = s / n;
            }
            m.last = last;
            m.avg = RevStats::from_array(&avg);
            m.run.revolutions = n;
            m.run.settled = if self.settled { 1.0 } else { 0.0 };
            m.run.t_settle = self.t_settle();
        }
        m
    }
}

impl Sink for MetricsSink {
    #[inline(always)]
    fn sample(&mut self, pt: &Point) {
        if self.stopped {
            return;
        }
        self.observe_run(pt);
        if let Some(open) = self.open.as_mut() {
            open.observe(pt);
        }
    }

    fn event(&mut self, before: &Point, ev: &Event, after: &Point) {
        if self.stopped {
            return;
        }
        self.observe_run(before);
        self.observe_run(after);
        let mut closed = None;
        if let Some(open) = self.open.as_mut() {
            open.observe(before);
            if ev.from_stage == 1 || ev.from_stage == 2 {
                open.dwell[(ev.from_stage - 1) as usize] += ev.t - open.seg_t0;
            }
            open.seg_t0 = ev.t;
            if ev.revolution_start {
                let stats = open.close(before, TAU, self.regen.total);
                for (s, v) in self.sum.iter_mut().zip(stats.to_array().iter()) {
                    *s += v;
                }
                self.count += 1;
                self.means
                    .push((open.t_start + 0.5 * stats.period, stats.omega_mean));
                self.last = Some(stats);
                closed = Some(stats);
            }
        }
        if ev.revolution_start {
            self.settle_test(after, closed.as_ref());
            self.open = Some(Open::start(after, self.regen.total));
        }
        if let Some(open) = self.open.as_mut() {
            open.observe(after);
            open.take_event(ev);
        }
    }

    fn done(&self) -> bool {
        self.stopped
    }
}
