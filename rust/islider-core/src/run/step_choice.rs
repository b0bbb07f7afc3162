//! Steps from an accuracy target (docs/accuracy.md): with `tol`, each
//! design's grid step is chosen so that the metrics of accuracy class
//! [`Accuracy::Events`] are within `tol` (relative) of the exact solution.
//!
//! Per design, a [`Plan`] asks for fixed-step runs and decides from their
//! metrics:
//!
//! 1. a pilot pair at h and 2h, h from `tol` by RK4's law (error ∝ h⁴)
//!    from a measured reference ([`H_REF`], [`E_REF`]), on a common grid
//!    for every design ([`pilot_steps`]);
//! 2. the error of the h run by Richardson for order 4,
//!    E = maxⱼ |mⱼ(h) − mⱼ(2h)| / 15 / scaleⱼ over the covered metrics
//!    ([`estimate`]); E ≤ tol: the h run is the result;
//! 3. otherwise one run at h·(SAFETY·tol/E)^¼, its step count rounded up
//!    onto a fixed ladder ([`rung_at_least`]) so that designs share grids,
//!    with the estimate E·(h'/h)⁴;
//! 4. pilots that fail (diverged, Zeno), disagree (revolutions, settled,
//!    NaNs) or are far from the h⁴ regime are refined by halving h, at most
//!    [`MAX_REFINE`] times; then a clear error. With until="settled", so
//!    are pilots that did not settle while their estimated error exceeds
//!    settle_tol (the discretization error, different in each revolution,
//!    can keep successive start states from agreeing to settle_tol).
//!
//! The plan only decides; it runs nothing. `run::simulate::simulate` and
//! `simulate_metrics` feed it one run after another, a batch feeds the
//! plans of all its designs round by round in lockstep groups
//! (`batch::parallel`). Both feed the same runs (bit-identical for any
//! grid), so both reach the same choice and the same bits.

use crate::drives::{Drive, PmControl};
use crate::error::{num, val, Error, Result, Rule};
use crate::metrics::table::{
    Accuracy, Metrics, N_REV, N_RUN, REV_ACCURACY, REV_METRICS, RUN_ACCURACY, RUN_METRICS,
};
use crate::model::dynamics::Model;
use crate::options::{Mechanism, RunOptions, Until, MAX_STEPS};

/// Reference step of the h⁴ law [s].
pub const H_REF: f64 = 1e-4;
/// Relative error of the covered metrics at [`H_REF`], measured: over the
/// 2,000 canonical designs (benches/canonical_designs.csv: DC start-up,
/// 1 s, spring cylinder, plastic impacts) the Richardson estimate at 1e-4 s
/// is 5.1·10⁻¹² (median) to 1.1·10⁻¹¹ (largest), the true error against
/// dt = 2.5e-5 s 5.0·10⁻¹² to 1.0·10⁻¹¹. The pilot for tol thus puts the
/// worst of them near tol (the ladder rounds its step down).
pub const E_REF: f64 = 1e-11;
/// Smallest pilot step [s].
pub const H_MIN: f64 = 1e-6;
/// Largest pilot step [s]: beyond it the pair (h, 2h) is not yet in the h⁴
/// regime for the faster designs (random designs' estimates fell up to 15×
/// short at h = 1.6 ms, 7× at 1 ms), while the covered metrics' errors at
/// 1 ms are ≲ 1e-7: a tol above ~1e-7 gets more accuracy than it asks for.
pub const H_MAX: f64 = 1e-3;
/// Fraction of tol a refined step aims at (the ladder rounds it smaller).
pub const SAFETY: f64 = 0.5;
/// A covered metric is measured relative to its own size, but never to
/// less than this fraction of the largest covered metric of its unit.
pub const SCALE_FLOOR: f64 = 1e-3;
/// Richardson's divisor for order 4: m(2h) − m(h) ≈ (2⁴ − 1) C h⁴.
pub const RICHARDSON: f64 = 15.0;
/// Most halvings of the pilot step.
pub const MAX_REFINE: u32 = 4;
/// Beyond E > EXTRAPOLATE_MAX · tol the pilot pair is refined rather than
/// extrapolated (a step more than ~5× smaller from the h⁴ law alone).
pub const EXTRAPOLATE_MAX: f64 = 256.0;

/// 2^(j/4), j = 0..3.
const QUARTERS: [f64; 4] = [
    1.0,
    1.189_207_115_002_721,
    std::f64::consts::SQRT_2,
    1.681_792_830_507_429,
];

/// Rung k (k ≥ 4) of the step-count ladder: the even number at or above
/// 2^(k/4) (…, 512, 610, 726, 862, 1024, …), four rungs per doubling.
pub fn rung(k: u32) -> f64 {
    let x = QUARTERS[(k % 4) as usize] * 2f64.powi((k / 4) as i32);
    2.0 * (0.5 * x).ceil()
}

/// The smallest rung ≥ x (at least 2), or None beyond [`MAX_STEPS`].
pub fn rung_at_least(x: f64) -> Option<usize> {
    if x.is_nan() || x > MAX_STEPS {
        return None;
    }
    let mut k = if x <= 2.0 {
        4
    } else {
        ((4.0 * x.log2()).floor() as u32).saturating_sub(1).max(4)
    };
    while rung(k) < x {
        k += 1;
    }
    while k > 4 && rung(k - 1) >= x {
        k -= 1;
    }
    let r = rung(k);
    (r <= MAX_STEPS).then_some(r as usize)
}

/// The step of a run of `n` steps to t_end.
#[inline]
pub fn step(t_end: f64, n: usize) -> f64 {
    t_end / n as f64
}

/// The fixed-step options of a run of `n` steps (tol off).
pub fn fixed(opts: &RunOptions, n: usize) -> RunOptions {
    RunOptions {
        dt: step(opts.t_end, n),
        tol: None,
        ..*opts
    }
}

/// Steps of the fine pilot run for `tol` (even: the coarse one has half):
/// h = H_REF (tol/E_REF)^¼ in [H_MIN, H_MAX], its count rounded up onto the
/// ladder. The same for every design of a run, so a batch's pilots share
/// one grid. None when t_end needs more than [`MAX_STEPS`].
pub fn pilot_steps(tol: f64, t_end: f64) -> Option<usize> {
    let h = (H_REF * (tol / E_REF).powf(0.25)).clamp(H_MIN, H_MAX);
    rung_at_least(t_end / h)
}

/// Steps of the run that reaches `tol` from a fine pilot of `n` steps
/// whose estimated error is `e` > tol: n (e/(SAFETY tol))^¼ rounded up onto
/// the ladder (the step rounded down).
pub fn final_steps(n: usize, e: f64, tol: f64) -> Option<usize> {
    rung_at_least(n as f64 * (e / (SAFETY * tol)).powf(0.25))
}

/// Whether `tol` can be met with this drive: the step choice assumes a
/// right-hand side that is smooth between the located stage changes, and
/// the servo's current limit is not (it clamps iq inside steps, where it
/// is not located: RK4 falls to first order, the metrics' errors stay
/// ~1e-6 at any step and the estimate says nothing). Ok without tol.
pub fn check(drive: &Drive, opts: &RunOptions) -> Result<()> {
    let Some(tol) = opts.tol else { return Ok(()) };
    if let Drive::PmServo {
        control: PmControl::Speed { iq_max, .. },
        ..
    } = *drive
    {
        if iq_max.is_finite() {
            return Err(Error::new(
                "tol",
                Rule::BadOption,
                format!(
                    "tol={} needs a right-hand side smooth between the stage changes, and the \
                     servo's current limit iq_max={} clamps iq inside steps (RK4 falls to first \
                     order there, the error cannot be estimated): run a fixed dt, or iq_max=None",
                    val(tol),
                    val(iq_max)
                ),
            ));
        }
    }
    Ok(())
}

/// Whether `tol` can be met for this design: the conventional mechanism's
/// slider reverses twice a revolution, where the Coulomb friction (smoothed
/// over v_ε = 1e-3 m/s) puts a kink into the right-hand side that RK4 does
/// not resolve at any practical step (its errors wander at 1e-9..1e-7 and
/// the estimate falls far short). Ok without tol, or without friction.
pub fn check_design(model: &Model, opts: &RunOptions) -> Result<()> {
    let Some(tol) = opts.tol else { return Ok(()) };
    if model.geom.mechanism == Mechanism::Conventional && model.c.fric != 0.0 {
        return Err(Error::new(
            "mu",
            Rule::AccuracyNotReached,
            format!(
                "tol={} with the conventional mechanism needs no slider friction (mu = 0, or m4 or \
                 g = 0): the friction's kink at each slider reversal keeps RK4 from fourth order \
                 and the error from being estimated; run a fixed dt",
                val(tol)
            ),
        ));
    }
    Ok(())
}

/// The covered metrics of a run as (name, unit, value) in column order:
/// the class-`events` metrics of the reported revolution, their `_avg`
/// when `with_avg`, and the run-level ones of that class.
fn covered(m: &Metrics, with_avg: bool) -> Vec<(&'static str, &'static str, f64)> {
    let last = m.last.to_array();
    let avg = m.avg.to_array();
    let run = m.run.to_array();
    let mut v = Vec::with_capacity(2 * N_REV);
    let events = |a: &Accuracy| *a == Accuracy::Events;
    for i in (0..N_REV).filter(|&i| events(&REV_ACCURACY[i])) {
        v.push((REV_METRICS[i].name, REV_METRICS[i].unit, last[i]));
    }
    if with_avg {
        for i in (0..N_REV).filter(|&i| events(&REV_ACCURACY[i])) {
            v.push((REV_METRICS[i].name, REV_METRICS[i].unit, avg[i]));
        }
    }
    for i in (0..N_RUN).filter(|&i| events(&RUN_ACCURACY[i])) {
        v.push((RUN_METRICS[i].name, RUN_METRICS[i].unit, run[i]));
    }
    v
}

/// Richardson's error estimate of the `fine` run (step h) from the
/// `coarse` one (2h): maxⱼ |aⱼ − bⱼ| / 15 / scaleⱼ over the covered
/// metrics, scaleⱼ = max(|aⱼ|, |bⱼ|, SCALE_FLOOR · the largest covered
/// |value| of the same unit). 0 when no covered metric is finite (no
/// complete revolution). `settled`: the runs stop once settled; if both
/// did, their reported revolutions are compared (their numbers may differ,
/// so the `_avg` are not); otherwise the revolutions must agree and the
/// `_avg` count too. Err: the runs disagree in kind, saying how.
pub fn estimate(
    fine: &Metrics,
    coarse: &Metrics,
    settled: bool,
) -> std::result::Result<f64, String> {
    let (sf, sc) = (fine.run.settled == 1.0, coarse.run.settled == 1.0);
    if settled && sf != sc {
        return Err("one settled, the other not".to_string());
    }
    let both_settled = settled && sf && sc;
    let (rf, rc) = (fine.run.revolutions, coarse.run.revolutions);
    if !both_settled && rf != rc {
        return Err(format!("{rf} and {rc} complete revolutions"));
    }
    let a = covered(fine, !both_settled);
    let b = covered(coarse, !both_settled);
    // the largest covered |value| of each unit
    let mut units: Vec<(&str, f64)> = Vec::new();
    for (&(name, unit, x), &(_, _, y)) in a.iter().zip(&b) {
        if x.is_nan() != y.is_nan() {
            return Err(format!("{name} is NaN at one step only"));
        }
        if x.is_nan() {
            continue;
        }
        if !(x.is_finite() && y.is_finite()) {
            return Err(format!("{name} is not finite"));
        }
        let size = x.abs().max(y.abs());
        match units.iter_mut().find(|u| u.0 == unit) {
            Some(u) => u.1 = u.1.max(size),
            None => units.push((unit, size)),
        }
    }
    let mut e: f64 = 0.0;
    for (&(_, unit, x), &(_, _, y)) in a.iter().zip(&b) {
        if x.is_nan() || x == y {
            continue;
        }
        let group = units.iter().find(|u| u.0 == unit).map_or(0.0, |u| u.1);
        let scale = x.abs().max(y.abs()).max(SCALE_FLOOR * group);
        e = e.max((x - y).abs() / RICHARDSON / scale);
    }
    Ok(e)
}

/// What a plan waits for.
#[derive(Clone, Debug)]
enum Phase {
    /// The coarse pilot (n/2 steps).
    Coarse,
    /// The fine pilot (n steps).
    Fine,
    /// The run that reaches tol, and its estimated error.
    Final { n: usize, est: f64 },
    /// The choice: the metrics (dt and error_estimate set) and the steps.
    Done(Box<Result<(Metrics, usize)>>),
}

/// The step choice for one design: asks for fixed-step runs ([`Plan::next`],
/// fed back with [`Plan::take`]) until it has chosen ([`Plan::result`]).
#[derive(Clone, Debug)]
pub struct Plan {
    tol: f64,
    t_end: f64,
    /// until="settled", and its settle_tol.
    settled: bool,
    settle_tol: f64,
    /// Steps of the fine pilot at this level.
    n: usize,
    /// Fine pilot steps of the first level (for messages).
    n0: usize,
    /// Most steps of one run (fewer where the run keeps its time series).
    limit: usize,
    level: u32,
    coarse: Option<Result<Metrics>>,
    phase: Phase,
}

impl Plan {
    /// The plan of a run with accuracy target `tol` and options `opts`
    /// (validated, `opts.tol == Some(tol)`), each run of at most `limit`
    /// steps ([`MAX_STEPS`], or `MAX_SERIES` where the series are kept).
    pub fn new(tol: f64, opts: &RunOptions, limit: usize) -> Plan {
        let n = pilot_steps(tol, opts.t_end).unwrap_or(usize::MAX);
        let mut plan = Plan {
            tol,
            t_end: opts.t_end,
            settled: opts.until == Until::Settled,
            settle_tol: opts.settle_tol,
            n,
            n0: n,
            limit,
            level: 0,
            coarse: None,
            phase: Phase::Coarse,
        };
        if n > limit {
            let h = (H_REF * (tol / E_REF).powf(0.25)).clamp(H_MIN, H_MAX);
            plan.phase = Phase::Done(Box::new(Err(plan.too_many(opts.t_end / h))));
        }
        plan
    }

    /// Steps of the run wanted next (to t_end), or None once chosen.
    pub fn next(&self) -> Option<usize> {
        match self.phase {
            Phase::Coarse => Some(self.n / 2),
            Phase::Fine => Some(self.n),
            Phase::Final { n, .. } => Some(n),
            Phase::Done(_) => None,
        }
    }

    /// The result of the run [`Plan::next`] asked for.
    pub fn take(&mut self, r: Result<Metrics>) {
        match std::mem::replace(&mut self.phase, Phase::Coarse) {
            Phase::Coarse => {
                self.coarse = Some(r);
                self.phase = Phase::Fine;
            }
            Phase::Fine => self.decide(r),
            Phase::Final { n, est } => {
                self.phase = Phase::Done(Box::new(match r {
                    Ok(m) => Ok((self.chosen(m, n, est), n)),
                    Err(e) => Err(self.failed(e, n)),
                }))
            }
            done @ Phase::Done(_) => self.phase = done,
        }
    }

    /// The chosen run's metrics and its number of steps; or the error
    /// that stopped the choice. Call once [`Plan::next`] is None.
    pub fn result(self) -> Result<(Metrics, usize)> {
        match self.phase {
            Phase::Done(r) => *r,
            _ => Err(Error::new(
                "tol",
                Rule::Interrupted,
                "the step choice was interrupted before it finished".to_string(),
            )),
        }
    }

    /// Both pilots are in: accept, extrapolate, refine or give up.
    fn decide(&mut self, fine: Result<Metrics>) {
        let n = self.n;
        let can_refine = self.level < MAX_REFINE;
        let coarse = self.coarse.take().unwrap_or_else(|| Err(self.stopped()));
        self.phase = match (coarse, fine) {
            (Ok(c), Ok(f)) => match estimate(&f, &c, self.settled) {
                // neither settled, at a step whose error may be what keeps
                // the start states from agreeing to settle_tol: a finer one
                Ok(e)
                    if self.settled
                        && f.run.settled != 1.0
                        && e > self.settle_tol
                        && can_refine =>
                {
                    return self.refine(Some(f))
                }
                Ok(e) if e <= self.tol => Phase::Done(Box::new(Ok((self.chosen(f, n, e), n)))),
                Ok(e) if e > EXTRAPOLATE_MAX * self.tol && can_refine => {
                    return self.refine(Some(f))
                }
                Ok(e) => match final_steps(n, e, self.tol).filter(|&nf| nf <= self.limit) {
                    Some(nf) => Phase::Final {
                        n: nf,
                        est: e * (n as f64 / nf as f64).powi(4),
                    },
                    None => Phase::Done(Box::new(Err(
                        self.too_many(n as f64 * (e / (SAFETY * self.tol)).powf(0.25))
                    ))),
                },
                Err(_) if can_refine => return self.refine(Some(f)),
                Err(why) => Phase::Done(Box::new(Err(self.disagree(&why)))),
            },
            (Err(_), Ok(f)) if can_refine => return self.refine(Some(f)),
            (Err(e), Ok(_)) => Phase::Done(Box::new(Err(self.failed(e, n / 2)))),
            (_, Err(_)) if can_refine => return self.refine(None),
            (_, Err(e)) => Phase::Done(Box::new(Err(self.failed(e, n)))),
        };
    }

    /// Halve the pilot step: the fine run (if it ran) becomes the coarse
    /// one of the next pair; if it failed, the next pair starts below it.
    fn refine(&mut self, fine: Option<Metrics>) {
        self.level += 1;
        let grow = if fine.is_some() { 2 } else { 4 };
        match self.n.checked_mul(grow).filter(|&m| m <= self.limit) {
            None => {
                let e = self.too_many(self.n as f64 * grow as f64);
                self.phase = Phase::Done(Box::new(Err(e)));
            }
            Some(m) => {
                self.n = m;
                self.phase = match fine {
                    Some(f) => {
                        self.coarse = Some(Ok(f));
                        Phase::Fine
                    }
                    None => Phase::Coarse,
                };
            }
        }
    }

    /// The chosen run's metrics with its step and estimated error.
    fn chosen(&self, mut m: Metrics, n: usize, est: f64) -> Metrics {
        m.run.dt = step(self.t_end, n);
        m.run.error_estimate = est;
        m
    }

    fn h(&self, n: usize) -> String {
        num(step(self.t_end, n))
    }

    fn stopped(&self) -> Error {
        Error::new(
            "tol",
            Rule::Interrupted,
            "the coarse pilot run is missing".to_string(),
        )
    }

    fn too_many(&self, steps: f64) -> Error {
        let kept = if (self.limit as f64) < MAX_STEPS {
            " in a run that keeps its time series (simulate_batch runs up to 2e9)"
        } else {
            ""
        };
        Error::new(
            "tol",
            Rule::AccuracyNotReached,
            format!(
                "tol={} needs {steps:.3e} steps for t_end={} (at most {:e}{kept}): \
                 give a larger tol or a shorter t_end",
                val(self.tol),
                val(self.t_end),
                self.limit as f64
            ),
        )
    }

    fn disagree(&self, why: &str) -> Error {
        Error::new(
            "tol",
            Rule::AccuracyNotReached,
            format!(
                "tol={}: the runs at dt={} and {} disagree ({why}) at every pilot step from \
                 dt={} down: the metrics jump with the step (a revolution ending at t_end, a \
                 stage change that comes and goes, a settling test met differently); change \
                 t_end or run a fixed dt",
                val(self.tol),
                self.h(self.n),
                self.h(self.n / 2),
                self.h(self.n0)
            ),
        )
    }

    fn failed(&self, e: Error, n: usize) -> Error {
        if e.rule == Rule::Interrupted {
            return e;
        }
        Error::new(
            "tol",
            e.rule,
            format!(
                "tol={}: the run at dt={} failed ({}), at every pilot step from dt={} down",
                val(self.tol),
                self.h(n),
                e.message,
                self.h(self.n0)
            ),
        )
    }
}

/// Run one design for `tol`: feed its plan with `run` (a fixed-step run of
/// the options given, returning its metrics and whatever else the caller
/// keeps, e.g. the time series; at most `limit` steps) and return the
/// chosen run's.
pub fn choose<T>(
    tol: f64,
    opts: &RunOptions,
    limit: usize,
    mut run: impl FnMut(&RunOptions) -> Result<(Metrics, T)>,
) -> Result<(Metrics, T)> {
    let mut plan = Plan::new(tol, opts, limit);
    let mut kept: Vec<(usize, T)> = Vec::new();
    while let Some(n) = plan.next() {
        let r = run(&fixed(opts, n)).map(|(m, t)| {
            kept.push((n, t));
            m
        });
        plan.take(r);
    }
    let (m, n) = plan.result()?;
    let t = kept
        .into_iter()
        .rev()
        .find(|(k, _)| *k == n)
        .map(|(_, t)| t)
        .expect("the chosen run was kept");
    Ok((m, t))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::table::column_index;

    #[test]
    fn the_ladder_has_four_even_rungs_per_doubling() {
        for k in 4..130 {
            let (a, b) = (rung(k), rung(k + 1));
            assert_eq!(a % 2.0, 0.0, "rung {k} is even");
            assert!(
                a >= 2f64.powf(k as f64 / 4.0),
                "rung {k} at or above 2^(k/4)"
            );
            assert!(b >= a, "rungs never fall");
            // the next rung is at most 2^¼ larger, plus the rounding to even
            assert!(b <= QUARTERS[1] * a + 2.0, "{k}: {a} -> {b}");
            if k >= 16 {
                assert!(b > a, "{k}: distinct rungs from 16 steps on");
            }
        }
        assert_eq!(rung(40), 1024.0);
        assert_eq!(rung(36), 512.0);
        assert_eq!(rung(37), 610.0);
    }

    #[test]
    fn rung_at_least_is_the_smallest_rung_not_below() {
        let rungs: Vec<f64> = (4..140).map(rung).collect();
        for x in [
            0.0, 0.5, 1.0, 2.0, 2.1, 3.9, 10.0, 511.0, 512.0, 512.5, 999.9, 1e3, 1.7e5, 123456.7,
        ] {
            let got = rung_at_least(x).unwrap() as f64;
            let want = rungs.iter().copied().find(|&r| r >= x).unwrap();
            assert_eq!(got, want, "x = {x}");
        }
        assert_eq!(rung_at_least(f64::NAN), None);
        assert_eq!(rung_at_least(3e9), None);
        assert!(rung_at_least(1.5e9).is_some(), "2^30.5 < MAX_STEPS");
        assert_eq!(
            rung_at_least(1.9e9),
            None,
            "the rung above is 2^31 > MAX_STEPS"
        );
    }

    #[test]
    fn pilot_follows_the_h4_law_on_the_ladder() {
        // tol = E_REF gives H_REF: 1 s / 1e-4 = 10000 → the rung above
        assert_eq!(pilot_steps(E_REF, 1.0), rung_at_least(1e4));
        // 10⁴ × tol: h × 10, one decade of steps fewer (and H_MAX)
        let n = pilot_steps(1e-7, 1.0).unwrap();
        assert_eq!(
            pilot_steps(1e-8, 1.0),
            rung_at_least(1e4 / 10f64.powf(0.75))
        );
        assert_eq!(n, 1024, "h = 1e-3 s rounded down onto the ladder");
        assert!(step(1.0, n) <= 1e-3 && step(1.0, n) > 1e-3 / 1.19);
        // the clamps
        assert_eq!(pilot_steps(1e-2, 1.0), rung_at_least(1.0 / H_MAX));
        assert_eq!(pilot_steps(1e-2, 1e-5), Some(2), "at least two steps");
        assert_eq!(pilot_steps(1e-12, 1e9), None, "too many steps");
        // the fine pilot is even, so the coarse one is exactly twice its step
        for tol in [1e-12, 3e-10, 1e-8, 1e-6, 1e-4] {
            let n = pilot_steps(tol, 0.7).unwrap();
            assert_eq!(n % 2, 0);
            assert_eq!(
                fixed(
                    &RunOptions {
                        t_end: 0.7,
                        ..Default::default()
                    },
                    n
                )
                .n_steps(),
                n
            );
        }
    }

    #[test]
    fn final_step_reaches_safety_tol_by_the_h4_law() {
        let (n, tol) = (1024, 1e-7);
        for e in [1.01e-7, 3e-7, 1e-6, 2e-5] {
            let nf = final_steps(n, e, tol).unwrap();
            let est = e * (n as f64 / nf as f64).powi(4);
            assert!(est <= SAFETY * tol * (1.0 + 1e-12), "e={e}: {est}");
            // the rung below would not have: the ladder rounds only to the next rung
            assert!(est > SAFETY * tol / 2.1, "e={e}: {est}");
            assert!(nf > n);
        }
    }

    fn metrics(dwell: f64, loss: f64, revs: f64) -> Metrics {
        let mut m = Metrics::NAN;
        m.last.dwell_right = dwell;
        m.last.period = 0.1;
        m.last.hit_loss_left = loss;
        m.last.impact_loss = 70.0;
        m.avg = m.last;
        m.run.revolutions = revs;
        m.run.settled = 0.0;
        m
    }

    #[test]
    fn estimate_is_richardsons_over_the_covered_metrics() {
        let a = metrics(0.02, 13.0, 9.0);
        let mut b = a;
        b.last.dwell_right = 0.02 + 15.0 * 0.02 * 1e-8;
        assert!((estimate(&a, &b, false).unwrap() / 1e-8 - 1.0).abs() < 1e-6);
        // a grid-sampled metric does not count
        let mut c = a;
        c.last.x_min = 1.0;
        c.last.torque_peak = 5.0;
        c.avg.regen_energy = 3.0;
        c.run.torque_peak_run = 9.0;
        assert_eq!(estimate(&c, &a, false), Ok(0.0));
        // near zero: measured against 1e-3 of the largest value of its unit
        let (z1, z2) = (metrics(0.02, 1e-12, 9.0), metrics(0.02, 2e-12, 9.0));
        let e = estimate(&z1, &z2, false).unwrap();
        assert!(
            (e / (1e-12 / 15.0 / (SCALE_FLOOR * 70.0)) - 1.0).abs() < 1e-3,
            "{e}"
        );
        // both zero, or both NaN: no error
        assert_eq!(
            estimate(&metrics(0.0, 0.0, 9.0), &metrics(0.0, 0.0, 9.0), false),
            Ok(0.0)
        );
        assert_eq!(estimate(&Metrics::NAN, &Metrics::NAN, false), Ok(0.0));
    }

    #[test]
    fn estimate_refuses_runs_that_differ_in_kind() {
        let a = metrics(0.02, 13.0, 9.0);
        assert!(estimate(&a, &metrics(0.02, 13.0, 10.0), false)
            .unwrap_err()
            .contains("revolutions"));
        let mut b = a;
        b.last.hit_speed_left = 1.0;
        assert!(estimate(&a, &b, false)
            .unwrap_err()
            .contains("hit_speed_left"));
        let mut c = a;
        c.avg.dwell_right = f64::INFINITY;
        assert!(estimate(&a, &c, false).is_err());
        // settled runs may differ in revolutions (each stops on its own), not in settling
        let (mut s1, mut s2) = (a, metrics(0.02, 13.0, 12.0));
        s1.run.settled = 1.0;
        s2.run.settled = 1.0;
        s2.avg.dwell_right = 1.0; // the _avg are not compared then
        assert_eq!(estimate(&s1, &s2, true), Ok(0.0));
        s2.run.settled = 0.0;
        assert!(estimate(&s1, &s2, true).unwrap_err().contains("settled"));
        assert!(column_index("error_estimate").is_some() && column_index("dt").is_some());
    }

    /// A made-up design whose covered metric has the error C h⁴ (+ `noise`
    /// where `bad(n)`), fed to a plan.
    fn feed(
        tol: f64,
        c: f64,
        bad: impl Fn(usize) -> bool,
    ) -> (Result<(Metrics, usize)>, Vec<usize>) {
        let opts = RunOptions {
            t_end: 1.0,
            tol: Some(tol),
            ..Default::default()
        };
        let mut plan = Plan::new(tol, &opts, MAX_STEPS as usize);
        let mut asked = Vec::new();
        while let Some(n) = plan.next() {
            asked.push(n);
            let h = step(1.0, n);
            let r = if bad(n) {
                Err(Error::new("dt", Rule::IntegrationFailed, "diverged".into()))
            } else {
                Ok(metrics(0.02 * (1.0 + c * h.powi(4)), 13.0, 9.0))
            };
            plan.take(r);
            assert!(asked.len() < 20, "the plan ends");
        }
        (plan.result(), asked)
    }

    #[test]
    fn plan_accepts_extrapolates_refines_and_gives_up() {
        let tol = 1e-7;
        let n0 = pilot_steps(tol, 1.0).unwrap();
        // error 1e-8 at the pilot: accepted, dt = the pilot's, estimate = the error
        let c = 1e-8 / step(1.0, n0).powi(4);
        let (r, asked) = feed(tol, c, |_| false);
        let (m, n) = r.unwrap();
        assert_eq!((asked, n), (vec![n0 / 2, n0], n0));
        assert_eq!(m.run.dt, step(1.0, n0));
        assert!(
            (m.run.error_estimate / 1e-8 - 1.0).abs() < 1e-6,
            "{}",
            m.run.error_estimate
        );
        // error 1e-6 at the pilot: one run on the ladder, at ~ (0.05)^¼ h
        let c6 = 1e-6 / step(1.0, n0).powi(4);
        let (r, asked) = feed(tol, c6, |_| false);
        let (m, n) = r.unwrap();
        assert_eq!(asked.len(), 3);
        assert!(
            n > n0 && rung_at_least(n as f64) == Some(n),
            "{n} is a rung"
        );
        let true_err = c6 * step(1.0, n).powi(4);
        assert!(
            (m.run.error_estimate / true_err - 1.0).abs() < 1e-3,
            "{m:?}"
        );
        assert!(m.run.error_estimate <= SAFETY * tol && m.run.error_estimate > SAFETY * tol / 2.1);
        assert_eq!(m.run.dt, step(1.0, n));
        // error 1e-3: far from the h⁴ regime: the pilot is halved first
        let (r, asked) = feed(tol, 1e-3 / step(1.0, n0).powi(4), |_| false);
        assert!(r.unwrap().0.run.error_estimate <= SAFETY * tol);
        assert_eq!(&asked[..4], &[n0 / 2, n0, 2 * n0, 4 * n0], "{asked:?}");
        // the coarse pilot fails: its fine run is the next pair's coarse one
        let (r, asked) = feed(tol, c, |n| n == n0 / 2);
        assert_eq!(asked, vec![n0 / 2, n0, 2 * n0]);
        assert_eq!(r.unwrap().1, 2 * n0);
        // the fine pilot fails: the next pair starts below it
        let (r, asked) = feed(tol, c, |n| n == n0);
        assert_eq!(asked, vec![n0 / 2, n0, 2 * n0, 4 * n0]);
        assert!(r.is_ok());
        // fails at every step: a bounded number of tries, then the run's error
        let (r, asked) = feed(tol, c, |_| true);
        let e = r.unwrap_err();
        assert!(asked.len() <= 2 * (MAX_REFINE as usize + 1), "{asked:?}");
        assert_eq!((e.param.as_str(), e.rule), ("tol", Rule::IntegrationFailed));
        assert!(
            e.message.contains("diverged") && e.message.contains("tol=1e-7"),
            "{}",
            e.message
        );
    }

    #[test]
    fn plan_gives_up_on_runs_that_disagree() {
        let opts = RunOptions {
            t_end: 1.0,
            tol: Some(1e-7),
            ..Default::default()
        };
        let mut plan = Plan::new(1e-7, &opts, MAX_STEPS as usize);
        let mut k = 0.0;
        let mut runs = 0;
        while plan.next().is_some() {
            k += 1.0; // every run completes a different number of revolutions
            plan.take(Ok(metrics(0.02, 13.0, k)));
            runs += 1;
        }
        assert!(runs <= 2 + MAX_REFINE as usize, "{runs}");
        let e = plan.result().unwrap_err();
        assert_eq!(
            (e.param.as_str(), e.rule),
            ("tol", Rule::AccuracyNotReached)
        );
        assert!(e.message.contains("revolutions"), "{}", e.message);
    }

    /// A settled-mode plan fed with runs whose error is C h⁴ and which
    /// settle once it is below `settles_below`.
    fn feed_settled(c: f64, settles_below: f64) -> (Metrics, usize, Vec<usize>) {
        let opts = RunOptions {
            t_end: 4.0,
            tol: Some(1e-6),
            until: Until::Settled,
            ..Default::default()
        };
        let mut plan = Plan::new(1e-6, &opts, MAX_STEPS as usize);
        let mut asked = Vec::new();
        while let Some(n) = plan.next() {
            asked.push(n);
            let err = c * step(4.0, n).powi(4);
            let mut m = metrics(0.02 * (1.0 + err), 13.0, 30.0);
            m.run.settled = if err < settles_below { 1.0 } else { 0.0 };
            plan.take(Ok(m));
        }
        let (m, n) = plan.result().unwrap();
        (m, n, asked)
    }

    #[test]
    fn settled_runs_kept_from_settling_by_their_error_are_refined() {
        let n0 = pilot_steps(1e-6, 4.0).unwrap();
        // error 1e-7 at the pilot (<= tol, > settle_tol), settling below 1e-8:
        // refined until both runs of the pair settle
        let c = 1e-7 / step(4.0, n0).powi(4);
        let (m, n, asked) = feed_settled(c, 1e-8);
        assert_eq!(asked, vec![n0 / 2, n0, 2 * n0, 4 * n0]);
        assert_eq!((n, m.run.settled), (4 * n0, 1.0));
        // a run that does not settle although its error is below settle_tol
        // (a time limit too short, no steady state) is taken as it is
        let c = 1e-10 / step(4.0, n0).powi(4);
        let (m, n, asked) = feed_settled(c, 0.0);
        assert_eq!((asked.len(), n, m.run.settled), (2, n0, 0.0));
    }

    #[test]
    fn a_plan_never_asks_for_more_steps_than_its_limit() {
        let opts = RunOptions {
            t_end: 1.0,
            tol: Some(1e-7),
            ..Default::default()
        };
        // the pilot itself is beyond the limit: refused before any run
        let plan = Plan::new(1e-7, &opts, 512);
        assert_eq!(plan.next(), None);
        let e = plan.result().unwrap_err();
        assert_eq!(
            (e.param.as_str(), e.rule),
            ("tol", Rule::AccuracyNotReached)
        );
        assert!(e.message.contains("keeps its time series"), "{}", e.message);
        // a finer run beyond it: refused instead of run
        let mut plan = Plan::new(1e-7, &opts, 1100);
        let mut asked = Vec::new();
        while let Some(n) = plan.next() {
            asked.push(n);
            let err = 1e-6 * (1024.0 / n as f64).powi(4);
            plan.take(Ok(metrics(0.02 * (1.0 + err), 13.0, 9.0)));
        }
        assert_eq!(asked, vec![512, 1024]);
        assert_eq!(plan.result().unwrap_err().rule, Rule::AccuracyNotReached);
    }
}
