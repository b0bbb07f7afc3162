//! N designs integrated in lockstep, one per SIMD lane: the group loop.
//!
//! Every lane runs the kernel of [`crate::solver::rhs::rhs`] on its own
//! numbers (lanes never mix), so a lane computes exactly what the scalar
//! run of the same design computes. All lanes share the grid t_k; a lane
//! whose step crosses a critical angle leaves the vector for that one grid
//! interval and is advanced by the scalar [`Stepper::advance`] — the very
//! code of `simulate()` — then rejoins. Stage changes are rare (a few per
//! revolution against hundreds of steps), so the vector path carries the
//! load.
//!
//! The loop is generic over its lane count and its out-of-line parts
//! (the trait `Kernel`); `batch::kernels` compiles it for each
//! instruction set.

#![allow(clippy::needless_range_loop)] // lane loops read best indexed

use crate::error::Error;
use crate::metrics::run_level::{Regen, RunPeak};
use crate::metrics::settle::SettleRule;
use crate::metrics::sink::MetricsSink;
use crate::metrics::table::Metrics;
use crate::model::dynamics::{class_of, Consts, Model};
use crate::options::RunOptions;
use crate::run::simulate::RunSpec;
use crate::series::record::Record;
use crate::simd::lanes::{build, Mask, Real, F};
use crate::simd::maths::sin_cos;
use crate::solver::rhs::{rhs_in, rk4_in, Shared};
use crate::solver::state::{ix, lane_state, power_back, Point, Sink, State, NY};
use crate::solver::stepper::{diverged, FullStep, Lane, Stepper};

use crate::batch::landing::{Ends, Landed, LaneOps, Tally, LANES_MIN, MB, PACK};

/// Run up to N designs (`models`, at least one) in lockstep; one result per
/// model. `K` holds the kernel's out-of-line parts (see [`Kernel`]).
#[inline(always)]
pub(super) fn run_lockstep<const N: usize, K: Kernel<N>>(
    models: &[Model],
    spec: &RunSpec,
    mut rec: Option<(&Record, &mut [f64])>,
) -> Vec<Result<Metrics, Error>> {
    let n_live = models.len();
    assert!(n_live >= 1 && n_live <= N);
    let opts = &spec.opts;
    if let Err(e) = spec.validate() {
        return vec![Err(e); n_live];
    }
    let pick = |i: usize| &models[i.min(n_live - 1)];
    let steppers: [Stepper; N] =
        std::array::from_fn(|i| Stepper::new(pick(i), spec.drive, opts.impact));
    let c_lanes: [&Consts<f64>; N] = std::array::from_fn(|i| &pick(i).c);
    let c: Consts<F<N>> = Consts::gather(&c_lanes);
    let sh = Shared::new(spec.drive, spec.opts.cylinder);
    let rule = SettleRule::new(&spec.drive, opts);
    let mut sinks: [MetricsSink; N] = std::array::from_fn(|_| MetricsSink::new(rule));
    // the sinks of a packed landing's unused lanes (never written)
    let mut spare: [MetricsSink; PACK] = std::array::from_fn(|_| MetricsSink::new(rule));
    let mut errors: [Option<Error>; N] = std::array::from_fn(|_| None);
    // lanes still running (a mask: lanes past n_live never are)
    let mut alive: Mask<N> = Mask::from_fn(|i| i < n_live);

    // per-lane scalar bookkeeping; the state itself lives in the vectors
    let mut lanes: [Lane; N] = std::array::from_fn(|i| steppers[i].initial(opts));
    for i in 0..N {
        sinks[i].sample(&lanes[i].point());
    }
    let n_steps = opts.n_steps();
    if let Some((r, buf)) = rec.as_mut() {
        for i in 0..n_live {
            r.write(buf, i, 0, n_steps, &lanes[i].point(), &steppers[i]);
        }
    }
    let gather = |lanes: &[Lane; N], f: &dyn Fn(&Lane) -> [f64; NY]| -> [F<N>; MB] {
        let rows: [[f64; NY]; N] = std::array::from_fn(|i| f(&lanes[i]));
        std::array::from_fn(|j| F(std::array::from_fn(|i| rows[i][j])))
    };
    let y0 = gather(&lanes, &|l| l.y);
    let start = Node {
        y: y0,
        comp: gather(&lanes, &|l| l.comp),
        sc: sin_cos(y0[ix::THETA]),
        k1: gather(&lanes, &|l| l.k1),
    };
    // the vector state at the current node and the next: a step reads one
    // and writes the other, and they swap roles (no copies)
    let mut nodes = [start, start];
    let mut cur = 0;
    let mut stage = F(std::array::from_fn(|i| lanes[i].stage as f64));
    let mut bounds: [(f64, f64); N] = std::array::from_fn(|i| steppers[i].bounds(&lanes[i]));

    let mut lo: F<N> = F(std::array::from_fn(|i| bounds[i].0));
    let mut hi: F<N> = F(std::array::from_fn(|i| bounds[i].1));
    // running extremes of the grid samples since each lane's last event;
    // merged into the lane's sink before its next event (min and max are
    // exact, so the order of merging does not matter)
    let mut acc = Extremes::<N>::new();
    // the run's peaks |τa|, |i| over the vector path's samples, with the
    // first time each is reached (merged into the sinks at the end)
    let mut run_tq = F::splat(f64::NEG_INFINITY);
    let mut run_tq_t = F::splat(f64::NAN);
    let mut run_cu = F::splat(f64::NEG_INFINITY);
    let mut run_cu_t = F::splat(f64::NAN);
    // the regen trapezoid sum and the power at the last node, per lane
    // (handed to the sink around each scalar step: one sum in time order)
    let mut rg_total = F(std::array::from_fn(|i| sinks[i].regen().total));
    let mut rg_p = F(std::array::from_fn(|i| sinks[i].regen().p));
    let mut tally = Tally::default();

    for k in 0..n_steps {
        let t = opts.grid_time(k, n_steps);
        if crate::cancel::poll(k) {
            for i in 0..n_live {
                if alive.get(i) {
                    errors[i] = Some(crate::cancel::interrupted(t));
                }
            }
            break;
        }
        let t_next = opts.grid_time(k + 1, n_steps);
        let h = t_next - t;
        let (a, b) = nodes.split_at_mut(1);
        let (now, next) = if cur == 0 {
            (&mut a[0], &mut b[0])
        } else {
            (&mut b[0], &mut a[0])
        };
        // one step of every lane, in the formulas of the lanes' stage class
        let node = K::step(class_of(stage), &c, &sh, stage, now, h, next);
        // lanes that need the scalar path: a crossing of a segment bound
        // (as [`crate::solver::events::crossing`]), a non-finite state, or dead
        let th0 = now.y[ix::THETA];
        let th1 = next.y[ix::THETA];
        let w1 = next.y[ix::OMEGA];
        let up = F::or(hi.lt(th1), F::and(th1.eq(hi), th0.lt(hi)));
        let down = F::and(
            F::not(up),
            F::or(th1.lt(lo), F::and(th1.eq(lo), lo.lt(th0))),
        );
        let inf = F::splat(f64::INFINITY);
        let finite = F::and(th1.abs().lt(inf), w1.abs().lt(inf));
        let crossed = F::or(up, down);
        let special = F::or(F::or(crossed, F::not(finite)), F::not(alive));
        let any_special = F::any(special);
        acc.update(special, w1, node.torque, node.current, node.accel, node.x);
        {
            let tq = node.torque.abs();
            let cu = node.current.abs();
            let tn = F::splat(t_next);
            let up_tq = F::and(F::not(special), run_tq.lt(tq));
            let up_cu = F::and(F::not(special), run_cu.lt(cu));
            run_tq = F::select(up_tq, tq, run_tq);
            run_tq_t = F::select(up_tq, tn, run_tq_t);
            run_cu = F::select(up_cu, cu, run_cu);
            run_cu_t = F::select(up_cu, tn, run_cu_t);
            let p_new = power_back(node.torque, w1);
            let total = rg_total + F::splat(0.5) * (rg_p + p_new) * F::splat(h);
            rg_total = F::select(special, rg_total, total);
            rg_p = F::select(special, rg_p, p_new);
        }
        let mut any_event = false;
        if any_special {
            for i in 0..N {
                if !special.get(i) || !alive.get(i) {
                    continue;
                }
                if crossed.get(i) {
                    any_event = true;
                } else {
                    errors[i] = Some(diverged(t, opts.dt));
                    alive.set(i, false);
                }
            }
        }
        if let Some((r, buf)) = rec.as_mut() {
            if r.wants(k + 1, n_steps) {
                for i in 0..n_live {
                    if alive.get(i) && !crossed.get(i) {
                        let yi: [f64; NY] =
                            std::array::from_fn(|j| if j < MB { next.y[j].0[i] } else { 0.0 });
                        let st = stage.0[i] as u8;
                        let (_, aux) = steppers[i].rhs(st, &yi);
                        let pt = Point {
                            t: t_next,
                            y: yi,
                            rev: lanes[i].rev,
                            stage: st,
                            aux,
                        };
                        r.write(buf, i, k + 1, n_steps, &pt, &steppers[i]);
                    }
                }
            }
        }
        cur = 1 - cur;
        if !any_event {
            continue;
        }
        // lanes that crossed: rebuild their scalar state from the old node,
        // land them in the lanes (several) or with the scalar code (one, or
        // what the lanes leave), and put them into the new one
        let mut in_lanes = Mask::from_fn(|_| false);
        let mut n_cross = 0;
        for i in 0..N {
            if !alive.get(i) || !crossed.get(i) {
                continue;
            }
            acc.flush(i, &mut sinks[i]);
            let lane = &mut lanes[i];
            lane.t = t;
            // the ledger's parts (W_motor, ...) are not carried: zero, unused
            lane.y = lane_state(&now.y, i);
            lane.k1 = lane_state(&now.k1, i);
            lane.comp = lane_state(&now.comp, i);
            lane.stage = stage.0[i] as u8;
            sinks[i].set_regen(Regen {
                total: rg_total.0[i],
                t,
                p: rg_p.0[i],
                started: true,
            });
            in_lanes.set(i, true);
            n_cross += 1;
        }
        let (landed, packed) = if opts.locate_events && n_cross >= LANES_MIN {
            let ends = Ends {
                y0: &now.y,
                comp0: &now.comp,
                sc0: now.sc,
                k0: &now.k1,
                y1: &next.y,
                k1: &next.k1,
            };
            K::land(
                in_lanes,
                (&c, &c_lanes),
                &sh,
                &steppers,
                &mut lanes,
                (&mut sinks, &mut spare),
                &ends,
                stage,
                (t, t_next),
            )
        } else {
            ([Landed::Not; N], 0)
        };
        tally.packed += packed as u64;
        for i in 0..N {
            if !in_lanes.get(i) {
                continue;
            }
            let lane = &mut lanes[i];
            // the lane's full step, as the vector computed it (the scalar
            // step gives the same bits): not integrated a second time
            let full = FullStep {
                y: lane_state(&next.y, i),
                comp: lane_state(&next.comp, i),
                k1: lane_state(&next.k1, i),
            };
            let result = match landed[i] {
                Landed::Done => {
                    tally.lanes += 1;
                    Ok(())
                }
                Landed::Continue(rest) => {
                    tally.lanes += 1;
                    tally.continued += 1;
                    K::advance(&steppers[i], lane, t_next, opts, &mut sinks[i], rest, 1)
                }
                Landed::Refine => {
                    tally.refined += 1;
                    K::advance(&steppers[i], lane, t_next, opts, &mut sinks[i], full, 0)
                }
                Landed::Not => {
                    tally.scalar += 1;
                    K::advance(&steppers[i], lane, t_next, opts, &mut sinks[i], full, 0)
                }
            };
            match result {
                Ok(()) => {
                    sinks[i].sample(&lane.point());
                    let r = sinks[i].regen();
                    rg_total.0[i] = r.total;
                    rg_p.0[i] = r.p;
                    if let Some((r, buf)) = rec.as_mut() {
                        if i < n_live && r.wants(k + 1, n_steps) {
                            r.write(buf, i, k + 1, n_steps, &lane.point(), &steppers[i]);
                        }
                    }
                    for j in 0..MB {
                        next.y[j].0[i] = lane.y[j];
                        next.k1[j].0[i] = lane.k1[j];
                        next.comp[j].0[i] = lane.comp[j];
                    }
                    stage.0[i] = lane.stage as f64;
                    let (s_i, c_i) = sin_cos(lane.y[ix::THETA]);
                    next.sc.0 .0[i] = s_i;
                    next.sc.1 .0[i] = c_i;
                    bounds[i] = steppers[i].bounds(lane);
                    lo.0[i] = bounds[i].0;
                    hi.0[i] = bounds[i].1;
                    if sinks[i].done() {
                        // settled: this lane is finished
                        alive.set(i, false);
                    }
                }
                Err(e) => {
                    errors[i] = Some(e);
                    alive.set(i, false);
                }
            }
        }
        if !(0..n_live).any(|i| alive.get(i)) {
            break;
        }
    }
    tally.publish();
    let last = &nodes[cur];
    let t_last = opts.grid_time(n_steps, n_steps);
    for i in 0..N {
        acc.flush(i, &mut sinks[i]);
        if i < n_live && alive.get(i) {
            // the last node, for the ledger (its samples are in already)
            let y: State = std::array::from_fn(|j| if j < MB { last.y[j].0[i] } else { 0.0 });
            let st = stage.0[i] as u8;
            let (_, aux) = steppers[i].rhs(st, &y);
            sinks[i].end(&Point {
                t: t_last,
                y,
                rev: lanes[i].rev,
                stage: st,
                aux,
            });
        }
        let peak = |v: F<N>, t: F<N>| RunPeak {
            value: v.0[i],
            t: t.0[i],
        };
        sinks[i].merge_run_peaks(peak(run_tq, run_tq_t), peak(run_cu, run_cu_t));
    }
    let refs: Vec<&Model> = models.iter().collect();
    let jm = spec.drive.jm();
    let ranges =
        crate::model::inertia::j_load_range::<F<N>, N>(&refs, &c, jm, |m, i| m.0[i], |th| F(*th));
    (0..n_live)
        .map(|i| match errors[i].take() {
            Some(e) => Err(e),
            None => {
                crate::metrics::ledger::check(&models[i], &spec.drive, opts, sinks[i].ledger())?;
                let mut m = sinks[i].finish();
                crate::run::simulate::set_inertia(&mut m, ranges[i].0, ranges[i].1, jm);
                Ok(m)
            }
        })
        .collect()
}

/// The lanes' vector state at a grid node.
#[derive(Clone, Copy)]
pub(super) struct Node<const N: usize> {
    /// The state and its rounding compensation (see [`crate::solver::rhs::rk4`]).
    y: [F<N>; MB],
    comp: [F<N>; MB],
    /// sin θ, cos θ.
    sc: (F<N>, F<N>),
    /// The right-hand side there (the next step's k1).
    k1: [F<N>; MB],
}

/// A node's values that the metrics sample: motor torque (N·m), current
/// (A), slider acceleration (m/s²) and slider position x_D (m).
pub(super) struct NodeSample<const N: usize> {
    torque: F<N>,
    current: F<N>,
    accel: F<N>,
    x: F<N>,
}

/// One grid step of every lane in the formulas of class `C`, from node
/// `from` to node `to`: the RK4 step, then sin θ, cos θ and the right-hand
/// side at the new node; returns the new node's samples (computing only
/// what the lockstep loop reads).
#[inline(always)]
pub(super) fn step<const N: usize, const C: u8>(
    c: &Consts<F<N>>,
    sh: &Shared,
    stage: F<N>,
    from: &Node<N>,
    h: f64,
    to: &mut Node<N>,
) -> NodeSample<N> {
    let hv = F::splat(h);
    // the RK4 step inlined here (the landing's `rk4_lanes` is another
    // instance: with `build!`, nothing of it is left out of line)
    (to.y, to.comp) =
        rk4_in::<F<N>, MB, C>(c, sh, stage, &from.y, from.sc, &from.comp, &from.k1, hv);
    let sc1 = sin_cos(to.y[ix::THETA]);
    let (k1_full, aux) = rhs_in::<F<N>, MB, C>(c, sh, stage, &to.y, sc1);
    let kin = &aux.red.kin;
    let w1 = to.y[ix::OMEGA];
    to.sc = sc1;
    to.k1 = build!(F::splat(0.0), MB, |j| k1_full[j]);
    NodeSample {
        torque: aux.torque,
        current: aux.current,
        accel: kin.xd_p * aux.alpha + kin.xd_pp * (w1 * w1),
        x: kin.x,
    }
}

/// The parts of a kernel compiled out of line, each for the kernel's
/// instruction set: the grid step of each stage class, the landing of a
/// step's crossings in the lanes (and its RK4 steps and right-hand sides,
/// [`LaneOps`]) and the scalar advance of a lane that crossed. Inlined into
/// one function, the three classes' RK4 steps and the scalar path made a
/// function so large that LLVM spent most of half an hour compiling it;
/// apart, each compiles in seconds, and a call per grid step of N lanes
/// costs nothing measurable.
pub(super) trait Kernel<const N: usize>: LaneOps<N> {
    /// [`step`] in the formulas of `class` (see [`class_of`]).
    fn step(
        class: u8,
        c: &Consts<F<N>>,
        sh: &Shared,
        stage: F<N>,
        from: &Node<N>,
        h: f64,
        to: &mut Node<N>,
    ) -> NodeSample<N>;

    /// [`Stepper::advance_from`] into a metrics sink, from the step the
    /// vector computed and the crossings taken in it already.
    fn advance(
        stepper: &Stepper,
        lane: &mut Lane,
        t_next: f64,
        opts: &RunOptions,
        sink: &mut MetricsSink,
        full_step: FullStep,
        n_events: usize,
    ) -> Result<(), Error>;

    /// [`crate::batch::landing::land_group`] into metrics sinks: the
    /// crossings of `lanes_in` landed in a pack of
    /// [`crate::batch::landing::PACK`] lanes or in the group's width;
    /// returns what became of each lane and how many went into a pack.
    #[allow(clippy::too_many_arguments)]
    fn land(
        lanes_in: Mask<N>,
        c: (&Consts<F<N>>, &[&Consts<f64>; N]),
        sh: &Shared,
        steppers: &[Stepper; N],
        lanes: &mut [Lane; N],
        sinks: (&mut [MetricsSink; N], &mut [MetricsSink; PACK]),
        e: &Ends<N>,
        stage: F<N>,
        t: (f64, f64),
    ) -> ([Landed; N], usize);
}

/// Per-lane running extremes of the metrics' samples (see [`MetricsSink`]).
struct Extremes<const N: usize> {
    w_min: F<N>,
    w_max: F<N>,
    torque: F<N>,
    current: F<N>,
    accel: F<N>,
    x_min: F<N>,
    x_max: F<N>,
}

impl<const N: usize> Extremes<N> {
    fn new() -> Self {
        let inf = F::splat(f64::INFINITY);
        Extremes {
            w_min: inf,
            w_max: -inf,
            torque: F::splat(0.0),
            current: F::splat(0.0),
            accel: F::splat(0.0),
            x_min: inf,
            x_max: -inf,
        }
    }

    /// Take in the samples of the lanes not marked `skip`.
    #[inline(always)]
    fn update(
        &mut self,
        skip: Mask<N>,
        w: F<N>,
        torque: F<N>,
        current: F<N>,
        accel: F<N>,
        x: F<N>,
    ) {
        let keep = |old: F<N>, new: F<N>| F::select(skip, old, new);
        self.w_min = keep(self.w_min, self.w_min.min(w));
        self.w_max = keep(self.w_max, self.w_max.max(w));
        self.torque = keep(self.torque, self.torque.max(torque.abs()));
        self.current = keep(self.current, self.current.max(current.abs()));
        self.accel = keep(self.accel, self.accel.max(accel.abs()));
        self.x_min = keep(self.x_min, self.x_min.min(x));
        self.x_max = keep(self.x_max, self.x_max.max(x));
    }

    /// Hand lane i's extremes to its sink (as two samples) and reset them.
    fn flush(&mut self, i: usize, sink: &mut MetricsSink) {
        if self.w_min.0[i] <= self.w_max.0[i] {
            let (t, c, a) = (self.torque.0[i], self.current.0[i], self.accel.0[i]);
            sink.sample_values(self.w_min.0[i], t, c, a, self.x_min.0[i]);
            sink.sample_values(self.w_max.0[i], t, c, a, self.x_max.0[i]);
        }
        self.w_min.0[i] = f64::INFINITY;
        self.w_max.0[i] = f64::NEG_INFINITY;
        self.torque.0[i] = 0.0;
        self.current.0[i] = 0.0;
        self.accel.0[i] = 0.0;
        self.x_min.0[i] = f64::INFINITY;
        self.x_max.0[i] = f64::NEG_INFINITY;
    }
}
