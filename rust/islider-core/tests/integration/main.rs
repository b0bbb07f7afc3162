//! The core's integration tests, one binary: each file a module of it
//! (a binary per file was most of `cargo test`'s time on two cores, all of
//! it in linking), `common` their shared helpers.

mod common;

mod accuracy;
mod batch;
mod constant_speed;
mod dynamics;
mod feasibility;
mod integrator;
mod jerk;
mod kinematics;
mod layers;
mod loads;
mod proptest;
