//! The sink that streams a run into its [`Metrics`] (docs/metrics.md),
//! so the batch path stores nothing per step: each node and stage change
//! goes to the open revolution, the settling test and the run-level
//! accumulators.

use crate::metrics::ledger::LedgerTrack;
use crate::metrics::loads::cylinder_condition;
use crate::metrics::revolution::Open;
use crate::metrics::run_level::{Regen, RunPeak};
use crate::metrics::settle::{SettleRule, Settling};
use crate::metrics::table::{Metrics, RevStats, N_REV};
use crate::model::dynamics::Model;
use crate::solver::state::{ix, power_back, Event, Point, Sink};
use std::f64::consts::TAU;

/// Streams a run into [`Metrics`].
#[derive(Clone, Debug)]
pub struct MetricsSink {
    open: Option<Open>,
    last: Option<RevStats>,
    sum: [f64; N_REV],
    count: usize,
    settling: Settling,
    stopped: bool,
    torque_run: RunPeak,
    current_run: RunPeak,
    regen: Regen,
    ledger: LedgerTrack,
    /// The model whose loads the load metrics take in (run option `loads`).
    loads: Option<Model>,
}

impl Default for MetricsSink {
    fn default() -> Self {
        MetricsSink::new(SettleRule::default())
    }
}

impl MetricsSink {
    pub fn new(rule: SettleRule) -> Self {
        MetricsSink {
            open: None,
            last: None,
            sum: [0.0; N_REV],
            count: 0,
            settling: Settling::new(rule),
            stopped: false,
            torque_run: RunPeak::NONE,
            current_run: RunPeak::NONE,
            regen: Regen::default(),
            ledger: LedgerTrack::default(),
            loads: None,
        }
    }

    /// Also take in the loads of `model` at every node (the load metrics).
    pub fn with_loads(mut self, model: &Model) -> Self {
        self.loads = Some(*model);
        self
    }

    /// The regen sum's state (for a batch's vector path).
    pub fn regen(&self) -> Regen {
        self.regen
    }

    /// What the run's own check needs ([`crate::metrics::ledger::check`]).
    pub fn ledger(&self) -> &LedgerTrack {
        &self.ledger
    }

    /// The last node of a run whose grid samples were taken elsewhere (a
    /// batch's vector path), for the ledger.
    pub fn end(&mut self, pt: &Point) {
        if !self.stopped {
            self.ledger.node(pt);
        }
    }

    /// Continue the regen sum from `r` (the vector path's state).
    pub fn set_regen(&mut self, r: Regen) {
        self.regen = r;
    }

    /// A grid sample given by its values: θ̇, τa, i, ẍ_D (computed as
    /// x_D' θ̈ + x_D'' θ̇², as [`crate::solver::state::time_derivatives`] does) and x.
    #[inline(always)]
    pub fn sample_values(&mut self, w: f64, torque: f64, current: f64, accel: f64, x: f64) {
        if self.stopped {
            return;
        }
        self.ledger.values(w, torque);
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
        self.ledger.node(pt);
        self.torque_run.observe(pt.aux.torque.abs(), pt.t);
        self.current_run.observe(pt.aux.current.abs(), pt.t);
        self.regen
            .node(pt.t, power_back(pt.aux.torque, pt.y[ix::OMEGA]));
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
            m.run.settled = if self.settling.settled { 1.0 } else { 0.0 };
            m.run.t_speed_2pct = self.settling.t_speed_2pct();
        }
        m
    }
}

/// A node into the open revolution, its loads too when `loads` is given.
#[inline(always)]
fn observe(open: &mut Open, loads: Option<&Model>, pt: &Point) {
    open.observe(pt);
    if let Some(model) = loads {
        open.loads.observe(pt.t, pt.stage, &pt.loads(model));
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
            observe(open, self.loads.as_ref(), pt);
        }
    }

    fn event(&mut self, before: &Point, ev: &Event, after: &Point) {
        if self.stopped {
            return;
        }
        self.observe_run(before);
        self.ledger.event(ev);
        self.observe_run(after);
        let mut closed = None;
        if let Some(open) = self.open.as_mut() {
            observe(open, self.loads.as_ref(), before);
            if ev.from_stage == 1 || ev.from_stage == 2 {
                open.dwell[(ev.from_stage - 1) as usize] += ev.t - open.seg_t0;
            }
            open.seg_t0 = ev.t;
            if ev.revolution_start {
                let mut stats = open.close(before, TAU, self.regen.total);
                if let Some(model) = &self.loads {
                    cylinder_condition(&mut stats, model);
                }
                for (s, v) in self.sum.iter_mut().zip(stats.to_array().iter()) {
                    *s += v;
                }
                self.count += 1;
                self.settling
                    .closed(open.t_start + 0.5 * stats.period, stats.omega_mean);
                self.last = Some(stats);
                closed = Some(stats);
            }
        }
        if ev.revolution_start {
            if self.settling.test(after, closed.as_ref()) {
                self.stopped = true;
            }
            self.open = Some(Open::start(after, self.regen.total));
        }
        if let Some(open) = self.open.as_mut() {
            observe(open, self.loads.as_ref(), after);
            open.take_event(ev);
        }
    }

    fn done(&self) -> bool {
        self.stopped
    }
}
