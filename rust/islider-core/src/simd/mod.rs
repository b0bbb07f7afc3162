//! SIMD lanes: the kernels' arithmetic on one design (`f64`) or on N
//! designs in lockstep (`F<N>`), and the elementary functions built from
//! it, bit for bit the same in every lane. Bottom-up:
//!
//! - [`lanes`]: the lane types `F<N>` and `Mask<N>`, and the `Real` trait of their IEEE operations;
//! - [`maths`]: sin/cos, tanh and acos in those operations.

pub mod lanes;
pub mod maths;
