//! The lockstep kernel compiled for each instruction set ([`Isa`]), and
//! the group entry point that runs the one this machine chose.
//!
//! The kernel is compiled three times: for AVX-512 (16 lanes: two
//! registers per value, whose independent dependency chains the CPU
//! overlaps), AVX2 (8 lanes) and a portable fallback (4 lanes), picked at
//! run time. The four stages of an RK4 step depend on each other, so one
//! register's worth of lanes leaves the CPU waiting on latency; two
//! interleaved registers measured 1.5× faster, four slower (spills).

use crate::batch::isa::Isa;
use crate::batch::landing::{land_group, Ends, Landed, LaneOps, MB, PACK};
use crate::batch::lockstep::{run_lockstep, step, Kernel, Node, NodeSample};
use crate::error::Error;
use crate::metrics::sink::MetricsSink;
use crate::metrics::table::Metrics;
use crate::model::dynamics::{class, Consts, Model};
use crate::options::RunOptions;
use crate::run::simulate::RunSpec;
use crate::series::record::Record;
use crate::simd::lanes::{Mask, F};
use crate::solver::rhs::{rhs_in, rk4_in, Shared};
use crate::solver::state::{AuxT, NY};
use crate::solver::stepper::{FullStep, Lane, Stepper};

/// The vector parts of the landing for lanes of type `$ty` ($n lanes),
/// compiled out of line with the target features `$feat`: one RK4 step
/// and one right-hand side of each stage class ([`LaneOps`]). (The grid
/// step inlines its own `rk4_in`; with the arrays written by
/// [`crate::simd::lanes::build`], neither instance leaves anything out of
/// line.)
macro_rules! lane_ops {
    ($ty:ident, $n:literal $(, $feat:literal)?) => {
        impl $ty {
            $(#[target_feature(enable = $feat)])?
            #[inline(never)]
            #[allow(clippy::too_many_arguments)]
            unsafe fn rk4_lanes<const C: u8>(
                c: &Consts<F<$n>>,
                sh: &Shared,
                stage: F<$n>,
                y: &[F<$n>; MB],
                sc: (F<$n>, F<$n>),
                comp: &[F<$n>; MB],
                k1: &[F<$n>; MB],
                h: F<$n>,
                y_out: &mut [F<$n>; MB],
                comp_out: &mut [F<$n>; MB],
            ) {
                (*y_out, *comp_out) = rk4_in::<F<$n>, MB, C>(c, sh, stage, y, sc, comp, k1, h);
            }

            $(#[target_feature(enable = $feat)])?
            #[inline(never)]
            unsafe fn rhs_lanes<const C: u8>(
                c: &Consts<F<$n>>,
                sh: &Shared,
                stage: F<$n>,
                y: &[F<$n>; MB],
                sc: (F<$n>, F<$n>),
            ) -> ([F<$n>; NY], AuxT<F<$n>>) {
                rhs_in::<F<$n>, MB, C>(c, sh, stage, y, sc)
            }

        }

        impl LaneOps<$n> for $ty {
            #[inline(always)]
            fn rk4(
                class: u8,
                c: &Consts<F<$n>>,
                sh: &Shared,
                stage: F<$n>,
                y: &[F<$n>; MB],
                sc: (F<$n>, F<$n>),
                comp: &[F<$n>; MB],
                k1: &[F<$n>; MB],
                h: F<$n>,
                y_out: &mut [F<$n>; MB],
                comp_out: &mut [F<$n>; MB],
            ) {
                // SAFETY: this kernel runs only where `Isa::current` found
                // its CPU features.
                unsafe {
                    match class {
                        class::FREE => Self::rk4_lanes::<{ class::FREE }>(c, sh, stage, y, sc, comp, k1, h, y_out, comp_out),
                        class::HELD => Self::rk4_lanes::<{ class::HELD }>(c, sh, stage, y, sc, comp, k1, h, y_out, comp_out),
                        _ => Self::rk4_lanes::<{ class::ANY }>(c, sh, stage, y, sc, comp, k1, h, y_out, comp_out),
                    }
                }
            }

            #[inline(always)]
            fn rhs(
                class: u8,
                c: &Consts<F<$n>>,
                sh: &Shared,
                stage: F<$n>,
                y: &[F<$n>; MB],
                sc: (F<$n>, F<$n>),
            ) -> ([F<$n>; NY], AuxT<F<$n>>) {
                // SAFETY: as above.
                unsafe {
                    match class {
                        class::FREE => Self::rhs_lanes::<{ class::FREE }>(c, sh, stage, y, sc),
                        class::HELD => Self::rhs_lanes::<{ class::HELD }>(c, sh, stage, y, sc),
                        _ => Self::rhs_lanes::<{ class::ANY }>(c, sh, stage, y, sc),
                    }
                }
            }
        }

    };
}

/// A kernel of `$n` lanes: its out-of-line parts compiled with the target
/// features `$feat` (none for the portable one), and its entry point.
macro_rules! kernel {
    ($kernel:ident, $entry:ident, $n:literal, $pack:ident $(, $feat:literal)?) => {
        struct $kernel;
        lane_ops!($kernel, $n $(, $feat)?);

        const _: () = assert!(Isa::$kernel.lanes() == $n, "the kernel's lanes are its Isa's");

        impl $kernel {
            $(#[target_feature(enable = $feat)])?
            #[inline(never)]
            unsafe fn step_in<const C: u8>(
                c: &Consts<F<$n>>,
                sh: &Shared,
                stage: F<$n>,
                from: &Node<$n>,
                h: f64,
                to: &mut Node<$n>,
            ) -> NodeSample<$n> {
                step::<$n, C>(c, sh, stage, from, h, to)
            }

            $(#[target_feature(enable = $feat)])?
            #[inline(never)]
            unsafe fn advance_in(
                stepper: &Stepper,
                lane: &mut Lane,
                t_next: f64,
                opts: &RunOptions,
                sink: &mut MetricsSink,
                full_step: FullStep,
                n_events: usize,
            ) -> Result<(), Error> {
                stepper.advance_from(lane, t_next, opts, sink, Some(full_step), n_events)
            }

            $(#[target_feature(enable = $feat)])?
            #[inline(never)]
            #[allow(clippy::too_many_arguments)]
            unsafe fn land_in(
                lanes_in: Mask<$n>,
                c: (&Consts<F<$n>>, &[&Consts<f64>; $n]),
                sh: &Shared,
                steppers: &[Stepper; $n],
                lanes: &mut [Lane; $n],
                sinks: (&mut [MetricsSink; $n], &mut [MetricsSink; PACK]),
                e: &Ends<$n>,
                stage: F<$n>,
                t: (f64, f64),
            ) -> ([Landed; $n], usize) {
                land_group::<$n, Self, $pack>(lanes_in, c, sh, steppers, lanes, sinks, e, stage, t)
            }
        }

        impl Kernel<$n> for $kernel {
            #[inline(always)]
            fn step(
                class: u8,
                c: &Consts<F<$n>>,
                sh: &Shared,
                stage: F<$n>,
                from: &Node<$n>,
                h: f64,
                to: &mut Node<$n>,
            ) -> NodeSample<$n> {
                // SAFETY: this kernel runs only where `Isa::current` found
                // its CPU features.
                unsafe {
                    match class {
                        class::FREE => {
                            Self::step_in::<{ class::FREE }>(c, sh, stage, from, h, to)
                        }
                        class::HELD => {
                            Self::step_in::<{ class::HELD }>(c, sh, stage, from, h, to)
                        }
                        _ => Self::step_in::<{ class::ANY }>(c, sh, stage, from, h, to),
                    }
                }
            }

            #[inline(always)]
            fn advance(
                stepper: &Stepper,
                lane: &mut Lane,
                t_next: f64,
                opts: &RunOptions,
                sink: &mut MetricsSink,
                full_step: FullStep,
                n_events: usize,
            ) -> Result<(), Error> {
                // SAFETY: as above.
                unsafe { Self::advance_in(stepper, lane, t_next, opts, sink, full_step, n_events) }
            }

            #[inline(always)]
            fn land(
                lanes_in: Mask<$n>,
                c: (&Consts<F<$n>>, &[&Consts<f64>; $n]),
                sh: &Shared,
                steppers: &[Stepper; $n],
                lanes: &mut [Lane; $n],
                sinks: (&mut [MetricsSink; $n], &mut [MetricsSink; PACK]),
                e: &Ends<$n>,
                stage: F<$n>,
                t: (f64, f64),
            ) -> ([Landed; $n], usize) {
                // SAFETY: as above.
                unsafe { Self::land_in(lanes_in, c, sh, steppers, lanes, sinks, e, stage, t) }
            }
        }

        $(#[target_feature(enable = $feat)])?
        unsafe fn $entry(
            models: &[Model],
            spec: &RunSpec,
            rec: Rec,
        ) -> Vec<Result<Metrics, Error>> {
            run_lockstep::<$n, $kernel>(models, spec, rec)
        }
    };
}

#[cfg(target_arch = "x86_64")]
kernel!(
    Avx512,
    run_avx512,
    16,
    Avx512Pack,
    "avx512f,avx512dq,avx512vl,avx2,avx,fma"
);
#[cfg(target_arch = "x86_64")]
kernel!(Avx2, run_avx2, 8, Avx2Pack, "avx2,avx,fma");
kernel!(Portable, run_portable, 4, Portable);

/// The landing of a few lanes, packed into [`PACK`] lanes, for the
/// AVX-512 kernel (one 256-bit register a value).
#[cfg(target_arch = "x86_64")]
struct Avx512Pack;
#[cfg(target_arch = "x86_64")]
lane_ops!(Avx512Pack, 4, "avx512f,avx512dq,avx512vl,avx2,avx,fma");
/// The same for the AVX2 kernel.
#[cfg(target_arch = "x86_64")]
struct Avx2Pack;
#[cfg(target_arch = "x86_64")]
lane_ops!(Avx2Pack, 4, "avx2,avx,fma");

const _: () = assert!(PACK == 4, "the pack kernels are of 4 lanes");

type Rec<'a> = Option<(&'a Record, &'a mut [f64])>;

/// Run a group of at most `Isa::current().lanes()` designs with the
/// kernel of [`Isa::current`]. `rec`: channels to record and a buffer of
/// models.len() × n_channels × n_out.
pub fn run_group(models: &[Model], spec: &RunSpec, rec: Rec) -> Vec<Result<Metrics, Error>> {
    match Isa::current() {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: the CPU features were detected at run time.
        Isa::Avx512 => unsafe { run_avx512(models, spec, rec) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as above.
        Isa::Avx2 => unsafe { run_avx2(models, spec, rec) },
        // SAFETY: the portable kernel needs no CPU feature.
        _ => unsafe { run_portable(models, spec, rec) },
    }
}
