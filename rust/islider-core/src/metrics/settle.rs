//! When a run counts as settled (docs/metrics.md): the rule, the test on
//! successive revolutions' start states (their distance from the periodic
//! orbit, extrapolated geometrically), and the settling time.

use crate::drives::{Drive, PmControl};
use crate::metrics::table::RevStats;
use crate::options::{RunOptions, Until, SETTLE_BAND, SETTLE_NOISE};
use crate::solver::state::{ix, Point};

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

/// The settling test's state over a run: the start states of the latest
/// revolutions and the mean crank speed of each complete one.
#[derive(Clone, Debug)]
pub(super) struct Settling {
    rule: SettleRule,
    /// (middle time, mean crank speed) of each complete revolution.
    means: Vec<(f64, f64)>,
    /// Start state (θ̇, drive state) of the latest revolution, and the
    /// distances between the last three start states.
    start: Option<(f64, f64)>,
    deltas: [f64; 2],
    /// Whether the latest start state counts as settled.
    pub(super) settled: bool,
}

impl Settling {
    pub(super) fn new(rule: SettleRule) -> Self {
        Settling {
            rule,
            means: Vec::new(),
            start: None,
            deltas: [f64::NAN; 2],
            settled: false,
        }
    }

    /// A complete revolution: its middle time and mean crank speed.
    pub(super) fn closed(&mut self, t_mid: f64, omega_mean: f64) {
        self.means.push((t_mid, omega_mean));
    }

    /// A revolution starts at `pt` (after `closed`, if one closed): the
    /// settling test on the start states; whether the run stops here.
    pub(super) fn test(&mut self, pt: &Point, closed: Option<&RevStats>) -> bool {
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
        self.settled && self.rule.stop
    }

    /// The settling time: the middle of the first revolution from which
    /// every one-revolution mean stays within ±SETTLE_BAND of the last.
    pub(super) fn t_speed_2pct(&self) -> f64 {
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
}
