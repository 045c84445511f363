//! What `POST /inverse` answers: the analysis of a recording, in the API's names.

use nearimpact_solver::recorded::{self as recorded, Analysis};
use nearimpact_solver::PendulumFit;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use super::frames_json::frame_pieces;
use super::request::ImpactEstimatorSpec;
use crate::error::FieldError;
use crate::schema::ImpactState;

/// The analysis of a recorded swing.
///
/// Which values rest on what (`provenance` lists the blocks): `frames`, `plane`, `axes`,
/// `club`, `filter`, `gaps` and, with a hub marker, `hub_motion` are **model-free** (the
/// recording and rigid-body mechanics alone); `impact` and `identified` are model-free from
/// the `local_polynomial` estimator and **model-based** from the `pendulum_fit` (the
/// default); `pendulum`, `model` and `agreement` are model-based always, and so is
/// `hub_motion` for the hub from the hands.
#[derive(Debug, Clone, Serialize, ToSchema)]
#[schema(example = crate::schema::examples::inverse_response)]
pub struct InverseResponse {
    /// One record per frame used (the frames every marker spans, up to a ball contact), in
    /// the swing plane's coordinates.
    pub frames: Vec<FrameRecord>,
    /// Everything else.
    #[serde(flatten)]
    pub results: InverseResults,
}

/// Everything `POST /inverse` answers but the frames.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct InverseResults {
    /// The values at impact, MacKenzie's numbers with their standard errors. The
    /// block can be posted to `POST /fit` as its `measured` as it is.
    pub impact: ImpactValues,
    /// Which estimator gave the values at impact, and which blocks are model-free and which
    /// model-based.
    pub provenance: Provenance,
    /// What the values need to be read with: a misfit of the model, a disagreement between
    /// the model-based and model-free values, a frame rate too low to tell the couple.
    pub warnings: Vec<InverseWarning>,
    /// Where the pendulum fit gave the values at impact: the whole fit (model-based).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub pendulum: Option<PendulumReport>,
    /// With a hub: how it moved over the frames within 30 ms of impact (model-free).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub hub_motion: Option<HubMotion>,
    /// The swing plane fitted to the motion near impact (3-D recordings only).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub plane: Option<Plane>,
    /// The swing plane's axes in the recording's coordinates.
    pub axes: PlaneAxes,
    /// The rigid-club check.
    pub club: Club,
    /// The low-pass filter applied to the per-frame values.
    pub filter: Filter,
    /// The frames used and the gaps filled.
    pub gaps: Gaps,
    /// With a hub: the model's inputs read off the recording at impact (model-free).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub identified: Option<Identified>,
    /// With a hub, where the model can make the identified swing: the model's impact state
    /// for it, with the measured arm and club lengths and the request's club and arm inertia
    /// (model-based).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub model: Option<ImpactState>,
    /// With a hub, where the model can make the identified swing: how the model's force,
    /// moment and couple differ from the recording's.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub agreement: Option<Agreement>,
    /// With a hub, where the model cannot make the identified swing: which of its inputs
    /// rules it out, and why (the head past the end of the accessible line, `δ ≤ 0`, a
    /// straight path, …).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub model_error: Option<FieldError>,
    /// The recording as it was read.
    pub source: Source,
}

/// One frame of the inverse dynamics (model.md §8), from the filtered paths by differences.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, ToSchema)]
pub struct FrameRecord {
    /// The frame's time, s, on the recording's clock.
    pub t_s: f64,
    /// The frame's number in the recording, from 0.
    pub frame: usize,
    /// Whether a marker's point in it was filled rather than recorded.
    pub filled: bool,
    /// The grip, x, m.
    pub hands_x_m: f64,
    /// The grip, y, m.
    pub hands_y_m: f64,
    /// The club head, x, m.
    pub head_x_m: f64,
    /// The club head, y, m.
    pub head_y_m: f64,
    /// The club's centre of mass, x, m.
    pub cm_x_m: f64,
    /// The club's centre of mass, y, m.
    pub cm_y_m: f64,
    /// The head's speed, m/s.
    pub head_speed_m_s: f64,
    /// The radius of curvature of the head's path, m; `null` where it is straight.
    pub radius_of_curvature_m: Option<f64>,
    /// `φ`, the club's angle from the x axis, rad.
    pub phi_rad: f64,
    /// `φ̇`, rad/s.
    pub phi_dot_rad_s: f64,
    /// `φ̈`, rad/s².
    pub phi_ddot_rad_s2: f64,
    /// The force of the hands on the club, x, N.
    pub force_x_n: f64,
    /// The force, y, N.
    pub force_y_n: f64,
    /// `|F|`, N.
    pub force_n: f64,
    /// `Mα`, the moment of the force about the club's centre of mass, N m.
    pub moment_of_force_n_m: f64,
    /// `Kα = Tα − Mα`, the couple at the hands, N m.
    pub k_alpha_n_m: f64,
    /// `Tα = I2,cm φ̈`, the club's total torque about its centre of mass, N m.
    pub club_torque_n_m: f64,
    /// With a hub: `θ`, the grip's angle from the hub, rad.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub theta_rad: Option<f64>,
    /// With a hub: `θ̇`, rad/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub theta_dot_rad_s: Option<f64>,
    /// With a hub: `θ̈`, rad/s².
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub theta_ddot_rad_s2: Option<f64>,
    /// With a hub: `α = θ − φ`, rad.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub alpha_rad: Option<f64>,
}

impl From<&recorded::Frame> for FrameRecord {
    fn from(f: &recorded::Frame) -> Self {
        FrameRecord {
            t_s: f.t_s,
            frame: f.frame,
            filled: f.filled,
            hands_x_m: f.hands_x_m,
            hands_y_m: f.hands_y_m,
            head_x_m: f.head_x_m,
            head_y_m: f.head_y_m,
            cm_x_m: f.cm_x_m,
            cm_y_m: f.cm_y_m,
            head_speed_m_s: f.head_speed_m_s,
            radius_of_curvature_m: f.radius_of_curvature_m,
            phi_rad: f.phi_rad,
            phi_dot_rad_s: f.phi_dot_rad_s,
            phi_ddot_rad_s2: f.phi_ddot_rad_s2,
            force_x_n: f.force_x_n,
            force_y_n: f.force_y_n,
            force_n: f.force_n,
            moment_of_force_n_m: f.moment_of_force_n_m,
            k_alpha_n_m: f.k_alpha_n_m,
            club_torque_n_m: f.club_torque_n_m,
            theta_rad: f.theta_rad,
            theta_dot_rad_s: f.theta_dot_rad_s,
            theta_ddot_rad_s2: f.theta_ddot_rad_s2,
            alpha_rad: f.alpha_rad,
        }
    }
}

/// How the impact was found, and whether values rest on the recording alone or also on
/// the model: the solver's own, serialized as they are.
pub use recorded::{Agreement, Basis, DetectedBy};

/// The values at impact: MacKenzie's numbers, from the impact estimator (not from the
/// filtered per-frame differences, which are at their worst at the end of a recording cut at
/// ball contact). Every field is also accepted by `POST /fit`'s `measured`, which reads
/// `force_n`, `moment_of_force_n_m`, `k_alpha_n_m` and `club_speed_m_s`.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct ImpactValues {
    /// The impact's time, s, on the recording's clock: the impact frame's, or at a detected
    /// ball contact the touch's, read off the head's speed, up to one interval after the last
    /// frame before it.
    pub t_s: f64,
    /// How the impact was found.
    pub detected_by: DetectedBy,
    /// The head's speed, m/s.
    pub club_speed_m_s: f64,
    /// The radius of curvature of the head's path, m (absent when straight).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub radius_of_curvature_m: Option<f64>,
    /// `|F|`, the force of the hands on the club, N.
    pub force_n: f64,
    /// `Mα`, its moment about the club's centre of mass, N m.
    pub moment_of_force_n_m: f64,
    /// `Kα`, the couple at the hands, N m (negative for a swing like MacKenzie's golfer's).
    pub k_alpha_n_m: f64,
    /// `Tα = Mα + Kα`, the club's total torque about its centre of mass, N m.
    pub club_torque_n_m: f64,
    /// One standard error of each value, from the recording's noise.
    pub uncertainty: Uncertainty,
    /// The estimator of the kinematics at impact: `local_polynomial` (model-free) or the
    /// constant-couple pendulum fit (model-based).
    pub estimator: String,
    /// Whether the values at impact are model-free or model-based.
    pub basis: Basis,
}

/// One standard error of each value at impact, from the recording's noise (the estimator's
/// residuals, propagated), with what the estimator's choice of span let through as bias.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Uncertainty {
    /// Of `force_n`, N.
    pub force_n: f64,
    /// Of `moment_of_force_n_m`, N m.
    pub moment_of_force_n_m: f64,
    /// Of `k_alpha_n_m`, N m.
    pub k_alpha_n_m: f64,
    /// Of `club_torque_n_m`, N m.
    pub club_torque_n_m: f64,
    /// Of `club_speed_m_s`, m/s.
    pub club_speed_m_s: f64,
}

impl From<&recorded::ImpactValues> for ImpactValues {
    fn from(i: &recorded::ImpactValues) -> Self {
        let u = &i.uncertainty;
        ImpactValues {
            t_s: i.t_s,
            detected_by: i.detected_by,
            club_speed_m_s: i.club_speed_m_s,
            radius_of_curvature_m: i.radius_of_curvature_m,
            force_n: i.force_n,
            moment_of_force_n_m: i.moment_of_force_n_m,
            k_alpha_n_m: i.k_alpha_n_m,
            club_torque_n_m: i.club_torque_n_m,
            uncertainty: Uncertainty {
                force_n: u.force_n,
                moment_of_force_n_m: u.moment_of_force_n_m,
                k_alpha_n_m: u.k_alpha_n_m,
                club_torque_n_m: u.club_torque_n_m,
                club_speed_m_s: u.club_speed_m_s,
            },
            estimator: i.estimator.to_string(),
            basis: i.basis,
        }
    }
}

/// Which estimator gave the values at impact, and what rests on what.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct Provenance {
    /// The request's `impact_estimator` (default `auto`).
    pub requested: ImpactEstimatorSpec,
    /// The estimator that gave `impact`: `local_polynomial` or `pendulum_fit`.
    pub estimator: String,
    /// Whether `impact` is model-free or model-based.
    pub impact: Basis,
    /// Whether `identified` is (it is read off the estimator's kinematics at impact).
    pub identified: Basis,
    /// The response's blocks that rest on the recording and rigid-body mechanics alone.
    pub model_free: Vec<String>,
    /// The response's blocks that also rest on the model's equations of motion.
    pub model_based: Vec<String>,
    /// With `auto` and a hub, where the pendulum fit could not be used and the local
    /// polynomial gave the values instead: why.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub fallback: Option<Fallback>,
    /// With the pendulum fit: how its couples may vary over its window, `linear` (each a
    /// straight line in time, the default) or `constant` (the paper's model).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub couples: Option<String>,
    /// With the pendulum fit: the factor its standard errors were multiplied by because its
    /// residuals run smoothly from frame to frame (the model does not explain the frames to
    /// within their noise); 1 where they look like noise.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub misfit_factor: Option<f64>,
    /// Where the impact was detected (not given): one standard error of its time, s — at the
    /// peak speed `dt/√12` about the frame taken, at a ball contact the touch's, from the
    /// speeds' noise and half a millisecond of contact — which the standard errors at impact
    /// include (the values' rates of change in time times it).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub impact_time_se_s: Option<f64>,
    /// With `auto` and the pendulum fit: the model-free estimate beside it, as a check.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub model_free_check: Option<ModelFreeCheck>,
    /// Where the hub (the model's pivot) came from: `marker` (the recording's), `hands`
    /// (estimated from the grip's circle: the recording has no hub), or `none`.
    pub hub: HubSource,
    /// The hub estimated from the hands (with a hub marker too, beside it as a check).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub hands_hub: Option<HandsHub>,
}

/// Where the hub came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum HubSource {
    /// The recording's hub marker (or fixed point).
    Marker,
    /// The centre of the grip's circle before impact (`hands_hub`).
    Hands,
    /// No hub: the values at impact are model-free.
    None,
}

/// The model-free values at impact beside the model-based ones.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct ModelFreeCheck {
    /// The model-free estimator: `local_polynomial`.
    pub estimator: String,
    /// Its `|F|`, N.
    pub force_n: f64,
    /// Its `Mα`, N m.
    pub moment_of_force_n_m: f64,
    /// Its `Kα`, N m.
    pub k_alpha_n_m: f64,
    /// One standard error of each.
    pub uncertainty: CheckUncertainty,
    /// The largest of the three differences from `impact`, in standard errors of the
    /// difference (`√(SE₁² + SE₂²)`); over 2 the answer warns (`estimators_disagree`).
    pub largest_z: f64,
}

/// One standard error of each value of a [`ModelFreeCheck`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, ToSchema)]
pub struct CheckUncertainty {
    /// Of `|F|`, N.
    pub force_n: f64,
    /// Of `Mα`, N m.
    pub moment_of_force_n_m: f64,
    /// Of `Kα`, N m.
    pub k_alpha_n_m: f64,
}

/// The hub estimated from the hands: the centre of the circle the grip runs along in the
/// swing plane over the frames before impact (model-based: the model's arms are a rigid rod
/// about a fixed hub).
// A copy of the solver's: the answer leaves out its residuals' autocorrelation, a test of
// the solver's own.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, ToSchema)]
pub struct HandsHub {
    /// The first frame fitted (the recording's numbering, from 0).
    pub first_frame: usize,
    /// The last frame fitted: the impact frame.
    pub last_frame: usize,
    /// The centre in the recording's coordinates, m (`[x, y, 0]` for a 2-D recording).
    pub centre_m: [f64; 3],
    /// The circle's radius (the arm's length), m.
    pub radius_m: f64,
    /// The centre's two principal standard errors, m, largest first.
    pub centre_se_m: [f64; 2],
    /// RMS distance of the grip from the circle, m.
    pub residual_rms_m: f64,
    /// The arc the grip turns through over the frames, rad.
    pub arc_rad: f64,
    /// Whether it stood in for a hub the recording does not have.
    pub used: bool,
    /// With a hub marker: the distance between the marker at impact and this centre, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub marker_distance_m: Option<f64>,
}

/// Something the values need to be read with.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct InverseWarning {
    /// `model_misfit` (the pendulum's residuals run smoothly through its window: its errors
    /// were widened), `estimators_disagree` (model-based and model-free values at impact
    /// differ beyond their errors), `rate_too_low` (`Kα`'s standard error is over half its
    /// value; the message names the frame rate that would tell it).
    pub code: String,
    /// What was found, with the numbers.
    pub message: String,
}

/// Why the default estimator was not used.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct Fallback {
    /// The estimator that could not be used: `pendulum_fit`.
    pub estimator: String,
    /// The input its error named, as the request names it (e.g. `motion.hub_m` for a hub
    /// that accelerates too fast).
    pub field: String,
    /// Its error, in words.
    pub reason: String,
}

/// The constant-couple double pendulum (model.md §3) fitted by least squares to the grip and
/// head within 30 ms of impact, about the hub's track: its values at the impact frame
/// (model-based), in the swing-plane axes moving with the hub's velocity at impact
/// (velocities, accelerations, the speed and the path radius are relative to the hub).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, ToSchema)]
pub struct PendulumReport {
    /// The impact's time, s (`impact.t_s`).
    pub t_s: f64,
    /// `R1`, the mean hub-to-grip distance over the window, m.
    pub arm_length_m: f64,
    /// `R2`, the mean grip-to-head distance over the window, m.
    pub club_length_m: f64,
    /// `I1`, the arm's moment of inertia about the hub, kg m² (absent where the recording
    /// does not determine it).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub arm_inertia_kg_m2: Option<f64>,
    /// `θ`, the arm's angle, rad.
    pub theta_rad: f64,
    /// `φ`, the club's angle, rad.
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
    /// The grip, `[x, y]`, m.
    pub hands_m: [f64; 2],
    /// Its velocity, m/s.
    pub hands_velocity_m_s: [f64; 2],
    /// Its acceleration, m/s².
    pub hands_acceleration_m_s2: [f64; 2],
    /// The club head, `[x, y]`, m.
    pub head_m: [f64; 2],
    /// Its velocity, m/s.
    pub head_velocity_m_s: [f64; 2],
    /// Its acceleration, m/s².
    pub head_acceleration_m_s2: [f64; 2],
    /// `Kθ`, the couple at the hub, N m (absent where the recording does not determine it;
    /// poorly determined where present: see its standard error).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub k_theta_n_m: Option<f64>,
    /// `Kα`, the couple at the hands of §3, N m.
    pub k_alpha_n_m: f64,
    /// The force of the hands on the club, x, N.
    pub force_x_n: f64,
    /// The force, y, N.
    pub force_y_n: f64,
    /// `|F|`, N.
    pub force_n: f64,
    /// `Mα`, the force's moment about the club's centre of mass, N m.
    pub moment_of_force_n_m: f64,
    /// `Tα = I2,cm φ̈`, N m.
    pub club_torque_n_m: f64,
    /// `Tα − Mα`, the couple the club feels: `Kα − Is (φ̈ − θ̈)`, equal to `Kα` when
    /// `Is = 0`, N m.
    pub club_couple_n_m: f64,
    /// The head's speed relative to the hub, m/s.
    pub club_speed_m_s: f64,
    /// The radius of curvature of the head's path, m (absent when straight).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub radius_of_curvature_m: Option<f64>,
    /// One standard error of each value, from the residuals.
    pub uncertainty: PendulumUncertainty,
    /// RMS distance between the fitted and recorded positions per coordinate, both markers,
    /// m.
    pub residual_rms_m: f64,
    /// The same for the grip alone, m.
    pub hands_residual_rms_m: f64,
    /// The same for the head alone, m.
    pub head_residual_rms_m: f64,
    /// Frames fitted, the impact frame included.
    pub frames_used: usize,
    /// Of which before the impact frame.
    pub frames_before: usize,
    /// Of which after it.
    pub frames_after: usize,
    /// Evaluations of the residuals the fit made.
    pub evaluations: usize,
}

/// One standard error of each of the pendulum fit's values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, ToSchema)]
pub struct PendulumUncertainty {
    /// Of `force_n`, N.
    pub force_n: f64,
    /// Of `moment_of_force_n_m`, N m.
    pub moment_of_force_n_m: f64,
    /// Of `k_alpha_n_m`, N m.
    pub k_alpha_n_m: f64,
    /// Of `k_theta_n_m`, N m (with it).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub k_theta_n_m: Option<f64>,
    /// Of `arm_inertia_kg_m2`, kg m² (with it).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub arm_inertia_kg_m2: Option<f64>,
    /// Of `club_torque_n_m`, N m.
    pub club_torque_n_m: f64,
    /// Of `club_couple_n_m`, N m.
    pub club_couple_n_m: f64,
    /// Of `theta_ddot_rad_s2`, rad/s².
    pub theta_ddot_rad_s2: f64,
    /// Of `phi_ddot_rad_s2`, rad/s².
    pub phi_ddot_rad_s2: f64,
    /// Of `club_speed_m_s`, m/s.
    pub club_speed_m_s: f64,
    /// Of `radius_of_curvature_m`, m (with it).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub radius_of_curvature_m: Option<f64>,
}

/// `v` where it is finite.
fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

impl PendulumReport {
    /// The fit in the API's names; `None` where a value it must report is not finite.
    fn new(p: &PendulumFit) -> Option<PendulumReport> {
        let u = &p.uncertainty;
        let straight = !p.radius_of_curvature_m.is_finite();
        let report = PendulumReport {
            t_s: p.t_s,
            arm_length_m: p.arm_length_m,
            club_length_m: p.club_length_m,
            arm_inertia_kg_m2: p.arm_inertia_kg_m2,
            theta_rad: p.theta_rad,
            phi_rad: p.phi_rad,
            alpha_rad: p.alpha_rad,
            theta_dot_rad_s: p.theta_dot_rad_s,
            phi_dot_rad_s: p.phi_dot_rad_s,
            theta_ddot_rad_s2: p.theta_ddot_rad_s2,
            phi_ddot_rad_s2: p.phi_ddot_rad_s2,
            hands_m: p.grip_m,
            hands_velocity_m_s: p.grip_velocity_m_s,
            hands_acceleration_m_s2: p.grip_acceleration_m_s2,
            head_m: p.head_m,
            head_velocity_m_s: p.head_velocity_m_s,
            head_acceleration_m_s2: p.head_acceleration_m_s2,
            k_theta_n_m: p.k_theta_n_m,
            k_alpha_n_m: p.k_alpha_n_m,
            force_x_n: p.force_x_n,
            force_y_n: p.force_y_n,
            force_n: p.force_n,
            moment_of_force_n_m: p.moment_of_force_n_m,
            club_torque_n_m: p.club_torque_n_m,
            club_couple_n_m: p.club_couple_n_m,
            club_speed_m_s: p.club_speed_m_s,
            radius_of_curvature_m: finite(p.radius_of_curvature_m),
            uncertainty: PendulumUncertainty {
                force_n: u.force_n,
                moment_of_force_n_m: u.moment_of_force_n_m,
                k_alpha_n_m: u.k_alpha_n_m,
                k_theta_n_m: u.k_theta_n_m,
                arm_inertia_kg_m2: u.arm_inertia_kg_m2,
                club_torque_n_m: u.club_torque_n_m,
                club_couple_n_m: u.club_couple_n_m,
                theta_ddot_rad_s2: u.theta_ddot_rad_s2,
                phi_ddot_rad_s2: u.phi_ddot_rad_s2,
                club_speed_m_s: u.club_speed_m_s,
                radius_of_curvature_m: if straight {
                    None
                } else {
                    finite(u.radius_of_curvature_m)
                },
            },
            residual_rms_m: p.residual_rms_m,
            hands_residual_rms_m: p.grip_residual_rms_m,
            head_residual_rms_m: p.head_residual_rms_m,
            frames_used: p.frames_used,
            frames_before: p.frames_before,
            frames_after: p.frames_after,
            evaluations: p.evaluations,
        };
        let r = &report;
        let u = &r.uncertainty;
        let values = [
            r.t_s,
            r.arm_length_m,
            r.club_length_m,
            r.arm_inertia_kg_m2.unwrap_or(0.0),
            r.theta_rad,
            r.phi_rad,
            r.alpha_rad,
            r.theta_dot_rad_s,
            r.phi_dot_rad_s,
            r.theta_ddot_rad_s2,
            r.phi_ddot_rad_s2,
            r.k_theta_n_m.unwrap_or(0.0),
            r.k_alpha_n_m,
            r.force_x_n,
            r.force_y_n,
            r.force_n,
            r.moment_of_force_n_m,
            r.club_torque_n_m,
            r.club_couple_n_m,
            r.club_speed_m_s,
            u.force_n,
            u.moment_of_force_n_m,
            u.k_alpha_n_m,
            u.k_theta_n_m.unwrap_or(0.0),
            u.arm_inertia_kg_m2.unwrap_or(0.0),
            u.club_torque_n_m,
            u.club_couple_n_m,
            u.theta_ddot_rad_s2,
            u.phi_ddot_rad_s2,
            u.club_speed_m_s,
            r.residual_rms_m,
            r.hands_residual_rms_m,
            r.head_residual_rms_m,
        ];
        let vectors = [
            r.hands_m,
            r.hands_velocity_m_s,
            r.hands_acceleration_m_s2,
            r.head_m,
            r.head_velocity_m_s,
            r.head_acceleration_m_s2,
        ];
        let all_finite = values
            .iter()
            .chain(vectors.iter().flatten())
            .all(|v| v.is_finite());
        all_finite.then_some(report)
    }
}

/// How the hub moved over the pendulum fit's window around impact, at the impact frame: with
/// a hub marker, a least-squares quadratic in time through each of its in-plane coordinates
/// (model-free); for the hub from the hands, the uniform motion the pendulum fit read off
/// the grip and head together with the hands' circle (model-based; its acceleration 0).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, ToSchema)]
pub struct HubMotion {
    /// The window's first frame, numbered as `frames[].frame`.
    pub first_frame: usize,
    /// Its last frame.
    pub last_frame: usize,
    /// The hub's velocity at impact, `[x, y]` in the swing plane, m/s.
    pub velocity_m_s: [f64; 2],
    /// Its magnitude, m/s.
    pub speed_m_s: f64,
    /// One standard error of each velocity component, m/s.
    pub velocity_se_m_s: f64,
    /// The hub's acceleration, `[x, y]`, m/s².
    pub acceleration_m_s2: [f64; 2],
    /// Its magnitude, m/s² (the pendulum fit refuses a hub accelerating at more than 9.81
    /// m/s² by two standard errors).
    pub acceleration_magnitude_m_s2: f64,
    /// One standard error of each acceleration component, m/s².
    pub acceleration_se_m_s2: f64,
}

impl HubMotion {
    /// The hub's motion in the API's names, its frames numbered as the recording's; `None`
    /// where a value is not finite.
    fn new(h: &recorded::HubMotion, frames: &[recorded::Frame]) -> Option<HubMotion> {
        let number = |i: usize| frames.get(i).map(|f| f.frame);
        let motion = HubMotion {
            first_frame: number(h.first_frame)?,
            last_frame: number(h.last_frame)?,
            velocity_m_s: h.velocity_m_s,
            speed_m_s: h.speed_m_s,
            velocity_se_m_s: h.velocity_se_m_s,
            acceleration_m_s2: h.acceleration_m_s2,
            acceleration_magnitude_m_s2: h.acceleration_magnitude_m_s2(),
            acceleration_se_m_s2: h.acceleration_se_m_s2,
        };
        let m = &motion;
        let values = [
            m.velocity_m_s[0],
            m.velocity_m_s[1],
            m.speed_m_s,
            m.velocity_se_m_s,
            m.acceleration_m_s2[0],
            m.acceleration_m_s2[1],
            m.acceleration_magnitude_m_s2,
            m.acceleration_se_m_s2,
        ];
        values.iter().all(|v| v.is_finite()).then_some(motion)
    }
}

/// The swing plane of a 3-D recording: the least-squares plane of the grip and head points
/// near impact.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, ToSchema)]
pub struct Plane {
    /// Its unit normal, `x × y` of the swing-plane axes, in the recording's coordinates.
    pub normal: [f64; 3],
    /// RMS distance of the fitted points from the plane, m.
    pub rms_out_of_plane_m: f64,
    /// Largest distance of a fitted point from the plane, m.
    pub max_out_of_plane_m: f64,
    /// How many points (grip and head over the frames near impact) it was fitted to.
    pub points: usize,
}

/// The swing plane's axes in the recording's coordinates (`z = 0` for a 2-D recording).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, ToSchema)]
pub struct PlaneAxes {
    /// The origin: the hub at impact, or without a hub the grip at impact, m.
    pub origin_m: [f64; 3],
    /// Unit `x`: in the plane, perpendicular to the head's velocity at impact, on the head's
    /// side.
    pub x_axis: [f64; 3],
    /// Unit `y`: along the head's velocity at impact.
    pub y_axis: [f64; 3],
}

/// The rigid-club check.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, ToSchema)]
pub struct Club {
    /// The mean grip-to-head distance over the frames used where both were recorded, m.
    pub measured_length_m: f64,
    /// Its spread, max − min, m: near 0 for a rigid club and well-placed markers.
    pub length_range_m: f64,
    /// The spread allowed, m (`club.tolerance_m`); more is `infeasible` (a slipped or swapped
    /// marker), or with `club.rigid` a warning.
    pub max_length_range_m: f64,
    /// The median grip-to-head distance over the frames checked, m: the club's length with
    /// `club.rigid`.
    pub median_length_m: f64,
    /// The first frame checked (the recording's numbering, from 0).
    pub first_frame: usize,
    /// The last frame checked: the last frame used.
    pub last_frame: usize,
    /// Whether the club was taken as rigid (`club.rigid`).
    pub rigid: bool,
}

/// How the filter's cutoff was arrived at.
// A copy of the solver's: the answer names its `Unfiltered` `none`, as the request's `filter`
// is named.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum CutoffSource {
    /// The request's `filter.cutoff_hz`.
    Given,
    /// Residual analysis: the cutoff at which the residual comes down to the noise.
    ResidualAnalysis,
    /// Residual analysis found no measurable noise: the highest cutoff, a quarter of the
    /// frame rate.
    HighestCutoff,
    /// Residual analysis found the path mostly noise: the lowest cutoff, 1/200 of the frame
    /// rate.
    LowestCutoff,
    /// `filter` = `none`.
    None,
}

impl From<recorded::CutoffSource> for CutoffSource {
    fn from(c: recorded::CutoffSource) -> Self {
        match c {
            recorded::CutoffSource::Given => CutoffSource::Given,
            recorded::CutoffSource::ResidualAnalysis => CutoffSource::ResidualAnalysis,
            recorded::CutoffSource::HighestCutoff => CutoffSource::HighestCutoff,
            recorded::CutoffSource::LowestCutoff => CutoffSource::LowestCutoff,
            recorded::CutoffSource::Unfiltered => CutoffSource::None,
        }
    }
}

/// The filter applied to the per-frame values (the values at impact come from the raw
/// paths).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, ToSchema)]
pub struct Filter {
    /// The −3 dB frequency of the zero-lag (two-pass) Butterworth filter, Hz; `null` when
    /// unfiltered.
    pub cutoff_hz: Option<f64>,
    /// How it was chosen.
    pub chosen_by: CutoffSource,
    /// The RMS marker noise per coordinate measured near impact from the paths' fourth
    /// differences, m.
    pub noise_rms_m: f64,
}

/// One filled run of missing points.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct FilledGap {
    /// The marker, as the request names it: `motion.hands_m`, `motion.head_m`, `motion.hub_m`.
    pub marker: String,
    /// Its first filled frame, from 0.
    pub first_frame: usize,
    /// Its last filled frame.
    pub last_frame: usize,
}

/// The frames used and the gaps filled.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct Gaps {
    /// Every run of missing points that was filled.
    pub filled: Vec<FilledGap>,
    /// The longest run filled, frames (0 when none was).
    pub longest_filled_frames: usize,
    /// The longest run that is filled at this frame rate, frames; a longer one is
    /// `infeasible`, naming the marker and the frames.
    pub max_gap_frames: usize,
    /// How the gaps were filled.
    pub method: String,
    /// Frames left out at the start because a marker had not yet been seen.
    pub dropped_at_start: usize,
    /// Frames left out at the end because a marker was no longer seen.
    pub dropped_at_end: usize,
    /// Frames left out after a ball contact.
    pub dropped_after_contact: usize,
}

/// The model's inputs as the recording shows them at impact (model.md §8), in the
/// swing-plane coordinates with the hub at the origin.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, ToSchema)]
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
    /// `y_max = sqrt(2 R1 δ − δ²)`, m (absent unless `0 < δ < 2 R1`).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub y_max_m: Option<f64>,
    /// `y / y_max` (absent without `y_max`).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub y_frac: Option<f64>,
    /// `ξ = R_c / x_L` (absent when the head's path is straight at impact).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub xi: Option<f64>,
    /// The head's speed, m/s.
    pub club_speed_m_s: f64,
    /// `θ`, the grip's angle from the hub, rad.
    pub theta_rad: f64,
    /// `α = θ − φ`, rad.
    pub alpha_rad: f64,
}

impl From<&recorded::Identified> for Identified {
    fn from(i: &recorded::Identified) -> Self {
        Identified {
            arm_length_m: i.arm_length_m,
            club_length_m: i.club_length_m,
            hub_to_line_m: i.hub_to_line_m,
            delta_m: i.delta_m,
            y_m: i.y_m,
            y_max_m: i.y_max_m,
            y_frac: i.y_frac,
            xi: i.xi,
            club_speed_m_s: i.club_speed_m_s,
            theta_rad: i.theta_rad,
            alpha_rad: i.alpha_rad,
        }
    }
}

/// The form the recording came in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum SourceFormat {
    /// The JSON body's `motion`.
    Json,
    /// A CSV table.
    Csv,
    /// A C3D file.
    C3d,
}

/// A labelled moment of a C3D file.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct Event {
    /// Its label (`EVENT:LABELS`).
    pub label: String,
    /// Its context (`EVENT:CONTEXTS`), empty when the file gives none.
    pub context: String,
    /// Its time, s, on the recording's clock (`0` at the file's first frame).
    pub time_s: f64,
}

/// The recording as it was read.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct Source {
    /// JSON, CSV or C3D.
    pub format: SourceFormat,
    /// The frames the recording holds (the analysis uses those every marker spans).
    pub frames: usize,
    /// 2 (in the swing plane) or 3 (in the lab).
    pub dimensions: usize,
    /// The frame rate, Hz: given, or the frames' mean rate.
    pub frame_rate_hz: f64,
    /// The unit the coordinates were read in (`mm`, `m`, …): C3D's `POINT:UNITS` or the
    /// request's `units`; `m` for JSON and CSV.
    pub units: String,
    /// C3D: the file's events, on the recording's clock (empty otherwise).
    pub events: Vec<Event>,
    /// Every departure from the C3D specification the reader met and what it did (empty
    /// for a file that keeps to it, and for JSON and CSV).
    pub warnings: Vec<crate::routes::inspect::FileWarning>,
}

/// What rests on what in the response of `a`, given which optional blocks it `has`.
fn provenance(
    a: &Analysis,
    requested: ImpactEstimatorSpec,
    form: SourceFormat,
    has: [(&'static str, bool); 6],
) -> Provenance {
    let p = &a.provenance;
    let present = |name: &str| has.iter().all(|(n, here)| *n != name || *here);
    let basis_of = |name: &str| match name {
        "impact" => p.impact,
        "identified" => p.identified,
        "pendulum" | "model" | "agreement" => recorded::Basis::ModelBased,
        // The hub from the hands, as the pendulum fit refined it.
        "hub_motion" if p.hands_hub.is_some_and(|h| h.used) => recorded::Basis::ModelBased,
        _ => recorded::Basis::ModelFree,
    };
    let blocks = [
        "frames",
        "impact",
        "plane",
        "axes",
        "club",
        "filter",
        "gaps",
        "hub_motion",
        "identified",
        "pendulum",
        "model",
        "agreement",
    ];
    let on = |basis: recorded::Basis| -> Vec<String> {
        blocks
            .iter()
            .filter(|b| present(b) && basis_of(b) == basis)
            .map(|b| b.to_string())
            .collect()
    };
    let hands_hub = p.hands_hub.map(|h| HandsHub {
        first_frame: h.first_frame,
        last_frame: h.last_frame,
        centre_m: h.centre_m,
        radius_m: h.radius_m,
        centre_se_m: h.centre_se_m,
        residual_rms_m: h.residual_rms_m,
        arc_rad: h.arc_rad,
        used: h.used,
        marker_distance_m: h.marker_distance_m,
    });
    let hub = match (
        hands_hub.is_some_and(|h| h.used),
        a.identification.is_some(),
    ) {
        (true, _) => HubSource::Hands,
        (false, true) => HubSource::Marker,
        (false, false) => HubSource::None,
    };
    Provenance {
        requested,
        estimator: p.estimator.to_string(),
        impact: p.impact,
        identified: p.identified,
        model_free: on(recorded::Basis::ModelFree),
        model_based: on(recorded::Basis::ModelBased),
        couples: p.couples.map(|c| c.as_str().to_string()),
        misfit_factor: p.misfit_factor,
        impact_time_se_s: p.impact_time_se_s,
        model_free_check: p.model_free_check.map(|c| ModelFreeCheck {
            estimator: c.estimator.to_string(),
            force_n: c.values[0],
            moment_of_force_n_m: c.values[1],
            k_alpha_n_m: c.values[2],
            uncertainty: CheckUncertainty {
                force_n: c.standard_errors[0],
                moment_of_force_n_m: c.standard_errors[1],
                k_alpha_n_m: c.standard_errors[2],
            },
            largest_z: c.largest_z,
        }),
        hub,
        hands_hub,
        fallback: p.fallback.as_ref().map(|f| {
            let (field, reason) = super::in_request(&f.error, form);
            Fallback {
                estimator: f.from.to_string(),
                field,
                reason,
            }
        }),
    }
}

/// The answer's opening, `{"frames":[…]`, in the pieces [`frame_pieces`] writes, to which
/// [`InverseResults::to_json`] appends the rest.
pub(crate) fn frames_json(frames: &[recorded::Frame]) -> Vec<Vec<u8>> {
    frame_pieces(b"{\"frames\":", frames)
}

impl InverseResults {
    /// Everything but the frames of the response for an analysis of a recording read from
    /// `source` with the estimator `requested`.
    pub(crate) fn new(a: &Analysis, source: Source, requested: ImpactEstimatorSpec) -> Self {
        let (identified, model, agreement, model_error) = match &a.identification {
            None => (None, None, None, None),
            Some(id) => {
                let identified = Some(Identified::from(&id.identified));
                match &id.model {
                    Ok(c) => (
                        identified,
                        Some(ImpactState::from(&c.state)),
                        Some(c.agreement),
                        None,
                    ),
                    Err(e) => (
                        identified,
                        None,
                        None,
                        Some(FieldError::new(e.parameter().name(), e.to_string())),
                    ),
                }
            }
        };
        let pendulum = a.pendulum.as_ref().and_then(PendulumReport::new);
        let hub_motion = a
            .hub_motion
            .as_ref()
            .and_then(|h| HubMotion::new(h, &a.frames));
        let provenance = provenance(
            a,
            requested,
            source.format,
            [
                ("plane", a.plane.is_some()),
                ("identified", identified.is_some()),
                ("pendulum", pendulum.is_some()),
                ("hub_motion", hub_motion.is_some()),
                ("model", model.is_some()),
                ("agreement", agreement.is_some()),
            ],
        );
        InverseResults {
            impact: ImpactValues::from(&a.impact),
            provenance,
            warnings: a
                .warnings
                .iter()
                .map(|w| InverseWarning {
                    code: w.code.to_string(),
                    message: w.message.clone(),
                })
                .collect(),
            pendulum,
            hub_motion,
            plane: a.plane.map(|p| Plane {
                normal: p.normal,
                rms_out_of_plane_m: p.rms_out_of_plane_m,
                max_out_of_plane_m: p.max_out_of_plane_m,
                points: p.points,
            }),
            axes: PlaneAxes {
                origin_m: a.axes.origin_m,
                x_axis: a.axes.x_axis,
                y_axis: a.axes.y_axis,
            },
            club: Club {
                measured_length_m: a.club.measured_length_m,
                length_range_m: a.club.length_range_m,
                max_length_range_m: a.club.max_length_range_m,
                median_length_m: a.club.median_length_m,
                first_frame: a.club.first_frame,
                last_frame: a.club.last_frame,
                rigid: a.club.rigid_assumed,
            },
            filter: Filter {
                cutoff_hz: a.filter.cutoff_hz,
                chosen_by: a.filter.chosen_by.into(),
                noise_rms_m: a.filter.noise_rms_m,
            },
            gaps: Gaps {
                filled: a
                    .gaps
                    .filled
                    .iter()
                    .map(|g| FilledGap {
                        marker: super::json_field(g.marker),
                        first_frame: g.first_frame,
                        last_frame: g.last_frame,
                    })
                    .collect(),
                longest_filled_frames: a.gaps.longest_filled_frames,
                max_gap_frames: a.gaps.max_gap_frames,
                method: a.gaps.method.to_string(),
                dropped_at_start: a.gaps.dropped_at_start,
                dropped_at_end: a.gaps.dropped_at_end,
                dropped_after_contact: a.frames_after_contact,
            },
            identified,
            model,
            agreement,
            model_error,
            source,
        }
    }

    /// The whole response's JSON, in pieces: `opening` as [`frames_json`] wrote it, and a
    /// last piece with these results. Joined, the bytes `serde_json::to_vec` gives for the
    /// [`InverseResponse`] (see `frames_json.rs` for why the frames are written by hand).
    ///
    /// # Errors
    /// Those of serde_json (none for these types of numbers, strings and booleans).
    pub(crate) fn to_json(
        &self,
        mut opening: Vec<Vec<u8>>,
    ) -> Result<Vec<Vec<u8>>, serde_json::Error> {
        let mut rest = serde_json::to_vec(self)?;
        // `rest` is an object with at least `impact`, `{"impact":…}`: its brace becomes the
        // comma after the frames.
        if let Some(brace) = rest.first_mut() {
            *brace = b',';
        }
        opening.push(rest);
        Ok(opening)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nearimpact_solver::recorded::analyze;
    use nearimpact_solver::recorded::testing::{SyntheticHub, SyntheticSwing};

    #[test]
    fn the_written_json_is_serdes_bytes_with_a_hub_and_without() {
        for hub in [SyntheticHub::PerFrame, SyntheticHub::None] {
            let rec = SyntheticSwing {
                hub,
                noise_m: 1e-4,
                ..SyntheticSwing::default()
            }
            .record()
            .unwrap();
            let analysis = analyze(&rec.recording, &Default::default()).unwrap();
            let source = Source {
                format: SourceFormat::Json,
                frames: rec.recording.t_s.len(),
                dimensions: 3,
                frame_rate_hz: 1000.0,
                units: "m".into(),
                events: Vec::new(),
                warnings: Vec::new(),
            };
            let response = InverseResponse {
                frames: analysis.frames.iter().map(FrameRecord::from).collect(),
                results: InverseResults::new(&analysis, source, ImpactEstimatorSpec::Auto),
            };
            let written = response
                .results
                .to_json(frames_json(&analysis.frames))
                .unwrap()
                .concat();
            assert_eq!(
                String::from_utf8(written).unwrap(),
                serde_json::to_string(&response).unwrap()
            );
        }
    }
}
