//! Many designs at once: groups of one SIMD width run in lockstep
//! ([`crate::lockstep`]), groups in parallel on the current rayon pool,
//! results written into preallocated columns. A design's numbers do not
//! depend on the thread count or its position in the batch.

use crate::error::{Error, Result, Rule};
use crate::metrics::{Metrics, N_METRICS};
use crate::params::{Params, FIELDS};
use crate::record::Record;
use crate::run::{simulate_metrics, RunSpec};
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};

/// Designs of a batch: a base and columns of overrides, by field index.
pub struct Designs<'a> {
    pub base: Params,
    pub columns: Vec<(usize, &'a [f64])>,
    pub len: usize,
}

impl Designs<'_> {
    /// Design number i (each column has length 1 or `len`: broadcast).
    #[inline(always)]
    pub fn get(&self, i: usize) -> Params {
        let mut p = self.base;
        for (field, col) in &self.columns {
            let v = if col.len() == 1 { col[0] } else { col[i] };
            p.set_index(*field, v);
        }
        p
    }
}

/// First invalid design, if any: (index, error, number of invalid designs).
pub fn first_invalid(designs: &Designs, spec: &RunSpec) -> Option<(usize, Error, usize)> {
    let mut first = None;
    let mut count = 0;
    for i in 0..designs.len {
        if let Err(e) = spec.model(&designs.get(i)) {
            count += 1;
            if first.is_none() {
                first = Some((i, e));
            }
        }
    }
    first.map(|(i, e)| (i, e, count))
}

/// Run a batch into `out` (len × N_METRICS, row-major) and `status` (len).
/// Designs run in groups of one SIMD width ([`crate::lockstep`]), groups in
/// parallel on the current rayon pool. Groups not started when `cancel`
/// becomes true get status [`Rule::Interrupted`] and NaN metrics.
pub fn run_batch(
    designs: &Designs,
    spec: &RunSpec,
    out: &mut [f64],
    status: &mut [i32],
    cancel: &AtomicBool,
) {
    run_batch_recording(designs, spec, out, status, cancel, None)
}

/// [`run_batch`], also recording channels into `rec.1`
/// (len × rec.0.len(n_steps), NaN for invalid designs).
pub fn run_batch_recording(
    designs: &Designs,
    spec: &RunSpec,
    out: &mut [f64],
    status: &mut [i32],
    cancel: &AtomicBool,
    rec: Option<(&Record, &mut [f64])>,
) {
    assert_eq!(out.len(), designs.len * N_METRICS);
    assert_eq!(status.len(), designs.len);
    let width = crate::lockstep::kernel().1;
    let n_steps = spec.opts.n_steps();
    let (record, rec_buf) = match rec {
        Some((r, b)) => (Some(r), b),
        None => (None, &mut [][..]),
    };
    let per = record.map_or(0, |r| r.len(n_steps));
    assert_eq!(rec_buf.len(), designs.len * per);
    // one dummy element per group when not recording, so the zip lines up
    let mut dummy = vec![
        0.0;
        if record.is_some() {
            0
        } else {
            designs.len.div_ceil(width)
        }
    ];
    let rec_chunks = if record.is_some() {
        rec_buf.par_chunks_mut(width * per.max(1))
    } else {
        dummy.par_chunks_mut(1)
    };
    out.par_chunks_mut(width * N_METRICS)
        .zip(status.par_chunks_mut(width))
        .zip(rec_chunks)
        .enumerate()
        .with_max_len(1)
        .for_each(|(g, ((rows, st), rbuf))| {
            let nan = Metrics::NAN.to_array();
            if record.is_some() {
                rbuf.fill(f64::NAN);
            }
            if cancel.load(Ordering::Relaxed) {
                for (row, s) in rows.chunks_mut(N_METRICS).zip(st.iter_mut()) {
                    *s = Rule::Interrupted.code();
                    row.copy_from_slice(&nan);
                }
                return;
            }
            let mut models = Vec::with_capacity(width);
            let mut slots = Vec::with_capacity(width);
            for (j, s) in st.iter_mut().enumerate() {
                match spec.model(&designs.get(g * width + j)) {
                    Ok(m) => {
                        models.push(m);
                        slots.push(j);
                    }
                    Err(e) => {
                        *s = e.rule.code();
                        rows[j * N_METRICS..(j + 1) * N_METRICS].copy_from_slice(&nan);
                    }
                }
            }
            if models.is_empty() {
                return;
            }
            let mut live_rec = vec![
                f64::NAN;
                if record.is_some() {
                    models.len() * per
                } else {
                    0
                }
            ];
            // a nearly empty group costs a whole vector pass: run it on the
            // scalar path, which computes the same bits
            let results = if record.is_none() && 2 * models.len() < width {
                models
                    .iter()
                    .map(|m| simulate_metrics(m, &spec.drive, &spec.opts))
                    .collect()
            } else {
                crate::lockstep::run_group(&models, spec, record.map(|r| (r, &mut live_rec[..])))
            };
            if record.is_some() {
                for (m, &j) in slots.iter().enumerate() {
                    rbuf[j * per..(j + 1) * per].copy_from_slice(&live_rec[m * per..(m + 1) * per]);
                }
            }
            for (j, r) in slots.into_iter().zip(results) {
                let row = &mut rows[j * N_METRICS..(j + 1) * N_METRICS];
                match r {
                    Ok(m) => {
                        st[j] = 0;
                        row.copy_from_slice(&m.to_array());
                    }
                    Err(e) => {
                        st[j] = e.rule.code();
                        row.copy_from_slice(&nan);
                    }
                }
            }
        });
}

/// Most threads a batch may ask for: 4 per core of this machine.
pub fn max_threads() -> usize {
    4 * std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// A thread count a user asked for, within 1 ..= [`max_threads`].
pub fn check_threads(threads: usize) -> Result<usize> {
    let max = max_threads();
    if threads == 0 || threads > max {
        return Err(Error::new(
            "threads",
            Rule::BadOption,
            format!("threads={threads} must be in 1..={max} (4 per core of this machine), or None for all cores"),
        ));
    }
    Ok(threads)
}

/// Check that a design table is consistent (column lengths broadcast).
pub fn check_lengths(columns: &[(usize, &[f64])]) -> Result<usize> {
    let mut n = 1usize;
    for (field, col) in columns {
        let l = col.len();
        if l == 0 {
            return Err(Error::new(
                FIELDS[*field],
                Rule::BadOption,
                format!("designs['{}'] is empty", FIELDS[*field]),
            ));
        }
        if l != 1 {
            if n != 1 && n != l {
                return Err(Error::new(
                    FIELDS[*field],
                    Rule::BadOption,
                    format!(
                        "designs['{}'] has length {l}, which does not broadcast with length {n}",
                        FIELDS[*field]
                    ),
                ));
            }
            n = l;
        }
    }
    Ok(n)
}

/// Kinematic dwell angles of many designs (the analytic dwell map):
/// right = 2 θ1, left = θ3 − θ2 [rad]; status as in [`run_batch`].
pub fn dwell_batch(designs: &Designs, right: &mut [f64], left: &mut [f64], status: &mut [i32]) {
    assert!(right.len() == designs.len && left.len() == designs.len && status.len() == designs.len);
    right
        .par_iter_mut()
        .zip(left.par_iter_mut())
        .zip(status.par_iter_mut())
        .enumerate()
        .with_min_len(4096)
        .for_each(|(i, ((r, l), s))| {
            let p = designs.get(i);
            match p.violation(true) {
                None => {
                    let t = crate::kinematics::critical_angles_unchecked(&p);
                    *r = 2.0 * t[0];
                    *l = t[2] - t[1];
                    *s = 0;
                }
                Some(rule) => {
                    *r = f64::NAN;
                    *l = f64::NAN;
                    *s = rule.code();
                }
            }
        });
}
