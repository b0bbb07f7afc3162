//! Many designs at once: the instruction set this machine runs, the
//! analytic dwell map in SIMD lanes, N designs in lockstep per SIMD
//! register, and the batch on a rayon pool. Bottom-up:
//!
//! - [`isa`]: the instruction set the kernels run on (CPU detection, `ISLIDER_KERNEL`);
//! - [`dwell_map`]: the analytic dwell map of many designs, in SIMD lanes;
//! - [`landing`]: the stage changes of a lockstep group, landed in its lanes;
//! - [`lockstep`]: N designs in lockstep, one per SIMD lane: the group loop;
//! - [`kernels`]: the lockstep kernel compiled for each instruction set, and the group entry point;
//! - [`parallel`]: many designs on a rayon pool: the checks, the runs (with `tol`, in rounds), the dwell map.

pub mod dwell_map;
pub mod isa;
pub mod kernels;
pub mod landing;
pub mod lockstep;
pub mod parallel;
