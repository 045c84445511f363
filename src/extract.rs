//! A JSON extractor and a query-string parser whose rejections are [`ApiError`]s, in words a
//! person reads, naming each offending field as it was sent, all of a request's at once.
//!
//! axum's own `Json` and `Query` answer bad input in plain text with their own statuses; these
//! answer in the project's problem format, name the offending field by its path in the request
//! (`swings[3].y_frac`), and reject unknown fields through the request types'
//! `#[serde(deny_unknown_fields)]`.
//!
//! serde stops at the first error and words it for Rust programmers ("invalid type: string
//! \"100\", expected f64"). A request that does not parse is therefore read again, off the fast
//! path: into a JSON tree (which also finds the keys given twice), then into its type, over and
//! over, each error in turn worded for people (`club_speed_mph = "100": must be a number,
//! written without quotes`) and its value set aside — a key not in the type removed, a value of
//! the wrong type replaced by a stand-in of the right one — until the request reads. The
//! request so read is then checked as every request is ([`Check`]), and its errors are added,
//! but for those at the fields already reported: so a request's errors come back together.
//! Each reading costs a pass over the tree, so this is done for bodies up to
//! [`REPAIR_LIMIT_BYTES`], for at most [`MAX_ERRORS`] errors, and for as many passes as make
//! [`REPAIR_BUDGET_BYTES`] read in all (100 over a body of 10 KiB, 16 over one of 64 KiB: about
//! 10 ms of CPU at most, measured in BENCHMARKS.md); a larger body with a wrong shape gets its
//! first error alone (the body limit is 8 MiB, and a tree of it could take hundreds of MB
//! where the typed request takes tens). The query string of `GET /couples` is read again the
//! same way, within the same budget.

use std::collections::HashSet;
use std::fmt;
use std::sync::Arc;

use axum::body::{Body, Bytes};
use axum::extract::{FromRef, FromRequest, Request};
use axum::http::header::CONTENT_TYPE;
use axum::http::HeaderMap;
use http_body_util::{BodyExt, Collected, LengthLimitError, Limited};
use mediatype::{names, MediaType};
use serde::de::{DeserializeOwned, DeserializeSeed, Deserializer, MapAccess, SeqAccess, Visitor};
use serde_json::{Map, Value};
use serde_path_to_error::Segment;

use crate::error::{covered, ApiError, FieldError};
use crate::strict::{count_objects, Object, OBJECTS_BEYOND_BATCH};
use crate::AppState;

/// The largest body whose shape errors are all found and reported together, bytes (64 KiB:
/// hundreds of swings, far more than a person types); a larger one gets its first error.
pub const REPAIR_LIMIT_BYTES: usize = 64 * 1024;

/// The most errors reported for one request's shape.
pub const MAX_ERRORS: usize = 50;

/// The most readings of a request with its values set aside, one per value.
const MAX_PASSES: usize = 2 * MAX_ERRORS;

/// How much the readings of one request with its values set aside may read in all, bytes: a
/// pass over a body or query costs about its length.
pub const REPAIR_BUDGET_BYTES: usize = 1024 * 1024;

/// The readings a request of `len` bytes may have within [`REPAIR_BUDGET_BYTES`].
fn passes_for(len: usize) -> usize {
    (REPAIR_BUDGET_BYTES / len.max(1)).clamp(1, MAX_PASSES)
}

/// The message for a key given twice in a JSON object.
const GIVEN_TWICE: &str = "given more than once: give each field once";

/// The message for a query parameter given twice (as `?figure=` and its kin say it).
const PARAMETER_GIVEN_TWICE: &str = "given more than once: give each query parameter once";

/// What a request becomes once its values are checked: the conversions a route runs on its
/// request, in one place, so that [`Checked`] can run them on a request whose shape errors were
/// set aside, and answer every error at once.
pub trait Check: Sized {
    /// The checked request.
    type Checked;

    /// Converts and checks every value of the request.
    ///
    /// # Errors
    /// Every error found, as one [`ApiError`] (see [`ApiError::and`]).
    fn check(self) -> Result<Self::Checked, ApiError>;
}

/// A JSON request body, deserialised into `T` and checked by [`Check::check`]: the handler
/// gets the checked request, and the client every error of the request's shape and values
/// at once.
///
/// Rejections: no or another `Content-Type` → 415; body over the limit → 413; a body cut
/// short → 400; not JSON → 400 with line and column; well-formed JSON of the wrong shape (a
/// string for a number, an unknown field, a missing required field) → 422 naming each field,
/// with the errors of [`Check::check`] added.
pub struct Checked<T: Check>(pub T::Checked);

impl<T: Check> fmt::Debug for Checked<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("Checked(..)")
    }
}

impl<S, T> FromRequest<S> for Checked<T>
where
    T: Check + DeserializeOwned,
    S: Send + Sync,
    Arc<AppState>: FromRef<S>,
{
    type Rejection = ApiError;

    async fn from_request(req: Request, state: &S) -> Result<Self, Self::Rejection> {
        let bytes = read_body(req, &Arc::<AppState>::from_ref(state)).await?;
        checked(read_json::<T>(&bytes)).map(Checked)
    }
}

/// The body of a JSON request: declared as JSON, within the body limit and the cap on objects.
async fn read_body(req: Request, state: &AppState) -> Result<Bytes, ApiError> {
    let (kind, declared) = body_kind(req.headers());
    if kind != BodyKind::Json {
        return Err(ApiError::UnsupportedMediaType {
            found: declared,
            expected: crate::error::JSON_BODY,
        });
    }
    let bytes = read_limited(req.into_body(), state.config.body_limit_bytes).await?;
    let max_batch = state.config.max_batch;
    let max_objects = max_batch.saturating_add(OBJECTS_BEYOND_BATCH);
    if count_objects(&bytes, max_objects).is_none() {
        return Err(ApiError::LimitExceeded {
            field: "(body)".into(),
            limit: format!("max_batch = {max_batch}"),
            requested: format!(
                "more than {max_objects} JSON objects (a batch of at most {max_batch} \
                 and {OBJECTS_BEYOND_BATCH} more)"
            ),
        });
    }
    Ok(bytes)
}

/// A whole request body, up to `limit_bytes`: the one reader of every route's body.
///
/// # Errors
/// [`ApiError::PayloadTooLarge`] past the limit; [`ApiError::MalformedBody`] for a body that
/// could not be read to its end (the client stopped sending half way, or sent a broken
/// chunked body).
pub(crate) async fn read_limited(body: Body, limit_bytes: usize) -> Result<Bytes, ApiError> {
    Limited::new(body, limit_bytes)
        .collect()
        .await
        .map(Collected::to_bytes)
        .map_err(|err| {
            if err.is::<LengthLimitError>() {
                ApiError::PayloadTooLarge { limit_bytes }
            } else {
                ApiError::MalformedBody {
                    detail: format!("the body could not be read: {err}"),
                }
            }
        })
}

/// What a request declares its body to be.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum BodyKind {
    /// `application/json`, or any `application/...+json`, with or without parameters.
    Json,
    /// `multipart/form-data`.
    Multipart,
    /// Anything else, or no `Content-Type`.
    Other,
}

/// The kind of body a request's `Content-Type` declares, and the header as sent.
pub(crate) fn body_kind(headers: &HeaderMap) -> (BodyKind, Option<String>) {
    let Some(value) = headers.get(CONTENT_TYPE) else {
        return (BodyKind::Other, None);
    };
    let declared = String::from_utf8_lossy(value.as_bytes()).into_owned();
    let kind = match MediaType::parse(&declared) {
        Ok(m)
            if m.ty == names::APPLICATION
                && (m.subty == names::JSON || m.suffix == Some(names::JSON)) =>
        {
            BodyKind::Json
        }
        Ok(m) if m.ty == names::MULTIPART && m.subty == names::FORM_DATA => BodyKind::Multipart,
        _ => BodyKind::Other,
    };
    (kind, Some(declared))
}

/// A request that did not read: its error, and the request read with the offending values set
/// aside, when they could be.
pub(crate) struct Shape<T> {
    /// Every error of the request's shape (or why it is not JSON at all).
    pub(crate) error: ApiError,
    /// The request without the offending values, to check the others.
    pub(crate) repaired: Option<T>,
}

impl<T> Shape<T> {
    fn alone(error: ApiError) -> Self {
        Shape {
            error,
            repaired: None,
        }
    }
}

/// The checked request of a reading: its [`Check`], or the errors of its shape and, but for
/// those at the fields already reported, of its values.
///
/// # Errors
/// As [`Check::check`], and the shape's.
pub(crate) fn checked<T: Check>(read: Result<T, Shape<T>>) -> Result<T::Checked, ApiError> {
    match read {
        Ok(value) => value.check(),
        Err(Shape { error, repaired }) => Err(match repaired.map(T::check) {
            Some(Err(more)) => error.and_beyond(more),
            _ => error,
        }),
    }
}

/// Deserialises a JSON document, classifying failures as 400 (syntax) or 422 (shape).
///
/// # Errors
/// [`ApiError::MalformedJson`] when `bytes` is not one well-formed JSON value;
/// [`ApiError::InvalidInput`] naming each field when it is well-formed but not a `T`.
///
/// # Example
/// ```
/// #[derive(Debug, serde::Deserialize)]
/// #[serde(deny_unknown_fields)]
/// struct Swing { xi: f64 }
/// let err = nearimpact::extract::from_json_slice::<Swing>(br#"{"xi": "one"}"#).unwrap_err();
/// assert_eq!(err.status(), 422);
/// assert_eq!(err.problem().errors[0].message, r#"xi = "one": must be a number"#);
/// ```
pub fn from_json_slice<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, ApiError> {
    read_json(bytes).map_err(|shape| shape.error)
}

/// [`from_json_slice`], keeping the request read without its offending values.
pub(crate) fn read_json<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, Shape<T>> {
    // Tracking the path costs an allocation per key, so it is paid only when there is an
    // error to locate: the document is parsed a second time, with tracking, to find it.
    // `Object`: the request must be sent as an object, not as an array of its fields in order.
    if let Ok(Object(value)) = serde_json::from_slice(bytes) {
        return Ok(value);
    }
    let mut de = serde_json::Deserializer::from_slice(bytes);
    let first = match serde_path_to_error::deserialize::<_, Object<T>>(&mut de) {
        // Trailing characters after the value are a syntax error, as in `serde_json::from_slice`.
        Ok(Object(value)) => {
            return match de.end() {
                Ok(()) => Ok(value),
                Err(err) => Err(Shape::alone(json_error(".", &err))),
            }
        }
        Err(err) => err,
    };
    let path = known_path(&first.path().to_string());
    let inner = first.into_inner();
    if !inner.is_data() || bytes.len() > REPAIR_LIMIT_BYTES {
        return Err(Shape::alone(json_error(&path, &inner)));
    }
    match read_tree(bytes) {
        Ok((tree, repeated)) => Err(repair(tree, repeated, passes_for(bytes.len()))),
        // Well-formed as far as the first error, broken after it.
        Err(err) => Err(Shape::alone(json_error(".", &err))),
    }
}

fn json_error(path: &str, err: &serde_json::Error) -> ApiError {
    use serde_json::error::Category;
    match err.classify() {
        Category::Data => {
            let message = without_position(err);
            ApiError::invalid(field_path(path, &message), in_words(path, &message, None))
        }
        Category::Syntax | Category::Eof | Category::Io => {
            let detail = match path {
                "." | "" => err.to_string(),
                _ => format!("{err} (in `{path}`)"),
            };
            ApiError::MalformedJson { detail }
        }
    }
}

/// Reads `tree` into a `T` again and again, each error in words and its value set aside, until
/// it reads, or an error cannot be set aside, or [`MAX_ERRORS`] are found, or `passes` are
/// made; `repeated` are the paths of the keys the document gives twice (the tree keeps the
/// first).
fn repair<T: DeserializeOwned>(mut tree: Value, repeated: Vec<String>, passes: usize) -> Shape<T> {
    let mut errors: Vec<FieldError> = repeated
        .into_iter()
        .map(|field| FieldError::new(field, GIVEN_TWICE))
        .collect();
    let mut repaired = None;
    let mut set_aside_at: Vec<String> = Vec::new();
    for _ in 0..passes {
        if errors.len() >= MAX_ERRORS {
            break;
        }
        let err = match serde_path_to_error::deserialize::<_, Object<T>>(&tree) {
            Ok(Object(value)) => {
                repaired = Some(value);
                break;
            }
            Err(err) => err,
        };
        let segments: Vec<Segment> = err.path().iter().cloned().collect();
        let path = known_path(&err.path().to_string());
        let message = without_position(err.inner());
        let field = field_path(&path, &message);
        if set_aside_at.contains(&field) {
            break;
        }
        // An error at or under a field already reported (given twice, or set aside with its
        // stand-in) is not the client's news.
        let reported: Vec<String> = errors.iter().map(|e| e.field.clone()).collect();
        if !covered(&reported, &field) {
            let sent = node(&tree, &segments).map(shown);
            let words = in_words(&path, &message, sent.as_deref());
            errors.push(FieldError::new(field.clone(), words));
        }
        if !set_aside(&mut tree, &segments, &message) {
            break;
        }
        // A missing field's probe is read again, as the type it turns out to need.
        if !message.starts_with("missing field") {
            set_aside_at.push(field);
        }
    }
    Shape {
        error: ApiError::InvalidInput { errors },
        repaired,
    }
}

/// The node of `tree` at `segments`.
fn node<'a>(tree: &'a Value, segments: &[Segment]) -> Option<&'a Value> {
    segments
        .iter()
        .try_fold(tree, |node, segment| match segment {
            Segment::Map { key } => node.get(key),
            Segment::Seq { index } => node.get(index),
            Segment::Enum { .. } | Segment::Unknown => None,
        })
}

/// The node of `tree` at `segments`, to change.
fn node_mut<'a>(tree: &'a mut Value, segments: &[Segment]) -> Option<&'a mut Value> {
    segments
        .iter()
        .try_fold(tree, |node, segment| match segment {
            Segment::Map { key } => node.get_mut(key),
            Segment::Seq { index } => node.get_mut(index),
            Segment::Enum { .. } | Segment::Unknown => None,
        })
}

/// Sets aside the value at `segments` that `message` is about: an unknown key is removed, a
/// value of the wrong type replaced by a stand-in of the type expected (whose own errors, at
/// the same field, are not reported). `false` when it cannot be.
fn set_aside(tree: &mut Value, segments: &[Segment], message: &str) -> bool {
    if let Some(rest) = message.strip_prefix("missing field `") {
        // A `null` probes the field's type: the next reading says what it expects, and a
        // stand-in of that type takes its place.
        let name = rest.trim_end_matches('`');
        return match node_mut(tree, segments) {
            Some(Value::Object(map)) if !map.contains_key(name) => {
                map.insert(name.to_string(), Value::Null);
                true
            }
            _ => false,
        };
    }
    let Some((last, parents)) = segments.split_last() else {
        return false;
    };
    let Some(parent) = node_mut(tree, parents) else {
        return false;
    };
    if message.starts_with("unknown field") {
        return match (parent, last) {
            (Value::Object(map), Segment::Map { key }) => map.shift_remove(key).is_some(),
            _ => false,
        };
    }
    let Some(stand_in) = stand_in(message) else {
        return false;
    };
    let slot = match (parent, last) {
        (Value::Object(map), Segment::Map { key }) => map.get_mut(key),
        (Value::Array(items), Segment::Seq { index }) => items.get_mut(*index),
        _ => None,
    };
    match slot {
        Some(slot) => {
            *slot = stand_in;
            true
        }
        None => false,
    }
}

/// A value of the type `message` says was expected.
fn stand_in(message: &str) -> Option<Value> {
    let (_, expected) = message.rsplit_once(", expected ")?;
    match expected {
        "f64"
        | "f32"
        | "u64"
        | "u32"
        | "usize"
        | "i64"
        | "i32"
        | "a number"
        | "a whole number, 0 or more" => Some(Value::from(1)),
        "a boolean" => Some(Value::Bool(false)),
        "a sequence" => Some(Value::Array(Vec::new())),
        other if other.starts_with("a list") => Some(Value::Array(Vec::new())),
        other if other.starts_with("struct ") => Some(Value::Object(Map::new())),
        _ => None,
    }
}

/// A value as a message shows it: its JSON, shortened past 40 characters.
fn shown(value: &Value) -> String {
    const LONGEST: usize = 40;
    let text = value.to_string();
    if text.chars().count() <= LONGEST {
        return text;
    }
    let mut short: String = text.chars().take(LONGEST - 1).collect();
    short.push('…');
    short
}

/// A JSON document as a [`Value`], and the paths of the keys it gives twice in one object
/// (the first value kept): serde_json's own `Value` keeps the last without a word.
///
/// # Errors
/// serde_json's, for a document that is not well-formed.
fn read_tree(bytes: &[u8]) -> Result<(Value, Vec<String>), serde_json::Error> {
    let mut repeated = Vec::new();
    let mut de = serde_json::Deserializer::from_slice(bytes);
    let tree = Tree {
        path: String::new(),
        repeated: &mut repeated,
    }
    .deserialize(&mut de)?;
    de.end()?;
    Ok((tree, repeated))
}

/// Reads one node of [`read_tree`]'s tree, at `path`.
struct Tree<'a> {
    path: String,
    repeated: &'a mut Vec<String>,
}

impl<'de> DeserializeSeed<'de> for Tree<'_> {
    type Value = Value;

    fn deserialize<D: Deserializer<'de>>(self, deserializer: D) -> Result<Value, D::Error> {
        deserializer.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for Tree<'_> {
    type Value = Value;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("any JSON value")
    }

    fn visit_bool<E>(self, v: bool) -> Result<Value, E> {
        Ok(Value::Bool(v))
    }

    fn visit_i64<E>(self, v: i64) -> Result<Value, E> {
        Ok(Value::from(v))
    }

    fn visit_u64<E>(self, v: u64) -> Result<Value, E> {
        Ok(Value::from(v))
    }

    fn visit_f64<E>(self, v: f64) -> Result<Value, E> {
        Ok(Value::from(v))
    }

    fn visit_str<E>(self, v: &str) -> Result<Value, E> {
        Ok(Value::String(v.to_string()))
    }

    fn visit_string<E>(self, v: String) -> Result<Value, E> {
        Ok(Value::String(v))
    }

    fn visit_unit<E>(self) -> Result<Value, E> {
        Ok(Value::Null)
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Value, A::Error> {
        let Tree { path, repeated } = self;
        let mut items = Vec::new();
        loop {
            let child = Tree {
                path: format!("{path}[{}]", items.len()),
                repeated: &mut *repeated,
            };
            match seq.next_element_seed(child)? {
                Some(item) => items.push(item),
                None => return Ok(Value::Array(items)),
            }
        }
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Value, A::Error> {
        let Tree { path, repeated } = self;
        let mut object = Map::new();
        while let Some(key) = map.next_key::<String>()? {
            let child_path = match path.as_str() {
                "" => key.clone(),
                parent => format!("{parent}.{key}"),
            };
            let child = Tree {
                path: child_path.clone(),
                repeated: &mut *repeated,
            };
            let value = map.next_value_seed(child)?;
            if object.contains_key(&key) {
                if !repeated.contains(&child_path) {
                    repeated.push(child_path);
                }
            } else {
                object.insert(key, value);
            }
        }
        Ok(Value::Object(object))
    }
}

/// The path without the `?` segments serde_path_to_error writes where the parser broke off
/// before it knew the next key (`swing.?` → `swing`).
fn known_path(path: &str) -> String {
    let known: Vec<&str> = path
        .split('.')
        .take_while(|segment| !segment.starts_with('?'))
        .collect();
    match known.join(".").as_str() {
        "" => ".".to_string(),
        joined => joined.to_string(),
    }
}

/// serde_json's message without its ` at line L column C` suffix, which is noise in a
/// message about a field that is already named.
fn without_position(err: &serde_json::Error) -> String {
    let text = err.to_string();
    let suffix = format!(" at line {} column {}", err.line(), err.column());
    text.strip_suffix(&suffix).unwrap_or(&text).to_string()
}

/// The path of the offending field. serde reports a missing or repeated field at the path of
/// the object that has it or lacks it; the field itself is the more useful pointer. The body
/// as a whole is `(body)`.
fn field_path(path: &str, message: &str) -> String {
    let path = if path == "." { "" } else { path };
    let named = ["missing field `", "duplicate field `"]
        .iter()
        .find_map(|prefix| message.strip_prefix(prefix))
        .and_then(|rest| rest.strip_suffix('`'));
    match (named, path.is_empty()) {
        (Some(name), true) => name.to_string(),
        (Some(name), false) => format!("{path}.{name}"),
        (None, true) => "(body)".to_string(),
        (None, false) => path.to_string(),
    }
}

/// What each object of a request holds, by its Rust type's name (which serde's messages give),
/// as an error says the value must be: "an object with …".
const OBJECTS: &[(&str, &str)] = &[
    (
        "SwingSpec",
        "an object with the swing's fields (`club_speed_mph` or `club_speed_m_s`, `delta_m` or \
         `delta_in`, `xi`, `y_frac`, `y_m` or `y_in`)",
    ),
    (
        "SweepSwingSpec",
        "an object with the sweep's speed and δ (`club_speed_mph` or `club_speed_m_s`, \
         `delta_m` or `delta_in`)",
    ),
    (
        "ModelSpec",
        "an object with the model's parameters (`club_length_m`, `club_mass_kg`, …)",
    ),
    (
        "ClubSpec",
        "an object with `tolerance_m` or `rigid`, such as {\"tolerance_m\": 0.02} or \
         {\"rigid\": true}",
    ),
    (
        "MeasuredSpec",
        "an object with what was measured (`force_n`, `moment_of_force_n_m`, `k_alpha_n_m`, \
         and `club_speed_mph` or `club_speed_m_s`)",
    ),
    (
        "FitSearchSpec",
        "an object with the box to search (`delta_in` or `delta_m`, `xi`, `y_frac`)",
    ),
    (
        "RangeSpec",
        "an object with `min`, `max` and `steps`, such as {\"min\": 0, \"max\": 1, \"steps\": 101}",
    ),
    (
        "SweepMark",
        "an object with the marked swing's `xi` and `y_frac`",
    ),
    (
        "CouplesOverride",
        "an object with `k_theta_n_m`, `k_alpha_n_m` or both",
    ),
    (
        "CouplesRequest",
        "an object with `swing` (one swing) or `swings` (a list), and optionally `model`",
    ),
    (
        "SweepRequest",
        "an object with `swing` and `xi`, and optionally `y_frac`, `model` and `mark`",
    ),
    (
        "SimulateRequest",
        "an object with `swing`, and optionally `t_start_s`, `t_end_s`, `sample_interval_s`, \
         `couples` and `model`",
    ),
    (
        "Uncertainty",
        "an object with one standard error of each value (`force_n`, `moment_of_force_n_m`, \
         `k_alpha_n_m`, `club_torque_n_m`, `club_speed_m_s`)",
    ),
    (
        "MotionSpec",
        "an object with the recording (`t_s` or `frame_rate_hz`, `hands_m`, `head_m`, and \
         optionally `hub_m`)",
    ),
    (
        "MarkersSpec",
        "an object with the C3D labels of each role (`hands`, `head`, and optionally `hub`)",
    ),
    (
        "InverseRequest",
        "an object with `motion`, and optionally `model`, `filter`, `impact_estimator`, \
         `impact_t_s` and `gravity_m_s2`",
    ),
    (
        "FileRequest",
        "an object with the options of the file (`markers`, `units`, `frame_rate_hz`, `model`, \
         `filter`, `impact_estimator`, `impact_t_s`, `gravity_m_s2`)",
    ),
    (
        "FitRequest",
        "an object with `measured`, and optionally `search`, `model`, `refine`, \
         `realizable_only` and `include_grid`",
    ),
];

/// What serde says was expected (`f64`, `struct SwingSpec`, `a sequence`), in words.
fn expected_in_words(expected: &str) -> String {
    let object = |name: &str| {
        OBJECTS
            .iter()
            .find(|(rust, _)| *rust == name)
            .map_or("an object", |(_, words)| words)
    };
    match expected {
        "f64" | "f32" => "a number".to_string(),
        "a boolean" => "true or false".to_string(),
        "usize" | "u64" | "u32" | "u16" | "u8" => "a whole number, 0 or more".to_string(),
        "i64" | "i32" => "a whole number".to_string(),
        "a sequence" => "a list".to_string(),
        other => {
            if let Some(name) = other.strip_prefix("a list of struct ") {
                format!("a list, each item {}", object(name))
            } else if let Some(name) = other.strip_prefix("struct ") {
                object(name).to_string()
            } else {
                other.to_string()
            }
        }
    }
}

/// What serde says was sent (`string "100"`, `integer `1``, `sequence`), as JSON or in words.
fn sent_in_words(unexpected: &str) -> String {
    let quoted = |rest: &str| rest.trim_matches('`').to_string();
    if let Some(rest) = unexpected.strip_prefix("string ") {
        return rest.to_string();
    }
    for prefix in ["integer ", "floating point ", "boolean "] {
        if let Some(rest) = unexpected.strip_prefix(prefix) {
            return quoted(rest);
        }
    }
    match unexpected {
        "null" | "unit" => "null".to_string(),
        "sequence" => "a list".to_string(),
        "map" => "an object".to_string(),
        other => other.to_string(),
    }
}

/// The last name of `path` with its indexes: `club_speed_mph` of `swing.club_speed_mph`,
/// `swings[3]`, `delta_in[1]` of `search.delta_in[1]`.
fn leaf(path: &str) -> &str {
    path.rsplit_once('.').map_or(path, |(_, leaf)| leaf)
}

/// A serde message about the input at `path`, in words a person reads; `sent` is the value as
/// sent (its JSON), when known.
///
/// # Example
/// ```
/// # use nearimpact::extract::in_words;
/// assert_eq!(
///     in_words("swing.club_speed_mph", r#"invalid type: string "100", expected f64"#, None),
///     r#"club_speed_mph = "100": must be a number, written without quotes"#
/// );
/// assert_eq!(
///     in_words("xi", "invalid type: integer `1`, expected a list of numbers", None),
///     "xi = 1: must be a list of numbers, such as [1]"
/// );
/// ```
pub fn in_words(path: &str, message: &str, sent: Option<&str>) -> String {
    if let Some(rest) = message.strip_prefix("unknown field `") {
        let (name, known) = rest.split_once('`').unwrap_or((rest, ""));
        let list = known
            .strip_prefix(", expected one of ")
            .or_else(|| known.strip_prefix(", expected "));
        return match list {
            Some(list) => format!("unknown field `{name}`; the fields here are {list}"),
            None => format!("unknown field `{name}`; this object takes none"),
        };
    }
    if let Some(rest) = message.strip_prefix("missing field `") {
        return format!("required: give `{}`", rest.trim_end_matches('`'));
    }
    if message.starts_with("duplicate field `") {
        return GIVEN_TWICE.to_string();
    }
    let kind = ["invalid type: ", "invalid value: "]
        .iter()
        .find_map(|prefix| message.strip_prefix(prefix));
    let Some((unexpected, expected)) = kind.and_then(|rest| rest.rsplit_once(", expected ")) else {
        return message.to_string();
    };
    let sent = sent.map_or_else(|| sent_in_words(unexpected), str::to_string);
    let expected = expected_in_words(expected);
    let hint = if sent == "null" {
        " (an optional field is left out, not sent as null)".to_string()
    } else if expected == "a number" && is_quoted_number(&sent) {
        ", written without quotes".to_string()
    } else if expected.starts_with("a list of") && sent.parse::<f64>().is_ok() {
        format!(", such as [{sent}]")
    } else {
        String::new()
    };
    match leaf(path) {
        "" | "." => format!("the body is {sent}: it must be {expected}"),
        name => format!("{name} = {sent}: must be {expected}{hint}"),
    }
}

/// Whether `sent` is a JSON string holding a number (`"100"`).
fn is_quoted_number(sent: &str) -> bool {
    sent.strip_prefix('"')
        .and_then(|rest| rest.strip_suffix('"'))
        .is_some_and(|inner| inner.trim().parse::<f64>().is_ok())
}

/// Deserialises a URL query string.
///
/// (`NaN` and `inf` parse as numbers here, unlike in JSON; the solver's constructors reject
/// them, also with a 422.)
///
/// # Errors
/// [`ApiError::InvalidInput`] naming each parameter when the query is not a `T`: a value of
/// the wrong type, an unknown or a repeated parameter.
///
/// # Example
/// ```
/// #[derive(Debug, serde::Deserialize)]
/// #[serde(deny_unknown_fields)]
/// struct Swing { xi: Option<f64> }
/// let err = nearimpact::extract::from_query_str::<Swing>("xi=one").unwrap_err();
/// assert_eq!(err.problem().errors[0].field, "xi");
/// assert_eq!(err.problem().errors[0].message, "xi = `one`: must be a number");
/// ```
pub fn from_query_str<T: DeserializeOwned>(query: &str) -> Result<T, ApiError> {
    read_query(query).map_err(|shape| shape.error)
}

/// [`from_query_str`], keeping the query read without its offending parameters.
pub(crate) fn read_query<T: DeserializeOwned>(query: &str) -> Result<T, Shape<T>> {
    // As for JSON: the errors are looked for only when there is one.
    if let Ok(value) = serde_urlencoded::from_str(query) {
        return Ok(value);
    }
    let mut errors = Vec::new();
    let mut names = HashSet::new();
    let mut pairs = Vec::new();
    for (name, value) in form_urlencoded::parse(query.as_bytes()) {
        if names.insert(name.clone()) {
            pairs.push((name.into_owned(), value.into_owned()));
        } else if !errors.iter().any(|e: &FieldError| e.field == name) {
            errors.push(FieldError::new(name.as_ref(), PARAMETER_GIVEN_TWICE));
        }
    }
    let mut repaired = None;
    let mut set_aside_at: Vec<String> = Vec::new();
    let passes = passes_for(query.len());
    while errors.len() < MAX_ERRORS && set_aside_at.len() < passes {
        let text = form_urlencoded::Serializer::new(String::new())
            .extend_pairs(&pairs)
            .finish();
        let de = serde_urlencoded::Deserializer::new(form_urlencoded::parse(text.as_bytes()));
        let err = match serde_path_to_error::deserialize::<_, T>(de) {
            Ok(value) => {
                repaired = Some(value);
                break;
            }
            Err(err) => err,
        };
        let path = err.path().to_string();
        let message = err.into_inner().to_string();
        let field = field_path(&path, &message);
        if set_aside_at.contains(&field) {
            break;
        }
        let at = pairs.iter().position(|(name, _)| *name == path);
        let reported: Vec<String> = errors.iter().map(|e| e.field.clone()).collect();
        if !covered(&reported, &field) {
            let words = match at {
                Some(i) => parameter_in_words(&pairs[i].0, &pairs[i].1, &message),
                None => in_words(&path, &message, None),
            };
            errors.push(FieldError::new(field.clone(), words));
        }
        set_aside_at.push(field);
        match at {
            Some(i) if message.starts_with("unknown field") => {
                pairs.remove(i);
            }
            // A number stands in for a value that did not parse; its own errors are at the
            // field already reported.
            Some(i) => pairs[i].1 = "1".to_string(),
            None => break,
        }
    }
    if errors.is_empty() {
        if let Some(value) = repaired {
            return Ok(value);
        }
    }
    Err(Shape {
        error: ApiError::InvalidInput { errors },
        repaired,
    })
}

/// A query parameter's error in words: serde_urlencoded's are the number parser's ("invalid
/// float literal"), which say neither the parameter nor its value.
fn parameter_in_words(name: &str, value: &str, message: &str) -> String {
    if let Some(rest) = message.strip_prefix("unknown field `") {
        let (_, known) = rest.split_once('`').unwrap_or((rest, ""));
        let list = known
            .strip_prefix(", expected one of ")
            .or_else(|| known.strip_prefix(", expected "))
            .unwrap_or("none");
        return format!("unknown query parameter `{name}`; the parameters here are {list}");
    }
    let expected = if message.contains("float") {
        "a number"
    } else if message.contains("digit") || message.contains("integer") {
        "a whole number"
    } else {
        return format!("{name} = `{value}`: {message}");
    };
    match value {
        "" => format!("{name} has no value: it must be {expected}"),
        value => format!("{name} = `{value}`: must be {expected}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use axum::http::HeaderValue;
    use axum::http::StatusCode;

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)] // the fields are only read by serde
    struct Outer {
        swing: Inner,
        swings: Option<Vec<Inner>>,
    }

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Inner {
        xi: f64,
        y_frac: Option<f64>,
    }

    fn fields(err: ApiError) -> Vec<String> {
        err.problem().errors.into_iter().map(|e| e.field).collect()
    }

    fn messages(err: ApiError) -> Vec<String> {
        err.problem()
            .errors
            .into_iter()
            .map(|e| e.message)
            .collect()
    }

    #[test]
    fn a_wrong_type_is_named_by_its_path() {
        let err = from_json_slice::<Outer>(
            br#"{"swing": {"xi": 1}, "swings": [{"xi": 1}, {"xi": "x"}]}"#,
        )
        .unwrap_err();
        assert_eq!(err.status(), StatusCode::UNPROCESSABLE_ENTITY);
        assert_eq!(fields(err), ["swings[1].xi"]);
    }

    #[test]
    fn a_missing_field_is_named_itself_not_its_parent() {
        let err = from_json_slice::<Outer>(br#"{"swing": {"y_frac": 0.5}}"#).unwrap_err();
        assert_eq!(fields(err), ["swing.xi"]);
    }

    #[test]
    fn an_unknown_field_is_named_by_its_path() {
        let err = from_json_slice::<Outer>(br#"{"swing": {"xi": 1, "xii": 2}}"#).unwrap_err();
        assert_eq!(fields(err), ["swing.xii"]);
    }

    #[test]
    fn broken_json_is_a_400_with_its_position() {
        let err = from_json_slice::<Outer>(b"{\"swing\": {\"xi\": 1,\n}}").unwrap_err();
        assert_eq!(err.status(), StatusCode::BAD_REQUEST);
        let detail = err.problem().detail;
        assert!(detail.contains("line 2 column 1"), "{detail}");
        assert!(detail.ends_with("(in `swing`)"), "{detail}");
        let trailing = from_json_slice::<Outer>(br#"{"swing": {"xi": 1}} x"#).unwrap_err();
        assert_eq!(trailing.status(), StatusCode::BAD_REQUEST);
        // Broken after an error of shape: still not JSON.
        let late = from_json_slice::<Outer>(br#"{"swing": {"xi": "x"}, "swings": [}"#);
        assert_eq!(late.unwrap_err().status(), StatusCode::BAD_REQUEST);
    }

    #[test]
    fn every_error_of_the_shape_comes_back_at_once() {
        let err = from_json_slice::<Outer>(
            br#"{"swing": {"xi": "1", "y_frac": true, "xj": 2}, "swings": [{"xi": 1}, 7, {"xi": null}]}"#,
        )
        .unwrap_err();
        assert_eq!(
            fields(err.clone()),
            [
                "swing.xi",
                "swing.y_frac",
                "swing.xj",
                "swings[1]",
                "swings[2].xi"
            ]
        );
        assert_eq!(
            messages(err),
            [
                r#"xi = "1": must be a number, written without quotes"#,
                "y_frac = true: must be a number",
                "unknown field `xj`; the fields here are `xi` or `y_frac`",
                "swings[1] = 7: must be an object",
                "xi = null: must be a number (an optional field is left out, not sent as null)",
            ]
        );
    }

    #[test]
    fn a_key_given_twice_is_named_with_its_path() {
        let err = from_json_slice::<Outer>(br#"{"swing": {"xi": 1, "xi": 2}}"#).unwrap_err();
        assert_eq!(fields(err.clone()), ["swing.xi"]);
        assert_eq!(messages(err), [GIVEN_TWICE]);
        let top = from_json_slice::<Outer>(br#"{"swing": {"xi": 1}, "swing": {"xi": 2}}"#);
        assert_eq!(fields(top.unwrap_err()), ["swing"]);
    }

    #[test]
    fn the_body_as_a_whole_is_named_body() {
        let err = from_json_slice::<Outer>(b"[1]").unwrap_err();
        assert_eq!(fields(err.clone()), ["(body)"]);
        assert_eq!(messages(err), ["the body is [1]: it must be an object"]);
    }

    #[test]
    fn a_large_body_gets_its_first_error_in_words() {
        let mut body = String::from(r#"{"swing": {"xi": "1"}, "swings": ["#);
        body.push_str(&vec![r#"{"xi": 1}"#; REPAIR_LIMIT_BYTES / 8].join(","));
        body.push_str(r#", {"xi": "x"}]}"#);
        let err = from_json_slice::<Outer>(body.as_bytes()).unwrap_err();
        assert_eq!(fields(err.clone()), ["swing.xi"]);
        assert_eq!(
            messages(err),
            [r#"xi = "1": must be a number, written without quotes"#]
        );
    }

    #[test]
    fn the_readings_of_a_large_body_stay_within_the_budget() {
        assert_eq!(passes_for(10 * 1024), MAX_PASSES);
        assert_eq!(passes_for(64 * 1024), 16);
        let valid = vec![r#"{"xi": 1}"#; 5000].join(",");
        let wrong = vec![r#"{"xi": "x"}"#; 100].join(",");
        let body = format!(r#"{{"swing": {{"xi": 1}}, "swings": [{valid}, {wrong}]}}"#);
        assert!(body.len() < REPAIR_LIMIT_BYTES, "{}", body.len());
        let err = from_json_slice::<Outer>(body.as_bytes()).unwrap_err();
        // One error found per reading, each a pass over the body.
        assert_eq!(fields(err).len(), passes_for(body.len()));
    }

    #[test]
    fn serdes_words_are_put_in_a_persons() {
        for (message, words) in [
            (
                "invalid type: sequence, expected struct SwingSpec",
                "swing = a list: must be an object with the swing's fields",
            ),
            (
                "invalid type: map, expected a sequence",
                "swing = an object: must be a list",
            ),
            (
                "invalid value: floating point `1.5`, expected a whole number, 0 or more",
                "swing = 1.5: must be a whole number, 0 or more",
            ),
            (
                "invalid type: integer `1`, expected a boolean",
                "swing = 1: must be true or false",
            ),
            (
                "invalid type: sequence, expected a list of struct SwingSpec",
                "swing = a list: must be a list, each item an object with the swing's fields",
            ),
        ] {
            let got = in_words("swing", message, None);
            assert!(got.starts_with(words), "{got}");
            assert!(!got.contains("struct") && !got.contains("f64"), "{got}");
        }
    }

    #[test]
    fn json_content_types_with_parameters_and_suffixes_are_accepted() {
        let mut headers = HeaderMap::new();
        let is_json = |h: &HeaderMap| body_kind(h).0 == BodyKind::Json;
        assert!(!is_json(&headers));
        for ok in [
            "application/json",
            "Application/JSON; charset=utf-8",
            "application/problem+json",
        ] {
            headers.insert(CONTENT_TYPE, HeaderValue::from_static(ok));
            assert!(is_json(&headers), "{ok}");
        }
        for bad in [
            "text/plain",
            "application/x-www-form-urlencoded",
            "application/jsonx",
        ] {
            headers.insert(CONTENT_TYPE, HeaderValue::from_static(bad));
            assert!(!is_json(&headers), "{bad}");
        }
    }

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Q {
        xi: Option<f64>,
        y_frac: Option<f64>,
    }

    #[test]
    fn query_type_errors_and_unknown_parameters_name_the_parameter() {
        assert_eq!(fields(from_query_str::<Q>("xi=abc").unwrap_err()), ["xi"]);
        assert_eq!(fields(from_query_str::<Q>("xj=1").unwrap_err()), ["xj"]);
        let nan = from_query_str::<Q>("xi=NaN").unwrap();
        assert!(nan.xi.unwrap().is_nan());
    }

    #[test]
    fn every_error_of_a_query_comes_back_at_once() {
        let err = from_query_str::<Q>("xi=1&xi=2&y_frac=half&figure=x").unwrap_err();
        assert_eq!(fields(err.clone()), ["xi", "y_frac", "figure"]);
        assert_eq!(
            messages(err),
            [
                PARAMETER_GIVEN_TWICE,
                "y_frac = `half`: must be a number",
                "unknown query parameter `figure`; the parameters here are `xi` or `y_frac`",
            ]
        );
        let empty = from_query_str::<Q>("xi=").unwrap_err();
        assert_eq!(messages(empty), ["xi has no value: it must be a number"]);
    }
}
