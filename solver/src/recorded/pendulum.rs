//! The model-based estimator at impact: the constant-couple double pendulum of
//! [`crate::pendulum_fit`] fitted to the frames around impact, behind [`ImpactEstimator`].
//!
//! [`crate::fit_pendulum`] takes the grip and head in the model's axes with the hub at the
//! origin, which is what an [`EstimatorInput`] holds (the hub at impact is its origin), and
//! its covariance of the grip's and shaft's kinematics is already in [`COVARIANCE_ORDER`]; so
//! the adapter hands the fit the input's frames within [`PendulumEstimator::window_s`] of
//! impact (the input ends at a contact, so no frame after one enters) and returns the fitted
//! kinematics at impact as a [`ClubEstimate`], from which §8 gives the loads like any other
//! estimator's. The whole fit, with `Kθ`, the arm's inertia `I1` and the rest, comes back
//! beside it ([`PendulumEstimator::fit`]).
//!
//! Everything it gives is model-based ([`Basis::ModelBased`]): the values of the pendulum
//! with constant couples and a fixed hub that best matches the recorded positions.
//!
//! ## A moving hub
//!
//! The model's hub is fixed. A recorded one (the mid-sternum) is not, and a fit that held it
//! fixed would be biased: on the model's own motion drifting at 0.1 m/s across the target
//! line, by 1.7–2 % in `Kα`, about 20 % per m/s (the accuracy study,
//! `docs/recorded-accuracy.md`, "A moving hub"); a real sternum moves at about 1 m/s near
//! impact. So the hub's track over the window is measured first ([`hub_motion`]: least-squares
//! lines and quadratics in time through its in-plane points, model-free), and the fit is made
//! in the frame that moves with the hub's **uniform** motion: every grip and head point less
//! `v τ`, the line's velocity times the time from impact. That frame is inertial, so the
//! model's equations hold in it unchanged (Galilean invariance: a uniform motion changes no
//! force or torque); the hub's velocity is added back to the grip's at impact, and its
//! covariance to the grip velocity's (the fit's own response to that error is left out: it
//! is below a tenth of the standard errors at 0.2 mm). A fixed hub (one point) moves at 0.
//!
//! An **accelerating** hub has no such frame: about it the club feels a uniform field `−a`
//! that the model (which has no gravity either) leaves out, and in the moving frame the
//! positions keep `½ a τ²`. The estimator refuses a hub whose acceleration over the window
//! exceeds [`PendulumEstimator::max_hub_acceleration_m_s2`] by more than two standard errors
//! (an error naming `motion.hub_m`), and [`super::analyze`]'s default then falls back to the
//! local polynomial and says why ([`super::EstimatorFallback`]). The default limit,
//! [`DEFAULT_MAX_HUB_ACCELERATION_M_S2`], is where the study's `Kα` error reaches 1 % (the
//! model's motion about a hub accelerating along the target line, 1000 Hz, cut at impact,
//! noise-free).

use crate::pendulum_fit::{
    fit_pendulum, InPlaneMotion, PendulumFit, PendulumOptions, DEFAULT_PENDULUM_WINDOW_S,
    MAX_PENDULUM_WINDOW_S,
};

use super::club::ClubKinematics;
use super::error::RecordingError;
#[cfg(doc)]
use super::estimate::COVARIANCE_ORDER;
use super::estimate::{Basis, ClubEstimate, EstimatorInput, ImpactEstimator};
use super::poly::PolyDesign;

/// Default [`PendulumEstimator::max_hub_acceleration_m_s2`], m/s² (the accuracy study, "A
/// moving hub").
pub const DEFAULT_MAX_HUB_ACCELERATION_M_S2: f64 = 5.0;

/// Relative slack on the window's ends, so that `0.03 / 0.001` frames count 30 (as the fit's).
const WINDOW_SLACK: f64 = 1e-9;

/// The constant-couple pendulum fitted to the frames around impact, as an
/// [`ImpactEstimator`]: the default of [`super::analyze`] when the recording has a hub.
///
/// # Example
/// ```
/// use nearimpact_solver::recorded::PendulumEstimator;
/// let e = PendulumEstimator::default();
/// assert_eq!(e.window_s, 0.03);
/// assert!(PendulumEstimator { window_s: 0.5, ..e }.check().is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PendulumEstimator {
    /// How far from the impact frame the fit reaches on each side the recording has, s, in
    /// `(0, MAX_PENDULUM_WINDOW_S]` (default: [`DEFAULT_PENDULUM_WINDOW_S`] = `0.03`).
    pub window_s: f64,
    /// The largest acceleration of the hub over the window the fit accepts, m/s² (default:
    /// [`DEFAULT_MAX_HUB_ACCELERATION_M_S2`]); see the module documentation.
    pub max_hub_acceleration_m_s2: f64,
}

impl Default for PendulumEstimator {
    fn default() -> Self {
        PendulumEstimator {
            window_s: DEFAULT_PENDULUM_WINDOW_S,
            max_hub_acceleration_m_s2: DEFAULT_MAX_HUB_ACCELERATION_M_S2,
        }
    }
}

/// How the hub moves over the pendulum's window, from least-squares polynomials in time
/// through its in-plane points. Model-free.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HubMotion {
    /// First frame of the window (an index into [`super::Analysis::frames`]).
    pub first_frame: usize,
    /// Last frame of the window.
    pub last_frame: usize,
    /// The hub's uniform motion over the window, the slope of a straight line through its
    /// points, m/s: what the pendulum fit's frame moves with.
    pub velocity_m_s: [f64; 2],
    /// Its magnitude, m/s.
    pub speed_m_s: f64,
    /// One standard error of each velocity component, m/s, from the line's residuals.
    pub velocity_se_m_s: f64,
    /// The hub's acceleration, the second derivative of a quadratic through its points, m/s².
    pub acceleration_m_s2: [f64; 2],
    /// One standard error of each acceleration component, m/s², from the quadratic's
    /// residuals.
    pub acceleration_se_m_s2: f64,
}

impl HubMotion {
    /// `|a|`, m/s².
    pub fn acceleration_magnitude_m_s2(&self) -> f64 {
        self.acceleration_m_s2[0].hypot(self.acceleration_m_s2[1])
    }

    fn at_rest(first_frame: usize, last_frame: usize) -> HubMotion {
        HubMotion {
            first_frame,
            last_frame,
            velocity_m_s: [0.0; 2],
            speed_m_s: 0.0,
            velocity_se_m_s: 0.0,
            acceleration_m_s2: [0.0; 2],
            acceleration_se_m_s2: 0.0,
        }
    }
}

/// The pendulum fit at impact, as an estimate and in full.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PendulumEstimate {
    /// The kinematics at impact and their covariance, for §8.
    pub estimate: ClubEstimate,
    /// The whole fit, in the input's axes: `Kθ`, `I1`, `θ`, `θ̇`, `θ̈`, the residuals, …
    pub fit: PendulumFit,
    /// How the hub moved over the window.
    pub hub: HubMotion,
}

/// The frames `[first, last]` of `t_s` within `window_s` of frame `impact`.
fn window(t_s: &[f64], impact: usize, window_s: f64) -> (usize, usize) {
    if impact >= t_s.len() {
        return (impact, impact);
    }
    let reach = window_s * (1.0 + WINDOW_SLACK);
    let t0 = t_s[impact];
    let first = t_s[..impact].partition_point(|t| t0 - t > reach);
    let last = impact + t_s[impact..].partition_point(|t| t - t0 <= reach) - 1;
    (first, last)
}

/// The hub's motion over the frames within `window_s` of the impact frame; `None` without a
/// hub, or with fewer than 5 frames in the window (too few for a quadratic and its noise).
pub fn hub_motion(input: &EstimatorInput<'_>, window_s: f64) -> Option<HubMotion> {
    let hub = input.hub_m?;
    let i0 = input.impact_index;
    let (first, last) = window(input.t_s, i0, window_s);
    let frames = last - first + 1;
    if frames < 5 || hub.len() <= last || last >= input.t_s.len() {
        return None;
    }
    let t0 = input.t_s[i0];
    let offsets: Vec<f64> = input.t_s[first..=last].iter().map(|t| t - t0).collect();
    // The rate (line) or acceleration (quadratic) of both coordinates, and its standard
    // error from the residuals of the two together.
    let derivative = |degree: usize| -> Option<([f64; 2], f64)> {
        let design = PolyDesign::new(&offsets, degree)?;
        let mut value = [0.0; 2];
        let mut residual_m2 = 0.0;
        for (k, v) in value.iter_mut().enumerate() {
            let y: Vec<f64> = hub[first..=last].iter().map(|p| p[k]).collect();
            let (c, r) = design.fit(&y);
            *v = design.derivatives_at_origin(&c)[degree];
            residual_m2 += r.norm_squared();
        }
        let variance_m2 = residual_m2 / (2 * (frames - design.terms())) as f64;
        let unit = design.derivative_covariance()[degree][degree];
        Some((value, (variance_m2 * unit).sqrt()))
    };
    let (velocity_m_s, velocity_se_m_s) = derivative(1)?;
    let (acceleration_m_s2, acceleration_se_m_s2) = derivative(2)?;
    Some(HubMotion {
        first_frame: first,
        last_frame: last,
        velocity_m_s,
        speed_m_s: velocity_m_s[0].hypot(velocity_m_s[1]),
        velocity_se_m_s,
        acceleration_m_s2,
        acceleration_se_m_s2,
    })
}

impl PendulumEstimator {
    /// Checks the window and the hub-speed limit.
    ///
    /// # Errors
    /// [`RecordingError::InvalidOption`] naming `pendulum.window_s` when it is not in
    /// `(0, MAX_PENDULUM_WINDOW_S]`, or `pendulum.max_hub_acceleration_m_s2` when it is
    /// negative or not a number (infinity accepts any hub).
    pub fn check(&self) -> Result<(), RecordingError> {
        if !(self.window_s > 0.0 && self.window_s <= MAX_PENDULUM_WINDOW_S) {
            return Err(RecordingError::InvalidOption {
                field: "pendulum.window_s",
                value: self.window_s,
                reason: format!("must be greater than 0 and at most {MAX_PENDULUM_WINDOW_S} s"),
            });
        }
        if !(self.max_hub_acceleration_m_s2 >= 0.0) {
            return Err(RecordingError::InvalidOption {
                field: "pendulum.max_hub_acceleration_m_s2",
                value: self.max_hub_acceleration_m_s2,
                reason: "must be 0 or more".into(),
            });
        }
        Ok(())
    }

    /// The fit at `input.impact_index`, with everything it finds.
    ///
    /// # Errors
    /// * those of [`Self::check`];
    /// * [`RecordingError::MarkerMissing`] on `motion.hub_m` without a hub (the model's
    ///   coordinates need one);
    /// * [`RecordingError::Degenerate`] on `motion.hub_m` when the hub moves faster than
    ///   [`Self::max_hub_speed_m_s`] over the window;
    /// * [`RecordingError::Solver`] with [`crate::fit_pendulum`]'s error: too few frames in
    ///   the window (`window_s`), too many ([`crate::SolverError::LimitExceeded`]), measured
    ///   lengths that make no model (e.g. a club shorter than `⟨R2⟩`), or a fit that does not
    ///   converge (`motion`: the recording is not a motion the model describes).
    pub fn fit(&self, input: &EstimatorInput<'_>) -> Result<PendulumEstimate, RecordingError> {
        self.check()?;
        if input.hub_m.is_none() {
            return Err(RecordingError::MarkerMissing {
                field: "motion.hub_m",
                reason: "the pendulum fit works in the model's coordinates about the hub, and \
                         the recording has no hub: give one, or choose the local polynomial"
                    .into(),
            });
        }
        let hub = hub_motion(input, self.window_s).unwrap_or_else(|| {
            // Too few frames to measure the hub: the fit itself refuses the window below.
            let (first, last) = window(input.t_s, input.impact_index, self.window_s);
            HubMotion::at_rest(first, last)
        });
        let a = hub.acceleration_magnitude_m_s2();
        if a - 2.0 * hub.acceleration_se_m_s2 > self.max_hub_acceleration_m_s2 {
            return Err(RecordingError::Degenerate {
                field: "motion.hub_m",
                reason: format!(
                    "the hub accelerates at {a:.2} ± {:.2} m/s² over the {} ms around impact, \
                     more than the {} m/s² the pendulum fit (whose hub moves uniformly) accepts",
                    hub.acceleration_se_m_s2,
                    self.window_s * 1e3,
                    self.max_hub_acceleration_m_s2
                ),
            });
        }
        // The frame moving with the hub's uniform motion: each point less v τ.
        let n = input
            .t_s
            .len()
            .min(input.grip_m.len())
            .min(input.head_m.len());
        let t0 = input.t_s.get(input.impact_index).copied().unwrap_or(0.0);
        let v = hub.velocity_m_s;
        let moving = |points: &[[f64; 2]]| -> Vec<[f64; 2]> {
            points[..n]
                .iter()
                .zip(input.t_s)
                .map(|(p, t)| [p[0] - v[0] * (t - t0), p[1] - v[1] * (t - t0)])
                .collect()
        };
        let (grip, head) = if v == [0.0, 0.0] {
            (input.grip_m[..n].to_vec(), input.head_m[..n].to_vec())
        } else {
            (moving(input.grip_m), moving(input.head_m))
        };
        let motion = InPlaneMotion {
            t_s: &input.t_s[..n],
            grip_m: &grip,
            head_m: &head,
        };
        let fit = fit_pendulum(
            input.model,
            &motion,
            input.impact_index,
            &PendulumOptions {
                window_s: self.window_s,
            },
        )?;
        Ok(PendulumEstimate {
            estimate: estimate_of(&fit, &hub, input.impact_index),
            fit,
            hub,
        })
    }
}

/// The fit's kinematics at impact and their covariance (already in [`COVARIANCE_ORDER`]),
/// back in the analysis's axes: the hub's uniform velocity added to the grip's, and its
/// variance to the grip velocity's.
fn estimate_of(fit: &PendulumFit, hub: &HubMotion, impact_index: usize) -> ClubEstimate {
    let v = hub.velocity_m_s;
    let mut covariance = fit.kinematics_covariance;
    // Ġx and Ġy, the second and fifth of the order.
    for i in [1, 4] {
        covariance[i][i] += hub.velocity_se_m_s.powi(2);
    }
    ClubEstimate {
        kinematics: ClubKinematics {
            grip_m: fit.grip_m,
            grip_velocity_m_s: [
                fit.grip_velocity_m_s[0] + v[0],
                fit.grip_velocity_m_s[1] + v[1],
            ],
            grip_acceleration_m_s2: fit.grip_acceleration_m_s2,
            phi_rad: fit.phi_rad,
            phi_dot_rad_s: fit.phi_dot_rad_s,
            phi_ddot_rad_s2: fit.phi_ddot_rad_s2,
            club_length_m: fit.club_length_m,
        },
        covariance,
        first_frame: impact_index - fit.frames_before,
        last_frame: impact_index + fit.frames_after,
        residual_rms_m: fit.residual_rms_m,
    }
}

impl ImpactEstimator for PendulumEstimator {
    fn name(&self) -> &'static str {
        "pendulum_fit"
    }

    fn basis(&self) -> Basis {
        Basis::ModelBased
    }

    fn estimate(&self, input: &EstimatorInput<'_>) -> Result<ClubEstimate, RecordingError> {
        self.fit(input).map(|p| p.estimate)
    }
}
