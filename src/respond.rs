//! The one place where a handler's typed response value becomes HTTP.
//!
//! Handlers build the value (`ImpactState`, the batch results, a simulation, a fit) and return
//! it through [`respond`]; the choice of representation lives here and nowhere else, so that
//! answering in other media types than JSON is a change to this module.

use std::convert::Infallible;

use axum::body::Body;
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
    respond_json_pieces(json.map(|body| vec![body]))
}

/// [`respond_json`] for JSON written in pieces, sent one after the other as they are (with
/// their `Content-Length`), not joined first.
pub(crate) fn respond_json_pieces(json: Result<Vec<Vec<u8>>, serde_json::Error>) -> Response {
    match json {
        Ok(mut pieces) if pieces.len() <= 1 => json_response(pieces.pop().unwrap_or_default()),
        Ok(pieces) => {
            let length = pieces.iter().map(Vec::len).sum::<usize>();
            let pieces = pieces.into_iter().map(Ok::<_, Infallible>);
            let mut response = json_response(Body::from_stream(futures_util::stream::iter(pieces)));
            response
                .headers_mut()
                .insert(header::CONTENT_LENGTH, HeaderValue::from(length));
            response
        }
        Err(err) => {
            tracing::error!(error = %err, "could not serialise a response");
            ApiError::Internal.into_response()
        }
    }
}

fn json_response(body: impl IntoResponse) -> Response {
    let json = HeaderValue::from_static("application/json");
    ([(header::CONTENT_TYPE, json)], body).into_response()
}
