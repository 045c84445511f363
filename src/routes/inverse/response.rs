//! What `POST /inverse` answers: the analysis of a recording, in the API's names.

use nearimpact_solver::recorded::{self as recorded, Analysis};
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use super::frames_json::{write_frames, BYTES_PER_FRAME};
use crate::error::FieldError;
use crate::schema::ImpactState;

/// The analysis of a recorded swing.
///
/// Which values rest on what: `frames`, `plane`, `club`, `identified` and, with the
/// `local_polynomial` estimator, `impact` are **model-free** (the recording and rigid-body
/// mechanics alone); `impact.basis` says which kind of estimator gave the values at impact;
/// `model` and `agreement` are the paper's model's own answer for the identified swing
/// (**model-based** by definition).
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
    /// The values at the impact frame, MacKenzie's numbers with their standard errors. The
    /// block can be posted to `POST /fit` as its `measured` as it is.
    pub impact: ImpactValues,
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

/// How the impact frame was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum DetectedBy {
    /// The last frame before the head's speed drops sharply: ball contact.
    Contact,
    /// The frame of peak head speed: the recording shows no contact.
    PeakSpeed,
    /// The request's `impact_t_s`, at the nearest frame.
    Given,
}

impl From<recorded::DetectedBy> for DetectedBy {
    fn from(d: recorded::DetectedBy) -> Self {
        match d {
            recorded::DetectedBy::Contact => DetectedBy::Contact,
            recorded::DetectedBy::PeakSpeed => DetectedBy::PeakSpeed,
            recorded::DetectedBy::Given => DetectedBy::Given,
        }
    }
}

/// Whether values rest on the recording alone or also on the model's equations of motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum Basis {
    /// From the recorded positions and rigid-body mechanics alone.
    ModelFree,
    /// Also from the model's equations of motion (a constant-couple fit to the frames).
    ModelBased,
}

impl From<recorded::Basis> for Basis {
    fn from(b: recorded::Basis) -> Self {
        match b {
            recorded::Basis::ModelFree => Basis::ModelFree,
            recorded::Basis::ModelBased => Basis::ModelBased,
        }
    }
}

/// The values at impact: MacKenzie's numbers, from the impact estimator (not from the
/// filtered per-frame differences, which are at their worst at the end of a recording cut at
/// ball contact). Every field is also accepted by `POST /fit`'s `measured`, which reads
/// `force_n`, `moment_of_force_n_m`, `k_alpha_n_m` and `club_speed_m_s`.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct ImpactValues {
    /// The impact frame's time, s, on the recording's clock.
    pub t_s: f64,
    /// How the impact frame was found.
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
            detected_by: i.detected_by.into(),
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
            basis: i.basis.into(),
        }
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
    /// The mean grip-to-head distance over the frames where both were recorded, m.
    pub measured_length_m: f64,
    /// Its spread, max − min, m: near 0 for a rigid club and well-placed markers.
    pub length_range_m: f64,
    /// The spread allowed, m; more is `infeasible` (a slipped or swapped marker).
    pub max_length_range_m: f64,
}

/// How the filter's cutoff was arrived at.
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

/// How the model's values at impact differ from the recording's: `(model − recorded) /
/// recorded`, and the paper's `E` (model.md §6) with the recording as the measurement.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, ToSchema)]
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

impl From<&recorded::Agreement> for Agreement {
    fn from(a: &recorded::Agreement) -> Self {
        Agreement {
            force_error: a.force_error,
            moment_of_force_error: a.moment_of_force_error,
            moment_ratio_error: a.moment_ratio_error,
            couple_error: a.couple_error,
            error: a.error,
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
}

impl InverseResponse {
    /// The response for an analysis of a recording read from `source`.
    pub(crate) fn new(a: &Analysis, source: Source) -> InverseResponse {
        let (identified, model, agreement, model_error) = match &a.identification {
            None => (None, None, None, None),
            Some(id) => {
                let identified = Some(Identified::from(&id.identified));
                match &id.model {
                    Ok(c) => (
                        identified,
                        Some(ImpactState::from(&c.state)),
                        Some(Agreement::from(&c.agreement)),
                        None,
                    ),
                    Err(e) => (
                        identified,
                        None,
                        None,
                        Some(FieldError::new(e.field(), e.to_string())),
                    ),
                }
            }
        };
        let results = InverseResults {
            impact: ImpactValues::from(&a.impact),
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
                        marker: g.marker.to_string(),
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
        };
        InverseResponse {
            frames: a.frames.iter().map(FrameRecord::from).collect(),
            results,
        }
    }

    /// The response's JSON, the bytes `serde_json::to_vec(self)` gives, with the frames
    /// written by [`write_frames`] (see there for why).
    ///
    /// # Errors
    /// Those of serde_json (none for these types of numbers, strings and booleans).
    pub(crate) fn to_json(&self) -> Result<Vec<u8>, serde_json::Error> {
        let rest = serde_json::to_vec(&self.results)?;
        let mut out = Vec::with_capacity(rest.len() + 16 + self.frames.len() * BYTES_PER_FRAME);
        out.extend_from_slice(b"{\"frames\":");
        write_frames(&mut out, &self.frames);
        // `rest` is an object with at least `impact`: `{"impact":…}`.
        out.push(b',');
        out.extend_from_slice(rest.get(1..).unwrap_or_default());
        Ok(out)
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
            let analysis = analyze(&rec.recording(), &Default::default()).unwrap();
            let source = Source {
                format: SourceFormat::Json,
                frames: rec.t_s.len(),
                dimensions: 3,
                frame_rate_hz: 1000.0,
                units: "m".into(),
                events: Vec::new(),
            };
            let response = InverseResponse::new(&analysis, source);
            assert_eq!(
                String::from_utf8(response.to_json().unwrap()).unwrap(),
                serde_json::to_string(&response).unwrap()
            );
        }
    }
}
