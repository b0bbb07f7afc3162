//! Load limits: the ratings of a design's hardware (the bearings at O, A
//! and D, the cylinder, the stops) and the utilisation of each by the load
//! metrics of a run (docs/metrics.md, "Loads"; the run option `loads`).
//!
//! A limit's demand is the largest of its metrics (in magnitude); its
//! utilisation is demand / limit (at most 1 passes), as `check_motor`'s:
//! one word, one meaning, across the package's limit checks. A demand that is NaN (the load metrics
//! not computed) fails: no verdict without the numbers.

use crate::error::{check_positive, Result};

/// One limit: its name, unit, the metrics whose largest magnitude is its
/// demand, and what it means.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LoadLimitEntry {
    pub name: &'static str,
    pub unit: &'static str,
    pub metrics: &'static [&'static str],
    pub definition: &'static str,
}

/// The load limits, in the order of [`LoadLimits::values`].
pub const LOAD_LIMITS: &[LoadLimitEntry] = &[
    LoadLimitEntry {
        name: "bearing_O",
        unit: "N",
        metrics: &["load_peak_O"],
        definition: "the main bearing's rating at O, against the peak bearing load load_peak_O",
    },
    LoadLimitEntry {
        name: "bearing_A",
        unit: "N",
        metrics: &["load_peak_A"],
        definition: "the crank pin's bearing rating at A, against load_peak_A",
    },
    LoadLimitEntry {
        name: "bearing_D",
        unit: "N",
        metrics: &["load_peak_D"],
        definition: "the slider pin's bearing rating at D, against load_peak_D",
    },
    LoadLimitEntry {
        name: "cylinder",
        unit: "N",
        metrics: &["cyl_force_max", "cyl_force_min"],
        definition: "the cylinder's axial force rating (either way), against max(|cyl_force_max|, |cyl_force_min|)",
    },
    LoadLimitEntry {
        name: "stop",
        unit: "N",
        metrics: &["stop_force_peak_right", "stop_force_peak_left"],
        definition: "a stop's force rating while the slider dwells, against the larger stop_force_peak_* (impact impulses are in hit_impulse_*)",
    },
];

/// Ratings [N], `None`: not checked; in the order of [`LOAD_LIMITS`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LoadLimits {
    pub values: [Option<f64>; 5],
}

impl LoadLimits {
    /// Every limit given is finite and > 0.
    pub fn validate(&self) -> Result<()> {
        for (e, v) in LOAD_LIMITS.iter().zip(self.values) {
            if let Some(v) = v {
                check_positive(e.name, v)?;
            }
        }
        Ok(())
    }
}

/// A limit's demand from its metrics' values (largest magnitude;
/// NaN if any is NaN: not computed).
pub fn demand(values: &[f64]) -> f64 {
    values.iter().fold(0.0, |d: f64, v| {
        if v.is_nan() || d.is_nan() {
            f64::NAN
        } else {
            d.max(v.abs())
        }
    })
}

/// (utilisation, passes) of a demand against a limit.
pub fn utilisation(demand: f64, limit: f64) -> (f64, bool) {
    let u = demand / limit;
    (u, u <= 1.0)
}
