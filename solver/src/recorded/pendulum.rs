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
//! with constant couples, swinging about the hub's track, that best matches the recorded
//! positions.
//!
//! ## A moving hub
//!
//! The model's hub is fixed; a recorded one (the mid-sternum) is not. A fit that held it
//! fixed at its position at impact would be biased by about 20 % of `Kα` per m/s of hub
//! speed across the target line (measured on the model's own motion drifting uniformly, 1000
//! Hz, through or cut at impact, noise-free), and a real sternum is not still near impact.
//! So the hub's track over the window is measured first ([`hub_motion`]: a
//! least-squares quadratic in time through each of its in-plane coordinates, model-free; a
//! fixed hub does not move) and the pendulum is fitted to the motion **about the hub**: every
//! grip and head point less the hub's fitted displacement since impact, `v τ + ½ a τ²`. The
//! hub's velocity and acceleration at impact are added back to the grip's, and their
//! covariance to the grip's (the fit's own response to their errors is left out; the study's
//! coverage includes it). On the model's motion about a hub moving at 1 m/s or accelerating
//! at 9 m/s² (the study, `docs/recorded-accuracy.md`, "A moving hub"; 20 m/s² in the tests,
//! with the limit below raised) this gives back the lab's loads exactly, and 0.2 mm of noise
//! on a hub tracked per frame costs little against a hub known exactly.
//!
//! What the fit leaves out is dynamic: about an accelerating hub the arms and the club feel a
//! uniform field `−a`, as they feel gravity, which the model (and so the fit) has neither of.
//! The estimator therefore refuses a hub whose acceleration over the window exceeds
//! [`PendulumEstimator::max_hub_acceleration_m_s2`] by more than two standard errors (an
//! error naming [`crate::Parameter::HubPosition`]), by default one `g` ([`DEFAULT_MAX_HUB_ACCELERATION_M_S2`]):
//! past it the field left out is larger than the gravity every recording already carries.
//! [`super::analyze`]'s default then falls back to the local polynomial and says why
//! ([`super::EstimatorFallback`]). How much a field of one `g` biases the fit is not
//! measured here: the study's recordings are the model's motion, which has none.

use crate::error::Parameter;
use crate::pendulum_fit::{
    fit_pendulum, CoupleModel, InPlaneMotion, PendulumFit, PendulumOptions, TrackEvidence,
    MAX_PENDULUM_WINDOW_S,
};

use super::circle::fit_circle;
use super::club::ClubKinematics;
use super::error::RecordingError;
#[cfg(doc)]
use super::estimate::COVARIANCE_ORDER;
use super::estimate::{Basis, ClubEstimate, EstimatorInput, HubPrior, ImpactEstimator};
use super::poly::PolyDesign;
use nalgebra::{Matrix2, Matrix4, Matrix6, SMatrix, Vector2, Vector4, Vector6};

/// Default [`PendulumEstimator::window_s`]: `0.045` s on each side of impact that the
/// recording has. With couples changing linearly in time ([`CoupleModel::Linear`], the
/// default) a longer window than the constant-couple fit's 30 ms costs no bias on a motion
/// whose couples drift, and it buys precision: cut at impact at 1000 Hz with 0.2 mm of
/// noise the median `Kα` error is 0.5 % against 1.8 % over 30 ms, and at 100 Hz the window
/// still holds the five frames the fit needs (`docs/recorded-accuracy.md`).
pub const DEFAULT_ESTIMATOR_WINDOW_S: f64 = 0.045;

/// Residual autocorrelation, in units of its spread for independent errors (`1/√(4n)` over
/// `n` frames), past which the fit's misfit is taken to run through the window: `2`.
pub const MISFIT_AUTOCORRELATION_Z: f64 = 2.0;

/// Largest residual autocorrelation the inflation of the errors takes: `0.95` (a factor of
/// 39 on the variances).
const MAX_AUTOCORRELATION: f64 = 0.95;

/// The standard deviation of an estimated hub's velocity in each in-plane coordinate
/// before the motion is seen, m/s: `1` (the largest drift of the accuracy study; a golfer's
/// sternum moves slower near impact). It matters only where the frames leave the velocity
/// undetermined, as a recording cut at impact may; through impact they tell it to a few
/// cm/s.
pub const HUB_VELOCITY_PRIOR_SD_M_S: f64 = 1.0;

/// Most refits of an estimated hub ([`EstimatorInput::hub_prior`]): `5` (the first
/// step takes a hub drifting at 1 m/s most of the way).
const HUB_PASSES: usize = 5;

/// The step in the drift taken off the grip's points by which the circle's centre is
/// differenced, m/s: `0.01`.
const CIRCLE_DRIFT_STEP_M_S: f64 = 0.01;

/// A hub step within this many of its standard errors, in every coordinate, ends the refits:
/// `0.2`.
const HUB_STEP_SETTLED: f64 = 0.2;

/// Default [`PendulumEstimator::max_hub_acceleration_m_s2`]: `9.81` m/s², one `g` (see the
/// module documentation, "A moving hub").
pub const DEFAULT_MAX_HUB_ACCELERATION_M_S2: f64 = 9.81;

/// Relative slack on the window's ends, so that `0.03 / 0.001` frames count 30 (as the fit's).
const WINDOW_SLACK: f64 = 1e-9;

/// The constant-couple pendulum fitted to the frames around impact, as an
/// [`ImpactEstimator`]: the default of [`super::analyze`] when the recording has a hub.
///
/// # Example
/// ```
/// use nearimpact_solver::recorded::PendulumEstimator;
/// let e = PendulumEstimator::default();
/// assert_eq!(e.window_s, 0.045);
/// assert!(PendulumEstimator { window_s: 0.5, ..e }.check().is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PendulumEstimator {
    /// How far from the impact frame the fit reaches on each side the recording has, s, in
    /// `(0, MAX_PENDULUM_WINDOW_S]` (default: [`DEFAULT_ESTIMATOR_WINDOW_S`] = `0.045`).
    pub window_s: f64,
    /// The largest acceleration of the hub over the window the fit accepts, m/s² (default:
    /// [`DEFAULT_MAX_HUB_ACCELERATION_M_S2`]); see the module documentation.
    pub max_hub_acceleration_m_s2: f64,
    /// How the couples may vary over the window (default: [`CoupleModel::Linear`]).
    pub couples: CoupleModel,
}

impl Default for PendulumEstimator {
    fn default() -> Self {
        PendulumEstimator {
            window_s: DEFAULT_ESTIMATOR_WINDOW_S,
            max_hub_acceleration_m_s2: DEFAULT_MAX_HUB_ACCELERATION_M_S2,
            couples: CoupleModel::Linear,
        }
    }
}

/// How the hub moves over the pendulum's window: a least-squares quadratic in time through
/// each of its in-plane coordinates, at the impact frame. Model-free.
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
    /// One standard error of each acceleration component, m/s², from the residuals.
    pub acceleration_se_m_s2: f64,
    /// The hub's position at the impact frame on its fitted track, m, about the analysis's
    /// origin (the hub at impact, from a shorter, higher-degree fit): its track is this plus
    /// `v τ + ½ a τ²`.
    pub position_m: [f64; 2],
    /// The covariance of `(x, ẋ, ẍ, y, ẏ, ÿ)` at the impact frame (m², m²/s, …): a marker's
    /// from the residuals of its quadratics, the two coordinates independent; an estimated
    /// hub's from the pendulum fit that refined it.
    pub covariance: [[f64; 6]; 6],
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
            position_m: [0.0; 2],
            covariance: [[0.0; 6]; 6],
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
    /// The factor applied to the fit's standard errors for a misfit that runs through the
    /// window (1 where the residuals look independent): `√((1 + ρ)/(1 − ρ))` for a residual
    /// autocorrelation `ρ` beyond [`MISFIT_AUTOCORRELATION_Z`] of its spread.
    pub misfit_factor: f64,
}

/// The factor on a fit's standard errors for its residuals' autocorrelation: where the
/// residuals of consecutive frames are correlated beyond chance, the model leaves a smooth
/// misfit, and the errors of values read off the fitted motion grow as those of the mean of
/// an autoregressive series do, by `√((1 + ρ)/(1 − ρ))`.
pub fn misfit_factor(fit: &PendulumFit) -> f64 {
    let rho = fit.residual_autocorrelation;
    let spread = 1.0 / (4.0 * fit.frames_used as f64).sqrt();
    if rho.is_finite() && rho > MISFIT_AUTOCORRELATION_Z * spread {
        let r = rho.min(MAX_AUTOCORRELATION);
        ((1.0 + r) / (1.0 - r)).sqrt()
    } else {
        1.0
    }
}

/// `fit` with every standard error multiplied by `factor` (the covariance by its square).
fn inflated(mut fit: PendulumFit, factor: f64) -> PendulumFit {
    if factor == 1.0 {
        return fit;
    }
    let u = &mut fit.uncertainty;
    for v in [
        &mut u.force_n,
        &mut u.moment_of_force_n_m,
        &mut u.k_alpha_n_m,
        &mut u.club_torque_n_m,
        &mut u.club_couple_n_m,
        &mut u.theta_ddot_rad_s2,
        &mut u.phi_ddot_rad_s2,
        &mut u.club_speed_m_s,
        &mut u.radius_of_curvature_m,
    ] {
        *v *= factor;
    }
    for v in [&mut u.k_theta_n_m, &mut u.arm_inertia_kg_m2]
        .into_iter()
        .flatten()
    {
        *v *= factor;
    }
    for row in fit.kinematics_covariance.iter_mut() {
        for v in row.iter_mut() {
            *v *= factor * factor;
        }
    }
    fit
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
    // A quadratic through each coordinate; the noise from the residuals of the two together.
    let design = PolyDesign::new(&offsets, 2)?;
    let mut d = [[0.0; 3]; 2];
    let mut residual_m2 = 0.0;
    for (k, dk) in d.iter_mut().enumerate() {
        let y: Vec<f64> = hub[first..=last].iter().map(|p| p[k]).collect();
        let (c, r) = design.fit(&y);
        *dk = design.derivatives_at_origin(&c);
        residual_m2 += r.norm_squared();
    }
    let variance_m2 = residual_m2 / (2 * (frames - design.terms())) as f64;
    let unit = design.derivative_covariance();
    let velocity_m_s = [d[0][1], d[1][1]];
    Some(HubMotion {
        first_frame: first,
        last_frame: last,
        velocity_m_s,
        speed_m_s: velocity_m_s[0].hypot(velocity_m_s[1]),
        velocity_se_m_s: (variance_m2 * unit[1][1]).sqrt(),
        acceleration_m_s2: [d[0][2], d[1][2]],
        acceleration_se_m_s2: (variance_m2 * unit[2][2]).sqrt(),
        position_m: [d[0][0], d[1][0]],
        covariance: std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                if i / 3 == j / 3 {
                    variance_m2 * unit[i % 3][j % 3]
                } else {
                    0.0
                }
            })
        }),
    })
}

impl PendulumEstimator {
    /// Checks the window and the hub-acceleration limit.
    ///
    /// # Errors
    /// [`RecordingError::InvalidOption`] naming `pendulum.window_s` when it is not in
    /// `(0, MAX_PENDULUM_WINDOW_S]`, or `pendulum.max_hub_acceleration_m_s2` when it is
    /// negative or not a number (infinity accepts any hub).
    pub fn check(&self) -> Result<(), RecordingError> {
        if !(self.window_s > 0.0 && self.window_s <= MAX_PENDULUM_WINDOW_S) {
            return Err(RecordingError::InvalidOption {
                parameter: Parameter::PendulumWindow,
                value: self.window_s,
                reason: format!("must be greater than 0 and at most {MAX_PENDULUM_WINDOW_S} s"),
            });
        }
        if self.max_hub_acceleration_m_s2.is_nan() || self.max_hub_acceleration_m_s2 < 0.0 {
            return Err(RecordingError::InvalidOption {
                parameter: Parameter::PendulumMaxHubAcceleration,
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
    /// * [`RecordingError::MarkerMissing`] on the hub without a hub (the model's
    ///   coordinates need one);
    /// * [`RecordingError::Degenerate`] on the hub when the hub's acceleration over
    ///   the window exceeds [`Self::max_hub_acceleration_m_s2`] by more than two standard
    ///   errors;
    /// * [`RecordingError::Solver`] with [`crate::fit_pendulum`]'s error: too few frames in
    ///   the window (`window_s`), too many ([`crate::SolverError::LimitExceeded`]), measured
    ///   lengths that make no model (e.g. a club shorter than `⟨R2⟩`), or a fit that does not
    ///   converge (`motion`: the recording is not a motion the model describes).
    pub fn fit(&self, input: &EstimatorInput<'_>) -> Result<PendulumEstimate, RecordingError> {
        self.check()?;
        if input.hub_m.is_none() {
            return Err(RecordingError::MarkerMissing {
                parameter: Parameter::HubPosition,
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
                parameter: Parameter::HubPosition,
                reason: format!(
                    "the hub accelerates at {a:.2} ± {:.2} m/s² over the {} ms around impact, \
                     more than the {} m/s² the pendulum fit accepts (it leaves out the field \
                     this puts on the arms and club about the hub)",
                    hub.acceleration_se_m_s2,
                    self.window_s * 1e3,
                    self.max_hub_acceleration_m_s2
                ),
            });
        }
        let mut hub = hub;
        let mut fit = self.fit_about(input, &hub)?;
        if let Some(prior) = input.hub_prior {
            // The hub refined from the motion under its prior: each pass moves the track to
            // where the residuals and the prior together put it, until a move is well within
            // its own error or a refit fails (the last fit then stands).
            let offset = input.impact_offset_s;
            let mut posterior = None;
            for pass in 0..=HUB_PASSES {
                let Some(evidence) = fit.track_evidence else {
                    break;
                };
                let Some((step, covariance)) =
                    hub_posterior(&hub, &evidence, &prior, input, self.window_s)
                else {
                    break;
                };
                posterior = Some(covariance);
                let settled =
                    (0..4).all(|i| step[i].abs() <= HUB_STEP_SETTLED * covariance[(i, i)].sqrt());
                if settled || pass == HUB_PASSES {
                    break;
                }
                // The move, of the track's position and velocity at impact, at its frame.
                let mut moved = hub;
                for k in 0..2 {
                    moved.velocity_m_s[k] += step[2 * k + 1];
                    moved.position_m[k] += step[2 * k] - step[2 * k + 1] * offset;
                }
                match self.fit_about(input, &moved) {
                    Ok(refit) => (hub, fit) = (moved, refit),
                    Err(_) => break,
                }
            }
            // The track's covariance at its frame, in the six's order.
            if let Some(c) = posterior {
                let six = Matrix6::from_fn(|i, j| match (FOUR_OF_SIX[i], FOUR_OF_SIX[j]) {
                    (Some(a), Some(b)) => c[(a, b)],
                    _ => 0.0,
                });
                let back = track_shift(-offset);
                let at_frame = back * six * back.transpose();
                hub.covariance = std::array::from_fn(|i| std::array::from_fn(|j| at_frame[(i, j)]));
            }
            hub.speed_m_s = hub.velocity_m_s[0].hypot(hub.velocity_m_s[1]);
            hub.velocity_se_m_s = (0.5 * (hub.covariance[1][1] + hub.covariance[4][4])).sqrt();
        }
        let factor = misfit_factor(&fit);
        let fit = inflated(fit, factor);
        Ok(PendulumEstimate {
            estimate: estimate_of(&fit, &hub, input),
            fit,
            hub,
            misfit_factor: factor,
        })
    }

    /// The pendulum fitted to the motion about the hub's track: each point less
    /// `p + v τ + ½ a τ²` from the impact frame.
    fn fit_about(
        &self,
        input: &EstimatorInput<'_>,
        hub: &HubMotion,
    ) -> Result<PendulumFit, RecordingError> {
        let n = input
            .t_s
            .len()
            .min(input.grip_m.len())
            .min(input.head_m.len());
        let t0 = input.t_s.get(input.impact_index).copied().unwrap_or(0.0);
        let (p0, v, a) = (hub.position_m, hub.velocity_m_s, hub.acceleration_m_s2);
        let about_hub = |points: &[[f64; 2]]| -> Vec<[f64; 2]> {
            points[..n]
                .iter()
                .zip(input.t_s)
                .map(|(p, t)| {
                    let tau = t - t0;
                    let track = |k: usize| p0[k] + v[k] * tau + 0.5 * a[k] * tau * tau;
                    [p[0] - track(0), p[1] - track(1)]
                })
                .collect()
        };
        let grip = about_hub(input.grip_m);
        let head = about_hub(input.head_m);
        let motion = InPlaneMotion {
            t_s: &input.t_s[..n],
            grip_m: &grip,
            head_m: &head,
        };
        Ok(fit_pendulum(
            input.model,
            &motion,
            input.impact_index,
            &PendulumOptions {
                window_s: self.window_s,
                couples: self.couples,
                impact_offset_s: input.impact_offset_s,
            },
        )?)
    }
}

/// Where in `(x, ẋ, y, ẏ)` each of `(x, ẋ, ẍ, y, ẏ, ÿ)` is.
const FOUR_OF_SIX: [Option<usize>; 6] = [Some(0), Some(1), None, Some(2), Some(3), None];

/// The move of an estimated hub's track, `(x, ẋ, y, ẏ)` at impact, to where the fit's
/// residuals and the prior together put it (the least-squares combination of the two, the
/// residuals weighed by their noise), and the covariance of the track there; `None` where
/// the two together do not determine it, or the grip's circle about the track cannot be
/// fitted.
fn hub_posterior(
    hub: &HubMotion,
    evidence: &TrackEvidence,
    prior: &HubPrior,
    input: &EstimatorInput<'_>,
    window_s: f64,
) -> Option<(Vector4<f64>, Matrix4<f64>)> {
    // The grip's circle over the window's frames before impact, about a track's drift: the
    // hub's position at the impact frame, with its covariance.
    let (first, _) = window(input.t_s, input.impact_index, window_s);
    let last = input.impact_index;
    let times = input.t_s.get(first..=last)?;
    let grip = input.grip_m.get(first..=last)?;
    let t0 = times[times.len() - 1];
    let circle_about = |v: [f64; 2]| {
        let points: Vec<[f64; 2]> = times
            .iter()
            .zip(grip)
            .map(|(t, g)| [0, 1].map(|k| g[k] - v[k] * (t - t0)))
            .collect();
        fit_circle(&points)
    };
    let v = hub.velocity_m_s;
    let circle = circle_about(v)?;
    // How the circle's centre moves with the drift taken off, per m/s of each coordinate.
    let mut centre_rate = Matrix2::zeros();
    for k in 0..2 {
        let mut moved = v;
        moved[k] += CIRCLE_DRIFT_STEP_M_S;
        let other = circle_about(moved)?;
        for i in 0..2 {
            centre_rate[(i, k)] = (other.centre_m[i] - circle.centre_m[i]) / CIRCLE_DRIFT_STEP_M_S;
        }
    }
    let c = circle.centre_covariance_m2;
    let position_precision = Matrix2::new(c[0][0], c[0][1], c[1][0], c[1][1]).try_inverse()?;
    // The prior's residuals, the track's position less the circle's centre (the same at the
    // frame and at impact, the two moving alike) and its velocity, and how they move with
    // the track's (x, ẋ, y, ẏ).
    let miss = Vector2::new(
        hub.position_m[0] - circle.centre_m[0],
        hub.position_m[1] - circle.centre_m[1],
    );
    let mut along = SMatrix::<f64, 2, 4>::zeros();
    for i in 0..2 {
        along[(i, 2 * i)] = 1.0;
        for k in 0..2 {
            along[(i, 2 * k + 1)] = -centre_rate[(i, k)];
        }
    }
    let velocity_precision = prior.velocity_sd_m_s.powi(-2);
    let precision = along.transpose() * position_precision * along
        + Matrix4::from_diagonal(&Vector4::new(0.0, 1.0, 0.0, 1.0)) * velocity_precision;
    let pull = along.transpose() * position_precision * miss
        + Vector4::new(0.0, v[0], 0.0, v[1]) * velocity_precision;
    let normal = Matrix4::from_fn(|i, j| evidence.normal[i][j]) / evidence.variance_m2;
    let gradient = Vector4::from_column_slice(&evidence.gradient) / evidence.variance_m2;
    let total = normal + precision;
    let covariance = total.try_inverse()?;
    let step = -(covariance * (gradient + pull));
    let finite = step.iter().chain(covariance.iter()).all(|x| x.is_finite());
    finite.then_some((step, covariance))
}

/// `(x, ẋ, ẍ, y, ẏ, ÿ)` of a track `tau_s` later, from those now: each coordinate's
/// position gains `ẋ τ + ½ ẍ τ²`, its velocity `ẍ τ`.
fn track_shift(tau_s: f64) -> Matrix6<f64> {
    Matrix6::from_fn(|i, j| match (i / 3 == j / 3, j as i64 - i as i64) {
        (true, 0) => 1.0,
        (true, 1) => tau_s,
        (true, 2) => 0.5 * tau_s * tau_s,
        _ => 0.0,
    })
}

/// The fit's kinematics at impact and their covariance (already in [`COVARIANCE_ORDER`]),
/// back in the analysis's axes: the hub's position, velocity and acceleration at impact (on
/// its track, `impact_offset_s` after the frame it was measured at) added to the grip's.
/// The track's error moves the grip's kinematics with it and, through the points the fit
/// saw about it, the fit's (by the fit's translation response): both together enter the
/// covariance, with the track's own covariance.
fn estimate_of(fit: &PendulumFit, hub: &HubMotion, input: &EstimatorInput<'_>) -> ClubEstimate {
    let shift = track_shift(input.impact_offset_s);
    let (p, v, a) = (hub.position_m, hub.velocity_m_s, hub.acceleration_m_s2);
    let at_impact = shift * Vector6::new(p[0], v[0], a[0], p[1], v[1], a[1]);
    let track = shift * Matrix6::from_fn(|i, j| hub.covariance[i][j]) * shift.transpose();
    // How the kinematics move per unit error of the track's six: the grip's six (the first
    // six of the order, in the track's) with it, less the fit's response to the points
    // moved the other way.
    let response = SMatrix::<f64, 9, 6>::from_fn(|i, c| {
        f64::from(u8::from(i == c)) - fit.translation_response[i][c]
    });
    let added = response * track * response.transpose();
    let covariance: [[f64; 9]; 9] = std::array::from_fn(|i| {
        std::array::from_fn(|j| fit.kinematics_covariance[i][j] + added[(i, j)])
    });
    let moved = [at_impact[0], at_impact[3]];
    let v = [at_impact[1], at_impact[4]];
    let a = [at_impact[2], at_impact[5]];
    ClubEstimate {
        kinematics: ClubKinematics {
            grip_m: [fit.grip_m[0] + moved[0], fit.grip_m[1] + moved[1]],
            grip_velocity_m_s: [
                fit.grip_velocity_m_s[0] + v[0],
                fit.grip_velocity_m_s[1] + v[1],
            ],
            grip_acceleration_m_s2: [
                fit.grip_acceleration_m_s2[0] + a[0],
                fit.grip_acceleration_m_s2[1] + a[1],
            ],
            phi_rad: fit.phi_rad,
            phi_dot_rad_s: fit.phi_dot_rad_s,
            phi_ddot_rad_s2: fit.phi_ddot_rad_s2,
            club_length_m: fit.club_length_m,
        },
        covariance,
        first_frame: input.impact_index - fit.frames_before,
        last_frame: input.impact_index + fit.frames_after,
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Model;

    /// Thirty-one frames 1 ms apart ending at impact, the hub on `track(τ)`.
    fn input_with<'a>(
        t_s: &'a [f64],
        points: &'a [[f64; 2]],
        hub: &'a [[f64; 2]],
        model: &'a Model,
    ) -> EstimatorInput<'a> {
        EstimatorInput {
            t_s,
            dt_s: 1e-3,
            grip_m: points,
            head_m: points,
            hub_m: Some(hub),
            impact_index: t_s.len() - 1,
            impact_offset_s: 0.0,
            hub_prior: None,
            model,
        }
    }

    #[test]
    fn the_hubs_motion_is_read_off_a_quadratic_track_exactly() {
        let t: Vec<f64> = (0..=30).map(|i| -0.03 + 1e-3 * i as f64).collect();
        let (v, a) = ([0.4, -1.2], [3.0, 7.0]);
        let hub: Vec<[f64; 2]> = t
            .iter()
            .map(|&t| [0, 1].map(|k| v[k] * t + 0.5 * a[k] * t * t))
            .collect();
        let points = vec![[1.0, 0.0]; t.len()];
        let model = Model::paper();
        let m = hub_motion(&input_with(&t, &points, &hub, &model), 0.03).unwrap();
        assert_eq!((m.first_frame, m.last_frame), (0, 30));
        for k in 0..2 {
            assert!((m.velocity_m_s[k] - v[k]).abs() < 1e-9, "{m:?}");
            assert!((m.acceleration_m_s2[k] - a[k]).abs() < 1e-6, "{m:?}");
        }
        assert!((m.speed_m_s - v[0].hypot(v[1])).abs() < 1e-9);
        assert!(m.velocity_se_m_s < 1e-9 && m.acceleration_se_m_s2 < 1e-6);
        // A shorter window: only the frames within it.
        let short = hub_motion(&input_with(&t, &points, &hub, &model), 0.01).unwrap();
        assert_eq!((short.first_frame, short.last_frame), (20, 30));
        // Four frames are too few for a quadratic and its noise; no hub, no motion.
        assert!(hub_motion(&input_with(&t, &points, &hub, &model), 0.003).is_none());
        let none = EstimatorInput {
            hub_m: None,
            ..input_with(&t, &points, &hub, &model)
        };
        assert!(hub_motion(&none, 0.03).is_none());
    }

    #[test]
    fn the_options_are_checked() {
        let ok = PendulumEstimator::default();
        assert!(ok.check().is_ok());
        let no_limit = PendulumEstimator {
            max_hub_acceleration_m_s2: f64::INFINITY,
            ..ok
        };
        assert!(no_limit.check().is_ok());
        for (bad, field) in [
            (
                PendulumEstimator {
                    window_s: f64::NAN,
                    ..ok
                },
                Parameter::PendulumWindow,
            ),
            (
                PendulumEstimator {
                    window_s: 0.2,
                    ..ok
                },
                Parameter::PendulumWindow,
            ),
            (
                PendulumEstimator {
                    max_hub_acceleration_m_s2: -1.0,
                    ..ok
                },
                Parameter::PendulumMaxHubAcceleration,
            ),
        ] {
            assert_eq!(bad.check().unwrap_err().parameter(), field);
        }
    }
}
