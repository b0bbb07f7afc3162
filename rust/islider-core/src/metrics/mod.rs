//! The summary metrics of a run (docs/metrics.md), computed while the run
//! streams past. Bottom-up:
//!
//! - [`table`]: the metric tables (per revolution, per run), their accuracy classes and columns;
//! - [`loads`]: the per-revolution load metrics (with the run option `loads`);
//! - [`revolution`]: the revolution being accumulated, closed into its metrics;
//! - [`settle`]: when a run counts as settled, and its settling time;
//! - [`run_level`]: the run's peaks with the time of each, and the regen sum;
//! - [`ledger`]: the run's own check: its energy ledger closes, its step held;
//! - [`sink`]: the sink that streams a run into its metrics.

pub mod ledger;
pub mod loads;
pub mod revolution;
pub mod run_level;
pub mod settle;
pub mod sink;
pub mod table;
