//! The time series of a run (docs/metrics.md; docs/model.md §7): its
//! channels, the full series `simulate()` keeps, and the channels a batch
//! records. Bottom-up:
//!
//! - [`time_series`]: the channels' table, their values at a node (the jerk's higher derivatives included), the full series and its sink;
//! - [`record`]: which channels a batch keeps, and how often.

pub mod record;
pub mod time_series;
