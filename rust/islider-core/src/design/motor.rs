//! Motor sizing: the limits of a motor (continuous and peak torque and
//! current, maximum speed, an optional torque–speed envelope and a largest
//! load-to-rotor inertia ratio) and the limits' utilisation by a design against them
//! (docs/metrics.md, "Motor sizing").
//!
//! Torques and speeds of a limit are at the motor shaft; the metrics are
//! at the crank, so a torque is divided by the gear ratio gr and a speed
//! multiplied by it. A limit's utilisation is value / limit (demand over
//! capacity): at most 1 passes. (Its column was called `margin_<limit>`
//! before: [`FORMER_PREFIX`].)

use crate::error::{check_positive, val, Error, Result, Rule};

/// One limit: its name, unit, the metric it bounds, how that metric is
/// carried to the motor shaft, and what the limit means.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LimitEntry {
    pub name: &'static str,
    pub unit: &'static str,
    pub metric: &'static str,
    pub to_shaft: ToShaft,
    pub definition: &'static str,
}

/// How a crank-side metric becomes a motor-shaft value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ToShaft {
    /// A torque: divided by gr.
    Torque,
    /// A speed: multiplied by gr.
    Speed,
    /// A current or a ratio: as it is.
    Same,
}

/// The scalar limits, in the order of [`MotorLimits::scalars`].
pub const LIMITS: &[LimitEntry] = &[
    LimitEntry {
        name: "torque_cont",
        unit: "N m",
        metric: "torque_rms",
        to_shaft: ToShaft::Torque,
        definition: "continuous torque: the RMS torque of the reported (settled) revolution, the thermal load",
    },
    LimitEntry {
        name: "torque_peak",
        unit: "N m",
        metric: "torque_peak_run",
        to_shaft: ToShaft::Torque,
        definition: "peak torque: the largest torque of the whole run, start-up included (intermittent capacity)",
    },
    LimitEntry {
        name: "current_cont",
        unit: "A",
        metric: "current_rms",
        to_shaft: ToShaft::Same,
        definition: "continuous current: the RMS current of the reported (settled) revolution",
    },
    LimitEntry {
        name: "current_peak",
        unit: "A",
        metric: "current_peak_run",
        to_shaft: ToShaft::Same,
        definition: "peak current: the largest current of the whole run, start-up included",
    },
    LimitEntry {
        name: "speed_max",
        unit: "rad/s",
        metric: "speed_peak",
        to_shaft: ToShaft::Speed,
        definition: "maximum motor speed: the peak speed of the reported revolution",
    },
    LimitEntry {
        name: "inertia_ratio_max",
        unit: "1",
        metric: "inertia_ratio",
        to_shaft: ToShaft::Same,
        definition: "largest load-to-rotor inertia ratio (servo tuning guideline, e.g. 10)",
    },
];

/// Name of the envelope check.
pub const ENVELOPE: &str = "envelope";

/// The prefix of a limit's column in a check's result: `utilisation_<limit>`
/// = value at the motor shaft / limit (≤ 1 passes).
pub const UTILISATION_PREFIX: &str = "utilisation_";

/// The prefix those columns had before (`margin_<limit>`, the same
/// value): read for one release with a deprecation warning.
pub const FORMER_PREFIX: &str = "margin_";

/// The column of a limit (or [`ENVELOPE`]) in a check's result.
pub fn utilisation_column(limit: &str) -> String {
    format!("{UTILISATION_PREFIX}{limit}")
}

/// The limits of a motor; `None` (or an empty envelope) is not checked.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MotorLimits {
    /// Limits in the order of [`LIMITS`].
    pub scalars: [Option<f64>; 6],
    /// Torque–speed envelope: (speed [rad/s], largest torque [N m]) at the
    /// motor shaft, speeds increasing; linear between points, no torque
    /// beyond the last speed.
    pub envelope: Vec<(f64, f64)>,
}

impl MotorLimits {
    /// Check the limits (the one place they are checked).
    pub fn validate(&self) -> Result<()> {
        for (e, v) in LIMITS.iter().zip(self.scalars.iter()) {
            if let Some(v) = v {
                check_positive(e.name, *v)?;
            }
        }
        if self.envelope.len() == 1 {
            return Err(envelope_error(
                "envelope needs at least two (speed, torque) points".to_string(),
            ));
        }
        for (i, &(s, t)) in self.envelope.iter().enumerate() {
            if !(s.is_finite() && t.is_finite() && s >= 0.0 && t >= 0.0) {
                return Err(envelope_error(format!(
                    "envelope point {i} = ({}, {}) must be finite with speed >= 0 and torque >= 0",
                    val(s),
                    val(t)
                )));
            }
            if i > 0 && s <= self.envelope[i - 1].0 {
                return Err(envelope_error(format!(
                    "envelope speeds must increase: point {i} has speed {} after {}",
                    val(s),
                    val(self.envelope[i - 1].0)
                )));
            }
        }
        Ok(())
    }

    /// The envelope's torque at a motor speed (|speed|), None if no envelope.
    pub fn envelope_torque(&self, speed: f64) -> Option<f64> {
        let e = &self.envelope;
        if e.is_empty() {
            return None;
        }
        let s = speed.abs();
        if s <= e[0].0 {
            return Some(e[0].1);
        }
        for w in e.windows(2) {
            let ((s0, t0), (s1, t1)) = (w[0], w[1]);
            if s <= s1 {
                return Some(t0 + (t1 - t0) * (s - s0) / (s1 - s0));
            }
        }
        Some(0.0)
    }

    /// Envelope utilisation of (speed, torque) points at the motor shaft: the
    /// largest |torque| / envelope(|speed|) (infinite beyond the envelope).
    pub fn envelope_utilisation(&self, points: impl Iterator<Item = (f64, f64)>) -> f64 {
        let mut worst: f64 = 0.0;
        let mut any = false;
        for (s, t) in points {
            any = true;
            let Some(cap) = self.envelope_torque(s) else {
                return f64::NAN;
            };
            let m = if t.abs() == 0.0 { 0.0 } else { t.abs() / cap };
            if m.is_nan() {
                return f64::NAN;
            }
            worst = worst.max(m);
        }
        if any {
            worst
        } else {
            f64::NAN
        }
    }
}

fn envelope_error(message: String) -> Error {
    Error::new(ENVELOPE, Rule::BadOption, message)
}

/// The motor-shaft value of a metric under a limit.
pub fn to_shaft(e: &LimitEntry, metric: f64, gr: f64) -> f64 {
    match e.to_shaft {
        ToShaft::Torque => metric / gr,
        ToShaft::Speed => metric * gr,
        ToShaft::Same => metric,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn envelope_interpolates_and_ends() {
        let lim = MotorLimits {
            scalars: [None; 6],
            envelope: vec![(0.0, 10.0), (100.0, 10.0), (200.0, 5.0)],
        };
        lim.validate().unwrap();
        assert_eq!(lim.envelope_torque(50.0), Some(10.0));
        assert_eq!(lim.envelope_torque(150.0), Some(7.5));
        assert_eq!(lim.envelope_torque(-150.0), Some(7.5));
        assert_eq!(lim.envelope_torque(250.0), Some(0.0));
        let m = lim.envelope_utilisation([(150.0, 3.75), (10.0, -2.0)].into_iter());
        assert_eq!(m, 0.5);
        assert!(lim
            .envelope_utilisation([(250.0, 1.0)].into_iter())
            .is_infinite());
    }

    #[test]
    fn bad_limits_name_themselves() {
        let mut lim = MotorLimits::default();
        lim.scalars[2] = Some(-1.0);
        assert_eq!(lim.validate().unwrap_err().param, "current_cont");
        let lim = MotorLimits {
            scalars: [None; 6],
            envelope: vec![(0.0, 1.0), (0.0, 2.0)],
        };
        assert_eq!(lim.validate().unwrap_err().param, "envelope");
    }
}
