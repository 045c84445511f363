//! Section IX: where the negative couple might come from (model.md §7).

use crate::error::Parameter;
use crate::error::{finite, positive, Result};

/// The force each hand must apply for two hands `grip_spacing_m` apart to make a couple
/// `couple_n_m`: `|K| / d`, N.
///
/// # Errors
/// [`crate::SolverError::InvalidParameter`] on `couple_n_m` when it is not finite, or on
/// `grip_spacing_m` when it is not finite and positive.
///
/// # Example
/// ```
/// // The paper: 50 N m over 1/6 m needs 300 N from each hand.
/// let f = nearimpact_solver::force_per_hand_n(50.0, 1.0 / 6.0).unwrap();
/// assert!((f - 300.0).abs() < 1e-9);
/// ```
pub fn force_per_hand_n(couple_n_m: f64, grip_spacing_m: f64) -> Result<f64> {
    let k = finite(Parameter::GripCouple, couple_n_m)?;
    let d = positive(Parameter::GripSpacing, grip_spacing_m)?;
    Ok(k.abs() / d)
}

/// The couple at the hands that balances an aerodynamic drag `drag_force_n` on the head one
/// club length `club_length_m` away: `F_d R2`, N m.
///
/// # Errors
/// [`crate::SolverError::InvalidParameter`] when `drag_force_n` is not finite or negative, or
/// `club_length_m` is not finite and positive.
///
/// # Example
/// ```
/// // 10 N of drag one club length (1.092 m) from the hands: about 10 N m.
/// let k = nearimpact_solver::drag_couple_n_m(10.0, 1.092).unwrap();
/// assert!((k - 10.92).abs() < 1e-9);
/// ```
pub fn drag_couple_n_m(drag_force_n: f64, club_length_m: f64) -> Result<f64> {
    let f = finite(Parameter::DragForce, drag_force_n)?;
    if f < 0.0 {
        return Err(crate::SolverError::InvalidParameter {
            parameter: Parameter::DragForce,
            value: f,
            reason: "must be 0 or greater (a magnitude)".into(),
        });
    }
    Ok(f * positive(Parameter::ClubLength, club_length_m)?)
}

/// The face-squaring inertia `Is` that would supply all of a couple `k_alpha_n_m` at a
/// relative angular acceleration `φ̈ − θ̈` (section IX.C: the `Is` term acts as the torque
/// `−Is (φ̈ − θ̈)`), kg m².
///
/// # Errors
/// [`crate::SolverError::InvalidParameter`] when either value is not finite, or
/// `relative_acceleration_rad_s2` is 0.
///
/// # Example
/// ```
/// // The paper: Kα ≈ −50 N m at φ̈ − θ̈ ≈ 500 rad/s² needs Is ≈ 0.1 kg m².
/// let is = nearimpact_solver::squaring_inertia_for(-50.0, 500.0).unwrap();
/// assert!((is - 0.1).abs() < 1e-12);
/// ```
pub fn squaring_inertia_for(k_alpha_n_m: f64, relative_acceleration_rad_s2: f64) -> Result<f64> {
    let k = finite(Parameter::CoupleAlpha, k_alpha_n_m)?;
    let a = finite(
        Parameter::RelativeAcceleration,
        relative_acceleration_rad_s2,
    )?;
    if a == 0.0 {
        return Err(crate::SolverError::InvalidParameter {
            parameter: Parameter::RelativeAcceleration,
            value: a,
            reason: "must not be 0".into(),
        });
    }
    Ok(-k / a)
}
