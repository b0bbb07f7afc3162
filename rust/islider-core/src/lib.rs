//! islider-core: the physics of the intermittent slider–crank mechanism of
//! Fung, Chiang and Chen (2009), free of Python. See MODEL.md for the model,
//! equation by equation.
//!
//! - [`params`]: the design parameters and their feasibility rules;
//! - [`kinematics`]: stages, critical angles, x, φ, x_D and θ-derivatives;
//! - [`dynamics`]: the reduced mass M̂, M̂', V' and friction (eq. 43);
//! - [`partition`]: the paper's coordinate-partitioning route to M̂ (reference);
//! - [`drives`]: constant speed, PM servo, DC motor;
//! - [`integrator`]: fixed-step RK4 with located stage changes and impacts;
//! - [`metrics`]: per-revolution dwell, speed, torque, current, energy;
//! - [`batch`]: many designs at once on a rayon pool.

pub mod batch;
pub mod drives;
pub mod dynamics;
pub mod error;
pub mod integrator;
pub mod kinematics;
pub mod lanes;
pub mod lockstep;
pub mod metrics;
pub mod params;
pub mod partition;

pub use drives::{Drive, PmControl};
pub use dynamics::{Cylinder, Model};
pub use error::{Error, Result, Rule};
pub use integrator::{simulate, Event, Impact, Options, Sink, TimeSeries};
pub use kinematics::{Geometry, Kin, Mechanism, Stage};
pub use metrics::{Metrics, RevStats, METRIC_NAMES};
pub use params::Params;
