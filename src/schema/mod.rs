//! The request and response types shared by several routes: the `model` and `swing` objects
//! clients send and the `ImpactState` record they get back.
//!
//! Requests are parsed, not validated: each `*Spec` converts with `TryFrom` into the solver's
//! validated type, and the solver's constructors are the one place the physics' rules live.

pub mod impact;
pub mod model;
pub mod swing;

pub use impact::ImpactState;
pub use model::{ModelDefaults, ModelSpec};
pub use swing::{SwingInput, SwingSpec, M_PER_IN, M_S_PER_MPH};
