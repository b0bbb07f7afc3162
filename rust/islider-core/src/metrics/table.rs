//! The metric tables (docs/metrics.md): the per-revolution and run-level
//! metrics, each with its unit, long name, definition and accuracy class;
//! the structs built from them ([`RevStats`], [`RunStats`], [`Metrics`]);
//! and the columns of a run's metrics in output order.

use crate::error::{Error, Result, Rule};
use crate::vocab::{lookup, Entry};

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
        /// (revolutions, settled, t_speed_2pct): exact, or off by a whole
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
        #[allow(non_snake_case)]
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

            pub(super) fn from_array(a: &[f64; N_REV]) -> Self {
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
    load_peak_O: "N", Grid, "peak bearing load at O", "max |F_O| over the revolution's nodes, the ground's force on the crank (docs/model.md §10; NaN unless loads=True)";
    load_peak_A: "N", Grid, "peak bearing load at A", "max |F_A| over the revolution's nodes, the crank's force on rod AB (NaN unless loads=True)";
    load_peak_D: "N", Grid, "peak bearing load at D", "max |F_D| over the revolution's nodes, rod CD's force on the slider (NaN unless loads=True)";
    load_rms_O: "N", Grid, "RMS bearing load at O", "sqrt(∫|F_O|² dt / period), trapezoids over the revolution's nodes (NaN unless loads=True)";
    load_rms_A: "N", Grid, "RMS bearing load at A", "sqrt(∫|F_A|² dt / period), trapezoids over the revolution's nodes (NaN unless loads=True)";
    load_rms_D: "N", Grid, "RMS bearing load at D", "sqrt(∫|F_D|² dt / period), trapezoids over the revolution's nodes (NaN unless loads=True)";
    cyl_force_max: "N", Grid, "largest cylinder axial force", "max f_cyl (+ compression) over the revolution's nodes (NaN unless loads=True)";
    cyl_force_min: "N", Grid, "smallest cylinder axial force", "min f_cyl (− tension) over the revolution's nodes (NaN unless loads=True)";
    cyl_force_free_max: "N", Grid, "largest cylinder force in the free slide", "max |f_cyl| over the revolution's stage-3 nodes: what the cylinder must hold at its free length (NaN unless loads=True)";
    cyl_side_peak: "N", Grid, "peak side force at the cylinder's telescopic joint", "max |f_cyl_side| over the revolution's nodes (NaN unless loads=True)";
    cyl_moment_peak: "N m", Grid, "peak bending moment at the cylinder's telescopic joint", "max |m_cyl| over the revolution's nodes (NaN unless loads=True)";
    guide_force_peak: "N", Grid, "peak guide normal force", "max |f_guide| over the revolution's nodes (NaN unless loads=True)";
    stop_force_peak_right: "N", Grid, "peak right-stop force while dwelling", "max f_stop over the revolution's stage-1 nodes (the impact impulses excluded; NaN if no dwell, or unless loads=True)";
    stop_force_peak_left: "N", Grid, "peak left-stop force while dwelling", "max f_stop over the revolution's stage-2 nodes (the impact impulses excluded; NaN if no dwell, or unless loads=True)";
    stop_force_min_right: "N", Grid, "minimum right-stop force while dwelling", "min f_stop over the revolution's stage-1 nodes: < 0 means the stop would have to pull (NaN if no dwell, or unless loads=True)";
    stop_force_min_left: "N", Grid, "minimum left-stop force while dwelling", "min f_stop over the revolution's stage-2 nodes: < 0 means the stop would have to pull (NaN if no dwell, or unless loads=True)";
    stage_model_holds: "1", Discrete, "the staged model holds (1) or not (0)", "1 if every dwell's stop force stays >= -1e-9 of the revolution's largest bearing load (a stop can only push) and, for cylinder=\"pressure\", cyl_force_free_max <= p·A (to the same tolerance: the cylinder holds ls in the free slide), else 0 (NaN unless loads=True)";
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
    settled: "1", Discrete, "settled: periodic to settle_tol (1) or not (0)", "1 if the start state (θ̇ and the drive's state) of the reported revolution is within settle_tol of the periodic orbit, by the geometric extrapolation of docs/metrics.md; 0 if not";
    t_speed_2pct: "s", Discrete, "time the mean speed stays within ±2 %", "middle of the first revolution from which every one-revolution mean crank speed stays within ±2 % of the reported revolution's (a band on the speed, not the periodic orbit `settled` tests)";
    torque_peak_run: "N m", Grid, "peak drive torque of the run", "max |τa| over every node of the run, start-up included";
    t_torque_peak_run: "s", Grid, "time of the run's peak torque", "the first time |τa| reaches torque_peak_run";
    current_peak_run: "A", Grid, "peak motor current of the run", "max |i| over every node of the run, start-up included";
    t_current_peak_run: "s", Grid, "time of the run's peak current", "the first time |i| reaches current_peak_run";
    j_load_min: "kg m^2", Exact, "minimum load inertia at the motor shaft", "min over θ of (M̂(θ) − Jm gr²)/gr²: the mechanism's reduced mass without the rotor, reflected to the motor shaft";
    j_load_max: "kg m^2", Exact, "maximum load inertia at the motor shaft", "max over θ of (M̂(θ) − Jm gr²)/gr²";
    inertia_ratio: "1", Exact, "load-to-rotor inertia ratio", "j_load_max / Jm (NaN when Jm = 0: at constant speed, where there is no rotor, or a motor with jm = 0)";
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
    column_index_of(name)
}

/// Metric names renamed to say what they are, (old, new): for one release
/// the old name still reads the new metric, with a deprecation warning
/// (the binding exports them with the motor check's renamed columns).
pub const RENAMED: &[(&str, &str)] = &[("t_settle", "t_speed_2pct")];

fn column_index_of(name: &str) -> Option<usize> {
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
