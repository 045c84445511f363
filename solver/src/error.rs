//! The one error type of the solver.

use thiserror::Error;

/// Everything that can go wrong in the solver.
///
/// Each variant names the offending input with the field name used by the HTTP API
/// (`xi`, `delta_m`, `club_length_m`, ...), so a caller can point the user at it.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SolverError {
    /// A parameter is not finite, out of its allowed range, or inconsistent with another.
    #[error("{field} = {value}: {reason}")]
    InvalidParameter {
        /// The parameter's name, e.g. `club_cm_distance_m`.
        field: &'static str,
        /// The value given.
        value: f64,
        /// Why it was rejected.
        reason: String,
    },
    /// The requested position is not on the accessible part of the target line, `[0, y_max]`.
    #[error("y = {y_m} m is off the accessible target line [0, {y_max_m}] m")]
    OffTargetLine {
        /// The position asked for, m.
        y_m: f64,
        /// The end of the accessible line, m.
        y_max_m: f64,
    },
    /// The arms are (nearly) aligned, `sin α ≈ 0`: the Jacobian of eq. 14 cannot be inverted.
    #[error("the arms are aligned (sin α = {sin_alpha:e}): the impact kinematics are singular")]
    Singular {
        /// The value of `sin α` found.
        sin_alpha: f64,
    },
    /// A request would do more work than the stated limit allows.
    #[error("{what} = {requested} exceeds the limit of {limit}")]
    LimitExceeded {
        /// What was counted, e.g. `fit grid cells`.
        what: &'static str,
        /// The limit.
        limit: usize,
        /// What the request asked for.
        requested: usize,
    },
    /// The inputs are valid numbers but so extreme that a result overflows to infinity.
    #[error("{reason}")]
    Overflow {
        /// What overflowed, naming the inputs.
        reason: String,
    },
    /// A fit panel has no cell that meets the search's conditions (e.g. `realizable_only`).
    #[error("no feasible cell for delta = {delta_m} m: {reason}")]
    NoFeasibleCell {
        /// The panel's `δ`, m.
        delta_m: f64,
        /// Why every cell was excluded.
        reason: String,
    },
    /// The ODE integrator failed (step size underflow or too many steps).
    #[error("integration failed at t = {t_s} s: {reason}")]
    Integration {
        /// Time reached when the integrator gave up, s.
        t_s: f64,
        /// The integrator's reason.
        reason: String,
    },
    /// A fit to a recording did not converge, or its result is not determined or not finite.
    #[error("{field}: {reason} (after {evaluations} evaluations)")]
    NotConverged {
        /// The input the fit was made to, e.g. `motion`.
        field: &'static str,
        /// Evaluations of the residuals made before giving up.
        evaluations: usize,
        /// Why the fit failed.
        reason: String,
    },
}

impl SolverError {
    /// The input field this error is about, in the API's naming.
    ///
    /// # Example
    /// ```
    /// use nearimpact_solver::{Swing, SwingParams};
    /// let err = Swing::new(SwingParams { xi: f64::NAN, ..SwingParams::default() }).unwrap_err();
    /// assert_eq!(err.field(), "xi");
    /// ```
    pub fn field(&self) -> &'static str {
        match self {
            SolverError::InvalidParameter { field, .. } => field,
            SolverError::OffTargetLine { .. } => "y_m",
            SolverError::Singular { .. } => "delta_m",
            SolverError::LimitExceeded { what, .. } => what,
            // The run that failed: backwards towards t_start_s or forwards towards t_end_s.
            SolverError::Integration { t_s, .. } if *t_s < 0.0 => "t_start_s",
            SolverError::Integration { .. } => "t_end_s",
            SolverError::NoFeasibleCell { .. } => "search",
            SolverError::Overflow { .. } => "club_speed_m_s",
            SolverError::NotConverged { field, .. } => field,
        }
    }
}

/// Shorthand for solver results.
pub type Result<T> = std::result::Result<T, SolverError>;

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(field: &'static str, value: f64) -> Result<f64> {
    if !value.is_finite() {
        return Err(SolverError::InvalidParameter {
            field,
            value,
            reason: "must be a finite number".into(),
        });
    }
    if value <= 0.0 {
        return Err(SolverError::InvalidParameter {
            field,
            value,
            reason: "must be greater than 0".into(),
        });
    }
    Ok(value)
}

/// Checks that `value` is finite.
pub(crate) fn finite(field: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(SolverError::InvalidParameter {
            field,
            value,
            reason: "must be a finite number".into(),
        })
    }
}
