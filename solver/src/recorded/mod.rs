//! Recorded motion: rigid-body inverse dynamics of a tracked club, and the model held
//! against it (model.md §8; the physics of `POST /inverse`).
//!
//! A [`Recording`] (the readers' type, `nearimpact-recording`'s, re-exported here) is the
//! grip and head marker paths (and optionally the hub's) over time, 2-D in the swing plane
//! or 3-D in the lab, with missing points marked `None`. [`analyze`] turns it into the forces
//! and torques on the club frame by frame and at impact:
//!
//! 1. **Checks** ([`RecordingError`]): equal lengths, one dimension, finite values, a clock
//!    strictly increasing and even to [`SAMPLING_TOLERANCE`], the frame limit.
//! 2. **Gaps** ([`gaps`]): the frames every marker spans; short gaps filled by a
//!    least-squares quintic through the neighbours, longer ones refused by marker and frames.
//! 3. **Rigid club**: the grip-to-head distance may spread by at most
//!    [`InverseOptions::max_length_range_m`].
//! 4. **Impact** ([`detect`]): given, or the frame before ball contact, or the frame of peak
//!    head speed; frames after a contact are dropped.
//! 5. **Smoothing** ([`smooth`]): zero-lag Butterworth, cutoff given or chosen by residual
//!    analysis.
//! 6. **Plane and axes** ([`plane`]): the least-squares swing plane near impact, and the
//!    model's axes in it (hub at the origin, `y` along the head's velocity at impact).
//! 7. **Per frame** ([`club`]): `φ`, `φ̇`, `φ̈`, `F`, `Mα`, `Tα`, `Kα`, speed, path radius
//!    from differences of the filtered paths (and `θ`, `α` with a hub).
//! 8. **At impact** ([`estimate`], [`pendulum`]): an [`ImpactEstimator`] gives the kinematics
//!    and their covariance from the raw (unfiltered) paths, and §8 the loads with a standard
//!    error each. By default ([`EstimatorChoice::Auto`]) it is the model-based
//!    [`PendulumEstimator`] — the constant-couple pendulum fitted to the frames within 30 ms
//!    of impact — when the recording has a hub, and the model-free [`LocalPolynomial`]
//!    without one (the pendulum needs the hub as its pivot). Where the pendulum cannot be
//!    used (the hub accelerates too fast, the fit does not converge, too few frames), the default
//!    falls back to the local polynomial and [`Provenance::fallback`] says why.
//! 9. **Identification** ([`identify`], with a hub): `R1`, `R2`, `x_L`, `δ`, `y`, `ξ`, the
//!    model's [`crate::ImpactState`] for them and the agreement (`E` of §6).
//!
//! **Model-free and model-based** ([`Provenance`]). The frames, the plane, the club check,
//! the filter, the gaps and the hub's motion rest on the recording and rigid-body mechanics
//! alone. The values at impact and the identified inputs (read off the estimator's kinematics
//! at impact) are model-free from the local polynomial and model-based from the pendulum fit,
//! whose other values ([`Analysis::pendulum`]: `Kθ`, the arm's inertia `I1`, `θ̈`, …) come
//! from the pendulum's equations of motion and are model-based always, as is
//! [`Identification::model`], the model's own answer for the identified swing. The accuracy
//! of each estimator is measured in `docs/recorded-accuracy.md`.
//!
//! ```
//! use nearimpact_solver::recorded::{analyze, Dimensions, InverseOptions, Recording, UnitsSource};
//! // A club spinning at 40 rad/s about a grip fixed at the origin, filmed in its plane at
//! // 1000 Hz for 40 ms: the force at the grip is centripetal and there is no couple.
//! let (t_s, head_m) = (0..41)
//!     .map(|i| {
//!         let t = 0.001 * i as f64;
//!         let a = 40.0 * t;
//!         (t, Some([1.092 * a.cos(), 1.092 * a.sin(), 0.0]))
//!     })
//!     .unzip();
//! let rec = Recording {
//!     t_s,
//!     frame_rate_hz: None,
//!     dimensions: Dimensions::Two,
//!     hands_m: vec![Some([0.0, 0.0, 0.0]); 41],
//!     head_m,
//!     hub_m: None,
//!     labels: Vec::new(),
//!     events: Vec::new(),
//!     units_source: UnitsSource::Metres,
//!     warnings: Vec::new(),
//! };
//! let opts = InverseOptions { impact_t_s: Some(0.02), ..InverseOptions::default() };
//! let out = analyze(&rec, &opts)?;
//! let m2_r = 0.382 * 0.661; // M2 ⟨R2⟩ of the default club
//! assert!((out.impact.force_n - m2_r * 1600.0).abs() < 1e-6 * m2_r * 1600.0);
//! assert!(out.impact.k_alpha_n_m.abs() < 1e-6);
//! assert!((out.impact.club_speed_m_s - 40.0 * 1.092).abs() < 1e-9);
//! # Ok::<(), nearimpact_solver::recorded::RecordingError>(())
//! ```
//!
//! ## Layout
//!
//! * [`Recording`], [`Point`], [`Hub`], [`Dimensions`] — the readers' (`nearimpact-recording`,
//!   which reads C3D files and CSV tables into it), taken as they are: the checks borrow the
//!   recording's arrays rather than converting them.
//! * [`input`] — [`InverseOptions`], [`Vector`] (gravity).
//! * [`error`] — [`RecordingError`], each variant naming the field and the frames.
//! * `validate` — the checks of step 1, and [`refuse_odd_point`] for a reader whose form can
//!   mix 2- and 3-coordinate points.
//! * [`gaps`], [`detect`], [`smooth`], [`plane`], [`club`], [`estimate`] (the trait and the
//!   local polynomial), [`pendulum`] (the pendulum fit as an estimator, the hub's motion),
//!   [`identify`] — steps 2–9.
//! * `poly` — the least-squares polynomials shared by the gap filler and the estimator.
//! * `testing` (feature `testing`) — recordings made from the model's own motion.

pub mod circle;
pub mod club;
pub mod detect;
pub mod error;
pub mod estimate;
pub mod gaps;
pub mod identify;
pub mod input;
pub mod pendulum;
pub mod plane;
mod poly;
pub mod smooth;
#[cfg(feature = "testing")]
pub mod testing;
mod validate;

pub use club::{club_loads, ClubKinematics, ClubLoads};
pub use detect::{DetectedBy, CONTACT_DROP, CONTACT_WINDOW_S};
pub use error::RecordingError;
pub use estimate::{
    values_at_impact, Basis, ClubEstimate, EstimatorInput, HubPrior, ImpactEstimator,
    LocalPolynomial, ShaftFit, Uncertainty, COVARIANCE_ORDER,
};
pub use gaps::{FilledGap, GapReport};
pub use identify::{Agreement, Identification, Identified, ModelComparison};
pub use input::{
    EstimatorChoice, FilterChoice, InverseOptions, Vector, DEFAULT_MAX_FRAMES, DEFAULT_MAX_GAP_S,
    DEFAULT_MAX_LENGTH_RANGE_M, DEFAULT_PLANE_WINDOW_S,
};
/// The recording the analysis takes: the readers' own type (`nearimpact-recording`).
pub use nearimpact_recording::{Dimensions, Hub, Point, Recording, UnitsSource};
pub use pendulum::{
    hub_motion, misfit_factor, HubMotion, PendulumEstimate, PendulumEstimator,
    DEFAULT_ESTIMATOR_WINDOW_S, DEFAULT_MAX_HUB_ACCELERATION_M_S2, MISFIT_AUTOCORRELATION_Z,
};
pub use plane::{Axes, PlaneFit};
pub use smooth::{CutoffSource, FilterReport};
pub use validate::{
    refuse_odd_point, OddPoint, MAX_COORDINATE_M, MAX_FRAME_INTERVAL_S, MIN_FRAMES,
    MIN_FRAME_INTERVAL_S, SAMPLING_TOLERANCE,
};

use crate::error::Parameter;
use crate::pendulum_fit::{CoupleModel, PendulumFit};
use poly::PolyDesign;
use smooth::ZeroLag;

/// Degree of the lab-frame fit that places the origin and the provisional axes: `4`.
const LAB_FIT_DEGREE: usize = 4;
/// Span of that fit, s: `0.02`.
const LAB_FIT_SPAN_S: f64 = 0.02;

/// Shortest grip-to-head distance taken for a club, m: `0.1`.
pub const MIN_CLUB_LENGTH_M: f64 = 0.1;

/// One frame of the per-frame inverse dynamics, in the model's in-plane axes, from the
/// filtered paths by differences.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// The frame's number in the recording (0-based).
    pub frame: usize,
    /// Its time, s.
    pub t_s: f64,
    /// Whether a marker's point in it was filled rather than recorded.
    pub filled: bool,
    /// Grip, x, m.
    pub hands_x_m: f64,
    /// Grip, y, m.
    pub hands_y_m: f64,
    /// Head, x, m.
    pub head_x_m: f64,
    /// Head, y, m.
    pub head_y_m: f64,
    /// Club centre of mass, x, m.
    pub cm_x_m: f64,
    /// Club centre of mass, y, m.
    pub cm_y_m: f64,
    /// Head speed, m/s.
    pub head_speed_m_s: f64,
    /// Radius of curvature of the head's path, m; `None` where it is straight.
    pub radius_of_curvature_m: Option<f64>,
    /// `φ`, rad (continuous through the recording, in `(−π, π]` at impact).
    pub phi_rad: f64,
    /// `φ̇`, rad/s.
    pub phi_dot_rad_s: f64,
    /// `φ̈`, rad/s².
    pub phi_ddot_rad_s2: f64,
    /// Force of the hands on the club, x, N.
    pub force_x_n: f64,
    /// Force, y, N.
    pub force_y_n: f64,
    /// `|F|`, N.
    pub force_n: f64,
    /// `Mα`, N m.
    pub moment_of_force_n_m: f64,
    /// `Kα = Tα − Mα`, N m.
    pub k_alpha_n_m: f64,
    /// `Tα = I2,cm φ̈`, N m.
    pub club_torque_n_m: f64,
    /// With a hub: `θ`, the grip's angle from the hub, rad.
    pub theta_rad: Option<f64>,
    /// With a hub: `θ̇`, rad/s.
    pub theta_dot_rad_s: Option<f64>,
    /// With a hub: `θ̈`, rad/s².
    pub theta_ddot_rad_s2: Option<f64>,
    /// With a hub: `α = θ − φ`, rad.
    pub alpha_rad: Option<f64>,
}

/// The values at impact, MacKenzie's numbers, from the estimator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImpactValues {
    /// The impact frame's number in the recording.
    pub frame: usize,
    /// The impact's time, s: the impact frame's, or at a detected contact the touch's, up to
    /// one interval after it.
    pub t_s: f64,
    /// How it was found.
    pub detected_by: DetectedBy,
    /// Head speed, m/s.
    pub club_speed_m_s: f64,
    /// Radius of curvature of the head's path, m; `None` when straight.
    pub radius_of_curvature_m: Option<f64>,
    /// Force of the hands on the club, x, N.
    pub force_x_n: f64,
    /// Force, y, N.
    pub force_y_n: f64,
    /// `|F|`, N.
    pub force_n: f64,
    /// `Mα`, N m.
    pub moment_of_force_n_m: f64,
    /// `Kα`, N m.
    pub k_alpha_n_m: f64,
    /// `Tα`, N m.
    pub club_torque_n_m: f64,
    /// `φ`, rad.
    pub phi_rad: f64,
    /// `φ̇`, rad/s.
    pub phi_dot_rad_s: f64,
    /// `φ̈`, rad/s².
    pub phi_ddot_rad_s2: f64,
    /// Grip, x, m.
    pub hands_x_m: f64,
    /// Grip, y, m.
    pub hands_y_m: f64,
    /// Head, x, m.
    pub head_x_m: f64,
    /// Head, y, m.
    pub head_y_m: f64,
    /// One standard error of each, from the recording's noise.
    pub uncertainty: Uncertainty,
    /// The estimator's name.
    pub estimator: &'static str,
    /// Whether these values are model-free or model-based.
    pub basis: Basis,
}

/// The rigid-club check, over the frames used.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClubCheck {
    /// Mean grip-to-head distance over the recorded frames used, m.
    pub measured_length_m: f64,
    /// Its median, m: the club's length with [`InverseOptions::rigid_club`].
    pub median_length_m: f64,
    /// Its spread, max − min, m.
    pub length_range_m: f64,
    /// The spread allowed, m.
    pub max_length_range_m: f64,
    /// The first frame checked (the recording's numbering).
    pub first_frame: usize,
    /// The last frame checked: the last frame used.
    pub last_frame: usize,
    /// Whether the club was taken as rigid whatever the spread.
    pub rigid_assumed: bool,
}

/// Swaps the grip and head points back in every frame where each is nearer the other
/// marker's point in the frame before (after that frame's own repair) than its own: a
/// recording system that loses the labels for a frame or a few. Continuity alone cannot say
/// which labelling is the right one; the head moves faster than the grip, so where the
/// repaired "head" has travelled less than the "grip", every frame is swapped the other way.
/// Returns the frames swapped.
fn unswap_labels(c: &mut validate::Checked) -> Vec<usize> {
    let mut flip = vec![false; c.t_s.len()];
    let mut previous: Option<([f64; 3], [f64; 3])> = None;
    for (i, (g, h)) in c.hands.iter().zip(c.head.iter()).enumerate() {
        let (Some(g), Some(h)) = (*g, *h) else {
            continue;
        };
        let (g, h) = match previous {
            Some((pg, ph))
                if distance(&h, &pg) + distance(&g, &ph)
                    < distance(&h, &ph) + distance(&g, &pg) =>
            {
                flip[i] = true;
                (h, g)
            }
            _ => (g, h),
        };
        previous = Some((g, h));
    }
    // The path lengths of the repaired tracks.
    let (mut grip_path, mut head_path) = (0.0, 0.0);
    let mut last: Option<([f64; 3], [f64; 3])> = None;
    for (f, (g, h)) in flip.iter().zip(c.hands.iter().zip(c.head.iter())) {
        let (Some(g), Some(h)) = (*g, *h) else {
            last = None;
            continue;
        };
        let (g, h) = if *f { (h, g) } else { (g, h) };
        if let Some((pg, ph)) = last {
            grip_path += distance(&g, &pg);
            head_path += distance(&h, &ph);
        }
        last = Some((g, h));
    }
    if head_path < grip_path {
        for (f, (g, h)) in flip.iter_mut().zip(c.hands.iter().zip(c.head.iter())) {
            if g.is_some() && h.is_some() {
                *f = !*f;
            }
        }
    }
    let mut swapped = Vec::new();
    for (i, f) in flip.iter().enumerate() {
        if *f {
            std::mem::swap(&mut c.hands.to_mut()[i], &mut c.head.to_mut()[i]);
            swapped.push(i);
        }
    }
    swapped
}

/// Something the values need to be read with: a misfit, a disagreement, a rate too low.
#[derive(Debug, Clone, PartialEq)]
pub struct AnalysisWarning {
    /// A short code: [`MODEL_MISFIT`], [`ESTIMATORS_DISAGREE`], [`RATE_TOO_LOW`].
    pub code: &'static str,
    /// What was found, with the numbers, in words.
    pub message: String,
}

/// [`AnalysisWarning::code`] where the pendulum fit's residuals run smoothly through its
/// window (the model does not explain the frames to within their noise) and its standard
/// errors were widened for it: `model_misfit`.
pub const MODEL_MISFIT: &str = "model_misfit";
/// [`AnalysisWarning::code`] where the model-based and model-free values at impact differ by
/// more than [`DISAGREEMENT_Z`] standard errors of their difference: `estimators_disagree`.
pub const ESTIMATORS_DISAGREE: &str = "estimators_disagree";
/// [`AnalysisWarning::code`] where `Kα`'s standard error is over half its value, so that the
/// recording does not tell the couple from its noise: `rate_too_low` (the message names the
/// frame rate that would).
pub const RATE_TOO_LOW: &str = "rate_too_low";
/// [`AnalysisWarning::code`] where grip and head points were swapped back: `labels_swapped`.
pub const LABELS_SWAPPED: &str = "labels_swapped";
/// [`AnalysisWarning::code`] where the detector sees a ball contact other than at the given
/// impact: `contact_elsewhere`.
pub const CONTACT_ELSEWHERE: &str = "contact_elsewhere";
/// [`AnalysisWarning::code`] where a club taken as rigid ([`InverseOptions::rigid_club`])
/// spreads by more than the tolerance: `club_length_spread`.
pub const CLUB_LENGTH_SPREAD: &str = "club_length_spread";

/// How many standard errors of their difference the model-based and model-free values at
/// impact may differ before the answer says so: `2`. The difference's error is taken as
/// `√(SE₁² + SE₂²)`, larger than the truth's for two estimates from the same frames, so the
/// warning errs towards silence.
pub const DISAGREEMENT_Z: f64 = 2.0;

/// The largest `SE(Kα) / |Kα|` given without a [`RATE_TOO_LOW`] warning: `0.5`.
pub const MAX_RELATIVE_SE: f64 = 0.5;

/// The model-free estimate beside the model-based one, as a check on the model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelFreeCheck {
    /// The model-free estimator: `local_polynomial`.
    pub estimator: &'static str,
    /// Its `|F|`, `Mα`, `Kα` at impact, N, N m, N m.
    pub values: [f64; 3],
    /// Their standard errors.
    pub standard_errors: [f64; 3],
    /// The largest of the three differences from the model-based values, in standard errors
    /// of the difference (`√(SE₁² + SE₂²)`).
    pub largest_z: f64,
}

/// Why the default estimator did not give the values at impact.
#[derive(Debug, Clone, PartialEq)]
pub struct EstimatorFallback {
    /// The estimator that could not be used: `pendulum_fit`.
    pub from: &'static str,
    /// Its error (e.g. about [`Parameter::HubPosition`] for a hub that moves too fast).
    pub error: RecordingError,
}

/// Which values of an [`Analysis`] rest on the model's equations of motion and which on the
/// recording and rigid-body mechanics alone.
///
/// Always model-free: [`Analysis::frames`], `plane`, `axes`, `club`, `filter`, `gaps`,
/// `hub_motion`. Always model-based: [`Analysis::pendulum`] and
/// [`Identification::model`] (the model's own state for the identified swing).
#[derive(Debug, Clone, PartialEq)]
pub struct Provenance {
    /// The estimator that gave the values at impact (as [`ImpactValues::estimator`]).
    pub estimator: &'static str,
    /// The basis of [`Analysis::impact`] and [`Analysis::estimate`].
    pub impact: Basis,
    /// The basis of [`Identification::identified`], read off the estimator's kinematics.
    pub identified: Basis,
    /// Where the default (the pendulum fit, with a hub) could not be used and the local
    /// polynomial stood in: why.
    pub fallback: Option<EstimatorFallback>,
    /// With the pendulum fit: how its couples may vary over the window.
    pub couples: Option<CoupleModel>,
    /// With the pendulum fit: the factor its standard errors were multiplied by for a misfit
    /// the residuals show (1 where they look like noise; [`pendulum::misfit_factor`]).
    pub misfit_factor: Option<f64>,
    /// With the default's pendulum fit: the model-free estimate beside it.
    pub model_free_check: Option<ModelFreeCheck>,
    /// The hub estimated from the hands: used as the hub where the recording has none (with
    /// the default estimator), and beside a recorded one as a check.
    pub hands_hub: Option<HandsHub>,
    /// Where the impact was detected (not given): one standard error of the impact's time,
    /// s, which the standard errors at impact include (the values' rates of change in time
    /// times it; [`impact_timing`]).
    pub impact_time_se_s: Option<f64>,
}

/// The time of the values at impact, and its standard error, where the impact was
/// detected (`None` for a given one, whose values are at its frame): from the impact frame,
/// s, and one standard error about that, s, for frames `dt_s` apart.
///
/// * At the peak speed the frame is the nearest the peak, which lies within half a frame of
///   it, uniformly for all the recording knows: `0`, `dt/√12`.
/// * At a contact the frame is the last the ball has not touched, and the touch is read off
///   the speed over the interval after it ([`detect::Contact`]): `f dt`, with the error of
///   `f` from the speeds' noise and [`CONTACT_DURATION_S`] of contact, uniformly within it,
///   taken with it. Where the noise alone leaves `f` no better known than anywhere in the
///   interval, the middle of the interval and `dt/√12`.
fn impact_timing(
    detected_by: DetectedBy,
    contact: Option<detect::Contact>,
    dt_s: f64,
) -> Option<(f64, f64)> {
    let uniform = dt_s / 12f64.sqrt();
    match (detected_by, contact) {
        (DetectedBy::Given, _) => None,
        (DetectedBy::Contact, Some(c)) if c.fraction_se * dt_s < uniform => Some((
            c.fraction * dt_s,
            (c.fraction_se * dt_s).hypot(CONTACT_DURATION_S / 12f64.sqrt()),
        )),
        (DetectedBy::Contact, Some(_)) => Some((0.5 * dt_s, uniform)),
        (DetectedBy::Contact, None) | (DetectedBy::PeakSpeed, _) => Some((0.0, uniform)),
    }
}

/// How long the ball's contact with the head lasts, s: `0.0005` (it takes about a third of
/// the head's speed in half a millisecond): the touch read off the speeds is somewhere in it.
pub const CONTACT_DURATION_S: f64 = 0.0005;

/// The hub estimated from the hands ([`circle`]): the centre of the grip's circle in the
/// swing plane over the frames of the pendulum's window before impact (model-based: the
/// model's arms are a rigid rod about a fixed hub).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandsHub {
    /// First frame fitted (the recording's numbering).
    pub first_frame: usize,
    /// Last frame fitted: the impact frame.
    pub last_frame: usize,
    /// The centre, in the recording's coordinates, m.
    pub centre_m: [f64; 3],
    /// The circle's radius (the arm's length), m.
    pub radius_m: f64,
    /// The centre's two principal standard errors, m, largest first.
    pub centre_se_m: [f64; 2],
    /// RMS distance of the grip from the circle, m.
    pub residual_rms_m: f64,
    /// Its residuals' correlation from frame to frame (towards 1: the grip's path is not a
    /// circle about a fixed point).
    pub residual_autocorrelation: f64,
    /// The arc the grip turns through over the frames, rad.
    pub arc_rad: f64,
    /// Whether it stood in for a hub the recording does not have.
    pub used: bool,
    /// With a recorded hub: its distance from the hub marker at impact, m.
    pub marker_distance_m: Option<f64>,
}

/// Everything [`analyze`] finds.
#[derive(Debug, Clone, PartialEq)]
pub struct Analysis {
    /// The per-frame inverse dynamics, one per frame used (the frames every marker spans, up
    /// to a contact).
    pub frames: Vec<Frame>,
    /// The values at impact.
    pub impact: ImpactValues,
    /// The estimator's kinematics at impact and their covariance.
    pub estimate: ClubEstimate,
    /// The swing plane (lab recordings only).
    pub plane: Option<PlaneFit>,
    /// The model's axes in the recording's coordinates.
    pub axes: Axes,
    /// The rigid-club check.
    pub club: ClubCheck,
    /// The filter applied to the per-frame values.
    pub filter: FilterReport,
    /// Gaps filled and frames dropped.
    pub gaps: GapReport,
    /// Frames dropped after a contact.
    pub frames_after_contact: usize,
    /// With a hub: the model's inputs, its state and the agreement.
    pub identification: Option<Identification>,
    /// Where the pendulum fit gave the values at impact: the whole fit (model-based), in the
    /// model's axes of [`Analysis::axes`] moving with the hub's uniform motion
    /// ([`HubMotion::velocity_m_s`]; velocities, speeds and the path radius are about the
    /// hub) — `Kθ`, the arm's inertia `I1`, `θ`, `θ̇`, `θ̈`, the club's couple `Tα − Mα`
    /// beside the model's `Kα`, the residuals, with standard errors.
    pub pendulum: Option<PendulumFit>,
    /// With a hub: how it moved over the pendulum's window around impact (a marker's:
    /// model-free; the hub from the hands: as the pendulum fit refined it, model-based).
    pub hub_motion: Option<HubMotion>,
    /// Which estimator gave the values at impact, which values are model-based and which
    /// model-free, and why the default was not used where it was not.
    pub provenance: Provenance,
    /// What the values need to be read with ([`AnalysisWarning`]).
    pub warnings: Vec<AnalysisWarning>,
}

/// Analyses a recording with the options' estimator at impact
/// ([`InverseOptions::impact_estimator`]: by default the [`PendulumEstimator`] with a hub,
/// falling back to the [`LocalPolynomial`] where it cannot be used, and the
/// [`LocalPolynomial`] without a hub).
///
/// # Errors
/// The [`RecordingError`] of the first problem found: the checks, a gap too long, a club
/// that is not rigid, too few frames before a contact, `impact_t_s` after a contact or
/// outside the frames every marker spans, a degenerate motion (no plane, a head that does
/// not move at impact, or a result that is not finite); with
/// [`EstimatorChoice::PendulumFit`], those of [`PendulumEstimator::fit`].
pub fn analyze(rec: &Recording, opts: &InverseOptions) -> Result<Analysis, RecordingError> {
    run(rec, opts, None, |_: &[Frame]| ()).map(|(a, ())| a)
}

/// [`analyze`], running `alongside` on the frames as soon as they are known, while the values
/// at impact are still being estimated (the estimate — with a hub, the pendulum fit — is
/// most of an analysis's time). Work on the frames that does not need the values at impact,
/// writing them out say, then costs the caller no time where a core is free.
///
/// `alongside` is not run where the analysis fails before the frames are known, and its
/// answer is dropped where the analysis fails after.
///
/// # Errors
/// Those of [`analyze`].
pub fn analyze_alongside<R: Send>(
    rec: &Recording,
    opts: &InverseOptions,
    alongside: impl FnOnce(&[Frame]) -> R + Send,
) -> Result<(Analysis, R), RecordingError> {
    run(rec, opts, None, alongside)
}

/// Step 8's and step 9's part of an [`Analysis`].
struct AtImpactValues {
    warnings: Vec<AnalysisWarning>,
    impact: ImpactValues,
    estimate: ClubEstimate,
    identification: Option<Identification>,
    pendulum: Option<PendulumFit>,
    hub_motion: Option<HubMotion>,
    provenance: Provenance,
}

/// The estimate at impact and what to say about it.
struct AtImpact {
    estimate: ClubEstimate,
    estimator: &'static str,
    basis: Basis,
    pendulum: Option<PendulumFit>,
    /// The hub's motion the pendulum fit used (a marker's track, or the estimated hub as the
    /// fit refined it).
    hub: Option<HubMotion>,
    fallback: Option<EstimatorFallback>,
    misfit_factor: Option<f64>,
}

/// Step 8's estimator: the caller's, or the options' choice.
fn estimate_at_impact(
    input: &EstimatorInput<'_>,
    opts: &InverseOptions,
    given: Option<&dyn ImpactEstimator>,
) -> Result<AtImpact, RecordingError> {
    let plain = |e: &dyn ImpactEstimator, fallback| -> Result<AtImpact, RecordingError> {
        Ok(AtImpact {
            estimate: e.estimate(input)?,
            estimator: e.name(),
            basis: e.basis(),
            pendulum: None,
            hub: None,
            fallback,
            misfit_factor: None,
        })
    };
    let fitted = |p: PendulumEstimate| AtImpact {
        estimate: p.estimate,
        estimator: opts.pendulum.name(),
        basis: opts.pendulum.basis(),
        pendulum: Some(p.fit),
        hub: Some(p.hub),
        fallback: None,
        misfit_factor: Some(p.misfit_factor),
    };
    if let Some(e) = given {
        return plain(e, None);
    }
    match (opts.impact_estimator, input.hub_m.is_some()) {
        (EstimatorChoice::LocalPolynomial, _) | (EstimatorChoice::Auto, false) => {
            plain(&opts.estimator, None)
        }
        (EstimatorChoice::PendulumFit, _) => opts.pendulum.fit(input).map(fitted),
        (EstimatorChoice::Auto, true) => match opts.pendulum.fit(input) {
            Ok(p) => Ok(fitted(p)),
            Err(e) => plain(
                &opts.estimator,
                Some(EstimatorFallback {
                    from: opts.pendulum.name(),
                    error: e,
                }),
            ),
        },
    }
}

/// The frames `[a, b]` within `reach` frames of `centre` and not past `end`, widened to at
/// least `min_count` frames where the recording allows.
fn frames_around(centre: usize, end: usize, reach: usize, min_count: usize) -> (usize, usize) {
    let mut a = centre.saturating_sub(reach);
    let mut b = (centre + reach).min(end);
    while b - a + 1 < min_count && (a > 0 || b < end) {
        a = a.saturating_sub(1);
        if b < end {
            b += 1;
        }
    }
    (a, b)
}

fn frames_in(time_s: f64, dt_s: f64) -> usize {
    (time_s / dt_s * (1.0 + 1e-9)).floor() as usize
}

fn distance(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// The filled paths of the frames every marker spans.
struct Paths {
    t_s: Vec<f64>,
    hands: Vec<[f64; 3]>,
    head: Vec<[f64; 3]>,
    hub: Option<HubPath>,
    filled: Vec<bool>,
}

enum HubPath {
    Fixed([f64; 3]),
    PerFrame(Vec<[f64; 3]>),
}

/// The usable frames' paths in one set of in-plane axes.
struct InPlane {
    grip: Vec<[f64; 2]>,
    head: Vec<[f64; 2]>,
    hub: Option<Vec<[f64; 2]>>,
}

impl InPlane {
    /// What an estimator is given, for the frames `..=end`.
    fn input<'a>(
        &'a self,
        t_s: &'a [f64],
        end: usize,
        dt_s: f64,
        impact_index: usize,
        model: &'a crate::model::Model,
    ) -> EstimatorInput<'a> {
        EstimatorInput {
            t_s: &t_s[..=end],
            dt_s,
            grip_m: &self.grip,
            head_m: &self.head,
            hub_m: self.hub.as_deref(),
            hub_prior: None,
            impact_index,
            impact_offset_s: 0.0,
            model,
        }
    }
}

/// Step 2: the common span and the gaps.
fn fill_gaps(
    c: &validate::Checked,
    opts: &InverseOptions,
) -> Result<(Paths, GapReport), RecordingError> {
    let n = c.t_s.len();
    let mut tracks: Vec<(Parameter, &[Option<[f64; 3]>])> = vec![
        (Parameter::HandsPosition, &c.hands),
        (Parameter::HeadPosition, &c.head),
    ];
    if let Some(Hub::PerFrame(h)) = &c.hub {
        tracks.push((Parameter::HubPosition, h));
    }
    let (first, last) = gaps::common_span(&tracks)?;
    if last - first + 1 < MIN_FRAMES {
        return Err(RecordingError::TooFewFrames {
            parameter: Parameter::Recording,
            frames: last - first + 1,
            needed: MIN_FRAMES,
            reason: format!(
                "frames {first} to {last} are the only ones between every marker's first and \
                 last point"
            ),
        });
    }
    let max_gap_frames = frames_in(opts.max_gap_s, c.dt_s);
    let mut report = GapReport {
        filled: Vec::new(),
        longest_filled_frames: 0,
        max_gap_frames,
        dropped_at_start: first,
        dropped_at_end: n - 1 - last,
        method: gaps::METHOD,
    };
    let limits = (max_gap_frames, opts.max_gap_s);
    let span = (first, last);
    let (hands, mut filled) = gaps::fill(
        Parameter::HandsPosition,
        &c.hands,
        span,
        c.t_s,
        limits,
        &mut report,
    )?;
    let (head, head_filled) = gaps::fill(
        Parameter::HeadPosition,
        &c.head,
        span,
        c.t_s,
        limits,
        &mut report,
    )?;
    let hub = match &c.hub {
        None => None,
        Some(Hub::Fixed(p)) => Some(HubPath::Fixed(*p)),
        Some(Hub::PerFrame(h)) => {
            let (hub, hub_filled) =
                gaps::fill(Parameter::HubPosition, h, span, c.t_s, limits, &mut report)?;
            for (f, g) in filled.iter_mut().zip(hub_filled) {
                *f |= g;
            }
            Some(HubPath::PerFrame(hub))
        }
    };
    for (f, g) in filled.iter_mut().zip(&head_filled) {
        *f |= g;
    }
    let paths = Paths {
        t_s: c.t_s[first..=last].to_vec(),
        hands,
        head,
        hub,
        filled,
    };
    Ok((paths, report))
}

/// Step 3: the rigid-club check, on the frames used (`first..=last` of the recording) where
/// both grip and head were recorded (filled points are not evidence); with
/// [`InverseOptions::rigid_club`] a spread is no refusal.
fn check_rigid(
    c: &validate::Checked,
    (first, last): (usize, usize),
    opts: &InverseOptions,
) -> Result<ClubCheck, RecordingError> {
    let max_range_m = opts.max_length_range_m;
    let (mut sum, mut count) = (0.0, 0usize);
    let (mut short, mut long) = ((f64::INFINITY, 0), (f64::NEG_INFINITY, 0));
    let mut lengths = Vec::new();
    let pairs = c.hands.iter().zip(c.head.iter()).enumerate();
    for (i, (g, h)) in pairs.skip(first).take(last + 1 - first) {
        if let (Some(g), Some(h)) = (g, h) {
            let l = distance(g, h);
            lengths.push(l);
            sum += l;
            count += 1;
            if l < short.0 {
                short = (l, i);
            }
            if l > long.0 {
                long = (l, i);
            }
        }
    }
    if count == 0 {
        return Err(RecordingError::MarkerMissing {
            parameter: Parameter::HeadPosition,
            reason: "no frame has both a grip and a head point".into(),
        });
    }
    let mean = sum / count as f64;
    if mean < MIN_CLUB_LENGTH_M {
        return Err(RecordingError::Degenerate {
            parameter: Parameter::Club,
            reason: format!(
                "the grip and head points are {mean} m apart on average, less than the \
                 {MIN_CLUB_LENGTH_M} m of any club: are they the same marker?"
            ),
        });
    }
    let range = long.0 - short.0;
    lengths.sort_by(f64::total_cmp);
    let median_length_m = lengths[lengths.len() / 2];
    if range > max_range_m && !opts.rigid_club {
        return Err(RecordingError::NotRigid {
            range_m: range,
            tolerance_m: max_range_m,
            shortest_m: short.0,
            shortest_frame: short.1,
            longest_m: long.0,
            longest_frame: long.1,
        });
    }
    Ok(ClubCheck {
        measured_length_m: mean,
        median_length_m,
        length_range_m: range,
        max_length_range_m: max_range_m,
        first_frame: first,
        last_frame: last,
        rigid_assumed: opts.rigid_club,
    })
}

/// A path filtered, or copied without a filter.
fn filter_path(path: &[[f64; 3]], filter: Option<&ZeroLag>) -> Vec<[f64; 3]> {
    filter.map_or_else(|| path.to_vec(), |f| f.apply_path(path))
}

/// Analyses a recording with a caller's estimator at impact (it replaces the options'
/// choice; [`Analysis::pendulum`] is then empty, whatever the estimator).
///
/// # Errors
/// Those of [`analyze`], and the estimator's own.
pub fn analyze_with(
    rec: &Recording,
    opts: &InverseOptions,
    estimator: &dyn ImpactEstimator,
) -> Result<Analysis, RecordingError> {
    run(rec, opts, Some(estimator), |_: &[Frame]| ()).map(|(a, ())| a)
}

/// The analysis, with `caller`'s estimator if given, and `alongside`'s answer on its frames.
fn run<R: Send>(
    rec: &Recording,
    opts: &InverseOptions,
    caller: Option<&dyn ImpactEstimator>,
    alongside: impl FnOnce(&[Frame]) -> R + Send,
) -> Result<(Analysis, R), RecordingError> {
    let mut c = validate::check(rec, opts)?;
    let mut warnings_before = Vec::new();
    let swapped = unswap_labels(&mut c);
    if let Some(&k) = swapped.first() {
        warnings_before.push(AnalysisWarning {
            code: LABELS_SWAPPED,
            message: format!(
                "the grip and head points were swapped back in {} frame(s), the first frame \
                 {k}: each was nearer the other marker's point in the frame before",
                swapped.len()
            ),
        });
    }
    let (mut paths, gap_report) = fill_gaps(&c, opts)?;
    let first = gap_report.dropped_at_start;
    let dt = c.dt_s;
    let rate_hz = 1.0 / dt;
    let t = &paths.t_s;
    let m = t.len();

    // Step 4: contact, a given impact, and the frames that can be used.
    let speeds = detect::interval_speeds(t, &paths.head);
    let detected = detect::contact_frame(&speeds, dt);
    let given = match opts.impact_t_s {
        None => None,
        Some(ti) => {
            let (t_first, t_last) = (t[0], t[m - 1]);
            if ti < t_first - 0.5 * dt || ti > t_last + 0.5 * dt {
                return Err(RecordingError::InvalidOption {
                    parameter: Parameter::ImpactTime,
                    value: ti,
                    reason: format!(
                        "is outside the frames where every marker is seen, {t_first} s to \
                         {t_last} s"
                    ),
                });
            }
            Some(detect::nearest_frame(t, ti))
        }
    };
    // A given impact overrides the detector: a contact seen before it is taken for a false
    // one (the frames after the given impact are searched again), one seen after it still
    // ends the frames used; either way the answer says so.
    let contact = match (given, detected) {
        (Some(g), Some(k)) if k.frame < g => {
            let later = detect::contact_frame(&speeds[g..], dt).map(|c| detect::Contact {
                frame: g + c.frame,
                ..c
            });
            warnings_before.push(AnalysisWarning {
                code: CONTACT_ELSEWHERE,
                message: format!(
                    "the head's speed drops as at a ball contact at {} s, before the given \
                     impact at {} s: the given impact is used{}",
                    t[k.frame],
                    t[g],
                    later.map_or(String::new(), |j| format!(
                        ", and the frames end at the contact seen at {} s after it",
                        t[j.frame]
                    ))
                ),
            });
            later
        }
        (Some(g), Some(k)) => {
            if k.frame > g {
                warnings_before.push(AnalysisWarning {
                    code: CONTACT_ELSEWHERE,
                    message: format!(
                        "a ball contact is seen at {} s, after the given impact at {} s: the \
                         given impact is used, and no frame after the contact",
                        t[k.frame], t[g]
                    ),
                });
            }
            Some(k)
        }
        (_, k) => k,
    };
    let end = contact.map_or(m - 1, |c| c.frame);
    if end + 1 < MIN_FRAMES {
        return Err(RecordingError::TooFewFrames {
            parameter: Parameter::Recording,
            frames: end + 1,
            needed: MIN_FRAMES,
            reason: format!(
                "frames up to the ball contact at {} s ({:.1} ms at {rate_hz:.0} Hz; the values \
                 at impact need {:.1} ms of frames before it)",
                t[end],
                end as f64 * dt * 1e3,
                (MIN_FRAMES - 1) as f64 * dt * 1e3
            ),
        });
    }
    let centre = given
        .or(contact.map(|c| c.frame))
        .unwrap_or_else(|| detect::peak_frame(&speeds[..end]));

    // Step 3, on the frames used: the rigid club.
    let club = check_rigid(&c, (first, first + end), opts)?;
    if opts.rigid_club {
        // Its direction from the markers, its length their median distance.
        let l = club.median_length_m;
        for (g, h) in paths.hands.iter().zip(paths.head.iter_mut()) {
            let d = [h[0] - g[0], h[1] - g[1], h[2] - g[2]];
            let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            if n > 0.0 {
                *h = [0, 1, 2].map(|i| g[i] + l * d[i] / n);
            }
        }
        if club.length_range_m > club.max_length_range_m {
            warnings_before.push(AnalysisWarning {
                code: CLUB_LENGTH_SPREAD,
                message: format!(
                    "the grip-to-head distance spreads by {:.1} mm over frames {} to {} (more \
                     than the {:.1} mm of a rigid club's markers): the club was taken as rigid, \
                     {:.4} m long (the median)",
                    club.length_range_m * 1e3,
                    club.first_frame,
                    club.last_frame,
                    club.max_length_range_m * 1e3,
                    l
                ),
            });
        }
    }

    // Step 5: the filter.
    let (filter, filter_report) = {
        let (a, b) = frames_around(centre, end, frames_in(smooth::AUTO_WINDOW_S, dt), 16);
        let windows = [&paths.hands[a..=b], &paths.head[a..=b]];
        let noise = smooth::noise_rms(&windows, c.dims);
        let (cutoff, source, noise) = match opts.filter {
            FilterChoice::None => (None, CutoffSource::Unfiltered, noise),
            FilterChoice::CutoffHz(f) => (Some(f), CutoffSource::Given, noise),
            FilterChoice::Auto => {
                let (f, source, noise) = smooth::auto_cutoff(&windows, c.dims, rate_hz);
                (Some(f), source, noise)
            }
        };
        (
            cutoff.and_then(|f| ZeroLag::new(f, rate_hz)),
            FilterReport {
                cutoff_hz: cutoff,
                chosen_by: source,
                noise_rms_m: noise,
            },
        )
    };
    let head_f = filter_path(&paths.head[..=end], filter.as_ref());

    // The impact frame.
    let (impact_index, detected_by) = match (given, contact) {
        (Some(g), _) => (g, DetectedBy::Given),
        (None, Some(k)) => (k.frame, DetectedBy::Contact),
        (None, None) => {
            let mut speed = vec![0.0; end + 1];
            for k in 0..3 {
                let x: Vec<f64> = head_f.iter().map(|p| p[k]).collect();
                let (d1, _) = club::differentiate(&x, dt);
                for (s, v) in speed.iter_mut().zip(d1) {
                    *s += v * v;
                }
            }
            (detect::peak_frame(&speed), DetectedBy::PeakSpeed)
        }
    };

    // Step 6: plane and axes.
    let lab_points = |a: usize, b: usize| -> Vec<[f64; 3]> {
        paths.hands[a..=b]
            .iter()
            .chain(&paths.head[a..=b])
            .copied()
            .collect()
    };
    let (plane, normal) = if c.dims == 3 {
        let (a, b) = frames_around(impact_index, end, frames_in(opts.plane_window_s, dt), 8);
        let fit = plane::fit_plane(&lab_points(a, b))?;
        (Some(fit), fit.normal)
    } else {
        (None, [0.0, 0.0, 1.0])
    };
    // Positions and the head's velocity at impact in the lab, for the origin and the
    // provisional axes: a short quartic, which the refinement below does not depend on.
    let (wa, wb) =
        LocalPolynomial::window(end + 1, impact_index, dt, (LAB_FIT_DEGREE, LAB_FIT_SPAN_S));
    let offsets: Vec<f64> = t[wa..=wb].iter().map(|ti| ti - t[impact_index]).collect();
    let design =
        PolyDesign::new(&offsets, LAB_FIT_DEGREE).ok_or_else(|| RecordingError::TooFewFrames {
            parameter: Parameter::Recording,
            frames: wb - wa + 1,
            needed: LAB_FIT_DEGREE + 3,
            reason: "the polynomial at impact needs this many frames up to the impact".into(),
        })?;
    let local = |path: &[[f64; 3]]| -> ([f64; 3], [f64; 3]) {
        let mut value = [0.0; 3];
        let mut rate = [0.0; 3];
        for k in 0..3 {
            let y: Vec<f64> = path[wa..=wb].iter().map(|p| p[k]).collect();
            let [v, d, _] = design.derivatives_at_origin(&design.fit(&y).0);
            value[k] = v;
            rate[k] = d;
        }
        (value, rate)
    };
    let (head_at, head_velocity) = local(&paths.head);
    // The hub from the hands: the centre of the grip's circle over the pendulum's window
    // before impact, in provisional axes about the grip at impact; where the recording has
    // no hub and the default estimator is asked for, it stands in for one.
    let hub_circle = {
        let pre = plane::axes(&normal, local(&paths.hands).0, &head_at, &head_velocity)?;
        let a = impact_index.saturating_sub(frames_in(opts.pendulum.window_s, dt));
        let points: Vec<[f64; 2]> = paths.hands[a..=impact_index]
            .iter()
            .map(|p| pre.project(p))
            .collect();
        circle::fit_circle(&points).map(|fit| {
            let lift = |v: [f64; 2]| [0, 1, 2].map(|i| v[0] * pre.x_axis[i] + v[1] * pre.y_axis[i]);
            let offset = lift(fit.centre_m);
            let centre_lab = [0, 1, 2].map(|i| pre.origin_m[i] + offset[i]);
            (fit, centre_lab, (first + a, first + impact_index))
        })
    };
    let hub_estimated = paths.hub.is_none()
        && caller.is_none()
        && opts.impact_estimator == EstimatorChoice::Auto
        && hub_circle.is_some();
    if hub_estimated {
        paths.hub = hub_circle.map(|(_, lab, _)| HubPath::Fixed(lab));
    }
    let origin = match &paths.hub {
        Some(HubPath::Fixed(p)) => *p,
        Some(HubPath::PerFrame(h)) => local(h).0,
        None => local(&paths.hands).0,
    };
    // The head's velocity from a Cartesian fit sets provisional axes; the local polynomial of
    // the shaft angle in them, less biased at impact, then sets the final y direction.
    let hands_hub = hub_circle.map(|(fit, lab, (first_frame, last_frame))| HandsHub {
        first_frame,
        last_frame,
        centre_m: lab,
        radius_m: fit.radius_m,
        centre_se_m: fit.principal_errors().map(|(sd, _)| sd),
        residual_rms_m: fit.residual_rms_m,
        residual_autocorrelation: fit.residual_autocorrelation,
        arc_rad: fit.arc_rad,
        used: hub_estimated,
        marker_distance_m: (!hub_estimated && c.hub.is_some()).then(|| distance(&origin, &lab)),
    });
    let provisional = plane::axes(&normal, origin, &head_at, &head_velocity)?;
    let in_plane = |axes: &Axes| -> InPlane {
        let project =
            |path: &[[f64; 3]]| -> Vec<[f64; 2]> { path.iter().map(|p| axes.project(p)).collect() };
        InPlane {
            grip: project(&paths.hands[..=end]),
            head: project(&paths.head[..=end]),
            hub: paths.hub.as_ref().map(|h| match h {
                HubPath::Fixed(p) => vec![axes.project(p); end + 1],
                HubPath::PerFrame(h) => project(&h[..=end]),
            }),
        }
    };
    let first_look = in_plane(&provisional);
    let refined =
        opts.estimator
            .estimate(&first_look.input(t, end, dt, impact_index, &opts.model))?;
    let v = club_loads(&refined.kinematics, &opts.model, [0.0, 0.0]).head_velocity_m_s;
    let (px, py) = (provisional.x_axis, provisional.y_axis);
    let v_lab = [0, 1, 2].map(|i| v[0] * px[i] + v[1] * py[i]);
    let axes = plane::axes(&normal, origin, &head_at, &v_lab)?;
    let InPlane {
        grip: grip2,
        head: head2,
        hub: hub2,
    } = in_plane(&axes);
    let gravity = c
        .gravity_m_s2
        .map(|g| axes.project_vector(&g))
        .unwrap_or([0.0, 0.0]);

    // Steps 7 and 8 at once: the frames, with the caller's work on them, and the values at
    // impact.
    let per_frame = || {
        let project =
            |path: &[[f64; 3]]| -> Vec<[f64; 2]> { path.iter().map(|p| axes.project(p)).collect() };
        let hands_f = filter_path(&paths.hands[..=end], filter.as_ref());
        let hub_f = match &paths.hub {
            Some(HubPath::PerFrame(h)) => Some(filter_path(&h[..=end], filter.as_ref())),
            _ => None,
        };
        let grip2_f = project(&hands_f);
        let head2_f = project(&head_f);
        let kinematics = club::frame_kinematics(&grip2_f, &head2_f, dt, impact_index);
        let arm = hub2.as_ref().map(|fixed_or_raw| {
            let hub_path: Vec<[f64; 2]> = match &hub_f {
                Some(h) => project(h),
                None => fixed_or_raw.clone(),
            };
            let rel: Vec<[f64; 2]> = grip2_f
                .iter()
                .zip(&hub_path)
                .map(|(g, o)| [g[0] - o[0], g[1] - o[1]])
                .collect();
            let theta = club::unwrapped_angles(&rel, impact_index);
            let (d1, d2) = club::differentiate(&theta, dt);
            (theta, d1, d2)
        });
        let frames: Vec<Frame> = kinematics
            .iter()
            .enumerate()
            .map(|(i, kin)| {
                let l = club_loads(kin, &opts.model, gravity);
                let theta = arm.as_ref().map(|(a, _, _)| a[i]);
                Frame {
                    frame: first + i,
                    t_s: t[i],
                    filled: paths.filled[i],
                    hands_x_m: kin.grip_m[0],
                    hands_y_m: kin.grip_m[1],
                    head_x_m: l.head_m[0],
                    head_y_m: l.head_m[1],
                    cm_x_m: l.cm_m[0],
                    cm_y_m: l.cm_m[1],
                    head_speed_m_s: l.head_speed_m_s,
                    radius_of_curvature_m: l.radius_of_curvature_m,
                    phi_rad: kin.phi_rad,
                    phi_dot_rad_s: kin.phi_dot_rad_s,
                    phi_ddot_rad_s2: kin.phi_ddot_rad_s2,
                    force_x_n: l.force_n[0],
                    force_y_n: l.force_n[1],
                    force_n: l.force_magnitude_n,
                    moment_of_force_n_m: l.moment_of_force_n_m,
                    k_alpha_n_m: l.k_alpha_n_m,
                    club_torque_n_m: l.club_torque_n_m,
                    theta_rad: theta,
                    theta_dot_rad_s: arm.as_ref().map(|(_, d, _)| d[i]),
                    theta_ddot_rad_s2: arm.as_ref().map(|(_, _, d)| d[i]),
                    alpha_rad: theta.map(|th| th - kin.phi_rad),
                }
            })
            .collect();

        let along = alongside(&frames);
        (frames, along)
    };
    // Where the impact lies after its frame, and its time's error: the estimators give their
    // values there.
    let impact_time = impact_timing(detected_by, contact, dt);
    let impact_offset_s = impact_time.map_or(0.0, |(offset_s, _)| offset_s);
    // The hub from the hands, for the pendulum fit to refine.
    let hub_prior = hub_estimated.then_some(HubPrior {
        velocity_sd_m_s: pendulum::HUB_VELOCITY_PRIOR_SD_M_S,
    });
    let at_impact = || -> Result<AtImpactValues, RecordingError> {
        let input = EstimatorInput {
            t_s: &t[..=end],
            dt_s: dt,
            grip_m: &grip2,
            head_m: &head2,
            hub_m: hub2.as_deref(),
            hub_prior,
            impact_index,
            impact_offset_s,
            model: &opts.model,
        };
        let hub_motion = input
            .hub_m
            .and_then(|_| pendulum::hub_motion(&input, opts.pendulum.window_s));
        // The estimate and the model-free check at once, each on its own core where one is
        // free; the check is dropped where the estimate turns out not model-based.
        let check_wanted = caller.is_none()
            && opts.impact_estimator == EstimatorChoice::Auto
            && input.hub_m.is_some();
        let (at, free) = rayon::join(
            || estimate_at_impact(&input, opts, caller),
            || {
                check_wanted
                    .then(|| opts.estimator.estimate(&input).ok())
                    .flatten()
            },
        );
        let AtImpact {
            estimate,
            estimator,
            basis,
            pendulum,
            hub,
            fallback,
            misfit_factor,
        } = at?;
        let hub_motion = hub.or(hub_motion);
        let mut estimate = estimate;
        // The check compares values at the same frame, which the impact's time moves alike.
        let (_, frame_uncertainty) = values_at_impact(&estimate, &opts.model, gravity);
        // A detected impact's time: the kinematics' rates of change times its error, added to
        // their covariance. The pendulum fit gives the rates along its motion (the hub's
        // track, a quadratic, adds no jerk); another estimator's are its estimates at the
        // neighbouring frames differenced.
        let timing = impact_time.and_then(|(_, se_t)| {
            let k = &estimate.kinematics;
            let rates = match pendulum.as_ref() {
                Some(fit) => Some([
                    k.grip_velocity_m_s[0],
                    k.grip_acceleration_m_s2[0],
                    fit.kinematics_rate[2],
                    k.grip_velocity_m_s[1],
                    k.grip_acceleration_m_s2[1],
                    fit.kinematics_rate[5],
                    k.phi_dot_rad_s,
                    k.phi_ddot_rad_s2,
                    fit.kinematics_rate[8],
                ]),
                None => {
                    let e: &dyn ImpactEstimator = caller.unwrap_or(&opts.estimator);
                    let at = |j: usize| {
                        e.estimate(&EstimatorInput {
                            impact_index: j,
                            ..input
                        })
                        .ok()
                        .map(|x| estimate::to_vector(&x.kinematics))
                    };
                    let here = estimate::to_vector(k);
                    let i = impact_index;
                    let (before, after) = (
                        i.checked_sub(1).and_then(at),
                        (i < end).then(|| at(i + 1)).flatten(),
                    );
                    match (before, after) {
                        (Some(b), Some(a)) => Some(std::array::from_fn(|m| {
                            (a[m] - b[m]) / (t[i + 1] - t[i - 1])
                        })),
                        (Some(b), None) => Some(std::array::from_fn(|m| {
                            (here[m] - b[m]) / (t[i] - t[i - 1])
                        })),
                        (None, Some(a)) => Some(std::array::from_fn(|m| {
                            (a[m] - here[m]) / (t[i + 1] - t[i])
                        })),
                        (None, None) => None,
                    }
                }
            };
            rates
                .filter(|r: &[f64; 9]| r.iter().all(|x| x.is_finite()))
                .map(|r| (se_t, r))
        });
        if let Some((se_t, r)) = timing {
            for (i, row) in estimate.covariance.iter_mut().enumerate() {
                for (j, v) in row.iter_mut().enumerate() {
                    *v += se_t * se_t * r[i] * r[j];
                }
            }
        }
        let estimate = estimate;
        let (loads, uncertainty) = values_at_impact(&estimate, &opts.model, gravity);
        let mut warnings = warnings_before.clone();
        if let Some(f) = misfit_factor.filter(|f| *f > 1.0) {
            let rho = pendulum.map_or(f64::NAN, |p| p.residual_autocorrelation);
            warnings.push(AnalysisWarning {
                code: MODEL_MISFIT,
                message: format!(
                    "the pendulum fit's residuals are correlated from frame to frame ({rho:.2}): \
                     the model does not explain the frames to within their noise, and the \
                     standard errors at impact were multiplied by {f:.2} for it"
                ),
            });
        }
        // The model-free estimate beside the default's model-based one.
        let model_free_check = free
            .filter(|_| caller.is_none() && basis == Basis::ModelBased)
            .map(|free| {
                let (l, u) = values_at_impact(&free, &opts.model, gravity);
                let values = [l.force_magnitude_n, l.moment_of_force_n_m, l.k_alpha_n_m];
                let standard_errors = [u.force_n, u.moment_of_force_n_m, u.k_alpha_n_m];
                let based = [
                    (loads.force_magnitude_n, frame_uncertainty.force_n),
                    (
                        loads.moment_of_force_n_m,
                        frame_uncertainty.moment_of_force_n_m,
                    ),
                    (loads.k_alpha_n_m, frame_uncertainty.k_alpha_n_m),
                ];
                let largest_z = based
                    .iter()
                    .zip(values.iter().zip(&standard_errors))
                    .map(|((v, e), (w, f))| (v - w).abs() / e.hypot(*f))
                    .fold(0.0, f64::max);
                ModelFreeCheck {
                    estimator: opts.estimator.name(),
                    values,
                    standard_errors,
                    largest_z,
                }
            });
        if let Some(c) = model_free_check.filter(|c| c.largest_z > DISAGREEMENT_Z) {
            warnings.push(AnalysisWarning {
                code: ESTIMATORS_DISAGREE,
                message: format!(
                    "the model-based values at impact (Kα {:.1} ± {:.1} N m, F {:.0} ± {:.0} N) and \
                     the model-free ones of the {} (Kα {:.1} ± {:.1} N m, F {:.0} ± {:.0} N) \
                     differ by up to {:.1} standard errors: the swing departs from the model \
                     in a way its fit does not show, or the model-free estimate is biased",
                    loads.k_alpha_n_m,
                    uncertainty.k_alpha_n_m,
                    loads.force_magnitude_n,
                    uncertainty.force_n,
                    c.estimator,
                    c.values[2],
                    c.standard_errors[2],
                    c.values[0],
                    c.standard_errors[0],
                    c.largest_z
                ),
            });
        }
        let relative = uncertainty.k_alpha_n_m / loads.k_alpha_n_m.abs();
        if relative.is_nan() || relative > MAX_RELATIVE_SE {
            // The standard error falls as the square root of the number of frames.
            let needed = rate_hz * (relative / MAX_RELATIVE_SE).powi(2);
            warnings.push(AnalysisWarning {
                code: RATE_TOO_LOW,
                message: format!(
                    "Kα at impact, {:.1} ± {:.1} N m, cannot be told from the recording's noise \
                     and the model's error (its standard error is over half its value): at this \
                     noise the recording would need about {:.0} Hz instead of {:.0} Hz",
                    loads.k_alpha_n_m,
                    uncertainty.k_alpha_n_m,
                    needed.min(1e6),
                    rate_hz
                ),
            });
        }
        let k = &estimate.kinematics;
        let impact = ImpactValues {
            frame: first + impact_index,
            t_s: t[impact_index] + impact_offset_s,
            detected_by,
            club_speed_m_s: loads.head_speed_m_s,
            radius_of_curvature_m: loads.radius_of_curvature_m,
            force_x_n: loads.force_n[0],
            force_y_n: loads.force_n[1],
            force_n: loads.force_magnitude_n,
            moment_of_force_n_m: loads.moment_of_force_n_m,
            k_alpha_n_m: loads.k_alpha_n_m,
            club_torque_n_m: loads.club_torque_n_m,
            phi_rad: k.phi_rad,
            phi_dot_rad_s: k.phi_dot_rad_s,
            phi_ddot_rad_s2: k.phi_ddot_rad_s2,
            hands_x_m: k.grip_m[0],
            hands_y_m: k.grip_m[1],
            head_x_m: loads.head_m[0],
            head_y_m: loads.head_m[1],
            uncertainty,
            estimator,
            basis,
        };

        // Step 9: with a hub.
        let identification = paths
            .hub
            .as_ref()
            .map(|_| identify::identify(&estimate, &loads, &opts.model));

        Ok(AtImpactValues {
            warnings,
            impact,
            estimate,
            identification,
            pendulum,
            hub_motion,
            provenance: Provenance {
                estimator,
                impact: basis,
                identified: basis,
                fallback,
                couples: pendulum.map(|p| p.couples),
                hands_hub,
                misfit_factor,
                model_free_check,
                impact_time_se_s: timing.map(|(se_t, _)| se_t),
            },
        })
    };
    let (at_impact, (frames, along)) = rayon::join(at_impact, per_frame);
    let AtImpactValues {
        warnings,
        impact,
        estimate,
        identification,
        pendulum,
        hub_motion,
        provenance,
    } = at_impact?;
    let analysis = Analysis {
        frames,
        impact,
        estimate,
        plane,
        axes,
        club,
        filter: filter_report,
        gaps: gap_report,
        frames_after_contact: m - 1 - end,
        identification,
        pendulum,
        hub_motion,
        provenance,
        warnings,
    };
    if !is_finite(&analysis) {
        return Err(RecordingError::Degenerate {
            parameter: Parameter::Recording,
            reason: "the recording's numbers lead to a result that is not finite".into(),
        });
    }
    Ok((analysis, along))
}

/// Whether every number of the frames and the values at impact is finite.
fn is_finite(a: &Analysis) -> bool {
    let i = &a.impact;
    let u = &i.uncertainty;
    let impact = [
        i.club_speed_m_s,
        i.radius_of_curvature_m.unwrap_or(0.0),
        i.force_x_n,
        i.force_y_n,
        i.force_n,
        i.moment_of_force_n_m,
        i.k_alpha_n_m,
        i.club_torque_n_m,
        i.phi_rad,
        i.phi_dot_rad_s,
        i.phi_ddot_rad_s2,
        i.hands_x_m,
        i.hands_y_m,
        i.head_x_m,
        i.head_y_m,
        u.force_n,
        u.moment_of_force_n_m,
        u.k_alpha_n_m,
        u.club_torque_n_m,
        u.club_speed_m_s,
    ];
    let frame_ok = |f: &Frame| {
        [
            f.hands_x_m,
            f.hands_y_m,
            f.head_x_m,
            f.head_y_m,
            f.cm_x_m,
            f.cm_y_m,
            f.head_speed_m_s,
            f.radius_of_curvature_m.unwrap_or(0.0),
            f.phi_rad,
            f.phi_dot_rad_s,
            f.phi_ddot_rad_s2,
            f.force_x_n,
            f.force_y_n,
            f.force_n,
            f.moment_of_force_n_m,
            f.k_alpha_n_m,
            f.club_torque_n_m,
            f.theta_rad.unwrap_or(0.0),
            f.theta_dot_rad_s.unwrap_or(0.0),
            f.theta_ddot_rad_s2.unwrap_or(0.0),
            f.alpha_rad.unwrap_or(0.0),
        ]
        .iter()
        .all(|v| v.is_finite())
    };
    impact.iter().all(|v| v.is_finite()) && a.frames.iter().all(frame_ok)
}
