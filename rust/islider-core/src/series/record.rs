//! Output sampling of a batch: which channels of the time series to keep,
//! and every how many grid steps (`simulate_batch(record=...)`).

use crate::error::{Error, Result, Rule};
use crate::model::loads::Loads;
use crate::options::RunOptions;
use crate::series::time_series::{channels, Ch, Higher, CHANNELS, FIRST_LOAD_CHANNEL};
use crate::solver::state::Point;
use crate::solver::stepper::Stepper;
use crate::vocab::{lookup, names};

/// Channels of the time series to keep, every `every` grid steps
/// (k = 0, every, 2 every, …, and the last step).
#[derive(Clone, Debug)]
pub struct Record {
    /// Indices into [`crate::series::time_series::CHANNELS`].
    pub channels: Vec<usize>,
    pub every: usize,
}

impl Record {
    /// Number of output times for a run of `n_steps`.
    pub fn n_out(&self, n_steps: usize) -> usize {
        n_steps.div_ceil(self.every) + 1
    }

    /// Values per design: channels × output times.
    pub fn len(&self, n_steps: usize) -> usize {
        self.channels.len() * self.n_out(n_steps)
    }

    pub fn is_empty(&self) -> bool {
        self.channels.is_empty()
    }

    #[inline]
    pub fn wants(&self, k: usize, n_steps: usize) -> bool {
        k.is_multiple_of(self.every) || k == n_steps
    }

    /// Output slot of grid step k.
    pub fn slot(&self, k: usize, n_steps: usize) -> usize {
        if k == n_steps {
            self.n_out(n_steps) - 1
        } else {
            k / self.every
        }
    }

    /// Write the channels of `pt` (grid step k) for model i of the group,
    /// run by `stepper` (θ⃛ is computed only if the slider's jerk is kept).
    pub fn write(
        &self,
        buf: &mut [f64],
        i: usize,
        k: usize,
        n_steps: usize,
        pt: &Point,
        stepper: &Stepper,
    ) {
        let n_out = self.n_out(n_steps);
        let base = i * self.len(n_steps);
        let slot = self.slot(k, n_steps);
        let hi = if self.channels.contains(&(Ch::xd_dddot as usize)) {
            Higher::for_slider(stepper, pt)
        } else {
            Higher::NONE
        };
        let ld = if self.channels.iter().any(|&c| c >= FIRST_LOAD_CHANNEL) {
            pt.loads(stepper.model)
        } else {
            Loads::default()
        };
        let c = channels(pt, &hi, &ld);
        for (j, &ch) in self.channels.iter().enumerate() {
            buf[base + j * n_out + slot] = c[ch];
        }
    }
}

/// Most values the record of one batch may hold (4 GB of f64).
pub const MAX_RECORD: f64 = 5.0e8;

impl Record {
    /// The record's values for `n` designs of `n_steps`, or an error when
    /// they would exceed [`MAX_RECORD`].
    pub fn check_size(&self, n: usize, n_steps: usize) -> Result<usize> {
        let total = n as f64 * self.len(n_steps) as f64;
        if total > MAX_RECORD {
            return Err(Error::new(
                "record",
                Rule::BadOption,
                format!(
                    "record would hold {total:.3e} values (at most {MAX_RECORD:e}): \
                     record fewer channels or raise record_every"
                ),
            ));
        }
        Ok(self.len(n_steps))
    }

    /// Whether the run can be recorded: the designs of a batch share one
    /// grid, so not with `tol` (each design has its own step).
    pub fn check_run(&self, opts: &RunOptions) -> Result<()> {
        if opts.loads {
            return Err(Error::new(
                "record",
                Rule::BadOption,
                "record= with loads=True is not available yet: the load metrics run on the \
                 scalar path, the record on the SIMD kernel (record the load channels, \
                 f_O_x ..., without loads=True; or simulate(..., loads=True) per design)"
                    .to_string(),
            ));
        }
        if opts.tol.is_some() {
            return Err(Error::new(
                "record",
                Rule::BadOption,
                "record= needs a fixed dt: with tol each design runs at its own step \
                 (simulate(..., tol=...) gives a design's time series)"
                    .to_string(),
            ));
        }
        Ok(())
    }

    /// A record of the named channels every `every` steps; unknown names
    /// and `every = 0` are errors naming `record` / `record_every`.
    pub fn new(names_: &[String], every: usize) -> Result<Record> {
        if every == 0 {
            return Err(Error::new(
                "record_every",
                Rule::NotPositive,
                "record_every=0 must be >= 1".to_string(),
            ));
        }
        let known = names(CHANNELS);
        let channels = names_
            .iter()
            .map(|n| lookup("channel", "record", n, &known))
            .collect::<Result<Vec<_>>>()?;
        Ok(Record { channels, every })
    }
}
