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
    fit_pendulum, CoupleModel, InPlaneMotion, PendulumFit, PendulumOptions, MAX_PENDULUM_WINDOW_S,
};

use super::club::ClubKinematics;
use super::error::RecordingError;
#[cfg(doc)]
use super::estimate::COVARIANCE_ORDER;
use super::estimate::{Basis, ClubEstimate, EstimatorInput, ImpactEstimator};
use super::poly::PolyDesign;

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
    /// The covariance of the position, velocity and acceleration of either coordinate at the
    /// impact frame, from the residuals (m², m²/s, …; the two coordinates independent).
    pub covariance: [[f64; 3]; 3],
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
            covariance: [[0.0; 3]; 3],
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
        covariance: unit.map(|row| row.map(|u| variance_m2 * u)),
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
        // The motion about the hub: each point less the hub's fitted track, p + v τ + ½ a τ²
        // from the impact frame.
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
        let fit = fit_pendulum(
            input.model,
            &motion,
            input.impact_index,
            &PendulumOptions {
                window_s: self.window_s,
                couples: self.couples,
                impact_offset_s: input.impact_offset_s,
            },
        )?;
        let factor = misfit_factor(&fit);
        let fit = inflated(fit, factor);
        Ok(PendulumEstimate {
            estimate: estimate_of(&fit, &hub, input),
            fit,
            hub,
            misfit_factor: factor,
        })
    }
}

/// The fit's kinematics at impact and their covariance (already in [`COVARIANCE_ORDER`]),
/// back in the analysis's axes: the hub's position, velocity and acceleration at impact (on
/// its track, `impact_offset_s` after the frame it was measured at) added to the grip's.
/// The track's error moves the grip's kinematics with it and, through the points the fit
/// saw about it, the fit's (by the fit's translation response): both, together, enter the
/// covariance, with the track's own covariance, for each coordinate.
fn estimate_of(fit: &PendulumFit, hub: &HubMotion, input: &EstimatorInput<'_>) -> ClubEstimate {
    let tau = input.impact_offset_s;
    let (p0, a) = (hub.position_m, hub.acceleration_m_s2);
    let v = [0, 1].map(|k| hub.velocity_m_s[k] + a[k] * tau);
    let moved = [0, 1].map(|k| p0[k] + (hub.velocity_m_s[k] + 0.5 * a[k] * tau) * tau);
    // The track's (position, velocity, acceleration) at impact from those at the frame.
    let shift = [
        [1.0, tau, 0.5 * tau * tau],
        [0.0, 1.0, tau],
        [0.0, 0.0, 1.0],
    ];
    let track = product(&product(&shift, &hub.covariance), &transpose(&shift));
    let mut covariance = fit.kinematics_covariance;
    for axis in 0..2 {
        // How the kinematics move per unit error of the track's three along this axis: the
        // grip's three of the axis (the first to third, or fourth to sixth, of the order)
        // with it, less the fit's response to the points moved the other way.
        let response: [[f64; 3]; 9] = std::array::from_fn(|i| {
            std::array::from_fn(|k| {
                let with = f64::from(u8::from(i == 3 * axis + k));
                with - fit.translation_response[i][3 * axis + k]
            })
        });
        for (i, row) in covariance.iter_mut().enumerate() {
            for (j, c) in row.iter_mut().enumerate() {
                *c += (0..3)
                    .flat_map(|k| (0..3).map(move |l| (k, l)))
                    .map(|(k, l)| response[i][k] * track[k][l] * response[j][l])
                    .sum::<f64>();
            }
        }
    }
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

/// `a b` of two 3 × 3 matrices.
fn product(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
}

fn transpose(a: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    std::array::from_fn(|i| std::array::from_fn(|j| a[j][i]))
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
