//! The mechanism's physics as functions of the design and the crank angle
//! θ (docs/model.md §2–4): no state vector, no time. Bottom-up:
//!
//! - [`params`]: the design parameters (their table) and the feasibility rules;
//! - [`kinematics`]: stages, critical angles, x, φ, x_D and their θ-derivatives;
//! - [`pressure`]: the pressure cylinder's area and force p·A, the pressure for a force;
//! - [`dynamics`]: per-design constants, reduced mass M̂, M̂', V', friction;
//! - [`loads`]: every joint and contact force at a node, from its accelerations;
//! - [`inertia`]: the load inertia reflected to the motor shaft, its range;
//! - [`partition`]: the paper's coordinate-partitioning route to M̂ (reference).

pub mod dynamics;
pub mod inertia;
pub mod kinematics;
pub mod loads;
pub mod params;
pub mod partition;
pub mod pressure;
