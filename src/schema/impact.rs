//! The `ImpactState` record: everything the model says about the club at impact.

use nearimpact_solver as solver;
use serde::Serialize;
use utoipa::ToSchema;

use crate::error::{ApiError, FieldError};
use crate::schema::model::{model_bounds, model_field};
use crate::schema::swing::SwingInput;
use crate::schema::{solver_error, solver_record};

solver_record! {
    /// Everything the model says about the club at impact, as one flat record (flat so that it
    /// is also a CSV row). SI units; angles from the x axis, which points from the hub
    /// perpendicular to the target line; y points along the line, in the direction the head moves.
    #[derive(Debug, Clone, Copy, PartialEq, Serialize, ToSchema)]
    #[schema(example = crate::schema::examples::impact_state)]
    pub struct ImpactState from solver::ImpactState {
        /// `v`, club-head speed at impact, m/s.
        club_speed_m_s,
        /// `δ`, how far inside full extension the target line lies, m.
        delta_m,
        /// `ξ = R_c / x_L`, the path's radius of curvature in units of `x_L`; dimensionless.
        xi,
        /// `y`, the head's position along the target line, m.
        y_m,
        /// `y / y_max`, dimensionless.
        y_frac,
        /// `y_max = sqrt(2 R1 δ − δ²)`, the end of the accessible target line, m.
        y_max_m,
        /// `x_L = R1 + R2 − δ`, the distance from the hub to the target line, m.
        hub_to_line_m,
        /// `R_c = ξ x_L`, the radius of curvature of the head's path at impact, m.
        radius_of_curvature_m,
        /// `θ`, the proximal arm's angle from the x axis, rad (positive at impact).
        theta_rad,
        /// `φ`, the club's angle from the x axis, rad (negative before the end of the line).
        phi_rad,
        /// `α = θ − φ`, the release angle, rad (positive while the hands lead the head).
        alpha_rad,
        /// `θ̇`, the proximal arm's angular speed, rad/s.
        theta_dot_rad_s,
        /// `φ̇`, the club's angular speed, rad/s.
        phi_dot_rad_s,
        /// `θ̈`, the proximal arm's angular acceleration, rad/s² (≤ 0 when realizable).
        theta_ddot_rad_s2,
        /// `φ̈`, the club's angular acceleration, rad/s² (≥ 0 when realizable).
        phi_ddot_rad_s2,
        /// `Kθ`, the constant couple at the hub that increases `θ`, N m.
        k_theta_n_m,
        /// `Kα`, the constant couple at the hands that increases `φ` relative to `θ`
        /// (MacKenzie's couple; negative across the realizable region), N m.
        k_alpha_n_m,
        /// `F_x`, the force the golfer applies to the club at the hands, x component, N.
        force_x_n,
        /// `F_y`, the force at the hands, y component, N.
        force_y_n,
        /// `|F|`, the magnitude of the force at the hands, N.
        force_n,
        /// `Mα`, the moment of the force at the hands about the club's centre of mass
        /// (MacKenzie's moment of force), N m.
        moment_of_force_n_m,
        /// `Tα = I2,cm φ̈`, the club's total torque about its centre of mass
        /// (= `moment_of_force_n_m + k_alpha_n_m`), N m.
        club_torque_n_m,
        /// `−C cos α θ̈`, the Euler torque in the frame of the hands (eq. 51), N m.
        euler_torque_n_m,
        /// `C sin α θ̇²`, the centrifugal torque in the frame of the hands (eq. 51), N m.
        centrifugal_torque_n_m,
        /// `−Is (φ̈ − θ̈)`, the face-squaring torque of section IX.C (0 when `Is` = 0), N m.
        squaring_torque_n_m,
        /// The hands (the hinge), x, m.
        hands_x_m,
        /// The hands, y, m.
        hands_y_m,
        /// The club head, x, m (equals `hub_to_line_m`).
        head_x_m,
        /// The club head, y, m (equals `y_m`).
        head_y_m,
        /// The club's centre of mass, x, m.
        cm_x_m,
        /// The club's centre of mass, y, m.
        cm_y_m,
    }
    /// `θ̈ ≤ 0` and `φ̈ ≥ 0`: the arms slow while the club speeds up, as golfers can do.
    realizable: bool,
}

/// The name of the first of `values` that is NaN or infinite.
pub(crate) fn first_non_finite<const N: usize>(
    values: [(&'static str, f64); N],
) -> Option<&'static str> {
    values
        .into_iter()
        .find(|(_, v)| !v.is_finite())
        .map(|(name, _)| name)
}

/// The error for a result that overflowed. No single input is out of its range, so it names
/// the object (`swing`, `swings[3]`); the query form has no object, and there the culprits can
/// only be the speed and `ξ` (the accelerations scale as `v² / (ξ x_L)`).
pub(crate) fn overflow_error(output_field: &str, swing: &SwingInput, swing_path: &str) -> ApiError {
    let message = format!(
        "the model's {output_field} is not a finite number for these inputs: the swing or \
         model parameters are too large or too small for double precision"
    );
    let fields = if swing_path.is_empty() {
        vec![
            swing
                .name_of(solver::Parameter::ClubSpeed)
                .unwrap_or("club_speed_m_s"),
            "xi",
        ]
    } else {
        vec![swing_path]
    };
    ApiError::Infeasible {
        errors: fields
            .into_iter()
            .map(|field| FieldError::new(field, message.clone()))
            .collect(),
    }
}

/// A solver error on this swing and model, placed under `swing_path` (`swing`, `swings[3]`,
/// or empty for a query string) or under `model`.
pub(crate) fn locate(err: &solver::SolverError, swing: &SwingInput, swing_path: &str) -> ApiError {
    if let Some(field) = model_field(err.parameter()) {
        solver_error(err, field, model_bounds(err.parameter())).within("model")
    } else {
        swing.error(err).within(swing_path)
    }
}

/// The impact state of a validated swing, as the API reports it.
///
/// # Errors
/// The solver's, located in the request; a non-finite result.
pub(crate) fn impact_state(
    model: &solver::Model,
    swing: &SwingInput,
    swing_path: &str,
) -> Result<ImpactState, ApiError> {
    solver_impact_state(model, swing, swing_path).map(|(_, reported)| reported)
}

/// [`impact_state`], with the solver's record it was made from (which figures are drawn
/// from).
///
/// # Errors
/// As [`impact_state`].
pub(crate) fn solver_impact_state(
    model: &solver::Model,
    swing: &SwingInput,
    swing_path: &str,
) -> Result<(solver::ImpactState, ImpactState), ApiError> {
    let state = solver::impact(model, &swing.swing).map_err(|e| locate(&e, swing, swing_path))?;
    let reported = ImpactState::from(&state);
    match reported.non_finite_field() {
        Some(field) => Err(overflow_error(field, swing, swing_path)),
        None => Ok((state, reported)),
    }
}
