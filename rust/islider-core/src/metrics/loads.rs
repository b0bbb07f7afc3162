//! The per-revolution load metrics (docs/metrics.md, "Loads"): peaks and
//! RMS values of the bearing loads, the cylinder's, the guide's and the
//! stops' forces over a revolution's nodes, and whether the staged model
//! holds (a stop can only push). Computed only with the run option
//! `loads`; otherwise they stay NaN.

use crate::metrics::table::RevStats;
use crate::model::dynamics::{Cylinder, Model};
use crate::model::loads::Loads;

/// The per-revolution metrics this file fills (NaN without `loads`).
pub const LOAD_METRICS: [&str; 17] = [
    "load_peak_O",
    "load_peak_A",
    "load_peak_D",
    "load_rms_O",
    "load_rms_A",
    "load_rms_D",
    "cyl_force_max",
    "cyl_force_min",
    "cyl_force_free_max",
    "cyl_side_peak",
    "cyl_moment_peak",
    "guide_force_peak",
    "stop_force_peak_right",
    "stop_force_peak_left",
    "stop_force_min_right",
    "stop_force_min_left",
    "stage_model_holds",
];

/// How far below 0 a dwell's stop force may go, relative to the
/// revolution's largest bearing load, and still count as pushing: the
/// rounding level of the forces (docs/model.md §10).
pub const STOP_FORCE_TOL: f64 = 1e-9;

/// The load metrics of the revolution being accumulated.
#[derive(Clone, Copy, Debug)]
pub(super) struct LoadsAcc {
    nodes: usize,
    /// Last node's time and |F|² at O, A, D (for the trapezoids).
    prev: Option<(f64, [f64; 3])>,
    sq: [f64; 3],
    peak: [f64; 3],
    cyl_max: f64,
    cyl_min: f64,
    cyl_free: f64,
    side: f64,
    moment: f64,
    guide: f64,
    /// Per stop (right, left): max and min of the stop force while held.
    stop_max: [f64; 2],
    stop_min: [f64; 2],
}

impl LoadsAcc {
    pub(super) const EMPTY: LoadsAcc = LoadsAcc {
        nodes: 0,
        prev: None,
        sq: [0.0; 3],
        peak: [0.0; 3],
        cyl_max: f64::NEG_INFINITY,
        cyl_min: f64::INFINITY,
        cyl_free: f64::NAN,
        side: 0.0,
        moment: 0.0,
        guide: 0.0,
        stop_max: [f64::NAN; 2],
        stop_min: [f64::NAN; 2],
    };

    /// Take in a node at time `t` in `stage` with its loads.
    #[inline]
    pub(super) fn observe(&mut self, t: f64, stage: u8, ld: &Loads) {
        let sq = [ld.f_o, ld.f_a, ld.f_d].map(|f| f[0] * f[0] + f[1] * f[1]);
        for (i, &q) in sq.iter().enumerate() {
            if let Some((t0, q0)) = self.prev {
                self.sq[i] += 0.5 * (q0[i] + q) * (t - t0);
            }
            self.peak[i] = self.peak[i].max(q.sqrt());
        }
        self.prev = Some((t, sq));
        self.cyl_max = self.cyl_max.max(ld.f_cyl);
        self.cyl_min = self.cyl_min.min(ld.f_cyl);
        self.side = self.side.max(ld.f_cyl_side.abs());
        self.moment = self.moment.max(ld.m_cyl.abs());
        self.guide = self.guide.max(ld.f_guide.abs());
        match stage {
            1 | 2 => {
                let i = (stage - 1) as usize;
                // f64::max/min take the number over a NaN (the first node)
                self.stop_max[i] = self.stop_max[i].max(ld.f_stop);
                self.stop_min[i] = self.stop_min[i].min(ld.f_stop);
            }
            _ => self.cyl_free = self.cyl_free.max(ld.f_cyl.abs()),
        }
        self.nodes += 1;
    }

    /// Write the revolution's load metrics (over `period`) into `r`; NaN
    /// when no node was taken in (loads off).
    pub(super) fn close(&self, period: f64, r: &mut RevStats) {
        if self.nodes == 0 {
            return;
        }
        let rms = self.sq.map(|s| (s / period).sqrt());
        r.load_peak_O = self.peak[0];
        r.load_peak_A = self.peak[1];
        r.load_peak_D = self.peak[2];
        r.load_rms_O = rms[0];
        r.load_rms_A = rms[1];
        r.load_rms_D = rms[2];
        r.cyl_force_max = self.cyl_max;
        r.cyl_force_min = self.cyl_min;
        r.cyl_force_free_max = self.cyl_free;
        r.cyl_side_peak = self.side;
        r.cyl_moment_peak = self.moment;
        r.guide_force_peak = self.guide;
        r.stop_force_peak_right = self.stop_max[0];
        r.stop_force_peak_left = self.stop_max[1];
        r.stop_force_min_right = self.stop_min[0];
        r.stop_force_min_left = self.stop_min[1];
        let floor = -STOP_FORCE_TOL * self.peak.into_iter().fold(0.0, f64::max);
        // a stop not dwelt at (NaN) cannot fail
        let holds = self.stop_min.iter().all(|&m| m.is_nan() || m >= floor);
        r.stage_model_holds = if holds { 1.0 } else { 0.0 };
    }
}

/// The pressure cylinder's condition on a closed revolution's metrics: in
/// the free slide it holds ls only while the axial force it must take stays
/// within its p·A (to the same relative tolerance as the stops), so a
/// revolution whose `cyl_force_free_max` exceeds p·A does not hold.
pub(super) fn cylinder_condition(r: &mut RevStats, model: &Model) {
    if model.cylinder != Cylinder::Pressure || r.stage_model_holds != 1.0 {
        return;
    }
    let scale = r.load_peak_O.max(r.load_peak_A).max(r.load_peak_D);
    if r.cyl_force_free_max > model.c.pa + STOP_FORCE_TOL * scale {
        r.stage_model_holds = 0.0;
    }
}
