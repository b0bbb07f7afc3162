//! islider-core: the physics of the intermittent slider–crank mechanism of
//! Fung, Chiang and Chen (2009), free of Python. The model, equation by
//! equation, is docs/model.md; the metrics are docs/metrics.md.
//!
//! The modules, bottom-up (each uses only those above it):
//!
//! - [`error`]: the error type and the table of rules (status codes);
//! - [`cancel`]: the cancel request (Ctrl-C) a long run polls;
//! - [`vocab`]: the shape of the name tables and the one name lookup;
//! - [`simd`]: lane arithmetic, f64 or N SIMD lanes; polynomial sin/cos/tanh/acos;
//! - [`params`]: the design parameters (their table) and feasibility rules;
//! - [`drives`]: constant speed, PM servo, DC motor (their kinds);
//! - [`options`]: the run options and the option choices (drive kinds included);
//! - [`cam`]: the standard cam rise laws the slider's motion is compared with;
//! - [`kinematics`]: stages, critical angles, x, φ, x_D and θ-derivatives;
//! - [`design`]: inverse design, the stops for wanted dwell angles;
//! - [`dynamics`]: per-design constants, reduced mass M̂, M̂', V', friction;
//! - [`inertia`]: the load inertia reflected to the motor shaft, its range;
//! - [`partition`]: the paper's coordinate-partitioning route to M̂ (reference);
//! - [`stepping`]: state, solution node, stage-change event, sink;
//! - [`rhs`]: the right-hand side of eq. (43) and one RK4 step;
//! - [`events`]: segments of a revolution, crossing location, impact map;
//! - [`stepper`]: fixed-step RK4 with located stage changes;
//! - [`metrics`]: per-revolution metrics (their table), streamed;
//! - [`series`]: the full time series (the channels' table) and the ledger;
//! - [`record`]: which channels a batch keeps, and how often;
//! - [`limits`]: the step limits of a trusted run, the finite-result check;
//! - [`accuracy`]: steps from an accuracy target (`tol`): the step choice;
//! - [`run`]: the run specification and `simulate` of one design;
//! - [`motor`]: motor limits and the margins of a design against them;
//! - [`lockstep`]: N designs per SIMD register, run-time kernel choice;
//! - [`dwell_map`]: the analytic dwell map of many designs, in SIMD lanes;
//! - [`batch`]: many designs on a rayon pool, the analytic dwell map.

pub mod batch;
pub mod cancel;
pub mod design;
pub mod drives;
pub mod error;
pub mod metrics;
pub mod model;
pub mod options;
pub mod run;
pub mod series;
pub mod simd;
pub mod solver;
pub mod vocab;

pub use drives::{Drive, PmControl};
pub use error::{Error, Result, Rule};
pub use metrics::table::{Metrics, RevStats, METRIC_NAMES};
pub use model::dynamics::Model;
pub use model::kinematics::{Geometry, Kin, Stage};
pub use model::params::Params;
pub use options::{Cylinder, Impact, Invalid, Mechanism, RunOptions};
pub use run::simulate::{simulate, RunSpec, SimResult};
pub use series::time_series::TimeSeries;
pub use solver::state::{Event, Point, Sink};
pub use solver::stepper::Stepper;
