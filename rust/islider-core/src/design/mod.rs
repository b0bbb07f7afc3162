//! Around a design, outside a run: the stops for wanted dwell angles, the
//! cam laws its slider motion is compared with, and how much of a motor's
//! limits its metrics use. Bottom-up:
//!
//! - [`inverse`]: inverse design, the stops (d, e) for wanted dwell angles;
//! - [`cam`]: the standard cam rise laws the slider's motion is compared with;
//! - [`motor`]: motor limits and the limits' utilisation by a design against them;
//! - [`load_limits`]: the ratings of the hardware and their utilisation by the loads.

pub mod cam;
pub mod inverse;
pub mod load_limits;
pub mod motor;
