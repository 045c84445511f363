//! The one place where a handler's typed response value becomes HTTP.
//!
//! Handlers build the value (`ImpactState`, the batch results, a simulation, a fit) and return
//! it through [`respond`]; the choice of representation lives here and nowhere else, so that
//! answering in other media types than JSON is a change to this module.

use axum::http::{header, HeaderValue};
use axum::response::{IntoResponse, Response};
use serde::Serialize;

use crate::error::ApiError;

/// The response for `value`: today, its JSON serialisation as `application/json`.
pub(crate) fn respond<T: Serialize>(value: &T) -> Response {
    // An impact state is about 1 kB: start there rather than grow through eight reallocations.
    let mut body = Vec::with_capacity(1024);
    match serde_json::to_writer(&mut body, value) {
        Ok(()) => json_response(body),
        Err(err) => {
            // The response types hold numbers, strings and booleans only; this is a bug.
            tracing::error!(
                error = %err,
                "could not serialise a response"
            );
            ApiError::Internal.into_response()
        }
    }
}

/// `body`, a JSON document, as an `application/json` response.
pub(crate) fn json_response(body: Vec<u8>) -> Response {
    let mut response = body.into_response();
    response.headers_mut().insert(
        header::CONTENT_TYPE,
        HeaderValue::from_static("application/json"),
    );
    response
}
