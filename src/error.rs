//! The one error type of the service, rendered as RFC 9457 problem details: every failure a
//! client can see is an [`ApiError`], and every one the same `application/problem+json` shape.

use std::time::Duration;

use axum::http::{header, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use serde::Serialize;
use utoipa::ToSchema;

/// What the routes with a JSON body read, as [`ApiError::UnsupportedMediaType`] says it.
pub const JSON_BODY: &str = "`application/json`";

/// The media type of every error response.
pub const PROBLEM_JSON: &str = "application/problem+json";

/// One offending input.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, ToSchema)]
#[schema(example = json!({"field": "swing.xi", "message": "xi = -1: must be greater than 0"}))]
pub struct FieldError {
    /// Path of the offending input in the request: `swing.xi`, `model.club_length_m`,
    /// `swings[3].y_frac`, `search.xi.steps`; a bare name for a query parameter (`xi`).
    pub field: String,
    /// What is wrong with it, in words.
    pub message: String,
}

impl FieldError {
    /// An error about `field`.
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        FieldError {
            field: field.into(),
            message: message.into(),
        }
    }
}

/// An RFC 9457 problem details document, the body of every error response.
#[derive(Debug, Clone, Serialize, ToSchema)]
#[schema(example = json!({
    "type": "urn:nearimpact:problem:invalid-input",
    "title": "Invalid input",
    "status": 422,
    "detail": "1 input is invalid",
    "errors": [{"field": "swing.xi", "message": "xi = -1: must be greater than 0"}]
}))]
pub struct Problem {
    /// URI naming the kind of problem: `urn:nearimpact:problem:` followed by
    /// `malformed-json`, `malformed-body` (a multipart form that is not well-formed),
    /// `unsupported-media-type`, `payload-too-large`, `invalid-input` (the
    /// request breaks a rule of this document), `infeasible` (the request keeps every rule of
    /// this document, but its values together describe nothing the model can compute: `y`
    /// past the end of the accessible line, the arms in line, `sin α ≈ 0`, a centre of mass
    /// beyond the club's end, a range whose `max` is below its `min`, a result beyond double
    /// precision), `unreadable-file` (an uploaded file broken beyond what peer readers
    /// tolerate), `limit-exceeded` (more work than a limit of the service allows),
    /// `not-acceptable`, `not-found`, `method-not-allowed`, `overloaded`, `timeout` or
    /// `internal`.
    #[serde(rename = "type")]
    pub type_uri: String,
    /// Short summary of the kind of problem; the same for every occurrence of a `type`.
    pub title: String,
    /// The HTTP status code.
    pub status: u16,
    /// What went wrong with this request, in words.
    pub detail: String,
    /// Each offending input (empty when the problem is not about a field).
    pub errors: Vec<FieldError>,
}

/// Everything that can go wrong with a request; its `Display` is the problem's `detail`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ApiError {
    /// 400: the body is not well-formed JSON; `detail` says where (line and column).
    #[error("the body is not well-formed JSON: {detail}")]
    MalformedJson { detail: String },
    /// 400: a multipart form that is not well-formed, or a body not read to its end.
    #[error("{detail}")]
    MalformedBody { detail: String },
    /// 415: the body is not declared as a media type the route reads.
    #[error("{}", match .found {
        Some(found) => format!("the body is declared as `{found}`; send it as {expected}"),
        None => format!("the request has no Content-Type; send the body as {expected}"),
    })]
    /// `found`: the `Content-Type` declared; `expected`: what the route reads, in words.
    UnsupportedMediaType {
        found: Option<String>,
        expected: &'static str,
    },
    /// 413: the body is larger than the limit.
    #[error("the body is larger than the limit of {limit_bytes} bytes")]
    PayloadTooLarge { limit_bytes: usize },
    /// 422: input that breaks a rule of the OpenAPI document.
    #[error("{}", inputs_that_are(.errors, "invalid"))]
    InvalidInput { errors: Vec<FieldError> },
    /// 422: input that keeps every rule of the document, but whose values together describe
    /// nothing the model can compute (what JSON Schema cannot state).
    #[error("{}", inputs_that_are(.errors, "physically infeasible"))]
    Infeasible { errors: Vec<FieldError> },
    /// 422: an uploaded file broken beyond what peer readers tolerate; each error names the
    /// part of the file.
    #[error("the file cannot be read: {}", .errors.iter().map(|e| e.message.as_str()).collect::<Vec<_>>().join("; "))]
    UnreadableFile { errors: Vec<FieldError> },
    /// 422: more work than a limit allows: the input that sets it, the limit's name and value
    /// (`max_batch = 10000`), and what was asked for, in words.
    #[error("the request asks for more work than the limit {limit} allows")]
    LimitExceeded {
        field: String,
        limit: String,
        requested: String,
    },
    /// 406: the `Accept` header as sent admits none of the route's media types.
    #[error("this route answers in {}; the Accept header `{accept}` admits none of them", .available.join(", "))]
    NotAcceptable {
        accept: String,
        available: Vec<&'static str>,
    },
    /// 404: no such route.
    #[error("there is no route {path}; GET /docs lists them")]
    NotFound { path: String },
    /// 405: the route exists but not with this method; `allowed` as in the `Allow` header.
    #[error("{path} does not take {method}{}", .allowed.as_ref().map(|a| format!("; it takes {a}")).unwrap_or_default())]
    MethodNotAllowed {
        method: String,
        path: String,
        allowed: Option<String>,
    },
    /// 503: every place for heavy work is taken (`Retry-After: retry_after_s`).
    #[error(
        "the service is computing as much as it can at once and has no place left to queue \
         this request; retry in {retry_after_s} s"
    )]
    Overloaded { retry_after_s: u64 },
    /// 503: the request took longer than the configured timeout.
    #[error("the request took longer than {} s; ask for less work", .after.as_secs_f64())]
    Timeout { after: Duration },
    /// 500: a bug, logged where it happened and never sent to the client.
    #[error("the service failed to answer; the cause has been logged")]
    Internal,
}

impl ApiError {
    /// A 422 about one field.
    pub fn invalid(field: impl Into<String>, message: impl Into<String>) -> Self {
        ApiError::InvalidInput {
            errors: vec![FieldError::new(field, message)],
        }
    }

    /// A 422 `unreadable-file` about one part of an uploaded file (or a body that is one).
    pub fn unreadable(field: impl Into<String>, message: impl Into<String>) -> Self {
        ApiError::UnreadableFile {
            errors: vec![FieldError::new(field, message)],
        }
    }

    /// A 422 `infeasible` about one field.
    pub fn infeasible(field: impl Into<String>, message: impl Into<String>) -> Self {
        ApiError::Infeasible {
            errors: vec![FieldError::new(field, message)],
        }
    }

    /// This error and `other` as one answer: the field errors of both 422s, `self`'s first,
    /// under the more basic type (`invalid-input`, then `infeasible`, then `limit-exceeded`:
    /// of two limits, the first); an error of another status stands alone, `self` first.
    ///
    /// # Example
    /// ```
    /// use nearimpact::ApiError;
    /// let both = ApiError::infeasible("swing.y_m", "off the line")
    ///     .and(ApiError::invalid("model.club_mass_kg", "must be greater than 0"));
    /// assert_eq!(both.problem().type_uri, "urn:nearimpact:problem:invalid-input");
    /// assert_eq!(both.problem().errors.len(), 2);
    /// ```
    #[must_use]
    pub fn and(self, other: ApiError) -> ApiError {
        let (Some(first), Some(second)) = (self.field_rank(), other.field_rank()) else {
            return self;
        };
        if first == FieldRank::Limit && second == FieldRank::Limit {
            return self;
        }
        let mut errors = self.problem().errors;
        errors.extend(other.problem().errors);
        match first.min(second) {
            FieldRank::Invalid => ApiError::InvalidInput { errors },
            FieldRank::Infeasible | FieldRank::Limit => ApiError::Infeasible { errors },
        }
    }

    /// Where this error stands among the 422s about fields; `None` for the other errors.
    fn field_rank(&self) -> Option<FieldRank> {
        match self {
            ApiError::InvalidInput { .. } => Some(FieldRank::Invalid),
            ApiError::Infeasible { .. } => Some(FieldRank::Infeasible),
            ApiError::LimitExceeded { .. } => Some(FieldRank::Limit),
            _ => None,
        }
    }

    /// The same error without its field errors at or under any of `fields`, or `None` if none
    /// is left.
    pub(crate) fn outside(self, fields: &[String]) -> Option<ApiError> {
        let covered = |field: &str| covered(fields, field);
        let keep = |errors: Vec<FieldError>| -> Vec<FieldError> {
            errors.into_iter().filter(|e| !covered(&e.field)).collect()
        };
        let left = match self {
            ApiError::InvalidInput { errors } => ApiError::InvalidInput {
                errors: keep(errors),
            },
            ApiError::Infeasible { errors } => ApiError::Infeasible {
                errors: keep(errors),
            },
            ApiError::LimitExceeded { ref field, .. } if covered(field) => return None,
            other => return Some(other),
        };
        (!left.problem().errors.is_empty()).then_some(left)
    }

    /// This error and those of `other` at fields this one does not already name.
    #[must_use]
    pub(crate) fn and_beyond(self, other: ApiError) -> ApiError {
        let reported: Vec<String> = self.problem().errors.into_iter().map(|e| e.field).collect();
        match other.outside(&reported) {
            Some(more) => self.and(more),
            None => self,
        }
    }

    /// The same error with every field path placed under `prefix` (`swing`, `swings[3]`).
    #[must_use]
    pub fn within(self, prefix: &str) -> Self {
        match self {
            ApiError::InvalidInput { errors } => ApiError::InvalidInput {
                errors: within(prefix, errors),
            },
            ApiError::Infeasible { errors } => ApiError::Infeasible {
                errors: within(prefix, errors),
            },
            ApiError::LimitExceeded {
                field,
                limit,
                requested,
            } => ApiError::LimitExceeded {
                field: join_path(prefix, &field),
                limit,
                requested,
            },
            other => other,
        }
    }

    /// The HTTP status of this error.
    pub fn status(&self) -> StatusCode {
        self.kind().0
    }

    /// The status, the problem type's last segment, and its title.
    fn kind(&self) -> (StatusCode, &'static str, &'static str) {
        use ApiError as E;
        use StatusCode as S;
        match self {
            E::MalformedJson { .. } => (S::BAD_REQUEST, "malformed-json", "Malformed JSON"),
            E::MalformedBody { .. } => (S::BAD_REQUEST, "malformed-body", "Malformed body"),
            E::UnsupportedMediaType { .. } => (
                S::UNSUPPORTED_MEDIA_TYPE,
                "unsupported-media-type",
                "Unsupported media type",
            ),
            E::PayloadTooLarge { .. } => (
                S::PAYLOAD_TOO_LARGE,
                "payload-too-large",
                "Payload too large",
            ),
            E::InvalidInput { .. } => (S::UNPROCESSABLE_ENTITY, "invalid-input", "Invalid input"),
            E::Infeasible { .. } => (S::UNPROCESSABLE_ENTITY, "infeasible", "Infeasible input"),
            E::UnreadableFile { .. } => (
                S::UNPROCESSABLE_ENTITY,
                "unreadable-file",
                "Unreadable file",
            ),
            E::LimitExceeded { .. } => {
                (S::UNPROCESSABLE_ENTITY, "limit-exceeded", "Limit exceeded")
            }
            E::NotAcceptable { .. } => (S::NOT_ACCEPTABLE, "not-acceptable", "Not acceptable"),
            E::NotFound { .. } => (S::NOT_FOUND, "not-found", "Not found"),
            E::MethodNotAllowed { .. } => (
                S::METHOD_NOT_ALLOWED,
                "method-not-allowed",
                "Method not allowed",
            ),
            E::Overloaded { .. } => (S::SERVICE_UNAVAILABLE, "overloaded", "Overloaded"),
            E::Timeout { .. } => (S::SERVICE_UNAVAILABLE, "timeout", "Timeout"),
            E::Internal => (S::INTERNAL_SERVER_ERROR, "internal", "Internal error"),
        }
    }

    /// The problem details document of this error.
    pub fn problem(&self) -> Problem {
        let (status, slug, title) = self.kind();
        let errors = match self {
            ApiError::InvalidInput { errors }
            | ApiError::Infeasible { errors }
            | ApiError::UnreadableFile { errors } => errors.clone(),
            ApiError::LimitExceeded {
                field,
                limit,
                requested,
            } => vec![FieldError::new(
                field.clone(),
                format!("{requested}: over the limit {limit}"),
            )],
            ApiError::NotAcceptable { accept, available } => vec![FieldError::new(
                "Accept",
                format!("`{accept}`: ask for one of {}", available.join(", ")),
            )],
            _ => Vec::new(),
        };
        Problem {
            type_uri: format!("urn:nearimpact:problem:{slug}"),
            title: title.to_string(),
            status: status.as_u16(),
            detail: self.to_string(),
            errors,
        }
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let body = match serde_json::to_vec(&self.problem()) {
            Ok(body) => body,
            // A struct of strings and an integer always serialises; keep a body regardless.
            Err(_) => br#"{"type":"urn:nearimpact:problem:internal","title":"Internal error","status":500,"detail":"","errors":[]}"#.to_vec(),
        };
        let mut response = (self.status(), body).into_response();
        response
            .headers_mut()
            .insert(header::CONTENT_TYPE, HeaderValue::from_static(PROBLEM_JSON));
        match &self {
            ApiError::MethodNotAllowed {
                allowed: Some(allowed),
                ..
            } => {
                if let Ok(value) = HeaderValue::from_str(allowed) {
                    response.headers_mut().insert(header::ALLOW, value);
                }
            }
            ApiError::Overloaded { retry_after_s } => {
                response
                    .headers_mut()
                    .insert(header::RETRY_AFTER, HeaderValue::from(*retry_after_s));
            }
            _ => {}
        }
        response
    }
}

/// The kinds of 422 about fields, the more basic first.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum FieldRank {
    Invalid,
    Infeasible,
    Limit,
}

/// Whether `field` is one of `fields` or under one (`swing` covers `swing.xi` and
/// `swing[2]`, not `swings`).
pub(crate) fn covered(fields: &[String], field: &str) -> bool {
    fields.iter().any(|f| {
        f == field
            || field
                .strip_prefix(f.as_str())
                .is_some_and(|rest| rest.starts_with('.') || rest.starts_with('['))
    })
}

/// Both results, or the errors of either or both as one ([`ApiError::and`], `a`'s first).
///
/// # Errors
/// `a`'s and `b`'s.
///
/// # Example
/// ```
/// use nearimpact::error::both;
/// use nearimpact::ApiError;
/// let xi: Result<f64, _> = Err(ApiError::invalid("swing.xi", "must be greater than 0"));
/// let mass: Result<f64, _> = Err(ApiError::invalid("model.club_mass_kg", "must be greater than 0"));
/// assert_eq!(both(xi, mass).unwrap_err().problem().errors.len(), 2);
/// assert_eq!(both(Ok::<_, ApiError>(1), Ok::<_, ApiError>(2)).unwrap(), (1, 2));
/// ```
pub fn both<A, B>(a: Result<A, ApiError>, b: Result<B, ApiError>) -> Result<(A, B), ApiError> {
    match (a, b) {
        (Ok(a), Ok(b)) => Ok((a, b)),
        (Err(err), Ok(_)) | (Ok(_), Err(err)) => Err(err),
        (Err(a), Err(b)) => Err(a.and(b)),
    }
}

/// A number as a message shows it: the shortest digits that read back as the same `f64`,
/// in scientific notation outside 0.00001 to 10¹⁶.
///
/// # Example
/// ```
/// use nearimpact::error::readable;
/// assert_eq!(readable(0.0784), "0.0784");
/// assert_eq!(readable(-0.44704), "-0.44704");
/// assert_eq!(readable(44.704e200), "4.4704e201");
/// assert_eq!(readable(1e-7), "1e-7");
/// assert_eq!(readable(100.0), "100");
/// ```
pub fn readable(value: f64) -> String {
    let magnitude = value.abs();
    if value == 0.0 || !value.is_finite() || (1e-5..1e16).contains(&magnitude) {
        format!("{value}")
    } else {
        format!("{value:e}")
    }
}

/// `text` with every number of more than 17 digits (as Rust's `{}` writes 1e200) rewritten by
/// [`readable`].
pub(crate) fn readable_numbers(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(start) = rest.find(|c: char| c.is_ascii_digit()) {
        let (before, from) = rest.split_at(start);
        out.push_str(before);
        let end = from
            .find(|c: char| !(c.is_ascii_digit() || c == '.'))
            .unwrap_or(from.len());
        let (number, after) = from.split_at(end);
        // A trailing full stop ends the sentence, not the number.
        let (number, after) = match number.strip_suffix('.') {
            Some(trimmed) => (trimmed, &from[end - 1..]),
            None => (number, after),
        };
        let digits = number.bytes().filter(u8::is_ascii_digit).count();
        match number.parse::<f64>() {
            Ok(value) if digits > 17 => out.push_str(&readable(value)),
            _ => out.push_str(number),
        }
        rest = after;
    }
    out.push_str(rest);
    out
}

/// "1 input is {what}", "3 inputs are {what}".
fn inputs_that_are(errors: &[FieldError], what: &str) -> String {
    match errors.len() {
        1 => format!("1 input is {what}"),
        n => format!("{n} inputs are {what}"),
    }
}

/// Each error with its field placed under `prefix`.
fn within(prefix: &str, errors: Vec<FieldError>) -> Vec<FieldError> {
    errors
        .into_iter()
        .map(|e| FieldError::new(join_path(prefix, &e.field), e.message))
        .collect()
}

/// `prefix.field`, or `prefix[3]` style when `field` is an index, or `prefix` alone.
fn join_path(prefix: &str, field: &str) -> String {
    match (prefix.is_empty(), field.is_empty()) {
        (true, _) => field.to_string(),
        (false, true) => prefix.to_string(),
        (false, false) if field.starts_with('[') => format!("{prefix}{field}"),
        (false, false) => format!("{prefix}.{field}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nested_errors_are_placed_under_their_prefix() {
        let err = ApiError::invalid("xi", "bad")
            .within("swings[3]")
            .within("");
        assert_eq!(
            err,
            ApiError::InvalidInput {
                errors: vec![FieldError::new("swings[3].xi", "bad")]
            }
        );
        assert_eq!(join_path("swings", "[3]"), "swings[3]");
        assert_eq!(join_path("swing", ""), "swing");
    }

    #[test]
    fn every_error_renders_its_own_status_in_the_body() {
        let all = [
            ApiError::MalformedJson { detail: "x".into() },
            ApiError::UnsupportedMediaType {
                found: None,
                expected: JSON_BODY,
            },
            ApiError::PayloadTooLarge { limit_bytes: 1 },
            ApiError::invalid("a", "b"),
            ApiError::infeasible("a", "b"),
            ApiError::NotAcceptable {
                accept: "text/html".into(),
                available: vec!["application/json"],
            },
            ApiError::NotFound { path: "/x".into() },
            ApiError::Overloaded { retry_after_s: 1 },
            ApiError::Internal,
        ];
        for err in all {
            assert_eq!(err.problem().status, err.status().as_u16());
            assert!(err
                .problem()
                .type_uri
                .starts_with("urn:nearimpact:problem:"));
        }
    }
}
