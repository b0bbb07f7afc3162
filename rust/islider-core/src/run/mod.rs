//! A run of one design, trusted: the step chosen for an accuracy target
//! and the run itself (the specification, `simulate`, the finite-result
//! check). Bottom-up:
//!
//! - [`step_choice`]: steps from an accuracy target (`tol`), the plan that chooses each design's step;
//! - [`simulate`]: the run specification, `simulate` and `simulate_metrics` of one design.

pub mod simulate;
pub mod step_choice;
