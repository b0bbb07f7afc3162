//! The state equation and its integration (docs/model.md §4–6): the
//! state vector, its right-hand side, the stage changes and the
//! event-located fixed-step RK4. Bottom-up:
//!
//! - [`state`]: the integrated state, a node of the solution, a stage change, and the sink that receives them;
//! - [`rhs`]: the right-hand side of eq. (43) and one RK4 step;
//! - [`events`]: segments of a revolution, crossing location, impact map;
//! - [`stepper`]: fixed-step RK4 with located stage changes;
//! - [`step_limits`]: the limits a fixed step must respect (the crank's turn per step, RK4's stability).

pub mod events;
pub mod rhs;
pub mod state;
pub mod step_limits;
pub mod stepper;
