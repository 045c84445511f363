//! # nearimpact-solver
//!
//! R. D. Grober's model of the golf club near impact ("Forces and Torques Near to Impact in
//! the Golf Swing", 2020): the club is the outer arm of a double pendulum whose head runs
//! straight down the target line at its peak speed, on a path of chosen curvature. From that
//! constraint the crate derives, in closed form, the angular speeds and accelerations, the
//! couples the golfer must apply at the hub (`Kθ`) and at the hands (`Kα`, MacKenzie's
//! *negative couple*), the force on the club at the hands and its moment; it simulates the
//! motion near impact under constant couples and recovers the forces by inverse dynamics; and
//! it fits the model to measured force, moment and couple. And it reads recorded club motion
//! (marker paths from motion capture) by rigid-body inverse dynamics and holds the model
//! against it.
//!
//! Pure Rust: no I/O, no async. SI units throughout; every name carries its unit.
//!
//! ```
//! use nearimpact_solver::{impact, Model, Swing, SwingParams};
//! let state = impact(&Model::paper(), &Swing::new(SwingParams::default())?)?;
//! assert!(state.k_alpha_n_m < 0.0); // the negative couple
//! # Ok::<(), nearimpact_solver::SolverError>(())
//! ```
//!
//! ## Layout
//!
//! * [`model`] — parameters and the derived constants `A`, `B`, `C`.
//! * [`geometry`] — the target line and the pose of the arms on it (§1).
//! * [`dynamics`] — the Lagrangian: couples, equations of motion, energy, force (§3–4).
//! * [`impact`] — swings and the impact state (§2–4).
//! * [`simulate`] — constant-couple simulation and inverse dynamics (§5).
//! * [`fit`] — fitting to measured force and torques (§6).
//! * [`pendulum_fit`] — the values at impact of a recording, by fitting the constant-couple
//!   pendulum to its last frames (§3, §8).
//! * [`sensitivity`] — exact partial derivatives of the couples, force and moment at impact
//!   with respect to the swing's inputs (§1–4).
//! * [`hands`] — the section IX estimates (§7).
//! * [`recorded`] — recorded motion: gaps, smoothing, swing plane, inverse dynamics, the
//!   values at impact (the pendulum fit with a hub, a local polynomial without),
//!   identification (§8).
//! * [`error`] — the one error type.
//!
//! Section numbers (§) refer to the repository's `docs/model.md`; equation numbers to the paper.

#![warn(missing_docs)]

pub mod dynamics;
pub mod error;
pub mod fit;
pub mod geometry;
pub mod hands;
pub mod impact;
pub mod model;
pub mod pendulum_fit;
pub mod recorded;
pub mod sensitivity;
pub mod simulate;

pub use dynamics::{
    accelerations, club_force, couples_for, energy_j, moment_of_force_n_m, AngularMotion, Couples,
    Force,
};
pub use error::{Parameter, Result, SolverError};
pub use fit::{fit, ErrorGrid, Fit, FitResult, FitSearch, Measured, Range, DEFAULT_MAX_FIT_CELLS};
pub use geometry::{Geometry, Pose, MIN_SIN_ALPHA};
pub use hands::{drag_couple_n_m, force_per_hand_n, squaring_inertia_for};
pub use impact::{impact, impact_kinematics, ImpactState, LinePosition, Swing, SwingParams};
pub use model::{Model, ModelParams};
pub use pendulum_fit::{
    fit_pendulum, Convergence, CoupleModel, InPlaneMotion, PendulumFit, PendulumOptions,
    PendulumUncertainty, TrackEvidence, DEFAULT_PENDULUM_WINDOW_S, MAX_PENDULUM_FRAMES,
    MAX_PENDULUM_WINDOW_S, MIN_PENDULUM_FRAMES, PENDULUM_KINEMATICS_ORDER,
};
pub use sensitivity::{sensitivity, Partials, Sensitivity};
pub use simulate::{
    simulate, Sample, SimOptions, Simulation, DEFAULT_MAX_SAMPLES, DEFAULT_MAX_WINDOW_S,
    MAX_INTEGRATION_STEPS, MAX_TOLERANCE, MIN_SAMPLES, MIN_TOLERANCE,
};

/// The Rust example of `docs/solver.md`, compiled and run as a doc test.
#[doc = include_str!("../../docs/solver.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
