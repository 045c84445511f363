//! The values at impact from a recording, by fitting the constant-couple double pendulum of
//! model.md §3 to the last tens of milliseconds of the grip and head positions (§8's
//! quantities, read off the fitted motion instead of differentiated from the data).
//!
//! A recording of a golf swing is cut at ball contact, so the impact frame lies at the end of
//! the usable data, where finite differences and filters are at their worst (one-sided second
//! differences at the last frame of the model's own motion at 1000 Hz miss `Kα` by 9 %, a
//! quartic over the last 20 ms by 0.5 %, and with 0.2 mm of marker noise by 6–15 %). The
//! model's own idea does better: near impact the hub is (nearly) fixed and the couples `Kθ`
//! and `Kα` are (nearly) constant, so a handful of numbers — the state at impact `(θ, φ, θ̇,
//! φ̇)`, the two couples and the arm's inertia — determine the whole motion of the window.
//! [`fit_pendulum`] finds them by nonlinear least squares on every frame's grip and head
//! positions at once, and reads everything at impact (accelerations, force, moment of force,
//! couples, path curvature) off the fitted motion in closed form (§2–4).
//!
//! ## Method
//!
//! * **Frames**: those within [`PendulumOptions::window_s`] of the impact frame, on either
//!   side ("through impact") or before it only ("cut at impact": the caller passes no frame
//!   after a contact). Times may be unevenly spaced: the integration steps to each frame's
//!   own time.
//! * **Lengths**: `R1` = mean `|G|` (the hub is the origin) and `R2` = mean `|H − G|` over the
//!   window, overriding the model's; `M2`, `⟨R2⟩`, `I2,cm` and `Is` are the model's, and `I1`
//!   is the start of its fit (below).
//! * **Unknowns** (seven): `θ, φ, θ̇, φ̇` at the impact frame; `Kα`; the hub's drive
//!   `g = (Kθ − Kα)/A`; and `β = A_model / A`. The equations of motion of §3 (with the `Is`
//!   extension) are written with `θ`'s divided by `A`, so that `1/A` appears linearly and
//!   `A → ∞` is a regular point rather than a boundary the fit could run away to.
//! * **Motion**: integrated from the impact frame backwards and forwards under the constant
//!   couples with the classical fourth-order Runge–Kutta method, a few fixed steps per frame
//!   interval (each at most [`STEP_ANGLE_RAD`] of turn at the initial guess's angular
//!   speeds), together with the variational equations, which give the exact Jacobian of the
//!   positions with respect to the unknowns. It is hand-written rather than `ode_solvers`'
//!   because those integrators output only on a uniform grid (the continuous output of 0.6 is
//!   not wired to them), and a recording's frame times need not be; a fixed step also keeps
//!   the residuals a smooth function of the unknowns, which adaptive step control does not.
//! * **Fit**: Levenberg–Marquardt (hand-written on the normal equations, see `minimize` for
//!   the measurement that chose it over the `levenberg-marquardt` crate) on the residuals `G_model(tᵢ) − Gᵢ` and `H_model(tᵢ) − Hᵢ` and the prior's
//!   below, from a start read off the data: angles unwrapped frame to frame, a quadratic in
//!   time fitted to each, and the couples that produce that motion (§3, "Solved for the
//!   couples"). At most [`MAX_EVALUATIONS`] evaluations of the residuals in all.
//!
//! ## The arm's inertia `A = I1 + M2 R1²`
//!
//! `A` appears only in `θ`'s equation of motion, and a recording of the club fixes `θ̈` at
//! impact: it tells `A` apart from the hub's drive only through the way the coupling terms
//! `C cos α φ̈ + C sin α φ̇²` change over the window. The paper's `I1` is "a stab in the dark"
//! (model.md), so taking `A` from the model is not safe: a recording of arms with
//! `I1` = 0.71 kg m² fitted with the printed 0.213 kg m² and `A` held at the model's misses
//! `Mα` by up to 24 % and `|F|` by up to 6 % (30 ms windows, noise-free, `ξ` from 0.8 to
//! 1.3). Fitting `A` freely is unbiased but, where the coupling terms hardly change (near
//! `y = 0`, where `θ̈ = 0`), leaves it undetermined and the club's standard errors tens to
//! hundreds of times larger.
//!
//! So `A` is fitted under a weak prior, `β = A_model / A = 1 ±` [`ARM_INERTIA_PRIOR`] (one
//! standard deviation: `I1` between about 0.07 and 0.65 kg m² for the paper's arms), entered
//! as one more residual `σ (β − 1) / 0.5` weighed against the markers' noise `σ`. The noise
//! is not known before the fit, hence up to three passes: the first holds `A` at the model's
//! and reads `σ` off its residuals; each later pass frees `A` under the prior weighed with
//! the previous pass's `σ` (the first estimate includes any misfit of the model's `A`, the
//! second does not), until the weight changes by less than 20 %. A noise-free recording
//! thus gets a negligible prior and the exact values whatever the model's `I1`; a noisy one
//! gets the data's `A` where they determine it and the model's where they do not.
//! `Kθ = Kα + g A` and `I1` are reported where the fitted `A` is positive (and `I1` where it
//! exceeds `M2 R1²`), with their standard errors; both rest on the prior where the data are
//! silent, so read them as model-based.
//!
//! ## Uncertainty
//!
//! The noise is read off the residuals, one variance for the grip marker and one for the
//! head, each `Σ r² / (dof)` with the degrees of freedom shared between them; the unknowns'
//! covariance is the least-squares sandwich `(JᵀJ)⁻¹ JᵀWJ (JᵀJ)⁻¹` (which is `σ² (JᵀJ)⁻¹`
//! when the two markers are equally noisy), the prior's row counted as one more measurement,
//! propagated to each output by the delta method (gradients by central differences of the
//! closed-form values at impact). This assumes the marker errors independent from frame to
//! frame: pass positions that have not been smoothed. On repeated noisy recordings of one
//! swing the true values lie within two standard errors in 96 to 100 % of them (the accuracy
//! study, `docs/recorded-accuracy.md`, 200 recordings a row; the tests check at least 80 %).
//!
//! Everything here is model-based: the values are those of the pendulum that best matches the
//! recording's positions, exact for a motion the model describes and biased where the
//! couples change within the window or the hub moves (the recorded-motion pipeline's
//! [`crate::recorded::PendulumEstimator`] fits the motion about a recorded hub's track).
//! Gravity is not in the model: a caller
//! with gravity subtracts `M2 g` from the force itself.
//!
//! ```
//! use nearimpact_solver::{fit_pendulum, simulate, InPlaneMotion, Model, PendulumOptions,
//!                         SimOptions, Swing, SwingParams};
//! let model = Model::paper();
//! let swing = Swing::new(SwingParams::default())?;
//! // The 30 ms before impact at 1000 Hz, cut at impact.
//! let opts = SimOptions { t_start_s: -0.03, t_end_s: 0.0, sample_interval_s: 0.001,
//!                         ..SimOptions::default() };
//! let sim = simulate(&model, &swing, &opts)?;
//! let t: Vec<f64> = sim.samples.iter().map(|s| s.t_s).collect();
//! let grip: Vec<[f64; 2]> = sim.samples.iter().map(|s| [s.hands_x_m, s.hands_y_m]).collect();
//! let head: Vec<[f64; 2]> = sim.samples.iter().map(|s| [s.head_x_m, s.head_y_m]).collect();
//! let motion = InPlaneMotion { t_s: &t, grip_m: &grip, head_m: &head };
//! let fit = fit_pendulum(&model, &motion, t.len() - 1, &PendulumOptions::default())?;
//! assert!((fit.k_alpha_n_m / sim.impact.k_alpha_n_m - 1.0).abs() < 1e-4);
//! # Ok::<(), nearimpact_solver::SolverError>(())
//! ```

mod frames;
mod minimiser;
mod model;
mod uncertainty;

use crate::error::{Result, SolverError};
use crate::model::Model;
use frames::{initial_guess, measured_model, Frames, Start};
use minimiser::{minimize, minimize_from};
use model::{kinematics_rate, ImpactValues, Problem};
use uncertainty::{autocorrelation, track_evidence, uncertainty, ArmLength, Noise, Sensitivity};

/// Default [`PendulumOptions::window_s`]: `0.03` s on each side of impact that the recording
/// has (30 frames at 1000 Hz cut at impact), chosen by the accuracy study
/// (`docs/recorded-accuracy.md`, "The estimators' windows").
pub const DEFAULT_PENDULUM_WINDOW_S: f64 = 0.03;
/// Largest accepted [`PendulumOptions::window_s`]: `0.1` s. Farther from impact the couples
/// of a real swing are not constant, and the model does not describe the motion.
pub const MAX_PENDULUM_WINDOW_S: f64 = 0.1;
/// Fewest frames the fit accepts: `5`, twenty residuals for seven unknowns and two lengths.
pub const MIN_PENDULUM_FRAMES: usize = 5;
/// Most frames one fit may use: `1000` (the largest window, ±0.1 s, holds 801 at 4000 Hz).
pub const MAX_PENDULUM_FRAMES: usize = 1000;
/// Most passes of the minimiser: `3` (see [`fit_pendulum`]).
const PASSES: usize = 3;
/// Relative change of the prior's weight below which another pass is not worth it: `0.2`
/// (it moves the values by a small fraction of their standard errors).
const REWEIGH: f64 = 0.2;
/// Most evaluations of the residuals one fit may make, its passes together: `240`, a third
/// of them for each pass. A clean fit takes fewer than 20.
pub const MAX_EVALUATIONS: usize = 240;
/// Relative tolerance of the minimiser on the sum of squares, the unknowns and the
/// gradient: `1e-9`.
const TOLERANCE: f64 = 1e-9;
/// The same for the first pass, which only gives the noise and a start: `1e-5`.
const PINNED_TOLERANCE: f64 = 1e-5;
/// One standard deviation of the prior on `β = A_model / A`: `0.5` (see the module
/// documentation, "The arm's inertia").
pub const ARM_INERTIA_PRIOR: f64 = 0.5;
/// The prior's weight in the first pass, m per unit of `β`, which holds `A` at the model's:
/// a metre of residual for a change of `β` of 1.
const PINNED_PRIOR_M: f64 = 1.0;
/// The least marker noise the prior is weighed against, m: `1e-9`, so that a noise-free
/// recording still gets a (negligible) prior, and an unknown it does not determine (`β` of a
/// club at rest) is still determined.
const NOISE_FLOOR_M: f64 = 1e-9;
/// Largest turn of either arm in one integration step at the initial guess's angular
/// speeds, rad: `0.1`, one step per frame at 1000 Hz up to 100 rad/s. The fourth-order error
/// it leaves is below 1e-7 of the values at impact over a 30 ms window: noise-free at 500 Hz
/// (`solver/tests/recorded.rs`), where this takes one step per frame, `F`, `Mα`, `Kα` come
/// within 9e-8 against 6e-9 with `0.05`'s two, a thousandth of what 0.1 mm of marker noise
/// costs; the accuracy study's tables do not change. `0.05` took two steps per frame for the
/// benchmark's swing (65 rad/s at 1000 Hz), and its fit 363 µs against 265–298 µs.
pub const STEP_ANGLE_RAD: f64 = 0.1;
/// The minimiser's first damping, relative to the normal matrix's diagonal: `1e-6`, nearly
/// Gauss–Newton, since the start read off the data is close.
const INITIAL_DAMPING: f64 = 1e-6;
/// The damping beyond which the minimiser gives up finding a step that lowers the misfit:
/// `1e16` times the normal matrix's diagonal.
const MAX_DAMPING: f64 = 1e16;
/// The residual, m, of every coordinate where the trial motion is not finite: far larger
/// than any recording's, and its squares sum to a finite number.
const BLOWN_UP_M: f64 = 1e100;
/// Most integration steps per frame interval: `64`.
const MAX_SUBSTEPS: usize = 64;
/// Most integration steps over the whole window, unless it has more frame intervals: `2000`
/// (a 30 ms window at 1000 Hz takes 30).
const MAX_STEPS: usize = 2000;
/// Relative slack on the window's ends, so that `0.03 / 0.001` frames count 30.
const WINDOW_SLACK: f64 = 1e-9;

/// The order of the variables in [`PendulumFit::kinematics_covariance`]:
/// `[Gx, Ġx, G̈x, Gy, Ġy, G̈y, φ, φ̇, φ̈]`.
pub const PENDULUM_KINEMATICS_ORDER: [&str; 9] = [
    "grip_x_m",
    "grip_vx_m_s",
    "grip_ax_m_s2",
    "grip_y_m",
    "grip_vy_m_s",
    "grip_ay_m_s2",
    "phi_rad",
    "phi_dot_rad_s",
    "phi_ddot_rad_s2",
];
/// Options of [`fit_pendulum`].
///
/// # Example
/// ```
/// use nearimpact_solver::PendulumOptions;
/// assert_eq!(PendulumOptions::default().window_s, 0.03);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PendulumOptions {
    /// How far from the impact frame the fit reaches on each side, s, in
    /// `(0, MAX_PENDULUM_WINDOW_S]` (default: [`DEFAULT_PENDULUM_WINDOW_S`] = `0.03`).
    pub window_s: f64,
    /// The couples over the window (default: [`CoupleModel::Constant`], the paper's model;
    /// the recorded-motion estimator takes [`CoupleModel::Linear`]).
    pub couples: CoupleModel,
    /// Where the impact lies after the impact frame, s, at least 0 and less than the interval
    /// to the next frame (default: `0`, at the frame): the values at impact are the fitted
    /// motion's there, and their errors too (a ball contact between two frames; the window
    /// is still counted from the frame).
    pub impact_offset_s: f64,
}

impl Default for PendulumOptions {
    fn default() -> Self {
        PendulumOptions {
            window_s: DEFAULT_PENDULUM_WINDOW_S,
            couples: CoupleModel::Constant,
            impact_offset_s: 0.0,
        }
    }
}

/// How the fitted pendulum's couples may vary over the window.
///
/// A real swing's couples are not constant: on the model's motion with both couples
/// changing by 20 % over the 30 ms before impact, the constant-couple fit cut at impact
/// misses `Kα` by about 10 % (half the change over the window: the fit finds the couples of
/// the window's middle) with standard errors of 0.5 %, so that the truth is never within
/// two of them. Letting each couple change linearly in time (two more unknowns, `ġ` and
/// `K̇α`) fits such a motion exactly and leaves the values at impact unbiased, for larger
/// standard errors (`docs/recorded-accuracy.md`, "Departures from the model").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CoupleModel {
    /// `Kθ` and `Kα` constant over the window: the paper's model.
    Constant,
    /// Each couple a straight line in time over the window; the values at impact are the
    /// line's there.
    Linear,
}

impl CoupleModel {
    /// The API's name: `constant` or `linear`.
    pub fn as_str(&self) -> &'static str {
        match self {
            CoupleModel::Constant => "constant",
            CoupleModel::Linear => "linear",
        }
    }
}

/// A recording in the swing plane, the model's axes (§8): hub at the origin, `x` from the
/// hub towards the target line, `y` along the head's velocity at impact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InPlaneMotion<'a> {
    /// Frame times, s, strictly increasing over the window.
    pub t_s: &'a [f64],
    /// The grip point `G` per frame (the API's `hands_m`), m.
    pub grip_m: &'a [[f64; 2]],
    /// The middle of the face `H` per frame, m.
    pub head_m: &'a [[f64; 2]],
}

/// How the fit ended (a failure is an error instead).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Convergence {
    /// The relative change of the sum of squares or of the unknowns fell below `1e-9`, or
    /// the residuals became orthogonal to the Jacobian's columns to `1e-9`: the minimum.
    Converged,
    /// The residuals are zero.
    ExactFit,
}

/// One standard error of each value at impact, from the recording's noise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PendulumUncertainty {
    /// Of `|F|`, N.
    pub force_n: f64,
    /// Of `Mα`, N m.
    pub moment_of_force_n_m: f64,
    /// Of `Kα`, N m.
    pub k_alpha_n_m: f64,
    /// Of `Kθ`, N m, where `Kθ` is determined.
    pub k_theta_n_m: Option<f64>,
    /// Of `I1`, kg m², where `I1` is determined.
    pub arm_inertia_kg_m2: Option<f64>,
    /// Of `Tα`, N m.
    pub club_torque_n_m: f64,
    /// Of `Tα − Mα`, N m.
    pub club_couple_n_m: f64,
    /// Of `θ̈`, rad/s².
    pub theta_ddot_rad_s2: f64,
    /// Of `φ̈`, rad/s².
    pub phi_ddot_rad_s2: f64,
    /// Of the head's speed, m/s.
    pub club_speed_m_s: f64,
    /// Of the head path's radius of curvature, m.
    pub radius_of_curvature_m: f64,
}

/// The values at impact of the pendulum fitted to a recording (model-based, see the module
/// documentation). Vectors are `[x, y]` in the recording's in-plane axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PendulumFit {
    /// Time of the impact frame, s.
    pub t_s: f64,
    /// `R1`, the mean hub-to-grip distance over the window, m.
    pub arm_length_m: f64,
    /// `R2`, the mean grip-to-head distance over the window, m.
    pub club_length_m: f64,
    /// `I1`, the arm's moment of inertia about the hub, fitted, kg m²; `None` where the
    /// recording puts `A = I1 + M2 R1²` at or below `M2 R1²` or beyond infinity (the fitted
    /// `1/A ≤ 0`): it does not determine the arm's inertia.
    pub arm_inertia_kg_m2: Option<f64>,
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
    /// `θ̈`, rad/s².
    pub theta_ddot_rad_s2: f64,
    /// `φ̈`, rad/s².
    pub phi_ddot_rad_s2: f64,
    /// Grip position, m.
    pub grip_m: [f64; 2],
    /// Grip velocity, m/s.
    pub grip_velocity_m_s: [f64; 2],
    /// Grip acceleration, m/s².
    pub grip_acceleration_m_s2: [f64; 2],
    /// Head position, m.
    pub head_m: [f64; 2],
    /// Head velocity, m/s.
    pub head_velocity_m_s: [f64; 2],
    /// Head acceleration, m/s².
    pub head_acceleration_m_s2: [f64; 2],
    /// `Kθ`, the couple at the hub, N m; `None` where the fitted `1/A ≤ 0`. Only `θ`'s
    /// equation of motion sees it, through `A`: poorly determined (see the module
    /// documentation and its standard error).
    pub k_theta_n_m: Option<f64>,
    /// `Kα`, the couple at the hands of §3, N m.
    pub k_alpha_n_m: f64,
    /// How the couples were allowed to vary over the window.
    pub couples: CoupleModel,
    /// `K̇α`, the rate of change of `Kα` over the window, N m/s (0 with
    /// [`CoupleModel::Constant`]).
    pub k_alpha_rate_n_m_s: f64,
    /// `F_x`, the force of the hands on the club (eqs. 52–55), N.
    pub force_x_n: f64,
    /// `F_y`, N.
    pub force_y_n: f64,
    /// `|F|`, N.
    pub force_n: f64,
    /// `Mα`, the force's moment about the club's centre of mass (§4), N m.
    pub moment_of_force_n_m: f64,
    /// `Tα = I2,cm φ̈`, N m.
    pub club_torque_n_m: f64,
    /// `Tα − Mα`, the couple the club feels, what inverse dynamics of the club measures
    /// (§8): `Kα − Is (φ̈ − θ̈)`, equal to `Kα` when `Is = 0`, N m.
    pub club_couple_n_m: f64,
    /// Head speed `|Ḣ|`, m/s.
    pub club_speed_m_s: f64,
    /// Radius of curvature of the head's path `|Ḣ|³ / |Ḣ × Ḧ|`, m (infinite on a straight
    /// path).
    pub radius_of_curvature_m: f64,
    /// One standard error of each value.
    pub uncertainty: PendulumUncertainty,
    /// The covariance of the grip's and the shaft's kinematics at impact, in the order of
    /// [`PENDULUM_KINEMATICS_ORDER`], for a caller that derives further values from them.
    pub kinematics_covariance: [[f64; 9]; 9],
    /// How the same kinematics at impact, in [`PENDULUM_KINEMATICS_ORDER`], move per unit
    /// translation of every recorded point of the window, grip and head alike, by
    /// `s₀ + ṡ τ + ½ s̈ τ²` (`τ` from impact) along x (columns `s₀`, `ṡ`, `s̈`) and then
    /// along y (to first order): for a caller whose frame of reference, a moving hub's
    /// track say, carries errors of its own, so that they can be carried into the values.
    pub translation_response: [[f64; 6]; 9],
    /// What the residuals say about the hub's track, for a caller whose hub is itself an
    /// estimate ([`TrackEvidence`]); `None` where it is not finite.
    pub track_evidence: Option<TrackEvidence>,
    /// The rate of change in time of the same kinematics at the impact frame along the fitted
    /// motion, in [`PENDULUM_KINEMATICS_ORDER`] (`[Ġx, G̈x, G⃛x, …, φ̇, φ̈, φ⃛]`), per s: how the
    /// values at impact move with the impact's time, for a caller whose impact time is
    /// uncertain.
    pub kinematics_rate: [f64; 9],
    /// Root-mean-square distance between the fitted and recorded marker positions, both
    /// markers, per coordinate, m.
    pub residual_rms_m: f64,
    /// The same for the grip alone, m.
    pub grip_residual_rms_m: f64,
    /// The same for the head alone, m.
    pub head_residual_rms_m: f64,
    /// The residuals' correlation from one frame to the next, over the four coordinates:
    /// near 0 (slightly below) where the model explains the frames to within their noise,
    /// towards 1 where a misfit runs smoothly through the window, which the standard errors
    /// (built on independent errors) do not own up to.
    pub residual_autocorrelation: f64,
    /// Frames used, the impact frame included.
    pub frames_used: usize,
    /// Of which before the impact frame.
    pub frames_before: usize,
    /// Of which after the impact frame.
    pub frames_after: usize,
    /// Evaluations of the residuals the fit made.
    pub evaluations: usize,
    /// How the fit ended.
    pub convergence: Convergence,
}

/// What a fit's residuals say about the hub's track, its position and velocity at impact
/// `s = (x, ẋ, y, ẏ)` (relative to the track the points were given about): moved by `s`,
/// with the fit's unknowns refitted, the sum of squared residuals changes by
/// `2 gᵀ s + sᵀ N s` to second order. With the residuals' noise variance `σ²`, the track
/// the residuals call for is `−N⁻¹ g` and its covariance `σ² N⁻¹`, where `N` is invertible
/// (a cut recording may leave the velocity all but undetermined: a caller adds what else it
/// knows of the hub, as a prior).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackEvidence {
    /// `N`, m² per unit of `s` squared.
    pub normal: [[f64; 4]; 4],
    /// `g`, m² per unit of `s`.
    pub gradient: [f64; 4],
    /// `σ²`, the residuals' noise variance per coordinate, m².
    pub variance_m2: f64,
}

/// Fits the constant-couple double pendulum (§3) to the frames of `motion` within
/// `opts.window_s` of frame `impact_index`, and returns the values at that frame with one
/// standard error each (the method, the passes and the prior on the arm's inertia: the
/// [module documentation](self)).
///
/// The work is bounded whatever the input: at most [`MAX_PENDULUM_FRAMES`] frames, 2000
/// integration steps over the window (or one per frame interval, if more) and
/// [`MAX_EVALUATIONS`] evaluations of the residuals, each one integration over the window.
///
/// # Errors
/// * [`SolverError::InvalidParameter`] naming
///   * `hands_m` or `head_m` when its length differs from `t_s`'s, or a point in the window
///     is not finite;
///   * `impact_t_s` when `impact_index` is not a frame;
///   * `t_s` when a time in the window is not finite or the times do not increase;
///   * `window_s` when it is not finite, not positive or above [`MAX_PENDULUM_WINDOW_S`], or
///     holds fewer than [`MIN_PENDULUM_FRAMES`] frames;
///   * `arm_length_m`, `club_length_m`, `club_cm_distance_m` or `club_inertia_cm_kg_m2`
///     when the measured lengths make no valid [`Model`] with the model's other parameters
///     (a grip at the hub names `arm_length_m`; a club shorter than `⟨R2⟩`,
///     `club_cm_distance_m`).
/// * [`SolverError::LimitExceeded`] when the window holds more than [`MAX_PENDULUM_FRAMES`].
/// * [`SolverError::NotConverged`] on `motion` when the fit does not converge within
///   [`MAX_EVALUATIONS`], the fitted motion is not finite, or the recording does not
///   determine the unknowns.
///
/// # Example
/// ```
/// use nearimpact_solver::{fit_pendulum, InPlaneMotion, Model, Parameter, PendulumOptions};
/// let t = [0.0, 0.001, 0.002];
/// let points = [[0.7, 0.0]; 3];
/// let motion = InPlaneMotion { t_s: &t, grip_m: &points, head_m: &points };
/// let err = fit_pendulum(&Model::paper(), &motion, 2, &PendulumOptions::default());
/// assert_eq!(err.unwrap_err().parameter(), Parameter::PendulumWindow); // three frames are too few
/// ```
pub fn fit_pendulum(
    model: &Model,
    motion: &InPlaneMotion<'_>,
    impact_index: usize,
    opts: &PendulumOptions,
) -> Result<PendulumFit> {
    let frames = Frames::select(motion, impact_index, opts)?;
    let model = measured_model(model, &frames)?;
    let start = initial_guess(&model, &frames);
    // Pass 1 holds A at the model's; each later pass frees it under the prior, weighed
    // against the noise the pass before read off its residuals (the first estimate includes
    // any misfit of the model's A, the second does not).
    // A pass is skipped when its weight would be within `REWEIGH` of the last pass's.
    let pinned = Problem::new(&model, &frames, &start, (PINNED_PRIOR_M, opts.couples));
    let mut fitted = minimize(pinned, PINNED_TOLERANCE)?;
    let mut last_prior_m = f64::INFINITY;
    for _ in 1..PASSES {
        let noise_m = Noise::from_residuals(&fitted.residuals, frames.len()).pooled_m();
        let prior_m = noise_m.max(NOISE_FLOOR_M) / ARM_INERTIA_PRIOR;
        if (prior_m / last_prior_m - 1.0).abs() < REWEIGH {
            break;
        }
        last_prior_m = prior_m;
        let restart = Start {
            p: fitted.problem.p,
            ..start
        };
        let done = fitted.evaluations;
        // The pass before ended here: its Jacobian holds but for the prior's weight.
        let jacobian = fitted.jacobian.take().map(|mut jac| {
            jac[(4 * frames.len(), 6)] = prior_m;
            jac
        });
        fitted = minimize_from(
            Problem::new(&model, &frames, &restart, (prior_m, opts.couples)),
            TOLERANCE,
            jacobian,
        )?;
        fitted.evaluations += done;
    }
    let not_converged = |reason: &str| SolverError::NotConverged {
        evaluations: fitted.evaluations,
        reason: reason.into(),
    };
    let p = fitted.problem.p;
    let jacobian = fitted
        .jacobian
        .take()
        .or_else(|| fitted.problem.jacobian())
        .ok_or_else(|| not_converged("the fitted motion is not finite"))?;
    let noise = Noise::from_residuals(&fitted.residuals, frames.len());
    let sensitivity = Sensitivity::new(&jacobian, &noise).ok_or_else(|| {
        not_converged(
            "the recording does not determine the state at impact and the couples (the \
             positions do not depend on one of the unknowns)",
        )
    })?;
    let convergence = fitted.convergence;
    let evaluations = fitted.evaluations;
    let values = ImpactValues::at(&model, &p);
    let arm = ArmLength::of(&model, &fitted.problem).ok_or_else(|| {
        not_converged("the measured arm length is at the edge of what the model takes")
    })?;
    let (uncertainty, kinematics_covariance, translation_response) =
        uncertainty(&model, &p, &sensitivity, &start.scale, &frames.tau_s, &arm);
    let track_evidence = track_evidence(
        &sensitivity,
        &fitted.residuals,
        &frames.tau_s,
        &arm,
        noise.pooled_m().powi(2),
    );
    let fit = PendulumFit {
        t_s: frames.t_impact_s,
        arm_length_m: model.params().arm_length_m,
        club_length_m: model.params().club_length_m,
        arm_inertia_kg_m2: defined(values.arm_inertia_kg_m2),
        theta_rad: p[0],
        phi_rad: p[1],
        alpha_rad: p[0] - p[1],
        theta_dot_rad_s: p[2],
        phi_dot_rad_s: p[3],
        theta_ddot_rad_s2: values.theta_ddot_rad_s2,
        phi_ddot_rad_s2: values.phi_ddot_rad_s2,
        grip_m: values.grip[0],
        grip_velocity_m_s: values.grip[1],
        grip_acceleration_m_s2: values.grip[2],
        head_m: values.head[0],
        head_velocity_m_s: values.head[1],
        head_acceleration_m_s2: values.head[2],
        k_theta_n_m: defined(values.k_theta_n_m),
        k_alpha_n_m: p[5],
        couples: opts.couples,
        k_alpha_rate_n_m_s: p[8],
        force_x_n: values.force_x_n,
        force_y_n: values.force_y_n,
        force_n: values.force_n,
        moment_of_force_n_m: values.moment_of_force_n_m,
        club_torque_n_m: values.club_torque_n_m,
        club_couple_n_m: values.club_torque_n_m - values.moment_of_force_n_m,
        club_speed_m_s: values.club_speed_m_s,
        radius_of_curvature_m: values.radius_of_curvature_m,
        uncertainty,
        kinematics_covariance,
        translation_response,
        track_evidence,
        kinematics_rate: kinematics_rate(&model, &p, frames.min_interval_s()),
        residual_rms_m: noise.rms_m,
        grip_residual_rms_m: noise.grip_rms_m,
        head_residual_rms_m: noise.head_rms_m,
        residual_autocorrelation: autocorrelation(&fitted.residuals, frames.len()),
        frames_used: frames.len(),
        frames_before: frames.impact,
        frames_after: frames.len() - 1 - frames.impact,
        evaluations,
        convergence,
    };
    if !all_finite(&fit) {
        return Err(not_converged("the fitted values at impact are not finite"));
    }
    Ok(fit)
}

/// `Some(x)` for a finite `x`.
fn defined(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// Whether every value of the fit is finite (the radius of curvature may be infinite: a
/// straight path).
fn all_finite(f: &PendulumFit) -> bool {
    let u = &f.uncertainty;
    let scalars = [
        f.arm_length_m,
        f.club_length_m,
        f.theta_rad,
        f.phi_rad,
        f.theta_dot_rad_s,
        f.phi_dot_rad_s,
        f.theta_ddot_rad_s2,
        f.phi_ddot_rad_s2,
        f.k_alpha_n_m,
        f.force_x_n,
        f.force_y_n,
        f.force_n,
        f.moment_of_force_n_m,
        f.club_torque_n_m,
        f.club_couple_n_m,
        f.club_speed_m_s,
        f.residual_rms_m,
        u.force_n,
        u.moment_of_force_n_m,
        u.k_alpha_n_m,
        u.club_torque_n_m,
        u.club_couple_n_m,
        u.theta_ddot_rad_s2,
        u.phi_ddot_rad_s2,
        u.club_speed_m_s,
    ];
    let vectors = [
        f.grip_m,
        f.grip_velocity_m_s,
        f.grip_acceleration_m_s2,
        f.head_m,
        f.head_velocity_m_s,
        f.head_acceleration_m_s2,
    ];
    scalars
        .iter()
        .chain(vectors.iter().flatten())
        .chain(f.kinematics_covariance.iter().flatten())
        .chain(f.translation_response.iter().flatten())
        .chain(&f.kinematics_rate)
        .all(|x| x.is_finite())
        && !f.radius_of_curvature_m.is_nan()
}

#[cfg(all(test, feature = "testing"))]
#[path = "../pendulum_fit_oracle.rs"]
mod oracle;
