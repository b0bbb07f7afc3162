//! Many designs at once: groups of one SIMD width run in lockstep
//! ([`crate::batch::lockstep`]), groups in parallel on the current rayon pool,
//! results written into preallocated columns. A design's numbers do not
//! depend on the thread count or its position in the batch.
//!
//! With `tol` ([`crate::run::step_choice`]) the batch runs in rounds: every
//! design's step plan asks for its next fixed-step run, the runs are
//! bucketed by their step count (the pilots of all designs share one grid,
//! the finer runs a ladder of them) and each bucket runs in lockstep groups;
//! the results go back to the plans, until every plan has chosen.

use crate::batch::dwell_map;
use crate::batch::isa::Isa;
use crate::error::{Error, Result, Rule};
use crate::metrics::table::{Metrics, N_METRICS};
use crate::model::dynamics::Model;
use crate::model::params::{Params, FIELDS};
use crate::options::MAX_STEPS;
use crate::run::simulate::{run_status, simulate_metrics, stamp, RunSpec};
use crate::run::step_choice::{self, Plan};
use crate::series::record::Record;
use rayon::prelude::*;
use std::collections::BTreeMap;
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

/// First invalid design, if any: (index, error, number of invalid designs);
/// with tol, a design the step choice cannot serve counts too. Parallel over
/// the designs on the current rayon pool.
pub fn first_invalid(designs: &Designs, spec: &RunSpec) -> Option<(usize, Error, usize)> {
    let bad: Vec<usize> = (0..designs.len)
        .into_par_iter()
        .with_min_len(CHECK_CHUNK)
        .filter(|&i| check_design(designs, spec, i).is_err())
        .collect();
    let &i = bad.first()?;
    let e = check_design(designs, spec, i).err()?;
    Some((i, e, bad.len()))
}

/// The design-level rules of design `i` under `spec`: its model (every
/// parameter and geometry rule, the step against the design's own limits)
/// and, with tol, whether the step choice can serve it.
fn check_design(designs: &Designs, spec: &RunSpec, i: usize) -> Result<()> {
    spec.model(&designs.get(i))
        .and_then(|m| step_choice::check_design(&m, &spec.opts))
}

/// Designs a task of [`check_batch`] checks.
const CHECK_CHUNK: usize = 4096;

/// Designs per task of the dwell map (a multiple of `dwell_map::LANES`).
const DWELL_CHUNK: usize = 4096;

/// The status each design would start a [`run_batch`] with, without
/// integrating anything: 0, or the code of the first design-level rule it
/// breaks (as [`first_invalid`] and `run_batch`'s status; a feasible design
/// can still fail while running, e.g. diverge). Checks the call first
/// (`spec.validate`: the options and the drive, an error for all designs);
/// parallel over the designs on the current rayon pool; designs not yet
/// checked when `cancel` is raised get [`Rule::Interrupted`]'s code.
pub fn check_batch(
    designs: &Designs,
    spec: &RunSpec,
    status: &mut [i32],
    cancel: &AtomicBool,
) -> Result<()> {
    assert_eq!(status.len(), designs.len);
    spec.validate()?;
    status
        .par_chunks_mut(CHECK_CHUNK)
        .enumerate()
        .for_each(|(c, st)| {
            let interrupted = cancel.load(Ordering::Relaxed);
            for (j, s) in st.iter_mut().enumerate() {
                *s = if interrupted {
                    Rule::Interrupted.code()
                } else {
                    check_design(designs, spec, c * CHECK_CHUNK + j)
                        .map_or_else(|e| e.rule.code(), |()| 0)
                };
            }
        });
    Ok(())
}

/// Run a batch into `out` (len × N_METRICS, row-major) and `status` (len).
/// Designs run in groups of one SIMD width ([`crate::batch::lockstep`]), groups in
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
    if let Some(tol) = spec.opts.tol {
        assert!(
            rec.is_none(),
            "record is refused with tol (Record::check_run)"
        );
        return run_batch_tol(tol, designs, spec, out, status, cancel);
    }
    let width = Isa::current().lanes();
    let n_steps = spec.opts.n_steps();
    let (record, rec_buf) = match rec {
        // no channels: nothing to record (and no buffer to split into groups)
        Some((r, b)) if r.len(n_steps) > 0 => (Some(r), b),
        _ => (None, &mut [][..]),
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
            // an invalid design has no metric at all (not even 0 revolutions)
            let nan = Metrics::INVALID.to_array();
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
            let results = crate::cancel::scoped(cancel, || match record {
                None => run_models(&models, spec),
                Some(r) => stamped(
                    crate::batch::kernels::run_group(&models, spec, Some((r, &mut live_rec[..]))),
                    spec,
                ),
            });
            if record.is_some() {
                for (m, &j) in slots.iter().enumerate() {
                    rbuf[j * per..(j + 1) * per].copy_from_slice(&live_rec[m * per..(m + 1) * per]);
                }
            }
            for (j, r) in slots.into_iter().zip(results) {
                let row = &mut rows[j * N_METRICS..(j + 1) * N_METRICS];
                match r {
                    Ok(m) => {
                        st[j] = run_status(&m);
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

/// Run a group of at most one SIMD width of models at the fixed step of
/// `spec`, metrics only: in lockstep, or (a nearly empty group costs a
/// whole vector pass) on the scalar path, which computes the same bits.
/// The load metrics (option `loads`) are computed on the scalar path only.
fn run_models(models: &[Model], spec: &RunSpec) -> Vec<Result<Metrics>> {
    if spec.opts.loads || 2 * models.len() < Isa::current().lanes() {
        models
            .iter()
            .map(|m| simulate_metrics(m, &spec.drive, &spec.opts))
            .collect()
    } else {
        stamped(crate::batch::kernels::run_group(models, spec, None), spec)
    }
}

/// Lockstep results with the step metrics of their fixed-step run.
fn stamped(results: Vec<Result<Metrics>>, spec: &RunSpec) -> Vec<Result<Metrics>> {
    results
        .into_iter()
        .map(|r| {
            r.and_then(|mut m| {
                stamp(&mut m, &spec.opts);
                crate::run::simulate::check_result(m)
            })
        })
        .collect()
}

/// [`run_batch`] with an accuracy target: each design's [`Plan`] fed round
/// by round, its runs bucketed by step count and run in lockstep groups.
fn run_batch_tol(
    tol: f64,
    designs: &Designs,
    spec: &RunSpec,
    out: &mut [f64],
    status: &mut [i32],
    cancel: &AtomicBool,
) {
    let width = Isa::current().lanes();
    let nan = Metrics::INVALID.to_array();
    let call = spec.validate();
    let mut plans: Vec<Option<Plan>> = (0..designs.len)
        .map(|i| {
            match call
                .clone()
                .and_then(|()| spec.model(&designs.get(i)))
                .and_then(|m| step_choice::check_design(&m, &spec.opts))
            {
                Ok(()) => Some(Plan::new(tol, &spec.opts, MAX_STEPS as usize)),
                Err(e) => {
                    status[i] = e.rule.code();
                    None
                }
            }
        })
        .collect();
    loop {
        // the runs wanted, by step count (largest first: the longest runs
        // start first), in groups of one SIMD width
        let mut buckets: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
        for (i, plan) in plans.iter().enumerate() {
            if let Some(n) = plan.as_ref().and_then(Plan::next) {
                buckets.entry(n).or_default().push(i);
            }
        }
        if buckets.is_empty() || cancel.load(Ordering::Relaxed) {
            break;
        }
        let tasks: Vec<(usize, &[usize])> = buckets
            .iter()
            .rev()
            .flat_map(|(&n, idx)| idx.chunks(width).map(move |g| (n, g)))
            .collect();
        let results: Vec<Option<Vec<Result<Metrics>>>> = tasks
            .par_iter()
            .with_max_len(1)
            .map(|&(n, group)| {
                if cancel.load(Ordering::Relaxed) {
                    return None;
                }
                let run = RunSpec {
                    drive: spec.drive,
                    opts: step_choice::fixed(&spec.opts, n),
                };
                let models: Vec<Model> = group
                    .iter()
                    .map(|&i| spec.model(&designs.get(i)).expect("checked above"))
                    .collect();
                Some(crate::cancel::scoped(cancel, || run_models(&models, &run)))
            })
            .collect();
        for (&(_, group), r) in tasks.iter().zip(results) {
            match r {
                Some(rs) => {
                    for (&i, r) in group.iter().zip(rs) {
                        if let Some(p) = plans[i].as_mut() {
                            p.take(r);
                        }
                    }
                }
                None => {
                    for &i in group {
                        plans[i] = None;
                        status[i] = Rule::Interrupted.code();
                    }
                }
            }
        }
    }
    for (i, plan) in plans.into_iter().enumerate() {
        let row = &mut out[i * N_METRICS..(i + 1) * N_METRICS];
        row.copy_from_slice(&nan);
        let Some(plan) = plan else { continue };
        if plan.next().is_some() {
            // Ctrl-C came before its choice was made
            status[i] = Rule::Interrupted.code();
            continue;
        }
        match plan.result() {
            Ok((m, _)) => {
                status[i] = run_status(&m);
                row.copy_from_slice(&m.to_array());
            }
            Err(e) => status[i] = e.rule.code(),
        }
    }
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

/// Check that a design table is consistent (column lengths broadcast, as
/// numpy's do: a length-1 column with any length, an empty one giving an
/// empty batch); the batch's length.
pub fn check_lengths(columns: &[(usize, &[f64])]) -> Result<usize> {
    let mut n = 1usize;
    for (field, col) in columns {
        let l = col.len();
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
    let batch = dwell_map::Batch::new(&designs.base, &designs.columns);
    right
        .par_chunks_mut(DWELL_CHUNK)
        .zip(left.par_chunks_mut(DWELL_CHUNK))
        .zip(status.par_chunks_mut(DWELL_CHUNK))
        .enumerate()
        .for_each(|(c, ((r, l), s))| batch.dwell_range(c * DWELL_CHUNK, r, l, s));
}
