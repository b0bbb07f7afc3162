//! islider-core: the physics of the intermittent slider–crank mechanism of
//! Fung, Chiang and Chen (2009), free of Python. The model, equation by
//! equation, is docs/model.md; the metrics are docs/metrics.md.
//!
//! The modules, bottom-up: each file at the top of src/ and each folder
//! uses only those listed before it, and inside a folder each file only
//! the files listed before it (tests/integration/layers.rs reads the tree
//! and checks both, against this list and the folders' mod.rs):
//!
//! - [`error`]: the error type and the table of rules (status codes);
//! - [`cancel`]: the cancel request (Ctrl-C) a long run polls;
//! - [`vocab`]: the shape of the name tables and the one name lookup;
//! - [`simd`]: the kernels' arithmetic, on f64 or N SIMD lanes, bit for bit the same:
//!   - [`simd::lanes`]: the lane types and the `Real` trait of their IEEE operations;
//!   - [`simd::maths`]: sin/cos, tanh and acos in those operations;
//! - [`drives`]: constant speed, PM servo, DC motor (their kinds);
//! - [`options`]: the run options and the option choices (drive kinds included);
//! - [`model`]: the mechanism as functions of the design and θ:
//!   - [`model::params`]: the design parameters (their table) and the feasibility rules;
//!   - [`model::kinematics`]: stages, critical angles, x, φ, x_D and their θ-derivatives;
//!   - [`model::pressure`]: the pressure cylinder's area and force p·A, the pressure for a force;
//!   - [`model::dynamics`]: per-design constants, reduced mass M̂, M̂', V', friction;
//!   - [`model::loads`]: every joint and contact force at a node, from its accelerations;
//!   - [`model::inertia`]: the load inertia reflected to the motor shaft, its range;
//!   - [`model::partition`]: the paper's coordinate-partitioning route to M̂ (reference);
//! - [`design`]: around a design, outside a run:
//!   - [`design::inverse`]: inverse design, the stops (d, e) for wanted dwell angles;
//!   - [`design::cam`]: the standard cam rise laws the slider's motion is compared with;
//!   - [`design::motor`]: motor limits and the limits' utilisation by a design against them;
//!   - [`design::load_limits`]: the ratings of the hardware and their utilisation by the loads;
//! - [`solver`]: the state equation and its integration:
//!   - [`solver::state`]: the integrated state, a node, a stage change, the sink;
//!   - [`solver::rhs`]: the right-hand side of eq. (43) and one RK4 step;
//!   - [`solver::events`]: segments of a revolution, crossing location, impact map;
//!   - [`solver::stepper`]: fixed-step RK4 with located stage changes;
//!   - [`solver::step_limits`]: the limits a fixed step must respect;
//! - [`metrics`]: the summary metrics, computed while a run streams past:
//!   - [`metrics::table`]: the metric tables, their accuracy classes and columns;
//!   - [`metrics::loads`]: the per-revolution load metrics (run option `loads`);
//!   - [`metrics::revolution`]: the revolution being accumulated;
//!   - [`metrics::settle`]: when a run counts as settled, and its settling time;
//!   - [`metrics::run_level`]: the run's peaks with their times, the regen sum;
//!   - [`metrics::ledger`]: the run's own check: its energy ledger closes, its step held;
//!   - [`metrics::sink`]: the sink that streams a run into its metrics;
//! - [`series`]: the time series of a run:
//!   - [`series::time_series`]: the channels' table, the full series and the ledger;
//!   - [`series::record`]: which channels a batch keeps, and how often;
//! - [`run`]: a run of one design, trusted:
//!   - [`run::step_choice`]: steps from an accuracy target (`tol`);
//!   - [`run::simulate`]: the run specification, `simulate` of one design, the finite-result check;
//! - [`batch`]: many designs at once:
//!   - [`batch::isa`]: the instruction set the kernels run on (CPU, `ISLIDER_KERNEL`);
//!   - [`batch::dwell_map`]: the analytic dwell map of many designs, in SIMD lanes;
//!   - [`batch::landing`]: the stage changes of a lockstep group, landed in its lanes;
//!   - [`batch::lockstep`]: N designs per SIMD register: the group loop;
//!   - [`batch::kernels`]: the lockstep kernel per instruction set, the group entry point;
//!   - [`batch::parallel`]: many designs on a rayon pool, with `tol` in rounds.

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
