//! With a hub: the model's inputs read off the recording at impact, the model's impact state
//! for them, and how well the two agree (model.md §8, §6).
//!
//! In the model's in-plane axes the hub at impact is the origin `O` and the head moves along
//! `ŷ`. From the estimator's kinematics at impact: `R1 = |G − O|`, `R2 = |H − G|`,
//! `x_L` = distance from `O` to the line through `H` along `Ḣ`, `δ = R1 + R2 − x_L`,
//! `y` = position of `H` along that line from the foot of the perpendicular from `O`,
//! `y_max = sqrt(2 R1 δ − δ²)`, `ξ = R_c / x_L`, `θ` = angle of `G − O`, `α = θ − φ`.

use crate::error::Parameter;
use crate::error::SolverError;
use crate::fit::Measured;
use crate::impact::{impact, ImpactState, LinePosition, Swing, SwingParams};
use crate::model::{Model, ModelParams};

use super::club::ClubLoads;
use super::estimate::ClubEstimate;

/// The model's inputs as the recording shows them at impact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Identified {
    /// `R1`, hub to grip, m.
    pub arm_length_m: f64,
    /// `R2`, grip to head, m.
    pub club_length_m: f64,
    /// `x_L`, hub to the head's line of motion, m.
    pub hub_to_line_m: f64,
    /// `δ = R1 + R2 − x_L`, m.
    pub delta_m: f64,
    /// `y`, the head along its line from the point nearest the hub, m.
    pub y_m: f64,
    /// `y_max = sqrt(2 R1 δ − δ²)`, m; `None` unless `0 < δ < 2 R1`.
    pub y_max_m: Option<f64>,
    /// `y / y_max`; `None` without `y_max`.
    pub y_frac: Option<f64>,
    /// `ξ = R_c / x_L`; `None` when the head's path is straight at impact.
    pub xi: Option<f64>,
    /// Head speed, m/s.
    pub club_speed_m_s: f64,
    /// `θ`, the angle of the grip from the hub, rad.
    pub theta_rad: f64,
    /// `α = θ − φ`, rad.
    pub alpha_rad: f64,
}

/// Fractional differences between the model and the recording at impact, `(model −
/// recorded) / recorded`, and the paper's `E` (§6) with the recording as the measurement.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(
    feature = "utoipa",
    derive(utoipa::ToSchema),
    schema(
        description = "How the model's values at impact differ from the recording's: `(model − recorded) /\nrecorded`, and the paper's `E` (model.md §6) with the recording as the measurement."
    )
)]
pub struct Agreement {
    /// Of `|F|`.
    pub force_error: f64,
    /// Of `Mα`.
    pub moment_of_force_error: f64,
    /// Of `m = Mα / |F|` (the term `E` uses).
    pub moment_ratio_error: f64,
    /// Of `Kα`.
    pub couple_error: f64,
    /// `E = sqrt((force_error² + moment_ratio_error² + couple_error²) / 3)`.
    pub error: f64,
}

/// The model held against the recording.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelComparison {
    /// The model's impact state for the identified swing, with the measured lengths and the
    /// options' club and arm inertia.
    pub state: ImpactState,
    /// How well it agrees with the recording.
    pub agreement: Agreement,
}

/// The identification and, where the model can make the identified swing, the comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct Identification {
    /// The model's inputs read off the recording.
    pub identified: Identified,
    /// The model's state and the agreement, or why the model cannot make this swing (e.g.
    /// the head past the end of the accessible line, `y < 0`, `δ ≤ 0`).
    pub model: Result<ModelComparison, SolverError>,
}

/// Reads the model's inputs off the kinematics at impact (hub at the origin) and holds the
/// model against the recorded loads.
pub(crate) fn identify(est: &ClubEstimate, recorded: &ClubLoads, model: &Model) -> Identification {
    let k = &est.kinematics;
    let g = k.grip_m;
    let r1 = g[0].hypot(g[1]);
    let r2 = k.club_length_m;
    let h = recorded.head_m;
    let v = recorded.head_velocity_m_s;
    let speed = recorded.head_speed_m_s;
    let along = [v[0] / speed, v[1] / speed];
    let y = h[0] * along[0] + h[1] * along[1];
    let x_l = (h[0] * along[1] - h[1] * along[0]).abs();
    let delta = r1 + r2 - x_l;
    let y_max =
        (delta > 0.0 && delta < 2.0 * r1).then(|| (2.0 * r1 * delta - delta * delta).sqrt());
    let theta = g[1].atan2(g[0]);
    let identified = Identified {
        arm_length_m: r1,
        club_length_m: r2,
        hub_to_line_m: x_l,
        delta_m: delta,
        y_m: y,
        y_max_m: y_max,
        y_frac: y_max.map(|m| y / m),
        xi: recorded.radius_of_curvature_m.map(|r| r / x_l),
        club_speed_m_s: speed,
        theta_rad: theta,
        alpha_rad: wrap(theta - k.phi_rad),
    };
    Identification {
        identified,
        model: compare(&identified, recorded, model),
    }
}

/// An angle in `(−π, π]`.
fn wrap(a: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let w = a - (a / tau).round() * tau;
    if w <= -std::f64::consts::PI {
        w + tau
    } else {
        w
    }
}

fn compare(
    id: &Identified,
    recorded: &ClubLoads,
    model: &Model,
) -> Result<ModelComparison, SolverError> {
    let measured_model = Model::new(ModelParams {
        club_length_m: id.club_length_m,
        arm_length_m: id.arm_length_m,
        ..*model.params()
    })?;
    let swing = Swing::new(SwingParams {
        club_speed_m_s: id.club_speed_m_s,
        delta_m: id.delta_m,
        xi: id.xi.ok_or_else(|| SolverError::InvalidParameter {
            parameter: Parameter::Xi,
            value: f64::INFINITY,
            reason: "the head's path is straight at impact".into(),
        })?,
        position: LinePosition::Metres(id.y_m),
    })?;
    let state = impact(&measured_model, &swing)?;
    let fit = Measured {
        force_n: recorded.force_magnitude_n,
        moment_of_force_n_m: recorded.moment_of_force_n_m,
        k_alpha_n_m: recorded.k_alpha_n_m,
        club_speed_m_s: id.club_speed_m_s,
    }
    .compare(state)?;
    Ok(ModelComparison {
        state,
        agreement: Agreement {
            force_error: fit.force_error,
            moment_of_force_error: (state.moment_of_force_n_m - recorded.moment_of_force_n_m)
                / recorded.moment_of_force_n_m,
            moment_ratio_error: fit.moment_ratio_error,
            couple_error: fit.couple_error,
            error: fit.error,
        },
    })
}
