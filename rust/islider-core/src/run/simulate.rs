//! A run of one design: the run specification (the drive and the run
//! options, shared by every design of a batch), `simulate` (full time
//! series) / `simulate_metrics` (metrics only), and the checks that a
//! finished run's ledger closes ([`crate::metrics::ledger`]) and its metrics
//! are all finite (docs/reliability.md). With `tol`
//! both choose the step by the plan of [`crate::run::step_choice`], fed with
//! fixed-step runs.

use crate::drives::Drive;
use crate::error::{val, Error, Result, Rule};
use crate::metrics::settle::SettleRule;
use crate::metrics::sink::MetricsSink;
use crate::metrics::table::Metrics;
use crate::model::dynamics::Model;
use crate::model::params::Params;
use crate::options::{RunOptions, MAX_SERIES, MAX_STEPS};
use crate::run::step_choice;
use crate::series::time_series::{SeriesSink, TimeSeries};
use crate::solver::stepper::Stepper;

/// How to run a design: the drive and the run options.
#[derive(Clone, Copy, Debug)]
pub struct RunSpec {
    pub drive: Drive,
    pub opts: RunOptions,
}

impl RunSpec {
    /// Check the drive and the options (and, with tol, that the drive
    /// allows it).
    pub fn validate(&self) -> Result<()> {
        self.drive.validate()?;
        self.opts.validate()?;
        step_choice::check(&self.drive, &self.opts)
    }

    /// The model of one design under this spec (validates the design for
    /// the spec's mechanism; `Err` names the parameter and rule).
    pub fn model(&self, p: &Params) -> Result<Model> {
        let m = Model::new(p, self.drive.jm(), self.opts.cylinder, self.opts.mechanism)?;
        crate::solver::step_limits::check_step(&m, &self.drive, &self.opts)?;
        Ok(m)
    }

    /// Run one design to its metrics: (status, metrics); status 0 = ok,
    /// [`Rule::NoRevolution`] for a run that completed no revolution (its
    /// run-level metrics given, [`run_status`]), else the [`Rule`] code
    /// (NaN metrics).
    pub fn run_design(&self, p: &Params) -> (i32, Metrics) {
        match self
            .model(p)
            .and_then(|m| simulate_metrics(&m, &self.drive, &self.opts))
        {
            Ok(m) => (run_status(&m), m),
            Err(e) => (e.rule.code(), Metrics::INVALID),
        }
    }
}

/// The status of a finished run: 0, or [`Rule::NoRevolution`] when the
/// crank completed no revolution (the per-revolution metrics NaN, the
/// run-level ones given). The status a batch gives such a run.
pub fn run_status(m: &Metrics) -> i32 {
    if m.run.revolutions >= 1.0 {
        0
    } else {
        Rule::NoRevolution.code()
    }
}

/// What [`run_status`] finds, as the warning `simulate` gives: `None` for a
/// run that completed a revolution, else a message naming t_end and the
/// fix. `turned`: θ(t_end) − θ(0) [rad] if known (a full run's series): a
/// crank that turned backwards completes no (forward) revolution however
/// long the run, which the message then says instead.
pub fn run_warning(m: &Metrics, opts: &RunOptions, turned: Option<f64>) -> Option<Error> {
    if run_status(m) == 0 {
        return None;
    }
    let fix = match turned {
        Some(a) if a < 0.0 => format!(
            "the crank turned backwards ({} rad): revolutions are forward turns of the crank \
             (θ increasing); drive it forwards (a positive speed or voltage)",
            crate::error::num(a)
        ),
        _ => Rule::NoRevolution.fix().to_string(),
    };
    Some(Error::new(
        "t_end",
        Rule::NoRevolution,
        format!(
            "the crank completed no revolution by t_end={} s: the metrics of a revolution \
             (dwell times, period, RMS values, ...) are NaN; {fix}",
            val(opts.t_end),
        ),
    ))
}

/// Result of one run.
#[derive(Clone, Debug)]
pub struct SimResult {
    pub series: TimeSeries,
    pub metrics: Metrics,
}

/// Simulate one design, keeping the full time series and events (with
/// `tol`, those of the run at the step chosen for it).
pub fn simulate(model: &Model, drive: &Drive, opts: &RunOptions) -> Result<SimResult> {
    drive.validate()?;
    opts.validate()?;
    match opts.tol {
        None => simulate_fixed(model, drive, opts),
        Some(tol) => {
            step_choice::check(drive, opts)?;
            step_choice::check_design(model, opts)?;
            let (metrics, r) = step_choice::choose(tol, opts, MAX_SERIES, |o| {
                simulate_fixed(model, drive, o).map(|r| (r.metrics, r))
            })?;
            Ok(SimResult {
                series: r.series,
                metrics,
            })
        }
    }
}

/// [`simulate`] at the fixed step `opts.dt`.
fn simulate_fixed(model: &Model, drive: &Drive, opts: &RunOptions) -> Result<SimResult> {
    if opts.n_steps() > MAX_SERIES {
        return Err(Error::new(
            "dt",
            Rule::BadOption,
            format!(
                "t_end={} with dt={} keeps {} samples of ~23 series: at most {MAX_SERIES} \
                 (use a larger dt, or simulate_batch with record= and record_every=)",
                val(opts.t_end),
                val(opts.dt),
                opts.n_steps() + 1
            ),
        ));
    }
    let stepper = Stepper::new(model, *drive, opts.impact);
    let mut sink = (
        SeriesSink::new(&stepper, opts.n_steps() + 1),
        metrics_sink(model, drive, opts),
    );
    stepper.run(opts, &mut sink)?;
    crate::metrics::ledger::check(model, drive, opts, sink.1.ledger())?;
    let mut metrics = sink.1.finish();
    with_inertia(&mut metrics, model, drive);
    stamp(&mut metrics, opts);
    let metrics = check_result(metrics)?;
    if !sink.0.ts.closure().is_finite() {
        return Err(crate::solver::stepper::diverged(opts.t_end, opts.dt));
    }
    Ok(SimResult {
        series: sink.0.ts,
        metrics,
    })
}

/// Simulate one design, keeping only the metrics (the batch path; with
/// `tol`, the metrics of the run at the step chosen for it).
pub fn simulate_metrics(model: &Model, drive: &Drive, opts: &RunOptions) -> Result<Metrics> {
    drive.validate()?;
    match opts.tol {
        None => metrics_fixed(model, drive, opts),
        Some(tol) => {
            opts.validate()?;
            step_choice::check(drive, opts)?;
            step_choice::check_design(model, opts)?;
            step_choice::choose(tol, opts, MAX_STEPS as usize, |o| {
                metrics_fixed(model, drive, o).map(|m| (m, ()))
            })
            .map(|(m, ())| m)
        }
    }
}

/// [`simulate_metrics`] at the fixed step `opts.dt`.
fn metrics_fixed(model: &Model, drive: &Drive, opts: &RunOptions) -> Result<Metrics> {
    let stepper = Stepper::new(model, *drive, opts.impact);
    let mut sink = metrics_sink(model, drive, opts);
    stepper.run(opts, &mut sink)?;
    crate::metrics::ledger::check(model, drive, opts, sink.ledger())?;
    let mut metrics = sink.finish();
    with_inertia(&mut metrics, model, drive);
    stamp(&mut metrics, opts);
    check_result(metrics)
}

/// The metrics sink of a scalar run (the loads' too with the option `loads`).
fn metrics_sink(model: &Model, drive: &Drive, opts: &RunOptions) -> MetricsSink {
    let sink = MetricsSink::new(SettleRule::new(drive, opts));
    if opts.loads {
        sink.with_loads(model)
    } else {
        sink
    }
}

/// The step metrics of a fixed-step run: dt the run's, no error estimate
/// (a run with `tol` sets both for the step it chose).
pub fn stamp(m: &mut Metrics, opts: &RunOptions) {
    m.run.dt = opts.dt;
    m.run.error_estimate = f64::NAN;
}

/// Fill in the load-inertia metrics of one design.
fn with_inertia(m: &mut Metrics, model: &Model, drive: &Drive) {
    let (lo, hi) = crate::model::inertia::j_load_range_one(model, drive.jm());
    set_inertia(m, lo, hi, drive.jm());
}

/// The load-inertia metrics from J_load's range and the rotor inertia.
pub fn set_inertia(m: &mut Metrics, lo: f64, hi: f64, jm: f64) {
    m.run.j_load_min = lo;
    m.run.j_load_max = hi;
    m.run.inertia_ratio = if jm > 0.0 { hi / jm } else { f64::NAN };
}

/// A finished run's metrics, or an error if any of them is infinite (a
/// metric may be NaN where it is undefined, e.g. no complete revolution;
/// an infinite one means the numbers overflowed).
pub fn check_result(m: Metrics) -> Result<Metrics> {
    let a = m.to_array();
    match a.iter().position(|v| v.is_infinite()) {
        None => Ok(m),
        Some(i) => {
            let name = crate::metrics::table::columns()
                .get(i)
                .map_or_else(|| format!("metric {i}"), |c| c.name.clone());
            Err(Error::new(
                "design",
                Rule::IntegrationFailed,
                format!(
                    "the run overflowed: the metric {name} is {}; the design's values are too \
                     far apart in magnitude for f64 (docs/reliability.md)",
                    a[i]
                ),
            ))
        }
    }
}
