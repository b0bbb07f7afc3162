//! Around a design, outside a run: the stops for wanted dwell angles, the
//! cam laws its slider motion is compared with, and how much of a motor's
//! limits its metrics use. Bottom-up:
//!
//! - [`inverse`]: inverse design, the stops (d, e) for wanted dwell angles;
//! - [`cam`]: the standard cam rise laws the slider's motion is compared with;
//! - [`motor`]: motor limits and the limits' utilisation by a design against them.

pub mod cam;
pub mod inverse;
pub mod motor;
