//! The one place where a handler's typed response value becomes HTTP.
//!
//! Handlers build the value (`ImpactState`, the batch results, a simulation, a fit) and return
//! it through [`respond`]; the choice of representation lives here and nowhere else, so that
//! answering in other media types than JSON is a change to this module.

use axum::http::{header, HeaderValue};
use axum::response::{IntoResponse, Response};
use serde::Serialize;

use crate::error::ApiError;

/// The response for `value`: its JSON serialisation as `application/json`. Unlike
/// `axum::Json`'s, a failure is logged (it is a bug: the response types hold numbers, strings
/// and booleans only) and answered with the service's problem document.
pub(crate) fn respond<T: Serialize>(value: &T) -> Response {
    respond_json(serde_json::to_vec(value))
}

/// The response for JSON a handler serialised itself (or the problem document of the failure,
/// logged, as [`respond`]'s).
pub(crate) fn respond_json(json: Result<Vec<u8>, serde_json::Error>) -> Response {
    match json {
        Ok(body) => {
            let json = HeaderValue::from_static("application/json");
            ([(header::CONTENT_TYPE, json)], body).into_response()
        }
        Err(err) => {
            tracing::error!(error = %err, "could not serialise a response");
            ApiError::Internal.into_response()
        }
    }
}
