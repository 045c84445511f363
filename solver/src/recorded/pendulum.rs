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
//! The model's hub is fixed, and the fit holds it fixed at its position at impact. A hub that
//! moves over the window is not absorbed: a uniform drift of the whole system at `v` leaves
//! every force and torque unchanged (the frame stays inertial) but adds `v τ` to every
//! position, which a pendulum about a fixed point cannot follow, and the fit's values are
//! biased. The hub's own track over the window is therefore measured first ([`hub_motion`]: a
//! least-squares quadratic in time through its points, model-free) and reported; a hub faster
//! than [`PendulumEstimator::max_hub_speed_m_s`] refuses the estimator (an error naming
//! `motion.hub_m`), and [`super::analyze`]'s default falls back to the local polynomial and
//! says why ([`super::EstimatorFallback`]). The limit's default,
//! [`DEFAULT_MAX_HUB_SPEED_M_S`], comes from the accuracy study (`docs/recorded-accuracy.md`,
//! "A moving hub"): the speed at which the fit's median `Kα` error on the model's own motion
//! drifting at that speed reaches 1 % at 1000 Hz cut at impact, noise-free. A fixed hub
//! (one point) has no motion and is never refused.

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

/// Default [`PendulumEstimator::max_hub_speed_m_s`]: `0.1` m/s (the accuracy study, "A
/// moving hub").
pub const DEFAULT_MAX_HUB_SPEED_M_S: f64 = 0.1;

/// Relative slack on the window's ends, so that `0.03 / 0.001` frames count 30 (as the fit's).
const WINDOW_SLACK: f64 = 1e-9;

/// The constant-couple pendulum fitted to the frames around impact, as an
/// [`ImpactEstimator`]: the default of [`super::analyze`] when the recording has a hub.
///
/// # Example
/// ```
/// use nearimpact_solver::recorded::PendulumEstimator;
/// let e = PendulumEstimator::default();
/// assert_eq!((e.window_s, e.max_hub_speed_m_s), (0.03, 0.1));
/// assert!(PendulumEstimator { window_s: 0.5, ..e }.check().is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PendulumEstimator {
    /// How far from the impact frame the fit reaches on each side the recording has, s, in
    /// `(0, MAX_PENDULUM_WINDOW_S]` (default: [`DEFAULT_PENDULUM_WINDOW_S`] = `0.03`).
    pub window_s: f64,
    /// The fastest the hub may move over the window, m/s (default:
    /// [`DEFAULT_MAX_HUB_SPEED_M_S`] = `0.1`); see the module documentation.
    pub max_hub_speed_m_s: f64,
}

impl Default for PendulumEstimator {
    fn default() -> Self {
        PendulumEstimator {
            window_s: DEFAULT_PENDULUM_WINDOW_S,
            max_hub_speed_m_s: DEFAULT_MAX_HUB_SPEED_M_S,
        }
    }
}

/// How the hub moves over the pendulum's window: a least-squares quadratic in time through
/// its in-plane points, at the impact frame. Model-free.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HubMotion {
    /// First frame of the window (an index into [`super::Analysis::frames`]).
    pub first_frame: usize,
    /// Last frame of the window.
    pub last_frame: usize,
    /// The hub's velocity at impact, m/s.
    pub velocity_m_s: [f64; 2],
    /// Its magnitude, m/s.
    pub speed_m_s: f64,
    /// One standard error of each velocity component, m/s, from the residuals.
    pub velocity_se_m_s: f64,
    /// The hub's acceleration, m/s².
    pub acceleration_m_s2: [f64; 2],
    /// The farthest the fitted track gets from its point at impact over the window, m.
    pub travel_m: f64,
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
    if frames < 5 || hub.len() <= last {
        return None;
    }
    let t0 = input.t_s[i0];
    let offsets: Vec<f64> = input.t_s[first..=last].iter().map(|t| t - t0).collect();
    let design = PolyDesign::new(&offsets, 2)?;
    let fits: [_; 2] = [0, 1].map(|k| {
        let y: Vec<f64> = hub[first..=last].iter().map(|p| p[k]).collect();
        design.fit(&y)
    });
    let d = fits
        .each_ref()
        .map(|(c, _)| design.derivatives_at_origin(c));
    let residual_m2: f64 = fits.iter().map(|(_, r)| r.norm_squared()).sum();
    let variance_m2 = residual_m2 / (2 * (frames - design.terms())) as f64;
    let travel_m = offsets
        .iter()
        .map(|&tau| {
            let dx = design.value_at(&fits[0].0, tau) - d[0][0];
            let dy = design.value_at(&fits[1].0, tau) - d[1][0];
            (dx * dx + dy * dy).sqrt()
        })
        .fold(0.0, f64::max);
    let velocity_m_s = [d[0][1], d[1][1]];
    Some(HubMotion {
        first_frame: first,
        last_frame: last,
        velocity_m_s,
        speed_m_s: velocity_m_s[0].hypot(velocity_m_s[1]),
        velocity_se_m_s: (variance_m2 * design.derivative_covariance()[1][1]).sqrt(),
        acceleration_m_s2: [d[0][2], d[1][2]],
        travel_m,
    })
}

impl PendulumEstimator {
    /// Checks the window and the hub-speed limit.
    ///
    /// # Errors
    /// [`RecordingError::InvalidOption`] naming `pendulum.window_s` when it is not in
    /// `(0, MAX_PENDULUM_WINDOW_S]`, or `pendulum.max_hub_speed_m_s` when it is negative or
    /// not a number (infinity accepts any hub).
    pub fn check(&self) -> Result<(), RecordingError> {
        if !(self.window_s > 0.0 && self.window_s <= MAX_PENDULUM_WINDOW_S) {
            return Err(RecordingError::InvalidOption {
                field: "pendulum.window_s",
                value: self.window_s,
                reason: format!("must be greater than 0 and at most {MAX_PENDULUM_WINDOW_S} s"),
            });
        }
        if !(self.max_hub_speed_m_s >= 0.0) {
            return Err(RecordingError::InvalidOption {
                field: "pendulum.max_hub_speed_m_s",
                value: self.max_hub_speed_m_s,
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
            HubMotion {
                first_frame: first,
                last_frame: last,
                velocity_m_s: [0.0; 2],
                speed_m_s: 0.0,
                velocity_se_m_s: 0.0,
                acceleration_m_s2: [0.0; 2],
                travel_m: 0.0,
            }
        });
        if !(hub.speed_m_s <= self.max_hub_speed_m_s) {
            return Err(RecordingError::Degenerate {
                field: "motion.hub_m",
                reason: format!(
                    "the hub moves at {:.3} m/s over the {} ms around impact, faster than the \
                     {} m/s the pendulum fit (which holds the hub fixed) accepts",
                    hub.speed_m_s,
                    self.window_s * 1e3,
                    self.max_hub_speed_m_s
                ),
            });
        }
        let n = input.t_s.len();
        let motion = InPlaneMotion {
            t_s: input.t_s,
            grip_m: &input.grip_m[..n.min(input.grip_m.len())],
            head_m: &input.head_m[..n.min(input.head_m.len())],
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
            estimate: estimate_of(&fit, input.impact_index),
            fit,
            hub,
        })
    }
}

/// The fit's kinematics at impact and their covariance (already in [`COVARIANCE_ORDER`]).
fn estimate_of(fit: &PendulumFit, impact_index: usize) -> ClubEstimate {
    ClubEstimate {
        kinematics: ClubKinematics {
            grip_m: fit.grip_m,
            grip_velocity_m_s: fit.grip_velocity_m_s,
            grip_acceleration_m_s2: fit.grip_acceleration_m_s2,
            phi_rad: fit.phi_rad,
            phi_dot_rad_s: fit.phi_dot_rad_s,
            phi_ddot_rad_s2: fit.phi_ddot_rad_s2,
            club_length_m: fit.club_length_m,
        },
        covariance: fit.kinematics_covariance,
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
