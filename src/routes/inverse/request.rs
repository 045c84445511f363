//! What `POST /inverse` is sent: the recording (JSON's `motion`, or a file) and the options,
//! and their conversion to the [`Recording`] the readers give and the solver takes, and the
//! solver's [`InverseOptions`].
//!
//! Points are read straight into the recording's arrays of [`Point`]s (no vector per point,
//! no copy afterwards), and a recording's arrays stop being read past the frame limit, so that
//! what a body of 32 MiB can cost in memory stays a small multiple of its size whatever it
//! holds.

use std::cell::Cell;
use std::fmt;

use nearimpact_solver::recorded::{
    Dimensions, EstimatorChoice, FilterChoice, Hub, InverseOptions, OddPoint, Point, Recording,
    UnitsSource, Vector, DEFAULT_MAX_LENGTH_RANGE_M,
};
use nearimpact_solver::Parameter;
use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::{Deserialize, Serialize};
use utoipa::openapi::{RefOr, Schema};
use utoipa::{PartialSchema, ToSchema};

use crate::error::ApiError;
use crate::schema::model::model_from;
use crate::schema::{present, ModelSpec};

/// Largest coordinate the document admits, m (the solver's `MAX_COORDINATE_M`).
pub(crate) const MAX_COORDINATE_M: f64 = nearimpact_solver::recorded::MAX_COORDINATE_M;
/// Largest time the document admits, s, either side of 0.
pub(crate) const MAX_TIME_S: f64 = 1e9;

thread_local! {
    /// The most entries an array of the recording may have while a request is parsed on this
    /// thread, and whether one had more.
    static FRAME_LIMIT: Cell<(usize, bool)> = const { Cell::new((usize::MAX, false)) };
}

/// Runs `parse` with the recording's arrays cut off after `max_frames` entries, and says
/// whether one was (then `parse` has failed on it).
pub(crate) fn with_frame_limit<T>(max_frames: usize, parse: impl FnOnce() -> T) -> (T, bool) {
    let before = FRAME_LIMIT.with(|l| l.replace((max_frames, false)));
    let value = parse();
    let (_, exceeded) = FRAME_LIMIT.with(|l| l.replace(before));
    (value, exceeded)
}

/// Reads a sequence's entries into `each`, refusing the sequence past the frame limit.
fn limited_each<'de, A, T>(mut seq: A, mut each: impl FnMut(T)) -> Result<(), A::Error>
where
    A: SeqAccess<'de>,
    T: Deserialize<'de>,
{
    let (limit, _) = FRAME_LIMIT.with(Cell::get);
    let mut read = 0;
    while let Some(item) = seq.next_element()? {
        if read == limit {
            FRAME_LIMIT.with(|l| l.set((limit, true)));
            return Err(de::Error::custom(format_args!(
                "more than {limit} frames, the limit (max_frames)"
            )));
        }
        each(item);
        read += 1;
    }
    Ok(())
}

/// The room to make for a sequence: its size if known, at most 4096 entries before they are
/// read.
fn capacity<'de, A: SeqAccess<'de>>(seq: &A) -> usize {
    seq.size_hint().unwrap_or(0).min(4096)
}

/// Reads a sequence into a vector, refusing it past the frame limit.
fn limited_seq<'de, A, T>(seq: A) -> Result<Vec<T>, A::Error>
where
    A: SeqAccess<'de>,
    T: Deserialize<'de>,
{
    let mut out = Vec::with_capacity(capacity(&seq));
    limited_each(seq, |item| out.push(item))?;
    Ok(out)
}

/// A recording's array: one entry per frame, read under the frame limit.
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct Frames<T>(pub Vec<T>);

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Frames<T> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct FramesVisitor<T>(std::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for FramesVisitor<T> {
            type Value = Frames<T>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("an array with one entry per frame")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Frames<T>, A::Error> {
                limited_seq(seq).map(Frames)
            }
        }
        deserializer.deserialize_seq(FramesVisitor(std::marker::PhantomData))
    }
}

/// One marker position: `[x, y]` in the swing plane or `[x, y, z]` in the lab, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PointSpec {
    /// The coordinates, `z = 0` for a planar point.
    pub xyz: Point,
    /// How many were given: 2 or 3.
    pub count: usize,
}

/// Reads the 2 or 3 coordinates of a point from a sequence whose first `first` are given.
fn point_from_seq<'de, A: SeqAccess<'de>>(
    mut seq: A,
    first: Option<f64>,
) -> Result<PointSpec, A::Error> {
    let mut c = [0.0; 3];
    let mut n = 0;
    if let Some(x) = first {
        c[0] = x;
        n = 1;
    }
    while let Some(v) = seq.next_element::<f64>()? {
        if n == 3 {
            return Err(de::Error::invalid_length(4, &POINT_EXPECTED));
        }
        c[n] = v;
        n += 1;
    }
    match n {
        2 | 3 => Ok(PointSpec { xyz: c, count: n }),
        _ => Err(de::Error::invalid_length(n, &POINT_EXPECTED)),
    }
}

const POINT_EXPECTED: &str = "a point of 2 coordinates [x, y] (in the swing plane) or 3 \
                              [x, y, z] (in the lab), m";

impl<'de> Deserialize<'de> for PointSpec {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct PointVisitor;
        impl<'de> Visitor<'de> for PointVisitor {
            type Value = PointSpec;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(POINT_EXPECTED)
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<PointSpec, A::Error> {
                point_from_seq(seq, None)
            }
        }
        deserializer.deserialize_seq(PointVisitor)
    }
}

/// The JSON Schema of a point: 2 or 3 coordinates, each within ±1e6 m.
fn point_schema(description: &str) -> serde_json::Value {
    serde_json::json!({
        "type": "array",
        "description": description,
        "minItems": 2,
        "maxItems": 3,
        "items": {
            "type": "number",
            "format": "double",
            "minimum": -MAX_COORDINATE_M,
            "maximum": MAX_COORDINATE_M
        },
        "example": [0.62, -0.31, 0.95]
    })
}

/// A JSON schema literal as utoipa's type; a literal of types, numbers and strings always
/// converts.
fn schema_of(value: serde_json::Value) -> RefOr<Schema> {
    serde_json::from_value(value).unwrap_or_else(|_| RefOr::T(Schema::default()))
}

impl ToSchema for PointSpec {}

impl PartialSchema for PointSpec {
    fn schema() -> RefOr<Schema> {
        schema_of(point_schema(
            "A marker position, m: `[x, y]` in the swing plane, or `[x, y, z]` in the lab. \
             Every point of a recording has the same number of coordinates.",
        ))
    }
}

/// How many coordinates a marker's points have: the first point's count, and the first frame
/// whose point has the other count.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(crate) struct Counts {
    /// The first point's frame and count.
    first: Option<(usize, usize)>,
    /// The first frame of a point of another count.
    other: Option<usize>,
}

impl Counts {
    /// Takes note of frame `frame`'s point of `count` coordinates.
    fn see(&mut self, frame: usize, count: usize) {
        match self.first {
            None => self.first = Some((frame, count)),
            Some((_, first)) if first != count && self.other.is_none() => self.other = Some(frame),
            Some(_) => {}
        }
    }

    /// The first point whose count is not `count`: its frame and its count.
    fn odd(&self, count: usize) -> Option<(usize, usize)> {
        let (frame, first) = self.first?;
        if first != count {
            return Some((frame, first));
        }
        // Counts are 2 or 3: the other is 5 − the first.
        self.other.map(|frame| (frame, 5 - count))
    }
}

/// A marker's path: one point per frame, `null` where the marker is missing.
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct Track {
    /// The points, `z = 0` for planar ones.
    pub(crate) points: Vec<Option<Point>>,
    /// Their numbers of coordinates.
    pub(crate) counts: Counts,
}

impl Track {
    /// Adds the next frame's point.
    fn push(&mut self, p: Option<PointSpec>) {
        if let Some(p) = p {
            self.counts.see(self.points.len(), p.count);
        }
        self.points.push(p.map(|p| p.xyz));
    }
}

impl<'de> Deserialize<'de> for Track {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct TrackVisitor;
        impl<'de> Visitor<'de> for TrackVisitor {
            type Value = Track;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("an array with one entry per frame")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Track, A::Error> {
                let mut track = Track {
                    points: Vec::with_capacity(capacity(&seq)),
                    counts: Counts::default(),
                };
                limited_each(seq, |p| track.push(p))?;
                Ok(track)
            }
        }
        deserializer.deserialize_seq(TrackVisitor)
    }
}

/// The schema of a marker's path.
fn track_schema(description: &str) -> serde_json::Value {
    serde_json::json!({
        "type": "array",
        "description": description,
        "items": {"oneOf": [point_schema("The marker's position in this frame, m."), {"type": "null"}]},
        "example": [[0.62, -0.31, 0.95], null, [0.64, -0.29, 0.94]]
    })
}

/// The frames' times.
pub(crate) struct Times;
impl ToSchema for Times {}
impl PartialSchema for Times {
    fn schema() -> RefOr<Schema> {
        schema_of(serde_json::json!({
            "type": "array",
            "description": "The time of each frame, s.",
            "items": {
                "type": "number",
                "format": "double",
                "minimum": -MAX_TIME_S,
                "maximum": MAX_TIME_S
            },
            "example": [0.0, 0.001, 0.002]
        }))
    }
}

/// The grip's path.
pub(crate) struct HandsTrack;
impl ToSchema for HandsTrack {}
impl PartialSchema for HandsTrack {
    fn schema() -> RefOr<Schema> {
        schema_of(track_schema(
            "The grip point (between the hands), one point per frame, `null` where missing.",
        ))
    }
}

/// The head's path.
pub(crate) struct HeadTrack;
impl ToSchema for HeadTrack {}
impl PartialSchema for HeadTrack {
    fn schema() -> RefOr<Schema> {
        schema_of(track_schema(
            "The middle of the club face, one point per frame, `null` where missing.",
        ))
    }
}

/// The hub: one point for the whole recording, or one per frame.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum HubSpec {
    /// `[x, y(, z)]`.
    Fixed(PointSpec),
    /// `[[x, y(, z)] or null, ...]`.
    PerFrame(Track),
}

impl<'de> Deserialize<'de> for HubSpec {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        /// The first entry of the hub's array decides which form it is.
        enum Entry {
            Coordinate(f64),
            Point(Option<PointSpec>),
        }
        impl<'de> Deserialize<'de> for Entry {
            fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
                struct EntryVisitor;
                impl<'de> Visitor<'de> for EntryVisitor {
                    type Value = Entry;
                    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                        f.write_str("a coordinate (a fixed hub) or a point or null (one per frame)")
                    }
                    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Entry, E> {
                        Ok(Entry::Coordinate(v))
                    }
                    fn visit_i64<E: de::Error>(self, v: i64) -> Result<Entry, E> {
                        Ok(Entry::Coordinate(v as f64))
                    }
                    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Entry, E> {
                        Ok(Entry::Coordinate(v as f64))
                    }
                    fn visit_unit<E: de::Error>(self) -> Result<Entry, E> {
                        Ok(Entry::Point(None))
                    }
                    fn visit_none<E: de::Error>(self) -> Result<Entry, E> {
                        Ok(Entry::Point(None))
                    }
                    fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Entry, A::Error> {
                        point_from_seq(seq, None).map(|p| Entry::Point(Some(p)))
                    }
                }
                deserializer.deserialize_any(EntryVisitor)
            }
        }

        struct HubVisitor;
        impl<'de> Visitor<'de> for HubVisitor {
            type Value = HubSpec;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(
                    "one point [x, y(, z)] for a fixed hub, or one point (or null) per frame",
                )
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<HubSpec, A::Error> {
                match seq.next_element::<Entry>()? {
                    // A recording of no frames has a hub of no points.
                    None => Ok(HubSpec::PerFrame(Track::default())),
                    Some(Entry::Coordinate(x)) => point_from_seq(seq, Some(x)).map(HubSpec::Fixed),
                    Some(Entry::Point(first)) => {
                        let mut track = Track {
                            points: Vec::with_capacity(capacity(&seq) + 1),
                            counts: Counts::default(),
                        };
                        track.push(first);
                        limited_each(seq, |p| track.push(p))?;
                        Ok(HubSpec::PerFrame(track))
                    }
                }
            }
        }
        deserializer.deserialize_seq(HubVisitor)
    }
}

impl ToSchema for HubSpec {}

impl PartialSchema for HubSpec {
    fn schema() -> RefOr<Schema> {
        schema_of(serde_json::json!({
            "description": "The hub (mid-sternum), m: one point for the whole recording, or one \
                point (or `null`) per frame, as many as the other markers'.",
            "oneOf": [
                point_schema("A fixed hub, m."),
                track_schema("The hub in each frame, `null` where missing.")
            ]
        }))
    }
}

/// The recorded motion: when each frame was taken, and the markers' paths.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({
    "frame_rate_hz": 1000.0,
    "hands_m": [[0.7697151, -0.2404158, 0.9639826], [0.7867278, -0.2293202, 0.9560017]],
    "head_m": [[-0.2558694, -0.4073798, 0.62818], [-0.2348806, -0.3840786, 0.6026887]],
    "hub_m": [1.2, -0.45, 1.56]
}))]
pub struct MotionSpec {
    /// The time of each frame, s, strictly increasing and evenly spaced (within 1 % of the
    /// median interval), each within ±1e9 s. Exactly one of `t_s` and `frame_rate_hz`.
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false, value_type = Option<Times>)]
    pub(crate) t_s: Option<Frames<f64>>,
    /// The frame rate, Hz, from 10 to 1000000, instead of `t_s`: frame `i` is at
    /// `t = i / frame_rate_hz`.
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false, example = 1000.0, minimum = 10, maximum = 1000000)]
    pub(crate) frame_rate_hz: Option<f64>,
    /// The grip point (between the hands) per frame.
    #[schema(value_type = HandsTrack)]
    pub(crate) hands_m: Track,
    /// The middle of the club face per frame.
    #[schema(value_type = HeadTrack)]
    pub(crate) head_m: Track,
    /// The hub (mid-sternum): optional; with it the model's inputs are identified.
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false, value_type = Option<HubSpec>)]
    pub(crate) hub_m: Option<HubSpec>,
}

/// The rules of [`MotionSpec`]: one clock.
pub(crate) const MOTION_RULES: &[crate::schema::rules::Rule] = &[
    crate::schema::rules::Rule::ExactlyOne(&["t_s", "frame_rate_hz"]),
];

/// The low-pass filter: `"auto"`, `"none"` or `{"cutoff_hz": f}`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct FilterSpec(pub FilterChoice);

impl<'de> Deserialize<'de> for FilterSpec {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(deny_unknown_fields)]
        struct Cutoff {
            cutoff_hz: f64,
        }
        struct FilterVisitor;
        impl<'de> Visitor<'de> for FilterVisitor {
            type Value = FilterSpec;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(r#""auto", "none" or {"cutoff_hz": a frequency in Hz}"#)
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<FilterSpec, E> {
                match v {
                    "auto" => Ok(FilterSpec(FilterChoice::Auto)),
                    "none" => Ok(FilterSpec(FilterChoice::None)),
                    other => Err(E::invalid_value(de::Unexpected::Str(other), &self)),
                }
            }
            fn visit_map<A: de::MapAccess<'de>>(self, map: A) -> Result<FilterSpec, A::Error> {
                let c = Cutoff::deserialize(de::value::MapAccessDeserializer::new(map))?;
                Ok(FilterSpec(FilterChoice::CutoffHz(c.cutoff_hz)))
            }
        }
        deserializer.deserialize_any(FilterVisitor)
    }
}

impl ToSchema for FilterSpec {}

impl PartialSchema for FilterSpec {
    fn schema() -> RefOr<Schema> {
        schema_of(serde_json::json!({
            "description": "The zero-lag low-pass filter of the per-frame values: `\"auto\"` \
                (the default: a 4th-order zero-lag Butterworth whose cutoff is chosen by \
                residual analysis against the noise measured near impact, and reported), \
                `\"none\"` (differences of the raw positions), or `{\"cutoff_hz\": f}`, f > 0 \
                and below the recording's Nyquist frequency (above it: `infeasible`).",
            "oneOf": [
                {"type": "string", "enum": ["auto", "none"]},
                {
                    "type": "object",
                    "required": ["cutoff_hz"],
                    "properties": {
                        "cutoff_hz": {
                            "type": "number",
                            "format": "double",
                            "exclusiveMinimum": 0,
                            "description": "The −3 dB frequency of the whole (two-pass) filter, Hz."
                        }
                    },
                    "additionalProperties": false
                }
            ],
            "example": "auto"
        }))
    }
}

/// How rigid the club must be: `{"tolerance_m": 0.02}` (the default) or `{"rigid": true}`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ClubSpec {
    /// How far the grip-to-head distance may vary over the frames used, m, before the club
    /// is refused as not rigid (`infeasible`, naming the range, the frames and this option)
    /// (default: 0.02).
    #[serde(default)]
    #[schema(exclusive_minimum = 0.0, example = 0.02)]
    pub(crate) tolerance_m: Option<f64>,
    /// Take the club as rigid whatever the spread: its direction from the markers, its
    /// length their median distance over the frames used, and a spread beyond the tolerance
    /// a warning (`club_length_spread`) instead of a refusal (default: false).
    #[serde(default)]
    pub(crate) rigid: Option<bool>,
}

/// A vector of the recording's frame, m/s²: 2 or 3 components.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct VectorSpec(pub Vector);

impl<'de> Deserialize<'de> for VectorSpec {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        PointSpec::deserialize(deserializer).map(|p| {
            VectorSpec(Vector {
                xyz: p.xyz,
                dimensions: dimensions(p.count),
            })
        })
    }
}

/// The dimensions of points of `count` coordinates (2 or 3).
fn dimensions(count: usize) -> Dimensions {
    if count == 2 {
        Dimensions::Two
    } else {
        Dimensions::Three
    }
}

impl ToSchema for VectorSpec {}

impl PartialSchema for VectorSpec {
    fn schema() -> RefOr<Schema> {
        schema_of(serde_json::json!({
            "type": "array",
            "description": "Gravity in the recording's coordinates, m/s², as many components \
                as the points have (e.g. `[0, 0, -9.81]` for a z-up lab); with the wrong \
                number: `infeasible`.",
            "minItems": 2,
            "maxItems": 3,
            "items": {"type": "number", "format": "double"},
            "example": [0.0, 0.0, -9.81]
        }))
    }
}

/// Which estimator gives the values at impact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum ImpactEstimatorSpec {
    /// The pendulum fit when the recording has a hub, falling back to the local polynomial
    /// (and saying why in `provenance.fallback`) where the fit cannot be used; the local
    /// polynomial without a hub (the default).
    #[default]
    Auto,
    /// The model-free local polynomial through the raw paths, with a hub or without.
    LocalPolynomial,
    /// The model-based fit of the constant-couple pendulum (model.md §3) to the frames within
    /// 30 ms of impact, about the hub's track; without a hub, or where the fit cannot be
    /// used, `infeasible` naming `impact_estimator` (no fallback).
    PendulumFit,
}

impl ImpactEstimatorSpec {
    /// The solver's choice.
    pub(crate) fn choice(self) -> EstimatorChoice {
        match self {
            ImpactEstimatorSpec::Auto => EstimatorChoice::Auto,
            ImpactEstimatorSpec::LocalPolynomial => EstimatorChoice::LocalPolynomial,
            ImpactEstimatorSpec::PendulumFit => EstimatorChoice::PendulumFit,
        }
    }
}

/// The options of an analysis, shared by the JSON body and a file upload's `request` part.
#[derive(Debug, Clone, Default, Deserialize)]
pub(crate) struct OptionsSpec {
    pub(crate) model: Option<ModelSpec>,
    pub(crate) filter: Option<FilterSpec>,
    pub(crate) impact_estimator: Option<ImpactEstimatorSpec>,
    pub(crate) impact_t_s: Option<f64>,
    pub(crate) gravity_m_s2: Option<VectorSpec>,
    pub(crate) club: Option<ClubSpec>,
}

/// A recording and how to analyse it.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = crate::schema::examples::inverse_request)]
pub struct InverseRequest {
    /// The recording.
    #[serde(deserialize_with = "crate::strict::object")]
    pub(crate) motion: MotionSpec,
    /// The club's mass, centre of mass and inertia (and, for the model's values at impact,
    /// the arm's inertia); omitted parameters take the paper's defaults. The lengths are
    /// measured from the recording: `club_length_m` and `arm_length_m` are not used.
    #[serde(default, deserialize_with = "crate::strict::optional")]
    #[schema(nullable = false)]
    pub(crate) model: Option<ModelSpec>,
    /// The low-pass filter (default: `"auto"`).
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false, value_type = Option<FilterSpec>)]
    pub(crate) filter: Option<FilterSpec>,
    /// The estimator of the values at impact (default: `"auto"`, the pendulum fit with a hub
    /// and the local polynomial without); `provenance` says which one ran.
    #[serde(default, deserialize_with = "present")]
    #[schema(nullable = false)]
    pub(crate) impact_estimator: Option<ImpactEstimatorSpec>,
    /// The time of impact, s, on the recording's clock; `null` or omitted detects it (the
    /// last frame before ball contact, or the frame of peak head speed). Given, it is the
    /// impact: a contact the detector sees elsewhere is a warning (`contact_elsewhere`),
    /// never a refusal. A time outside the recording is `infeasible`.
    #[serde(default)]
    #[schema(example = json!(null))]
    pub(crate) impact_t_s: Option<f64>,
    /// Gravity in the recording's coordinates, m/s²; `null` or omitted leaves it out, as the
    /// paper's model does.
    #[serde(default)]
    #[schema(value_type = Option<VectorSpec>)]
    pub(crate) gravity_m_s2: Option<VectorSpec>,
    /// How rigid the club must be (default: `{"tolerance_m": 0.02}`).
    #[serde(default, deserialize_with = "crate::strict::optional")]
    #[schema(nullable = false)]
    pub(crate) club: Option<ClubSpec>,
}

impl InverseRequest {
    /// The options of the body, for the conversion they share with a file's.
    pub(crate) fn options(&self) -> OptionsSpec {
        OptionsSpec {
            model: self.model.clone(),
            filter: self.filter,
            impact_estimator: self.impact_estimator,
            impact_t_s: self.impact_t_s,
            gravity_m_s2: self.gravity_m_s2,
            club: self.club,
        }
    }
}

/// The solver's options for a request's, with the service's frame limit.
///
/// # Errors
/// An [`ApiError`] naming `model.*` for a model the solver refuses.
pub(crate) fn inverse_options(
    spec: &OptionsSpec,
    max_frames: usize,
) -> Result<InverseOptions, ApiError> {
    Ok(InverseOptions {
        model: model_from(spec.model.as_ref())?,
        filter: spec.filter.map_or(FilterChoice::Auto, |f| f.0),
        impact_estimator: spec.impact_estimator.unwrap_or_default().choice(),
        impact_t_s: spec.impact_t_s,
        gravity_m_s2: spec.gravity_m_s2.map(|g| g.0),
        max_frames,
        max_length_range_m: spec
            .club
            .and_then(|c| c.tolerance_m)
            .unwrap_or(DEFAULT_MAX_LENGTH_RANGE_M),
        rigid_club: spec.club.and_then(|c| c.rigid).unwrap_or(false),
        ..InverseOptions::default()
    })
}

/// The JSON form's recording: the [`Recording`] the readers give, and the first point (in the
/// order the analysis checks them) whose number of coordinates is not the recording's, which
/// a recording cannot hold: the analysis refuses it where its checks reach it
/// ([`nearimpact_solver::recorded::refuse_odd_point`]).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct MotionRecording {
    pub(crate) recording: Recording,
    pub(crate) odd_point: Option<OddPoint>,
}

impl MotionRecording {
    /// The JSON form's recording: in metres; its dimensions its first grip or head point's
    /// (3 without one); a declared rate kept as a rate, the frames at `i / rate`.
    ///
    /// # Errors
    /// [`ApiError::InvalidInput`] naming `motion.t_s` and `motion.frame_rate_hz` when both or
    /// neither is given.
    pub(crate) fn from_motion(motion: MotionSpec) -> Result<MotionRecording, ApiError> {
        let clock = "give the frames' times as `t_s` or their rate as `frame_rate_hz`";
        let t_s = match (motion.t_s, motion.frame_rate_hz) {
            (Some(_), Some(_)) => {
                return Err(ApiError::InvalidInput {
                    errors: ["motion.t_s", "motion.frame_rate_hz"]
                        .into_iter()
                        .map(|f| {
                            crate::error::FieldError::new(f, format!("give only one: {clock}"))
                        })
                        .collect(),
                })
            }
            (None, None) => {
                return Err(ApiError::invalid(
                    "motion.t_s",
                    format!("required: {clock}"),
                ))
            }
            (Some(t), None) => t.0,
            // Counted by the grip's points, as the analysis counts the frames of a rate.
            (None, Some(rate)) => (0..motion.hands_m.points.len())
                .map(|i| i as f64 / rate)
                .collect(),
        };
        let (hands, head) = (motion.hands_m, motion.head_m);
        let count = hands
            .counts
            .first
            .or(head.counts.first)
            .map_or(3, |(_, count)| count);
        let odd = |parameter: Parameter, counts: &Counts| {
            counts.odd(count).map(|(frame, dimensions)| OddPoint {
                parameter,
                frame,
                dimensions,
            })
        };
        let mut odd_point = odd(Parameter::HandsPosition, &hands.counts)
            .or_else(|| odd(Parameter::HeadPosition, &head.counts));
        let hub_m = motion.hub_m.map(|hub| match hub {
            HubSpec::Fixed(p) => {
                if p.count != count {
                    odd_point = odd_point.or(Some(OddPoint {
                        parameter: Parameter::HubPosition,
                        frame: 0,
                        dimensions: p.count,
                    }));
                }
                Hub::Fixed(p.xyz)
            }
            HubSpec::PerFrame(track) => {
                odd_point = odd_point.or_else(|| odd(Parameter::HubPosition, &track.counts));
                Hub::PerFrame(track.points)
            }
        });
        Ok(MotionRecording {
            recording: Recording {
                t_s,
                frame_rate_hz: motion.frame_rate_hz,
                dimensions: dimensions(count),
                hands_m: hands.points,
                head_m: head.points,
                hub_m,
                labels: Vec::new(),
                events: Vec::new(),
                units_source: UnitsSource::Metres,
                warnings: Vec::new(),
            },
            odd_point,
        })
    }
}
