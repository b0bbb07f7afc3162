//! The stage changes of a lockstep group, landed in its lanes: when two or
//! more lanes' grid step crossed a segment bound ([`LANES_MIN`]; a lone
//! crossing goes to the scalar path), they are located, landed, mapped and
//! finished at once, masked, with the scalar stepper's algorithm and bits
//! (`solver::stepper`: the quintic Hermite fraction, RK4 over it, the shift
//! onto θb, the impact map, the rest of the step) — in a pack of [`PACK`]
//! lanes when at most that many cross ([`land_group`]), in the group's
//! width else; a lane that needs more (a landing to refine by Newton, a
//! second crossing in the step, a state that is not finite) is left to the
//! scalar path, from where the vector left it, and counted.
//!
//! The right-hand sides and RK4 steps run in the vector, in the formulas
//! of the crossing lanes' stage class (the other lanes compute a crossing
//! lane's stage and are ignored); the per-lane scalar parts (the root of
//! the interpolant, the segment bookkeeping, the velocity map, the event
//! to the sink) are the stepper's own functions.

#![allow(clippy::needless_range_loop)] // lane loops read best indexed

use crate::metrics::sink::MetricsSink;
use crate::model::dynamics::{class_of, Consts};
use crate::simd::lanes::{Mask, Real, F};
use crate::simd::maths::sin_cos;
use crate::solver::events::{crossing, landing_ok, landing_shift, shift_landing};
use crate::solver::rhs::Shared;
use crate::solver::state::{ix, lane_state, AuxT, Sink, State, NY};
use crate::solver::stepper::{FullStep, Lane, Stepper};
use std::cell::Cell;
use std::sync::atomic::{AtomicU64, Ordering};

/// Components of the state a batch carries (see [`ix::CHECK_STATE`]).
pub(super) const MB: usize = ix::CHECK_STATE;

/// The least number of a group's lanes crossing in one step for the
/// vector to land them: a lone crossing stays scalar (the same bits either
/// way), since landing it in a pack of [`PACK`] cost more instructions
/// than the scalar path (callgrind, AVX2, 64 canonical designs at
/// dt = 1e-3: 42.0 M against 41.5 M).
pub const LANES_MIN: usize = 2;

/// The lanes of a packed landing: a step in which at most this many of a
/// group's lanes cross is landed in a vector of this width (their values
/// gathered into it and scattered back), not in the group's full width —
/// the landing's eleven right-hand sides cost by the vector's width, and
/// most steps with a crossing have one or two.
pub const PACK: usize = 4;

/// The out-of-line vector parts of the landing, each compiled for the
/// kernel's instruction set (`batch::kernels`) and dispatched by stage
/// class.
pub(super) trait LaneOps<const N: usize> {
    /// One RK4 step of every lane with its own step h (see
    /// [`crate::solver::rhs::rk4_in`]), written into `y_out` and
    /// `comp_out` (returned by value, the arrays were copied once more:
    /// 1 % more instructions at dt = 1e-3, callgrind, AVX2).
    #[allow(clippy::too_many_arguments)]
    fn rk4(
        class: u8,
        c: &Consts<F<N>>,
        sh: &Shared,
        stage: F<N>,
        y: &[F<N>; MB],
        sc: (F<N>, F<N>),
        comp: &[F<N>; MB],
        k1: &[F<N>; MB],
        h: F<N>,
        y_out: &mut [F<N>; MB],
        comp_out: &mut [F<N>; MB],
    );

    /// The right-hand side of every lane at y, given (sin θ, cos θ).
    fn rhs(
        class: u8,
        c: &Consts<F<N>>,
        sh: &Shared,
        stage: F<N>,
        y: &[F<N>; MB],
        sc: (F<N>, F<N>),
    ) -> ([F<N>; NY], AuxT<F<N>>);
}

/// One grid step of a group as the vector computed it: the state, its
/// compensation, sin θ, cos θ and the right-hand side at the start, the
/// state and the right-hand side (in the step's stages) at the end.
pub(super) struct Ends<'a, const N: usize> {
    pub y0: &'a [F<N>; MB],
    pub comp0: &'a [F<N>; MB],
    pub sc0: (F<N>, F<N>),
    pub k0: &'a [F<N>; MB],
    pub y1: &'a [F<N>; MB],
    pub k1: &'a [F<N>; MB],
}

/// What the landing did with a lane.
// N of them on the stack per step with crossings: no allocation for the
// large variant
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug)]
pub(super) enum Landed {
    /// Not a lane it was given.
    Not,
    /// Crossed, and advanced to the step's end.
    Done,
    /// Its landing needs refining: the scalar path takes the whole step.
    Refine,
    /// Crossed once; the rest of the step (this one, from the lane's state)
    /// crossed again or is not finite: the scalar path continues.
    Continue(FullStep),
}

/// Crossings of every batch run so far: landed in the lanes (of them,
/// continued by the scalar path after a second crossing), refined by the
/// scalar path, taken by the scalar path alone (fewer than [`LANES_MIN`]
/// lanes crossing in the step, or `locate_events = false`), and of those
/// given to the lanes, how many in a pack of [`PACK`].
static COUNTS: [AtomicU64; 5] = [const { AtomicU64::new(0) }; 5];

/// One group's crossings, by how they were landed (see [`counts`]).
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Tally {
    pub lanes: u64,
    pub continued: u64,
    pub refined: u64,
    pub scalar: u64,
    pub packed: u64,
}

thread_local! {
    /// [`COUNTS`] of the groups run on this thread.
    static HERE: Cell<[u64; 5]> = const { Cell::new([0; 5]) };
}

impl Tally {
    /// Add the group's figures to the process-wide ones and to this
    /// thread's.
    pub fn publish(&self) {
        let v = [
            self.lanes,
            self.continued,
            self.refined,
            self.scalar,
            self.packed,
        ];
        for (c, v) in COUNTS.iter().zip(v) {
            if v > 0 {
                c.fetch_add(v, Ordering::Relaxed);
            }
        }
        HERE.with(|h| {
            let mut a = h.get();
            for (a, v) in a.iter_mut().zip(v) {
                *a += v;
            }
            h.set(a);
        });
    }
}

/// [`counts`] of the groups run on the calling thread only (a test that
/// runs its batch on a one-thread pool of its own reads its own figures
/// there, whatever other tests run beside it).
pub fn counts_here() -> [u64; 5] {
    HERE.with(Cell::get)
}

/// The crossings of every batch run in this process so far: [landed in
/// the lanes, of them continued by the scalar path, refined by the scalar
/// path, taken by the scalar path alone, given to the lanes in a pack] (a
/// diagnostic for the examples, benchmarks and tests).
pub fn counts() -> [u64; 5] {
    std::array::from_fn(|i| COUNTS[i].load(Ordering::Relaxed))
}

/// [`land`] of a group of N lanes: in a pack of [`PACK`] lanes (ops `P`)
/// when at most that many cross, in the group's width (ops `L`) else.
/// `c`: the group's constants, as lanes and per lane; `sinks`: the
/// group's, and spares for a pack's unused lanes. A lane computes the same
/// bits in either (its numbers, lane-wise operations). Also returns how
/// many lanes went into a pack (0: the group's width).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(super) fn land_group<const N: usize, L: LaneOps<N>, P: LaneOps<PACK>>(
    lanes_in: Mask<N>,
    (c, c_lanes): (&Consts<F<N>>, &[&Consts<f64>; N]),
    sh: &Shared,
    steppers: &[Stepper; N],
    lanes: &mut [Lane; N],
    (sinks, spare): (&mut [MetricsSink; N], &mut [MetricsSink; PACK]),
    e: &Ends<N>,
    stage: F<N>,
    t: (f64, f64),
) -> ([Landed; N], usize) {
    let count = (0..N).filter(|&i| lanes_in.get(i)).count();
    if PACK >= N || count > PACK || count == 0 {
        let st: [&Stepper; N] = steppers.each_ref();
        let mut sk: [&mut MetricsSink; N] = sinks.each_mut();
        let landed = land::<N, L, MetricsSink>(lanes_in, c, sh, &st, lanes, &mut sk, e, stage, t);
        return (landed, 0);
    }
    // the lanes that cross, in order; the pack's unused lanes repeat the
    // first lane's values and are not in the pack's mask: `land` treats
    // them as lanes that did not cross (lane-wise, they touch no other
    // lane's numbers) and never writes them back
    let mut idx = [0usize; PACK];
    let mut k = 0;
    for i in 0..N {
        if lanes_in.get(i) {
            idx[k] = i;
            k += 1;
        }
    }
    for s in count..PACK {
        idx[s] = idx[0];
    }
    let cp = Consts::<F<PACK>>::gather(&std::array::from_fn(|s| c_lanes[idx[s]]));
    let pick = |v: F<N>| F::<PACK>(std::array::from_fn(|s| v.0[idx[s]]));
    let pick_all = |v: &[F<N>; MB]| -> [F<PACK>; MB] { std::array::from_fn(|j| pick(v[j])) };
    let (y0, comp0, k0, y1, k1) = (
        pick_all(e.y0),
        pick_all(e.comp0),
        pick_all(e.k0),
        pick_all(e.y1),
        pick_all(e.k1),
    );
    let ends = Ends {
        y0: &y0,
        comp0: &comp0,
        sc0: (pick(e.sc0.0), pick(e.sc0.1)),
        k0: &k0,
        y1: &y1,
        k1: &k1,
    };
    let st: [&Stepper; PACK] = std::array::from_fn(|s| &steppers[idx[s]]);
    let mut ln: [Lane; PACK] = std::array::from_fn(|s| lanes[idx[s]]);
    let mut group: [Option<&mut MetricsSink>; N] = sinks.each_mut().map(Some);
    let mut spares: [Option<&mut MetricsSink>; PACK] = spare.each_mut().map(Some);
    let mut sk: [&mut MetricsSink; PACK] = std::array::from_fn(|s| {
        let taken = if s < count {
            group[idx[s]].take()
        } else {
            spares[s].take()
        };
        taken.expect("the crossing lanes are distinct")
    });
    let in_pack = Mask::from_fn(|s| s < count);
    let landed = land::<PACK, P, MetricsSink>(
        in_pack,
        &cp,
        sh,
        &st,
        &mut ln,
        &mut sk,
        &ends,
        pick(stage),
        t,
    );
    let mut out = [Landed::Not; N];
    for s in 0..count {
        lanes[idx[s]] = ln[s];
        out[idx[s]] = landed[s];
    }
    (out, count)
}

/// Land the crossings of the lanes in `lanes_in`, whose grid step from t to
/// t_next (`e`) left their segments, in the lanes: each lane's state
/// (`lanes`, set to the step's start) is advanced to t_next, its events to
/// its sink, as [`Stepper::advance_from`] would; what became of each lane
/// is returned (the lanes it did not finish are as they were, or after
/// their first crossing: see [`Landed`]).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(super) fn land<const N: usize, L: LaneOps<N>, S: Sink>(
    lanes_in: Mask<N>,
    c: &Consts<F<N>>,
    sh: &Shared,
    steppers: &[&Stepper; N],
    lanes: &mut [Lane; N],
    sinks: &mut [&mut S; N],
    e: &Ends<N>,
    stage: F<N>,
    (t, t_next): (f64, f64),
) -> [Landed; N] {
    let h = t_next - t;
    let mut out = [Landed::Not; N];
    // where each lane's step left its segment, and the located fraction
    let mut up = [false; N];
    let mut thb = F::splat(0.0);
    let mut hs = F::splat(h);
    let Some(first) = (0..N).find(|&i| lanes_in.get(i)) else {
        return out;
    };
    for i in 0..N {
        if !lanes_in.get(i) {
            continue;
        }
        let b = steppers[i].bounds(&lanes[i]);
        let (th0, th1) = (e.y0[ix::THETA].0[i], e.y1[ix::THETA].0[i]);
        let (w0, a0) = (e.y0[ix::OMEGA].0[i], e.k0[ix::OMEGA].0[i]);
        let (w1, a1) = (e.y1[ix::OMEGA].0[i], e.k1[ix::OMEGA].0[i]);
        up[i] = crossing(th0, th1, b.0, b.1).0;
        let ex = Stepper::exit(up[i], th0, w0, a0, th1, w1, a1, h, b);
        thb.0[i] = ex.thb;
        hs.0[i] = ex.hs;
    }
    // the other lanes compute in the stage of a lane that crossed
    let like = |v: F<N>, m: Mask<N>, r: usize| F::select(m, v, F::splat(v.0[r]));
    let st_old = like(stage, lanes_in, first);

    // RK4 over the located fraction; onto θb by the shift, or at the
    // step's start where the fraction is 0
    let mut ys = [F::splat(0.0); MB];
    let mut cs = [F::splat(0.0); MB];
    L::rk4(
        class_of(st_old),
        c,
        sh,
        st_old,
        e.y0,
        e.sc0,
        e.comp0,
        e.k0,
        hs,
        &mut ys,
        &mut cs,
    );
    let zero = hs.eq(F::splat(0.0));
    let hv = F::splat(h);
    let shift = landing_shift(thb, ys[ix::THETA], ys[ix::OMEGA]);
    let ok = landing_ok(
        thb,
        ys[ix::THETA],
        e.y0[ix::THETA],
        e.y1[ix::THETA],
        hs,
        shift,
        hv,
    );
    let mut yl = ys;
    shift_landing(&mut yl, thb, shift, hs / hv, e.k0, e.k1);
    let mut y_land: [F<N>; MB] = std::array::from_fn(|j| F::select(zero, e.y0[j], yl[j]));
    y_land[ix::THETA] = thb;
    let mut c_land: [F<N>; MB] = std::array::from_fn(|j| F::select(zero, e.comp0[j], cs[j]));
    c_land[ix::THETA] = F::splat(0.0);
    let hs_land = F::select(zero, F::splat(0.0), hs + shift);
    let accept = F::and(lanes_in, F::or(zero, ok));
    for i in 0..N {
        if lanes_in.get(i) && !accept.get(i) {
            out[i] = Landed::Refine;
        }
    }
    let Some(r) = (0..N).find(|&i| accept.get(i)) else {
        return out;
    };

    // the node before the map: the right-hand side in the old stage
    let st_b = like(stage, accept, r);
    let sc_land = sin_cos(y_land[ix::THETA]);
    let (_, aux_b) = L::rhs(class_of(st_b), c, sh, st_b, &y_land, sc_land);

    // into the next segment through the velocity map, lane by lane
    let mut y_after = y_land;
    let mut st_new = stage;
    let mut entered = [None; N];
    for i in 0..N {
        if !accept.get(i) {
            continue;
        }
        let before = lane_state(&y_land, i);
        let aux_bi = aux_b.lane(i);
        let mut ya = before;
        let xd = aux_bi.red.kin.xd_p;
        let en = steppers[i].enter(&mut lanes[i], up[i], thb.0[i], &mut ya, xd);
        for j in 0..MB {
            y_after[j].0[i] = ya[j];
        }
        st_new.0[i] = lanes[i].stage as f64;
        entered[i] = Some((en, before, aux_bi));
    }

    // the node after: the right-hand side in the new stage; the event
    let st_a = like(st_new, accept, r);
    let cls_a = class_of(st_a);
    let sc_a = sin_cos(y_after[ix::THETA]);
    let (k_a, aux_a) = L::rhs(cls_a, c, sh, st_a, &y_after, sc_a);
    let lane_f = |k: &[F<N>; NY], i: usize| -> State { std::array::from_fn(|j| k[j].0[i]) };
    let mut h_rest = hv;
    for i in 0..N {
        let Some((en, before, aux_bi)) = entered[i] else {
            continue;
        };
        let t_ev = if hs_land.0[i] >= h {
            t_next
        } else {
            t + hs_land.0[i]
        };
        let ya = lane_state(&y_after, i);
        let ca = lane_state(&c_land, i);
        let after = (lane_f(&k_a, i), aux_a.lane(i));
        steppers[i].finish(
            &mut lanes[i],
            en,
            up[i],
            t_ev,
            (&before, aux_bi),
            (&ya, &ca),
            after,
            &mut *sinks[i],
        );
        h_rest.0[i] = t_next - lanes[i].t;
    }

    // the rest of the step in the new stage, and its end's right-hand side
    let k_a6: [F<N>; MB] = std::array::from_fn(|j| k_a[j]);
    let mut y2 = [F::splat(0.0); MB];
    let mut c2 = [F::splat(0.0); MB];
    L::rk4(
        cls_a, c, sh, st_a, &y_after, sc_a, &c_land, &k_a6, h_rest, &mut y2, &mut c2,
    );
    let sc2 = sin_cos(y2[ix::THETA]);
    let (k2, aux2) = L::rhs(cls_a, c, sh, st_a, &y2, sc2);
    for i in 0..N {
        if !accept.get(i) {
            continue;
        }
        if h_rest.0[i] <= 0.0 {
            // the crossing ended the step (as the scalar path's `h <= 0`)
            out[i] = Landed::Done;
            continue;
        }
        let b = steppers[i].bounds(&lanes[i]);
        let (th_a, th2, w2) = (
            y_after[ix::THETA].0[i],
            y2[ix::THETA].0[i],
            y2[ix::OMEGA].0[i],
        );
        let (u2, d2) = crossing(th_a, th2, b.0, b.1);
        let step = FullStep {
            y: lane_state(&y2, i),
            comp: lane_state(&c2, i),
            k1: lane_f(&k2, i),
        };
        if u2 || d2 || !th2.is_finite() || !w2.is_finite() {
            out[i] = Landed::Continue(step);
        } else {
            let lane = &mut lanes[i];
            lane.y = step.y;
            lane.comp = step.comp;
            lane.t = t_next;
            lane.k1 = step.k1;
            lane.aux = aux2.lane(i);
            out[i] = Landed::Done;
        }
    }
    out
}
