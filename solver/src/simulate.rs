//! Simulating the motion near impact under constant couples (model.md §5), with the
//! inverse-dynamics recovery of the forces from the sampled motion alone.

use crate::dynamics::Couples;
use crate::error::Result;
use crate::impact::{ImpactState, Swing};
use crate::model::Model;

/// Options of a simulation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimOptions {
    /// Start of the window, s, `≤ 0` (default: `-0.01`).
    pub t_start_s: f64,
    /// End of the window, s, `≥ 0` (default: `0.01`).
    pub t_end_s: f64,
    /// Interval between samples, s, `> 0`; samples fall on whole multiples of it, so `t = 0`
    /// is always one (default: `0.0005`).
    pub sample_interval_s: f64,
    /// The constant couples; `None` uses the values required at impact (default: `None`).
    pub couples: Option<Couples>,
    /// Relative and absolute tolerance of the adaptive integrator (default: `1e-10`).
    pub tolerance: f64,
    /// Most samples a simulation may produce (default: [`DEFAULT_MAX_SAMPLES`]).
    pub max_samples: usize,
    /// Longest window `t_end_s − t_start_s` allowed, s (default: [`DEFAULT_MAX_WINDOW_S`]).
    pub max_window_s: f64,
}

/// Default cap on samples per simulation.
pub const DEFAULT_MAX_SAMPLES: usize = 200_000;
/// Default cap on the simulated window, s.
pub const DEFAULT_MAX_WINDOW_S: f64 = 1.0;

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions {
            t_start_s: -0.01,
            t_end_s: 0.01,
            sample_interval_s: 0.0005,
            couples: None,
            tolerance: 1e-10,
            max_samples: DEFAULT_MAX_SAMPLES,
            max_window_s: DEFAULT_MAX_WINDOW_S,
        }
    }
}

/// One sample of a simulation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time from impact, s.
    pub t_s: f64,
    /// `θ`, rad.
    pub theta_rad: f64,
    /// `φ`, rad.
    pub phi_rad: f64,
    /// `α = θ − φ`, rad.
    pub alpha_rad: f64,
    /// `θ̇`, rad/s.
    pub theta_dot_rad_s: f64,
    /// `φ̇`, rad/s.
    pub phi_dot_rad_s: f64,
    /// `θ̈` from the equations of motion, rad/s².
    pub theta_ddot_rad_s2: f64,
    /// `φ̈` from the equations of motion, rad/s².
    pub phi_ddot_rad_s2: f64,
    /// Hands, x, m.
    pub hands_x_m: f64,
    /// Hands, y, m.
    pub hands_y_m: f64,
    /// Club head, x, m.
    pub head_x_m: f64,
    /// Club head, y, m.
    pub head_y_m: f64,
    /// Club centre of mass, x, m.
    pub cm_x_m: f64,
    /// Club centre of mass, y, m.
    pub cm_y_m: f64,
    /// Speed of the club head, m/s.
    pub head_speed_m_s: f64,
    /// `head_x_m − x_L`: how far the head is off the target line (negative = inside), m.
    pub head_offset_m: f64,
    /// Theory (eqs. 52–55): force on the club at the hands, x, N.
    pub force_x_n: f64,
    /// Theory: force, y, N.
    pub force_y_n: f64,
    /// Theory: `|F|`, N.
    pub force_n: f64,
    /// Theory: `Mα`, N m.
    pub moment_of_force_n_m: f64,
    /// Theory: `Tα = I2,cm φ̈`, N m.
    pub club_torque_n_m: f64,
    /// Conserved energy `KE − Kθ θ + Kα α`, J.
    pub energy_j: f64,
    /// Inverse dynamics: `M2 r̈_cm`, x, from finite differences of the sampled positions, N.
    pub inv_force_x_n: f64,
    /// Inverse dynamics: force, y, N.
    pub inv_force_y_n: f64,
    /// Inverse dynamics: `Mα` from the recovered force and the sampled shaft, N m.
    pub inv_moment_of_force_n_m: f64,
    /// Inverse dynamics: `Tα = I2,cm φ̈` with `φ̈` from finite differences, N m.
    pub inv_club_torque_n_m: f64,
    /// Inverse dynamics: `Kα = Tα − Mα`, N m.
    pub inv_k_alpha_n_m: f64,
}

/// The result of [`simulate`].
#[derive(Debug, Clone, PartialEq)]
pub struct Simulation {
    /// The impact state the simulation starts from.
    pub impact: ImpactState,
    /// The constant couples used.
    pub couples: Couples,
    /// The samples, in time order.
    pub samples: Vec<Sample>,
}

/// Integrates the equations of motion (§3) backwards and forwards from the impact state of
/// `swing` under constant couples, and samples the motion.
///
/// # Errors
/// Those of [`crate::impact`], and [`crate::SolverError::InvalidParameter`] /
/// [`crate::SolverError::LimitExceeded`] / [`crate::SolverError::Integration`] for bad options.
pub fn simulate(model: &Model, swing: &Swing, opts: &SimOptions) -> Result<Simulation> {
    let _ = (model, swing, opts);
    todo!("issue 2: simulation")
}
