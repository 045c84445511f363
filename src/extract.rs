//! The JSON extractor and the query-string reader: rejections are [`ApiError`]s naming each
//! offending field by its path as sent (`swings[3].y_frac`), all of a request's at once.
//!
//! The fast path is serde's. A request that does not parse is read again into a JSON tree
//! (finding the keys given twice) and from it by [`crate::reading`], which finds every error of
//! its shape; the request so repaired is then [`Check`]ed and its errors added. This is done for
//! bodies up to [`REPAIR_LIMIT_BYTES`], for at most [`MAX_ERRORS`] errors and within
//! [`REPAIR_BUDGET_BYTES`] read in all (BENCHMARKS.md); a larger body gets its first error.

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

use crate::error::{ApiError, FieldError};
use crate::reading;
use crate::strict::{count_objects, Object, OBJECTS_BEYOND_BATCH};
use crate::AppState;

/// The largest body whose shape errors are all reported together, bytes.
pub const REPAIR_LIMIT_BYTES: usize = 64 * 1024;

pub use crate::reading::MAX_ERRORS;

/// The most readings of a request with its values set aside, one per value.
const MAX_PASSES: usize = 2 * MAX_ERRORS;

/// How much the readings of one request may read in all, bytes.
pub const REPAIR_BUDGET_BYTES: usize = 1024 * 1024;

/// The readings a request of `len` bytes may have within [`REPAIR_BUDGET_BYTES`].
fn passes_for(len: usize) -> usize {
    (REPAIR_BUDGET_BYTES / len.max(1)).clamp(1, MAX_PASSES)
}

/// The messages for a JSON key and a query parameter given twice.
const GIVEN_TWICE: &str = "given more than once: give each field once";
pub(crate) const PARAMETER_GIVEN_TWICE: &str =
    "given more than once: give each query parameter once";

/// The conversions and checks a route runs on its request, so that they run on a request
/// whose shape errors were set aside too.
pub trait Check: Sized {
    /// The checked request.
    type Checked;

    /// Converts and checks every value of the request.
    ///
    /// # Errors
    /// Every error found, as one [`ApiError`] (see [`ApiError::and`]).
    fn check(self) -> Result<Self::Checked, ApiError>;
}

/// A JSON request body read into `T` and checked: 415 for another `Content-Type`, 413 over
/// the limit, 400 for a body cut short or not JSON, 422 naming each field of a wrong shape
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

/// The body of a JSON request: declared as JSON, within the body limit and the cap on
/// objects ([`count_objects`]).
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
/// could not be read to its end.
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
    pub(crate) error: ApiError,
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

/// The checked request of a reading, or the errors of its shape and those of its values at
/// fields not already reported.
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

/// Deserialises a JSON document.
///
/// # Errors
/// [`ApiError::MalformedJson`] (400) when `bytes` is not one well-formed JSON value;
/// [`ApiError::InvalidInput`] (422) naming each field when it is not a `T`.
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
    // The path is tracked, at an allocation per key, only when there is an error to locate.
    if let Ok(Object(value)) = serde_json::from_slice(bytes) {
        return Ok(value);
    }
    let mut de = serde_json::Deserializer::from_slice(bytes);
    let first = match serde_path_to_error::deserialize::<_, Object<T>>(&mut de) {
        // Trailing characters after the value are a syntax error, as in `serde_json::from_slice`.
        Ok(Object(value)) => {
            return match de.end() {
                Ok(()) => Ok(value),
                Err(err) => Err(Shape::alone(syntax_error(".", &err))),
            }
        }
        Err(err) => err,
    };
    let path = first.path().to_string();
    let inner = first.into_inner();
    if !inner.is_data() {
        return Err(Shape::alone(syntax_error(&path, &inner)));
    }
    if bytes.len() > REPAIR_LIMIT_BYTES {
        let field = known_path(&path);
        return Err(Shape::alone(ApiError::invalid(
            field,
            format!(
                "not of the kind this field takes; the body is over {} KiB, so only its first \
                 error is reported: a smaller body has each error in words",
                REPAIR_LIMIT_BYTES / 1024
            ),
        )));
    }
    match read_tree(bytes) {
        Ok((tree, repeated)) => {
            let given_twice = repeated
                .into_iter()
                .map(|field| FieldError::new(field, GIVEN_TWICE))
                .collect();
            let (error, repaired) = reading::every_error::<Object<T>>(
                tree,
                given_twice,
                passes_for(bytes.len()),
                false,
            );
            Err(Shape {
                error,
                repaired: repaired.map(|Object(value)| value),
            })
        }
        // Well-formed as far as the first error, broken after it.
        Err(err) => Err(Shape::alone(syntax_error(".", &err))),
    }
}

/// A body that is not JSON: 400, with serde_json's line and column.
fn syntax_error(path: &str, err: &serde_json::Error) -> ApiError {
    let detail = match known_path(path).as_str() {
        "(body)" => err.to_string(),
        path => format!("{err} (in `{path}`)"),
    };
    ApiError::MalformedJson { detail }
}

/// A JSON document as a [`Value`], and the paths of the keys it gives twice in one object
/// (the first value kept; serde_json's `Value` keeps the last without a word).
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
        "" | "." => "(body)".to_string(),
        joined => joined.to_string(),
    }
}

/// Deserialises a URL query string (`NaN` and `inf` are numbers here; the solver refuses them).
///
/// # Errors
/// [`ApiError::InvalidInput`] naming each parameter of the wrong type, unknown or repeated.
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

/// A query string's parameters, names and values, decoded.
pub(crate) type QueryPairs = Vec<(String, String)>;

/// A query string's parameters, decoded, each once (the first value kept), and an error for
/// each given more than once: the one reading of every query string.
pub(crate) fn query_pairs(query: &str) -> (QueryPairs, Vec<FieldError>) {
    let mut pairs: QueryPairs = Vec::new();
    let mut repeated: Vec<FieldError> = Vec::new();
    for (name, value) in form_urlencoded::parse(query.as_bytes()) {
        if !pairs.iter().any(|(given, _)| *given == name) {
            pairs.push((name.into_owned(), value.into_owned()));
        } else if !repeated.iter().any(|e| e.field == name) {
            repeated.push(FieldError::new(name.as_ref(), PARAMETER_GIVEN_TWICE));
        }
    }
    (pairs, repeated)
}

/// [`from_query_str`], keeping the query read without its offending parameters.
pub(crate) fn read_query<T: DeserializeOwned>(query: &str) -> Result<T, Shape<T>> {
    let (pairs, repeated) = query_pairs(query);
    read_query_pairs(pairs, repeated, query.len())
}

/// [`read_query`] of a query string already split ([`query_pairs`]), of `len` bytes.
pub(crate) fn read_query_pairs<T: DeserializeOwned>(
    pairs: QueryPairs,
    errors: Vec<FieldError>,
    len: usize,
) -> Result<T, Shape<T>> {
    let pairs: Map<String, Value> = pairs
        .into_iter()
        .map(|(name, value)| (name, Value::String(value)))
        .collect();
    let passes = passes_for(len);
    let (error, repaired) = reading::every_error::<T>(Value::Object(pairs), errors, passes, true);
    match (error, repaired) {
        (ApiError::InvalidInput { errors }, Some(value)) if errors.is_empty() => Ok(value),
        (error, repaired) => Err(Shape { error, repaired }),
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
    fn a_large_body_gets_its_first_error_alone() {
        let mut body = String::from(r#"{"swing": {"xi": "1"}, "swings": ["#);
        body.push_str(&vec![r#"{"xi": 1}"#; REPAIR_LIMIT_BYTES / 8].join(","));
        body.push_str(r#", {"xi": "x"}]}"#);
        let err = from_json_slice::<Outer>(body.as_bytes()).unwrap_err();
        assert_eq!(fields(err.clone()), ["swing.xi"]);
        assert!(messages(err)[0].contains("only its first error is reported"));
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
