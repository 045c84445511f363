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

use crate::error::Parameter;
use nalgebra::{DMatrix, DVector, Dyn, Matrix3, OMatrix, SMatrix, Vector3, Vector4};
type U9 = nalgebra::Const<UNKNOWNS>;

use crate::dynamics::{club_force, couples_for, moment_of_force_n_m, AngularMotion};
use crate::error::{finite, Result, SolverError};
use crate::geometry::Pose;
use crate::model::{Model, ModelParams};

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
/// Values given an uncertainty: those of [`PendulumUncertainty`] and [`PENDULUM_KINEMATICS_ORDER`].
const UNCERTAIN: usize = 11 + 9;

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
}

impl Default for PendulumOptions {
    fn default() -> Self {
        PendulumOptions {
            window_s: DEFAULT_PENDULUM_WINDOW_S,
            couples: CoupleModel::Constant,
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
        fitted = minimize(
            Problem::new(&model, &frames, &restart, (prior_m, opts.couples)),
            TOLERANCE,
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
    let (uncertainty, kinematics_covariance) = uncertainty(&model, &p, &sensitivity, &start.scale);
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

/// A converged least-squares problem.
struct Minimum<'a> {
    problem: Problem<'a>,
    residuals: DVector<f64>,
    /// The Jacobian at the minimum, where the last test was made on it.
    jacobian: Option<OMatrix<f64, Dyn, U9>>,
    evaluations: usize,
    convergence: Convergence,
}

/// Levenberg–Marquardt on `problem` from its current unknowns, to relative `tolerance`:
/// Marquardt's scaling of the damping by the normal matrix's diagonal (never decreasing, as
/// MINPACK's), Nielsen's update of the damping, and MINPACK's three tests — the relative
/// reduction of the sum of squares, the relative size of the step, and the cosine between
/// the residuals and the Jacobian's columns — each against `tolerance`.
///
/// Hand-written on the 7 × 7 normal equations rather than with the `levenberg-marquardt`
/// crate (0.15, MINPACK's `lmder`), whose QR factorisation of the whole Jacobian at each step
/// took 52 % of the fit's instructions (callgrind: 2.1 of 4.0 million per fit, 31 frames
/// cut at impact, 0.2 mm of noise); the normal equations take about 4 thousand per step.
/// They square the condition number, which the column scaling and the prior on `β` keep far
/// from the rounding error (noise-free, the fit comes within 1e-7 of the values).
fn minimize(mut problem: Problem<'_>, tolerance: f64) -> Result<Minimum<'_>> {
    let budget = MAX_EVALUATIONS / PASSES;
    let not_converged = |evaluations: usize, reason: String| SolverError::NotConverged {
        evaluations,
        reason,
    };
    let non_finite =
        |evaluations| not_converged(evaluations, "the fitted motion is not finite".into());
    let mut residuals = problem.residuals();
    let mut cost = residuals.norm_squared();
    let mut evaluations = 1;
    if cost.is_nan() || cost >= BLOWN_UP_M {
        return Err(non_finite(evaluations));
    }
    let mut diag = Params::zeros();
    let mut damping = INITIAL_DAMPING;
    let mut growth = 2.0;
    'accepted: loop {
        if cost == 0.0 {
            return Ok(Minimum {
                problem,
                residuals,
                jacobian: None,
                evaluations,
                convergence: Convergence::ExactFit,
            });
        }
        let jac = problem.jacobian().ok_or_else(|| non_finite(evaluations))?;
        let normal: Square = jac.transpose() * &jac;
        let gradient: Params = jac.transpose() * &residuals;
        for j in 0..UNKNOWNS {
            diag[j] = diag[j].max(normal[(j, j)]);
        }
        if diag.iter().any(|d| !(*d > 0.0 && d.is_finite())) {
            return Err(not_converged(
                evaluations,
                "the recording does not determine the state at impact and the couples (the \
                 positions do not depend on one of the unknowns)"
                    .into(),
            ));
        }
        // gtol: every column of J nearly orthogonal to the residuals.
        let cosine = (0..UNKNOWNS)
            .map(|j| gradient[j].abs() / (normal[(j, j)] * cost).sqrt())
            .fold(0.0, f64::max);
        if cosine <= tolerance {
            return Ok(Minimum {
                problem,
                residuals,
                jacobian: Some(jac),
                evaluations,
                convergence: Convergence::Converged,
            });
        }
        let p = problem.p;
        let scaled_norm = |v: &Params| v.component_mul(&diag.map(f64::sqrt)).norm();
        loop {
            let damped = normal + Square::from_diagonal(&(diag * damping));
            let step = match damped.cholesky() {
                Some(c) => -c.solve(&gradient),
                None => Params::from_element(f64::NAN),
            };
            if step.iter().all(|x| x.is_finite()) {
                // xtol: the step is negligible against the unknowns.
                if scaled_norm(&step) <= tolerance * (scaled_norm(&p) + tolerance) {
                    return Ok(Minimum {
                        problem,
                        residuals,
                        jacobian: Some(jac),
                        evaluations,
                        convergence: Convergence::Converged,
                    });
                }
                if evaluations >= budget {
                    return Err(not_converged(
                        evaluations,
                        format!(
                            "the pendulum fit did not converge in {budget} evaluations: the \
                             recording is not a swing the model describes near impact"
                        ),
                    ));
                }
                problem.set_params(&(p + step));
                let trial = problem.residuals();
                evaluations += 1;
                let trial_cost = trial.norm_squared();
                // The reduction the linear model predicts: −2 gᵀδ − δᵀ Jᵀ J δ.
                let predicted = -(2.0 * gradient.dot(&step) + step.dot(&(normal * step)));
                let ratio = (cost - trial_cost) / predicted;
                if trial_cost < cost && ratio > 0.0 {
                    // ftol: the sum of squares falls, and is predicted to fall, by a
                    // negligible fraction.
                    let negligible =
                        (cost - trial_cost) <= tolerance * cost && predicted <= tolerance * cost;
                    residuals = trial;
                    cost = trial_cost;
                    damping *= (1.0 - (2.0 * ratio - 1.0).powi(3)).max(0.1);
                    growth = 2.0;
                    if negligible {
                        return Ok(Minimum {
                            problem,
                            residuals,
                            jacobian: None,
                            evaluations,
                            convergence: Convergence::Converged,
                        });
                    }
                    continue 'accepted;
                }
            }
            // Rejected (or not finite): back to p, more damping.
            problem.set_params(&p);
            damping *= growth;
            growth *= 2.0;
            if damping.is_nan() || damping >= MAX_DAMPING {
                return Err(not_converged(
                    evaluations,
                    "the pendulum fit found no step that lowers the misfit".into(),
                ));
            }
        }
    }
}

/// The frames of the window, times counted from the impact frame.
struct Frames {
    t_impact_s: f64,
    tau_s: Vec<f64>,
    grip: Vec<[f64; 2]>,
    head: Vec<[f64; 2]>,
    /// Index of the impact frame in these vectors.
    impact: usize,
}

impl Frames {
    /// Validates the recording and options and collects the frames within the window,
    /// looking only at those (and their neighbours), so that the work does not grow with
    /// the length of the recording.
    fn select(
        motion: &InPlaneMotion<'_>,
        impact_index: usize,
        opts: &PendulumOptions,
    ) -> Result<Frames> {
        let invalid = |parameter: Parameter, value: f64, reason: String| {
            Err(SolverError::InvalidParameter {
                parameter,
                value,
                reason,
            })
        };
        let window = finite(Parameter::PendulumWindow, opts.window_s)?;
        if window <= 0.0 || window > MAX_PENDULUM_WINDOW_S {
            return invalid(
                Parameter::PendulumWindow,
                window,
                format!("must be greater than 0 and at most {MAX_PENDULUM_WINDOW_S} s"),
            );
        }
        let n = motion.t_s.len();
        for (parameter, len) in [
            (Parameter::HandsPosition, motion.grip_m.len()),
            (Parameter::HeadPosition, motion.head_m.len()),
        ] {
            if len != n {
                return invalid(
                    parameter,
                    len as f64,
                    format!("has {len} frames but t_s has {n}"),
                );
            }
        }
        if impact_index >= n {
            return invalid(
                Parameter::ImpactTime,
                impact_index as f64,
                format!("the impact frame index must be below the {n} frames"),
            );
        }
        let t = motion.t_s;
        let t0 = finite(Parameter::Times, t[impact_index])?;
        let reach = window * (1.0 + WINDOW_SLACK);
        let mut first = impact_index;
        while first > 0 && t0 - t[first - 1] <= reach {
            first -= 1;
        }
        let mut last = impact_index;
        while last + 1 < n && t[last + 1] - t0 <= reach {
            last += 1;
        }
        // A NaN time or a decreasing one stops the walk above; look one frame further to
        // report it instead of silently shortening the window.
        let lo = first.saturating_sub(1);
        let hi = (last + 1).min(n - 1);
        for i in lo..=hi {
            finite(Parameter::Times, t[i])?;
            if i > lo && t[i] <= t[i - 1] {
                return invalid(
                    Parameter::Times,
                    t[i],
                    format!("must increase: frame {i} is not later than frame {}", i - 1),
                );
            }
        }
        let count = last - first + 1;
        if count > MAX_PENDULUM_FRAMES {
            return Err(SolverError::LimitExceeded {
                parameter: Parameter::PendulumWindow,
                what: "frames in the pendulum fit's window",
                limit: MAX_PENDULUM_FRAMES,
                requested: count,
            });
        }
        if count < MIN_PENDULUM_FRAMES {
            return invalid(
                Parameter::PendulumWindow,
                window,
                format!(
                    "the window holds {count} frame(s) around the impact; the pendulum fit \
                     needs at least {MIN_PENDULUM_FRAMES}: widen it or record faster"
                ),
            );
        }
        for (parameter, points) in [
            (Parameter::HandsPosition, motion.grip_m),
            (Parameter::HeadPosition, motion.head_m),
        ] {
            if let Some(i) = (first..=last).find(|&i| !points[i].iter().all(|c| c.is_finite())) {
                return invalid(
                    parameter,
                    f64::NAN,
                    format!("the point of frame {i} is missing or not finite"),
                );
            }
        }
        Ok(Frames {
            t_impact_s: t0,
            tau_s: t[first..=last].iter().map(|ti| ti - t0).collect(),
            grip: motion.grip_m[first..=last].to_vec(),
            head: motion.head_m[first..=last].to_vec(),
            impact: impact_index - first,
        })
    }

    fn len(&self) -> usize {
        self.tau_s.len()
    }
}

/// The model with the recording's lengths: `R1` = mean `|G|`, `R2` = mean `|H − G|`.
fn measured_model(model: &Model, frames: &Frames) -> Result<Model> {
    let n = frames.len() as f64;
    let r1 = frames.grip.iter().map(|g| g[0].hypot(g[1])).sum::<f64>() / n;
    let r2 = frames
        .grip
        .iter()
        .zip(&frames.head)
        .map(|(g, h)| (h[0] - g[0]).hypot(h[1] - g[1]))
        .sum::<f64>()
        / n;
    Model::new(ModelParams {
        arm_length_m: r1,
        club_length_m: r2,
        ..*model.params()
    })
    .map_err(|e| match e {
        SolverError::InvalidParameter {
            parameter,
            value,
            reason,
        } => SolverError::InvalidParameter {
            parameter,
            value,
            reason: format!("as measured over the pendulum fit's window, {reason}"),
        },
        other => other,
    })
}

/// How many unknowns the fit has.
const UNKNOWNS: usize = 9;

/// The unknowns: the state `(θ, φ, θ̇, φ̇)` at the impact frame, the hub's drive
/// `g = (Kθ − Kα) / A` (rad/s²), `Kα` (N m), and `β = A_model / A` at the impact frame, then
/// the rates of change of `g` (rad/s³) and of `Kα` (N m/s) (see [`Drive`]; held at 0 with
/// [`CoupleModel::Constant`]).
type Params = SMatrix<f64, UNKNOWNS, 1>;

/// A square matrix over the unknowns.
type Square = SMatrix<f64, UNKNOWNS, UNKNOWNS>;

/// The starting point of the fit, and the scale of each unknown (for difference steps).
struct Start {
    p: Params,
    scale: Params,
    /// The larger angular speed, rad/s, which sets the integration step.
    omega_rad_s: f64,
}

/// Angles unwrapped frame to frame, a quadratic in time fitted to each, and the couples that
/// produce that motion at impact (§3, "Solved for the couples").
fn initial_guess(model: &Model, frames: &Frames) -> Start {
    let grip_angle = |i: usize| frames.grip[i];
    let shaft = |i: usize| {
        let (g, h) = (frames.grip[i], frames.head[i]);
        [h[0] - g[0], h[1] - g[1]]
    };
    let theta = quadratic_fit(frames, unwrapped(frames, grip_angle));
    let phi = quadratic_fit(frames, unwrapped(frames, shaft));
    let pose = pose_at(theta[0], phi[0]);
    let motion = AngularMotion {
        theta_dot_rad_s: theta[1],
        phi_dot_rad_s: phi[1],
        theta_ddot_rad_s2: theta[2],
        phi_ddot_rad_s2: phi[2],
    };
    let k = couples_for(model, &pose, &motion);
    let span = frames.tau_s[frames.len() - 1] - frames.tau_s[0];
    let omega = theta[1].abs().max(phi[1].abs()).max(1.0 / span);
    // The drive g = (Kθ − Kα) / A with the model's A; β = 1 is the model's A.
    let g = (k.k_theta_n_m - k.k_alpha_n_m) / model.a_kg_m2();
    let g_scale = g.abs().max(omega * omega);
    let k_scale = k.k_alpha_n_m.abs().max(model.b_kg_m2() * omega * omega);
    Start {
        p: Params::from([
            theta[0],
            phi[0],
            theta[1],
            phi[1],
            g,
            k.k_alpha_n_m,
            1.0,
            0.0,
            0.0,
        ]),
        scale: Params::from([
            1.0,
            1.0,
            omega,
            omega,
            g_scale,
            k_scale,
            1.0,
            g_scale / span,
            k_scale / span,
        ]),
        omega_rad_s: omega,
    }
}

/// The sines and cosines of the arms at angles `θ`, `φ` (the head's position along the line,
/// which only [`crate::impact`] uses, is left at 0).
fn pose_at(theta_rad: f64, phi_rad: f64) -> Pose {
    let (sin_theta, cos_theta) = theta_rad.sin_cos();
    let (sin_phi, cos_phi) = phi_rad.sin_cos();
    let (sin_alpha, cos_alpha) = (theta_rad - phi_rad).sin_cos();
    Pose {
        y_m: 0.0,
        sin_theta,
        cos_theta,
        sin_phi,
        cos_phi,
        sin_alpha,
        cos_alpha,
    }
}

/// The direction angle of `v(i)` at every frame, continuous from frame to frame (each turn
/// taken in `(−π, π]`), starting from its `atan2` at the impact frame.
fn unwrapped(frames: &Frames, v: impl Fn(usize) -> [f64; 2]) -> Vec<f64> {
    let turn =
        |a: [f64; 2], b: [f64; 2]| (a[0] * b[1] - a[1] * b[0]).atan2(a[0] * b[0] + a[1] * b[1]);
    let n = frames.len();
    let mut angle = vec![0.0; n];
    let i0 = frames.impact;
    let v0 = v(i0);
    angle[i0] = v0[1].atan2(v0[0]);
    for i in i0 + 1..n {
        angle[i] = angle[i - 1] + turn(v(i - 1), v(i));
    }
    for i in (0..i0).rev() {
        angle[i] = angle[i + 1] - turn(v(i), v(i + 1));
    }
    angle
}

/// Least-squares `f(τ) ≈ c0 + c1 τ + ½ c2 τ²`, returned as `[c0, c1, c2]` (value, rate and
/// acceleration at impact). Falls back to the impact frame's value at rest if the normal
/// equations are singular (they are not for five distinct times).
fn quadratic_fit(frames: &Frames, f: Vec<f64>) -> [f64; 3] {
    let span = frames.tau_s[frames.len() - 1] - frames.tau_s[0];
    let mut normal = Matrix3::zeros();
    let mut rhs = Vector3::zeros();
    for (tau, fi) in frames.tau_s.iter().zip(&f) {
        let s = tau / span;
        let basis = Vector3::new(1.0, s, 0.5 * s * s);
        normal += basis * basis.transpose();
        rhs += basis * *fi;
    }
    match normal.cholesky().map(|c| c.solve(&rhs)) {
        Some(c) if c.iter().all(|x| x.is_finite()) => [c[0], c[1] / span, c[2] / (span * span)],
        _ => [f[frames.impact], 0.0, 0.0],
    }
}

/// The least-squares problem: residuals `G_model − G` and `H_model − H`, four per frame,
/// and last the prior's on `β`.
struct Problem<'a> {
    /// The model with the recording's lengths.
    model: &'a Model,
    frames: &'a Frames,
    /// Integration steps for each frame interval `[τᵢ, τᵢ₊₁]`.
    substeps: Vec<usize>,
    p: Params,
    /// Weight of the prior on `β`: its residual is `prior_m (β − 1)`, m.
    prior_m: f64,
    /// Weight of the rows that hold the couples' rates of change at 0, m per rate of its
    /// scale (`scale` of the start): [`PINNED_PRIOR_M`] with [`CoupleModel::Constant`], 0 (free)
    /// with [`CoupleModel::Linear`].
    rate_prior_m: f64,
    /// The scales of the two rates, for their rows.
    rate_scale: [f64; 2],
    /// The state `(θ, φ, θ̇, φ̇)` at each frame for the current `p`.
    states: Vec<Vector4<f64>>,
}

/// The state with its sensitivities: column 0 is `(θ, φ, θ̇, φ̇)`, column `1 + j` its
/// derivative with respect to unknown `j`.
type Augmented = SMatrix<f64, 4, { UNKNOWNS + 1 }>;

impl<'a> Problem<'a> {
    fn new(
        model: &'a Model,
        frames: &'a Frames,
        start: &Start,
        (prior_m, couples): (f64, CoupleModel),
    ) -> Problem<'a> {
        let mut substeps: Vec<usize> = frames
            .tau_s
            .windows(2)
            .map(|w| {
                let turn = (w[1] - w[0]) * start.omega_rad_s / STEP_ANGLE_RAD;
                (turn.ceil() as usize).clamp(1, MAX_SUBSTEPS)
            })
            .collect();
        // Past the cap on the whole integration, fewer steps everywhere (one at least).
        let total: usize = substeps.iter().sum();
        if total > MAX_STEPS {
            let keep = MAX_STEPS as f64 / total as f64;
            for m in &mut substeps {
                *m = ((*m as f64 * keep).floor() as usize).max(1);
            }
        }
        let mut problem = Problem {
            model,
            frames,
            substeps,
            p: start.p,
            prior_m,
            rate_prior_m: match couples {
                CoupleModel::Constant => PINNED_PRIOR_M,
                CoupleModel::Linear => 0.0,
            },
            rate_scale: [start.scale[7], start.scale[8]],
            states: Vec::with_capacity(frames.len()),
        };
        problem.integrate_states();
        problem
    }

    fn integrate_states(&mut self) {
        let (model, d) = (self.model, Drive::of(self.model, &self.p));
        let y0 = Vector4::new(self.p[0], self.p[1], self.p[2], self.p[3]);
        let mut states = std::mem::take(&mut self.states);
        self.propagate(y0, |tau, y| rate(model, &d.at(tau), y), &mut states);
        self.states = states;
    }

    /// Integrates from the impact frame to every other frame, writing the state at each
    /// frame into `out` in frame order.
    fn propagate<T>(&self, x0: T, f: impl Fn(f64, &T) -> T, out: &mut Vec<T>)
    where
        T: Copy + std::ops::Add<Output = T> + std::ops::Mul<f64, Output = T>,
    {
        let (tau, i0) = (&self.frames.tau_s, self.frames.impact);
        out.clear();
        out.resize(tau.len(), x0);
        let advance = |mut x: T, from: f64, to: f64, m: usize| {
            let h = (to - from) / m as f64;
            for k in 0..m {
                x = rk4_step(&f, from + k as f64 * h, x, h);
            }
            x
        };
        for i in i0..tau.len() - 1 {
            out[i + 1] = advance(out[i], tau[i], tau[i + 1], self.substeps[i]);
        }
        for i in (1..=i0).rev() {
            out[i - 1] = advance(out[i], tau[i], tau[i - 1], self.substeps[i - 1]);
        }
    }
}

/// One step of the classical fourth-order Runge–Kutta method from time `tau`.
fn rk4_step<T>(f: &impl Fn(f64, &T) -> T, tau: f64, x: T, h: f64) -> T
where
    T: Copy + std::ops::Add<Output = T> + std::ops::Mul<f64, Output = T>,
{
    let k1 = f(tau, &x);
    let k2 = f(tau + 0.5 * h, &(x + k1 * (0.5 * h)));
    let k3 = f(tau + 0.5 * h, &(x + k2 * (0.5 * h)));
    let k4 = f(tau + h, &(x + k3 * h));
    x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
}

/// The drive of the pendulum in the fit's unknowns, at one time (its couples change
/// linearly in time: [`Drive::at`]).
///
/// §3's equations of motion with `θ`'s divided by `A`:
///
/// ```text
/// (1 + Is/A) θ̈ + (C cos α − Is)/A · φ̈ = g − C sin α φ̇² / A,     g = (Kθ − Kα) / A
/// (C cos α − Is) θ̈ + (B + Is) φ̈       = Kα + C sin α θ̇²
/// ```
///
/// Written in `1/A` rather than `A`, the arm's inertia has no boundary to run away to: a
/// recording that cannot tell it apart from infinity (`θ̈` driven by the hub alone) fits
/// with `1/A` near 0 instead of sending `A` and `Kθ` to infinity together.
#[derive(Debug, Clone, Copy)]
struct Drive {
    /// `g = (Kθ − Kα) / A`, rad/s².
    g_rad_s2: f64,
    /// `Kα`, N m.
    k_alpha_n_m: f64,
    /// `1/A`, 1/(kg m²).
    inv_a: f64,
    /// `ġ`, rad/s³.
    g_rate_rad_s3: f64,
    /// `K̇α`, N m/s.
    k_alpha_rate_n_m_s: f64,
}

impl Drive {
    /// At the impact frame.
    fn of(model: &Model, p: &Params) -> Drive {
        Drive {
            g_rad_s2: p[4],
            k_alpha_n_m: p[5],
            inv_a: p[6] / model.a_kg_m2(),
            g_rate_rad_s3: p[7],
            k_alpha_rate_n_m_s: p[8],
        }
    }

    /// At `tau` from the impact frame: `g + ġ τ`, `Kα + K̇α τ`.
    fn at(&self, tau: f64) -> Drive {
        Drive {
            g_rad_s2: self.g_rad_s2 + self.g_rate_rad_s3 * tau,
            k_alpha_n_m: self.k_alpha_n_m + self.k_alpha_rate_n_m_s * tau,
            ..*self
        }
    }
}

/// The matrix `N` of [`Drive`]'s equations at release angle `α`, as a solver of `N x = v`.
/// Its determinant is `det M / A > 0` for any `A > 0`; past that (`1/A < 0`, which only a
/// noisy fit can try) it may vanish, and the results are then not finite.
fn drive_matrix(model: &Model, d: &Drive, cos_alpha: f64) -> impl Fn(f64, f64) -> (f64, f64) {
    let is = model.params().squaring_inertia_kg_m2;
    let m12 = model.c_kg_m2() * cos_alpha - is;
    let m22 = model.b_kg_m2() + is;
    let (n11, n12) = (1.0 + is * d.inv_a, d.inv_a * m12);
    let det = n11 * m22 - n12 * m12;
    move |v0: f64, v1: f64| ((m22 * v0 - n12 * v1) / det, (n11 * v1 - m12 * v0) / det)
}

/// `(θ̈, φ̈)` under the constant drive `d` (§3, as [`Drive`] writes it).
fn drive_accelerations(
    model: &Model,
    d: &Drive,
    (sin_alpha, cos_alpha): (f64, f64),
    (theta_dot, phi_dot): (f64, f64),
) -> (f64, f64) {
    let cs = model.c_kg_m2() * sin_alpha;
    drive_matrix(model, d, cos_alpha)(
        d.g_rad_s2 - d.inv_a * cs * phi_dot * phi_dot,
        d.k_alpha_n_m + cs * theta_dot * theta_dot,
    )
}

/// `d/dt (θ, φ, θ̇, φ̇)` under the constant drive `d`.
fn rate(model: &Model, d: &Drive, y: &Vector4<f64>) -> Vector4<f64> {
    let (tdd, pdd) = drive_accelerations(model, d, (y[0] - y[1]).sin_cos(), (y[2], y[3]));
    Vector4::new(y[2], y[3], tdd, pdd)
}

/// `d/dt` of the state and of its sensitivities (the variational equations of [`Drive`]'s
/// equations of motion).
///
/// With `a = (θ̈, φ̈) = N⁻¹ r`, `b = 1/A`, `r = (g − b C sin α φ̇², Kα + C sin α θ̇²)`:
/// `∂a/∂α = N⁻¹ (∂r/∂α − ∂N/∂α a)`, and `∂/∂θ = ∂/∂α = −∂/∂φ`; `∂a/∂θ̇ = N⁻¹ (0,
/// 2 C sin α θ̇)`; `∂a/∂φ̇ = N⁻¹ (−2 b C sin α φ̇, 0)`; `∂a/∂g = N⁻¹ (1, 0)`; `∂a/∂Kα =
/// N⁻¹ (0, 1)`; `∂a/∂b = N⁻¹ (−C sin α φ̇² − Is θ̈ − (C cos α − Is) φ̈, 0)`, and
/// `∂b/∂β = 1/A_model`; `∂a/∂ġ = τ ∂a/∂g`, `∂a/∂K̇α = τ ∂a/∂Kα`. `d` is the drive at `tau`.
fn rate_augmented(model: &Model, d: &Drive, tau: f64, x: &Augmented) -> Augmented {
    let y = Vector4::new(x[(0, 0)], x[(1, 0)], x[(2, 0)], x[(3, 0)]);
    let (sin_alpha, cos_alpha) = (y[0] - y[1]).sin_cos();
    let (tdd, pdd) = drive_accelerations(model, d, (sin_alpha, cos_alpha), (y[2], y[3]));
    let solve = drive_matrix(model, d, cos_alpha);
    let c = model.c_kg_m2();
    let is = model.params().squaring_inertia_kg_m2;
    let (cs, cc, b) = (c * sin_alpha, c * cos_alpha, d.inv_a);
    let d_alpha = solve(
        b * (-cc * y[3] * y[3] + cs * pdd),
        cc * y[2] * y[2] + cs * tdd,
    );
    let d_theta_dot = solve(0.0, 2.0 * cs * y[2]);
    let d_phi_dot = solve(-2.0 * b * cs * y[3], 0.0);
    // Constant in time: the columns of g, Kα and β.
    let d_g = solve(1.0, 0.0);
    let d_k_alpha = solve(0.0, 1.0);
    let d_b = solve(-cs * y[3] * y[3] - is * tdd - (cc - is) * pdd, 0.0);
    let d_beta = (d_b.0 / model.a_kg_m2(), d_b.1 / model.a_kg_m2());
    // ∂a/∂(θ, φ, θ̇, φ̇), rows θ̈ and φ̈
    let jac = [
        [d_alpha.0, -d_alpha.0, d_theta_dot.0, d_phi_dot.0],
        [d_alpha.1, -d_alpha.1, d_theta_dot.1, d_phi_dot.1],
    ];
    let mut out = Augmented::zeros();
    out[(0, 0)] = y[2];
    out[(1, 0)] = y[3];
    out[(2, 0)] = tdd;
    out[(3, 0)] = pdd;
    for j in 1..=UNKNOWNS {
        out[(0, j)] = x[(2, j)];
        out[(1, j)] = x[(3, j)];
        for (row, dj) in jac.iter().enumerate() {
            out[(2 + row, j)] = (0..4).map(|l| dj[l] * x[(l, j)]).sum::<f64>();
        }
    }
    let d_g_rate = (tau * d_g.0, tau * d_g.1);
    let d_k_alpha_rate = (tau * d_k_alpha.0, tau * d_k_alpha.1);
    for (col, direct) in [
        (5, d_g),
        (6, d_k_alpha),
        (7, d_beta),
        (8, d_g_rate),
        (9, d_k_alpha_rate),
    ] {
        out[(2, col)] += direct.0;
        out[(3, col)] += direct.1;
    }
    out
}

/// The grip and the head for the state `y`, with the lengths of `model`.
fn positions(model: &Model, y: &Vector4<f64>) -> ([f64; 2], [f64; 2]) {
    let p = model.params();
    let (st, ct) = y[0].sin_cos();
    let (sp, cp) = y[1].sin_cos();
    let grip = [p.arm_length_m * ct, p.arm_length_m * st];
    (
        grip,
        [
            grip[0] + p.club_length_m * cp,
            grip[1] + p.club_length_m * sp,
        ],
    )
}

impl Problem<'_> {
    fn set_params(&mut self, p: &Params) {
        self.p.copy_from(p);
        self.integrate_states();
    }

    /// The residuals; where the trial unknowns make the motion blow up (not finite), a
    /// vector of [`BLOWN_UP_M`] instead, which the minimiser rejects as a step that made
    /// things worse and retreats from.
    fn residuals(&self) -> DVector<f64> {
        let n = self.frames.len();
        let mut r = DVector::zeros(4 * n + PRIOR_ROWS);
        for (i, y) in self.states.iter().enumerate() {
            let (g, h) = positions(self.model, y);
            let (gd, hd) = (self.frames.grip[i], self.frames.head[i]);
            r[4 * i] = g[0] - gd[0];
            r[4 * i + 1] = g[1] - gd[1];
            r[4 * i + 2] = h[0] - hd[0];
            r[4 * i + 3] = h[1] - hd[1];
        }
        r[4 * n] = self.prior_m * (self.p[6] - 1.0);
        r[4 * n + 1] = self.rate_prior_m * self.p[7] / self.rate_scale[0];
        r[4 * n + 2] = self.rate_prior_m * self.p[8] / self.rate_scale[1];
        if !r.iter().all(|x| x.is_finite()) {
            r.fill(BLOWN_UP_M);
        }
        r
    }

    fn jacobian(&self) -> Option<OMatrix<f64, Dyn, U9>> {
        let (model, d) = (self.model, Drive::of(self.model, &self.p));
        let mut x0 = Augmented::zeros();
        for i in 0..4 {
            x0[(i, 0)] = self.p[i];
            x0[(i, 1 + i)] = 1.0;
        }
        let mut states = Vec::with_capacity(self.frames.len());
        self.propagate(
            x0,
            |tau, x| rate_augmented(model, &d.at(tau), tau, x),
            &mut states,
        );
        let (r1, r2) = (model.params().arm_length_m, model.params().club_length_m);
        let n = self.frames.len();
        let mut jac = OMatrix::<f64, Dyn, U9>::zeros(4 * n + PRIOR_ROWS);
        jac[(4 * n, 6)] = self.prior_m;
        jac[(4 * n + 1, 7)] = self.rate_prior_m / self.rate_scale[0];
        jac[(4 * n + 2, 8)] = self.rate_prior_m / self.rate_scale[1];
        for (i, x) in states.iter().enumerate() {
            let (st, ct) = x[(0, 0)].sin_cos();
            let (sp, cp) = x[(1, 0)].sin_cos();
            for j in 0..UNKNOWNS {
                let (dt, dp) = (x[(0, 1 + j)], x[(1, 1 + j)]);
                let dg = [-r1 * st * dt, r1 * ct * dt];
                jac[(4 * i, j)] = dg[0];
                jac[(4 * i + 1, j)] = dg[1];
                jac[(4 * i + 2, j)] = dg[0] - r2 * sp * dp;
                jac[(4 * i + 3, j)] = dg[1] + r2 * cp * dp;
            }
        }
        jac.iter().all(|x| x.is_finite()).then_some(jac)
    }
}

/// The recording's noise, read off the residuals.
struct Noise {
    rms_m: f64,
    grip_rms_m: f64,
    head_rms_m: f64,
    /// Variance per coordinate of the grip's and of the head's errors, m².
    grip_var_m2: f64,
    head_var_m2: f64,
}

/// Unknowns fitted: the pendulum's and the two lengths.
const FITTED: usize = UNKNOWNS + 2;

/// Rows after the markers' residuals: the priors on `β` and on the two rates.
const PRIOR_ROWS: usize = 3;

impl Noise {
    /// From the residuals of `n` frames (the prior's, after them, is not noise).
    fn from_residuals(r: &DVector<f64>, n: usize) -> Noise {
        let (mut grip, mut head) = (0.0, 0.0);
        for i in 0..n {
            grip += r[4 * i].powi(2) + r[4 * i + 1].powi(2);
            head += r[4 * i + 2].powi(2) + r[4 * i + 3].powi(2);
        }
        // The degrees of freedom of each marker: its 2n coordinates less half the unknowns.
        let dof = (2 * n) as f64 - FITTED as f64 / 2.0;
        Noise {
            rms_m: ((grip + head) / (4 * n) as f64).sqrt(),
            grip_rms_m: (grip / (2 * n) as f64).sqrt(),
            head_rms_m: (head / (2 * n) as f64).sqrt(),
            grip_var_m2: grip / dof,
            head_var_m2: head / dof,
        }
    }

    /// The standard deviation of both markers' errors together, m.
    fn pooled_m(&self) -> f64 {
        (0.5 * (self.grip_var_m2 + self.head_var_m2)).sqrt()
    }
}

/// `Σ rᵢ rᵢ₊₁ / Σ rᵢ²` over the frames of each of the four coordinates (0 without residuals).
fn autocorrelation(r: &DVector<f64>, n: usize) -> f64 {
    let (mut lagged, mut total) = (0.0, 0.0);
    for i in 0..n {
        for c in 0..4 {
            let x = r[4 * i + c];
            total += x * x;
            if i + 1 < n {
                lagged += x * r[4 * (i + 1) + c];
            }
        }
    }
    if total > 0.0 {
        lagged / total
    } else {
        0.0
    }
}

/// Smallest singular value of the column-scaled Jacobian kept, relative to the largest:
/// `1e-7`, about the square root of the rounding error of the normal equations.
const SINGULAR_VALUE_FLOOR: f64 = 1e-7;

/// How the unknowns respond to the recording's errors: the column-scaled Jacobian's
/// singular value decomposition `J D = U S Vᵀ` and each residual's variance.
///
/// The least-squares unknowns move by `δp = −D V S⁻¹ Uᵀ e` for marker errors `e`, so a value
/// with gradient `g` moves by `−hᵀ e` with `h = U S⁻¹ Vᵀ D g`, and its variance is
/// `Σ wᵢ hᵢ²` — the sandwich `gᵀ (JᵀJ)⁻¹ JᵀWJ (JᵀJ)⁻¹ g`, computed so that it cannot come out
/// negative, and equal to `σ² gᵀ (JᵀJ)⁻¹ g` when every `wᵢ = σ²`. A direction the recording
/// (nearly) does not determine keeps a huge variance rather than none: its singular value is
/// floored at [`SINGULAR_VALUE_FLOOR`] of the largest, never dropped, so that a value
/// depending on it gets a huge standard error.
struct Sensitivity {
    scale: Params,
    u: DMatrix<f64>,
    /// `S⁻¹ Vᵀ`.
    s_inv_vt: Square,
    variance_m2: DVector<f64>,
}

impl Sensitivity {
    fn new(jac: &OMatrix<f64, Dyn, U9>, noise: &Noise) -> Option<Sensitivity> {
        let mut scaled = DMatrix::from_fn(jac.nrows(), UNKNOWNS, |i, j| jac[(i, j)]);
        let mut scale = Params::zeros();
        for j in 0..UNKNOWNS {
            let norm = scaled.column(j).norm();
            if !(norm > 0.0 && norm.is_finite()) {
                return None; // an unknown the residuals do not depend on at all
            }
            scale[j] = 1.0 / norm;
            scaled.column_mut(j).scale_mut(scale[j]);
        }
        let svd = scaled.svd(true, true);
        let (u, vt) = (svd.u?, svd.v_t?);
        let largest = svd.singular_values.max();
        let floor = SINGULAR_VALUE_FLOOR * largest;
        let s_inv_vt = Square::from_fn(|i, j| vt[(i, j)] / svd.singular_values[i].max(floor));
        // The priors' rows, last, weigh like measurements as noisy as the markers.
        let frames = jac.nrows() / 4;
        let variance_m2 = DVector::from_fn(jac.nrows(), |i, _| match i % 4 {
            _ if i >= 4 * frames => noise.pooled_m().powi(2),
            0 | 1 => noise.grip_var_m2,
            _ => noise.head_var_m2,
        });
        Some(Sensitivity {
            scale,
            u,
            s_inv_vt,
            variance_m2,
        })
    }

    /// One standard error of a value whose gradient with respect to the unknowns is `g`.
    fn standard_error(&self, g: &Params) -> f64 {
        let h = self.influence(g);
        self.covariance(&h, &h).sqrt()
    }

    /// `h = U S⁻¹ Vᵀ D g`: how much each residual moves the value of gradient `g`.
    fn influence(&self, g: &Params) -> DVector<f64> {
        let t = self.s_inv_vt * g.component_mul(&self.scale);
        &self.u * DVector::from_column_slice(t.as_slice())
    }

    /// The covariance `Σ wᵢ hᵢ kᵢ` of two values with influences `h` and `k`.
    fn covariance(&self, h: &DVector<f64>, k: &DVector<f64>) -> f64 {
        // On the slices: nalgebra's element iterators cost several times as much here.
        h.as_slice()
            .iter()
            .zip(k.as_slice())
            .zip(self.variance_m2.as_slice())
            .map(|((hi, ki), w)| w * hi * ki)
            .sum()
    }
}

/// The values at impact that follow from the unknowns in closed form (§2–4, §8).
struct ImpactValues {
    /// `Kθ`, N m; NaN where the fitted `1/A ≤ 0`.
    k_theta_n_m: f64,
    /// `I1`, kg m²; NaN where the fitted `A ≤ M2 R1²` or `1/A ≤ 0`.
    arm_inertia_kg_m2: f64,
    theta_ddot_rad_s2: f64,
    phi_ddot_rad_s2: f64,
    /// Position, velocity, acceleration.
    grip: [[f64; 2]; 3],
    head: [[f64; 2]; 3],
    force_x_n: f64,
    force_y_n: f64,
    force_n: f64,
    moment_of_force_n_m: f64,
    club_torque_n_m: f64,
    club_speed_m_s: f64,
    radius_of_curvature_m: f64,
}

impl ImpactValues {
    /// The values for the unknowns `p`.
    fn at(model: &Model, p: &Params) -> ImpactValues {
        let mp = model.params();
        let d = Drive::of(model, p);
        let (td, pd) = (p[2], p[3]);
        let pose = pose_at(p[0], p[1]);
        let (tdd, pdd) = drive_accelerations(model, &d, (pose.sin_alpha, pose.cos_alpha), (td, pd));
        // Kθ = Kα + g A and I1 = A − M2 R1², where A = 1/(1/A) is positive and finite.
        let a_kg_m2 = if d.inv_a > 0.0 {
            1.0 / d.inv_a
        } else {
            f64::NAN
        };
        let i1 = a_kg_m2 - mp.club_mass_kg * mp.arm_length_m * mp.arm_length_m;
        let (st, ct, sp, cp) = (pose.sin_theta, pose.cos_theta, pose.sin_phi, pose.cos_phi);
        let (r1, r2) = (mp.arm_length_m, mp.club_length_m);
        // A point at distance `r` along a unit vector at angle `(s, c)` turning at `w`, `dw`.
        let arm = |r: f64, (s, c): (f64, f64), w: f64, dw: f64| {
            [
                [r * c, r * s],
                [-r * s * w, r * c * w],
                [-r * (s * dw + c * w * w), r * (c * dw - s * w * w)],
            ]
        };
        let grip = arm(r1, (st, ct), td, tdd);
        let club = arm(r2, (sp, cp), pd, pdd);
        let head: [[f64; 2]; 3] =
            std::array::from_fn(|i| [grip[i][0] + club[i][0], grip[i][1] + club[i][1]]);
        let motion = AngularMotion {
            theta_dot_rad_s: td,
            phi_dot_rad_s: pd,
            theta_ddot_rad_s2: tdd,
            phi_ddot_rad_s2: pdd,
        };
        let f = club_force(model, &pose, &motion); // eqs. 52–55
        let [_, v, a] = head;
        let speed = v[0].hypot(v[1]);
        let cross = (v[0] * a[1] - v[1] * a[0]).abs();
        ImpactValues {
            k_theta_n_m: d.k_alpha_n_m + d.g_rad_s2 * a_kg_m2,
            arm_inertia_kg_m2: if i1 > 0.0 { i1 } else { f64::NAN },
            theta_ddot_rad_s2: tdd,
            phi_ddot_rad_s2: pdd,
            grip,
            head,
            force_x_n: f.x_n,
            force_y_n: f.y_n,
            force_n: f.magnitude_n(),
            moment_of_force_n_m: moment_of_force_n_m(model, (sp, cp), &f),
            club_torque_n_m: mp.club_inertia_cm_kg_m2 * pdd,
            club_speed_m_s: speed,
            // §8: R_c = |Ḣ|³ / |Ḣ × Ḧ|
            radius_of_curvature_m: if cross > 0.0 {
                speed.powi(3) / cross
            } else {
                f64::INFINITY
            },
        }
    }

    /// The values that get a standard error, in [`PendulumUncertainty`]'s order, then those
    /// of [`PendulumFit::kinematics_covariance`] in [`PENDULUM_KINEMATICS_ORDER`].
    fn uncertain(&self, p: &Params) -> [f64; UNCERTAIN] {
        let [g, v, a] = self.grip;
        [
            self.force_n,
            self.moment_of_force_n_m,
            p[5],
            self.k_theta_n_m,
            self.arm_inertia_kg_m2,
            self.club_torque_n_m,
            self.club_torque_n_m - self.moment_of_force_n_m,
            self.theta_ddot_rad_s2,
            self.phi_ddot_rad_s2,
            self.club_speed_m_s,
            self.radius_of_curvature_m,
            g[0],
            v[0],
            a[0],
            g[1],
            v[1],
            a[1],
            p[1],
            p[3],
            self.phi_ddot_rad_s2,
        ]
    }
}

/// One standard error of each value, by the delta method: `sqrt(gᵀ Σ g)` with `g` the
/// value's gradient, by central differences at steps `1e-6` of each unknown's scale.
fn uncertainty(
    model: &Model,
    p: &Params,
    sensitivity: &Sensitivity,
    scale: &Params,
) -> (PendulumUncertainty, [[f64; 9]; 9]) {
    let mut grad = [[0.0; UNKNOWNS]; UNCERTAIN];
    for j in 0..UNKNOWNS {
        let h = 1e-6 * scale[j];
        let (mut up, mut down) = (*p, *p);
        up[j] += h;
        down[j] -= h;
        let values = |q: &Params| ImpactValues::at(model, q).uncertain(q);
        let (hi, lo) = (values(&up), values(&down));
        for (g, (a, b)) in grad.iter_mut().zip(hi.iter().zip(&lo)) {
            g[j] = (a - b) / (2.0 * h);
        }
    }
    let se: [f64; 11] = std::array::from_fn(|i| sensitivity.standard_error(&Params::from(grad[i])));
    let influence: Vec<DVector<f64>> = grad[11..]
        .iter()
        .map(|g| sensitivity.influence(&Params::from(*g)))
        .collect();
    // Symmetric: each pair once.
    let mut kinematics = [[0.0; 9]; 9];
    for a in 0..9 {
        for b in a..9 {
            let c = sensitivity.covariance(&influence[a], &influence[b]);
            kinematics[a][b] = c;
            kinematics[b][a] = c;
        }
    }
    let uncertainty = PendulumUncertainty {
        force_n: se[0],
        moment_of_force_n_m: se[1],
        k_alpha_n_m: se[2],
        k_theta_n_m: defined(se[3]),
        arm_inertia_kg_m2: defined(se[4]),
        club_torque_n_m: se[5],
        club_couple_n_m: se[6],
        theta_ddot_rad_s2: se[7],
        phi_ddot_rad_s2: se[8],
        club_speed_m_s: se[9],
        radius_of_curvature_m: se[10],
    };
    (uncertainty, kinematics)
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
        .all(|x| x.is_finite())
        && !f.radius_of_curvature_m.is_nan()
}

#[cfg(all(test, feature = "testing"))]
#[path = "pendulum_fit_oracle.rs"]
mod oracle;

#[cfg(test)]
mod tests {
    use super::*;

    /// Twenty-one frames 1 ms apart ending at impact (the positions do not enter the
    /// Jacobian).
    fn frames() -> Frames {
        let tau_s: Vec<f64> = (0..=20).map(|i| -0.02 + 0.001 * i as f64).collect();
        let n = tau_s.len();
        Frames {
            t_impact_s: 0.0,
            tau_s,
            grip: vec![[0.7, 0.1]; n],
            head: vec![[1.7, 0.1]; n],
            impact: n - 1,
        }
    }

    /// The equations of motion in `1/A` are §3's: the same accelerations as
    /// `dynamics::accelerations` for `g = (Kθ − Kα)/A`, with and without `Is`.
    #[test]
    fn the_drive_form_is_the_models_equations_of_motion() {
        use crate::dynamics::{accelerations, Couples};
        for is in [0.0, 0.1] {
            let model = Model::new(ModelParams {
                squaring_inertia_kg_m2: is,
                ..ModelParams::default()
            })
            .unwrap();
            let k = Couples {
                k_theta_n_m: 250.0,
                k_alpha_n_m: -45.0,
            };
            let a = model.a_kg_m2();
            let d = Drive {
                g_rad_s2: (k.k_theta_n_m - k.k_alpha_n_m) / a,
                k_alpha_n_m: k.k_alpha_n_m,
                inv_a: 1.0 / a,
                g_rate_rad_s3: 0.0,
                k_alpha_rate_n_m_s: 0.0,
            };
            let angles = 0.7f64.sin_cos();
            let (t, p) = accelerations(&model, &k, angles, (21.0, 43.0));
            let (td, pd) = drive_accelerations(&model, &d, angles, (21.0, 43.0));
            assert!((t - td).abs() < 1e-9 * t.abs().max(1.0), "{t} vs {td}");
            assert!((p - pd).abs() < 1e-9 * p.abs().max(1.0), "{p} vs {pd}");
        }
    }

    /// The variational equations against central differences of the plain integration.
    #[test]
    fn jacobian_matches_differences_of_the_residuals() {
        for is in [0.0, 0.1] {
            let model = Model::new(ModelParams {
                squaring_inertia_kg_m2: is,
                ..ModelParams::default()
            })
            .unwrap();
            let frames = frames();
            let start = Start {
                p: Params::from([0.15, -0.3, 20.0, 45.0, 200.0, -40.0, 0.3, 3000.0, -500.0]),
                scale: Params::from([1.0, 1.0, 45.0, 45.0, 200.0, 200.0, 1.0, 10000.0, 10000.0]),
                omega_rad_s: 45.0,
            };
            let mut problem = Problem::new(&model, &frames, &start, (0.3, CoupleModel::Constant));
            let jac = problem.jacobian().unwrap();
            for j in 0..UNKNOWNS {
                let h = 1e-6 * start.scale[j];
                let mut up = start.p;
                up[j] += h;
                problem.set_params(&up);
                let r_up = problem.residuals();
                let mut down = start.p;
                down[j] -= h;
                problem.set_params(&down);
                let r_down = problem.residuals();
                for i in 0..r_up.len() {
                    let numeric = (r_up[i] - r_down[i]) / (2.0 * h);
                    let tol = 1e-6 * jac.column(j).amax().max(1e-12);
                    assert!(
                        (numeric - jac[(i, j)]).abs() <= tol,
                        "row {i}, column {j}: {numeric} vs {}",
                        jac[(i, j)]
                    );
                }
            }
        }
    }
}
