//! The run-level accumulators of the metrics (docs/metrics.md): a peak
//! over every node of the run with the first time it is reached, and the
//! regen energy's trapezoid sum; a batch's vector path keeps both too, and
//! hands them over, so that every path gives the same bits.

/// The first node at which |q| reaches its maximum so far.
#[derive(Clone, Copy, Debug)]
pub struct RunPeak {
    pub value: f64,
    pub t: f64,
}

impl RunPeak {
    pub(super) const NONE: RunPeak = RunPeak {
        value: f64::NEG_INFINITY,
        t: f64::NAN,
    };

    #[inline(always)]
    pub(super) fn observe(&mut self, v: f64, t: f64) {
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

    pub(super) fn value_or_nan(&self) -> f64 {
        if self.value.is_finite() {
            self.value
        } else {
            f64::NAN
        }
    }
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
