//! A JSON extractor and a query-string parser whose rejections are [`ApiError`]s.
//!
//! axum's own `Json` and `Query` answer bad input in plain text with their own statuses; these
//! answer in the project's problem format, name the offending field by its path in the request
//! (`swings[3].y_frac`), and reject unknown fields through the request types'
//! `#[serde(deny_unknown_fields)]`.

use std::sync::Arc;

use axum::extract::{FromRef, FromRequest, Request};
use axum::http::header::CONTENT_TYPE;
use axum::http::HeaderMap;
use http_body_util::{BodyExt, Collected, LengthLimitError, Limited};
use serde::de::DeserializeOwned;

use crate::error::ApiError;
use crate::strict::{count_objects, Object, OBJECTS_BEYOND_BATCH};
use crate::AppState;

/// A JSON request body, deserialised into `T`.
///
/// Rejections: no or another `Content-Type` → 415; body over the limit → 413; not JSON → 400
/// with line and column; well-formed JSON of the wrong shape (a string for a number, an
/// unknown field, a missing required field) → 422 naming the field.
#[derive(Debug, Clone, Copy, Default)]
pub struct Json<T>(pub T);

impl<S, T> FromRequest<S> for Json<T>
where
    T: DeserializeOwned,
    S: Send + Sync,
    Arc<AppState>: FromRef<S>,
{
    type Rejection = ApiError;

    async fn from_request(req: Request, state: &S) -> Result<Self, Self::Rejection> {
        check_json_content_type(req.headers())?;
        let limit_bytes = Arc::<AppState>::from_ref(state).config.body_limit_bytes;
        let body = Limited::new(req.into_body(), limit_bytes);
        let bytes = body
            .collect()
            .await
            .map(Collected::to_bytes)
            .map_err(|err| {
                if err.is::<LengthLimitError>() {
                    ApiError::PayloadTooLarge { limit_bytes }
                } else {
                    // The client stopped sending half way, or sent a broken chunked body.
                    ApiError::MalformedJson {
                        detail: format!("the body could not be read: {err}"),
                    }
                }
            })?;
        let max_batch = Arc::<AppState>::from_ref(state).config.max_batch;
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
        from_json_slice(&bytes).map(Json)
    }
}

/// `application/json`, or any `application/...+json`, with or without parameters.
fn check_json_content_type(headers: &HeaderMap) -> Result<(), ApiError> {
    let Some(value) = headers.get(CONTENT_TYPE) else {
        return Err(ApiError::UnsupportedMediaType {
            found: None,
            expected: crate::error::JSON_BODY,
        });
    };
    let declared = String::from_utf8_lossy(value.as_bytes()).into_owned();
    let is_json = declared.parse::<mime::Mime>().is_ok_and(|m| {
        m.type_() == mime::APPLICATION
            && (m.subtype() == mime::JSON || m.suffix() == Some(mime::JSON))
    });
    if is_json {
        Ok(())
    } else {
        Err(ApiError::UnsupportedMediaType {
            found: Some(declared),
            expected: crate::error::JSON_BODY,
        })
    }
}

/// Deserialises a JSON document, classifying failures as 400 (syntax) or 422 (shape).
///
/// # Errors
/// [`ApiError::MalformedJson`] when `bytes` is not one well-formed JSON value;
/// [`ApiError::InvalidInput`] naming the field when it is well-formed but not a `T`.
///
/// # Example
/// ```
/// #[derive(Debug, serde::Deserialize)]
/// #[serde(deny_unknown_fields)]
/// struct Swing { xi: f64 }
/// let err = nearimpact::extract::from_json_slice::<Swing>(br#"{"xi": "one"}"#).unwrap_err();
/// assert_eq!(err.status(), 422);
/// ```
pub fn from_json_slice<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, ApiError> {
    // Tracking the path costs an allocation per key, so it is paid only when there is an
    // error to locate: the document is parsed a second time, with tracking, to find it.
    // `Object`: the request must be sent as an object, not as an array of its fields in order.
    if let Ok(Object(value)) = serde_json::from_slice(bytes) {
        return Ok(value);
    }
    let mut de = serde_json::Deserializer::from_slice(bytes);
    let Object(value) = serde_path_to_error::deserialize(&mut de).map_err(|err| {
        let path = known_path(&err.path().to_string());
        let inner = err.into_inner();
        json_error(&path, &inner)
    })?;
    // Trailing characters after the value are a syntax error, as in `serde_json::from_slice`.
    de.end().map_err(|err| json_error(".", &err))?;
    Ok(value)
}

fn json_error(path: &str, err: &serde_json::Error) -> ApiError {
    use serde_json::error::Category;
    match err.classify() {
        Category::Data => {
            let message = without_position(err);
            ApiError::invalid(field_path(path, &message), message)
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

/// The path of the offending field. serde reports a missing field at the path of the object
/// that lacks it; the field itself is the more useful pointer.
fn field_path(path: &str, message: &str) -> String {
    let path = if path == "." { "" } else { path };
    let missing = message
        .strip_prefix("missing field `")
        .and_then(|rest| rest.strip_suffix('`'));
    match (missing, path.is_empty()) {
        (Some(name), true) => name.to_string(),
        (Some(name), false) => format!("{path}.{name}"),
        (None, _) => path.to_string(),
    }
}

/// Deserialises a URL query string.
///
/// (`NaN` and `inf` parse as numbers here, unlike in JSON; the solver's constructors reject
/// them, also with a 422.)
///
/// # Errors
/// [`ApiError::InvalidInput`] naming the parameter when the query is not a `T`: a value of
/// the wrong type, an unknown or a repeated parameter.
///
/// # Example
/// ```
/// #[derive(Debug, serde::Deserialize)]
/// #[serde(deny_unknown_fields)]
/// struct Swing { xi: Option<f64> }
/// let err = nearimpact::extract::from_query_str::<Swing>("xi=one").unwrap_err();
/// assert_eq!(err.problem().errors[0].field, "xi");
/// ```
pub fn from_query_str<T: DeserializeOwned>(query: &str) -> Result<T, ApiError> {
    // As for JSON: the path is tracked only on a second pass, when there is an error.
    if let Ok(value) = serde_urlencoded::from_str(query) {
        return Ok(value);
    }
    let de = serde_urlencoded::Deserializer::new(form_urlencoded::parse(query.as_bytes()));
    serde_path_to_error::deserialize(de).map_err(|err| {
        let path = err.path().to_string();
        let message = err.into_inner().to_string();
        ApiError::invalid(field_path(&path, &message), message)
    })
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
    }

    #[test]
    fn json_content_types_with_parameters_and_suffixes_are_accepted() {
        let mut headers = HeaderMap::new();
        assert!(check_json_content_type(&headers).is_err());
        for ok in [
            "application/json",
            "Application/JSON; charset=utf-8",
            "application/problem+json",
        ] {
            headers.insert(CONTENT_TYPE, HeaderValue::from_static(ok));
            assert!(check_json_content_type(&headers).is_ok(), "{ok}");
        }
        for bad in [
            "text/plain",
            "application/x-www-form-urlencoded",
            "application/jsonx",
        ] {
            headers.insert(CONTENT_TYPE, HeaderValue::from_static(bad));
            assert!(check_json_content_type(&headers).is_err(), "{bad}");
        }
    }

    #[test]
    fn query_type_errors_and_unknown_parameters_name_the_parameter() {
        #[derive(Debug, serde::Deserialize)]
        #[serde(deny_unknown_fields)]
        #[allow(dead_code)]
        struct Q {
            xi: Option<f64>,
        }
        assert_eq!(fields(from_query_str::<Q>("xi=abc").unwrap_err()), ["xi"]);
        assert_eq!(fields(from_query_str::<Q>("xj=1").unwrap_err()), ["xj"]);
        let nan = from_query_str::<Q>("xi=NaN").unwrap();
        assert!(nan.xi.unwrap().is_nan());
    }
}
