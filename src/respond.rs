//! Where a handler's typed response value becomes JSON over HTTP.

use std::convert::Infallible;

use axum::body::Body;
use axum::http::{header, HeaderValue};
use axum::response::{IntoResponse, Response};
use serde::Serialize;

use crate::error::ApiError;

/// `value` as `application/json`; unlike `axum::Json`, a failure (a bug) is logged and
/// answered with the service's problem document.
pub(crate) fn respond<T: Serialize>(value: &T) -> Response {
    let mut body = Vec::with_capacity(RESPONSE_BYTES);
    respond_json(serde_json::to_writer(&mut body, value).map(|()| body))
}

/// The room a JSON answer is written into at first: a simulation's 37 KB at once. A buffer
/// grown from serde_json's 128 bytes is copied at each doubling (callgrind: the copies were
/// 8 % of a `POST /simulate`'s instructions, BENCHMARKS.md).
const RESPONSE_BYTES: usize = 64 * 1024;

/// As [`respond`], for JSON a handler serialised itself.
pub(crate) fn respond_json(json: Result<Vec<u8>, serde_json::Error>) -> Response {
    respond_json_pieces(json.map(|body| vec![body]))
}

/// [`respond_json`] for JSON written in pieces, sent as they are (not joined first).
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
