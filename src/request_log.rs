//! The request id (a client's kept only if sensible), the request's span and its log line,
//! for tower-http's `SetRequestIdLayer` and `TraceLayer`.

use std::time::Duration;

use axum::extract::Request;
use axum::http::{HeaderName, Response};
use tower_http::request_id::RequestId;
use tracing::Span;

/// The header that carries a request's id, in the request and in its response.
pub const REQUEST_ID: HeaderName = HeaderName::from_static("x-request-id");

/// Longest request id taken from a client, bytes; a longer one is replaced.
pub const MAX_REQUEST_ID_BYTES: usize = 128;

/// `req` without its `x-request-id` unless that is 1 to [`MAX_REQUEST_ID_BYTES`] bytes of
/// visible ASCII.
pub(crate) fn drop_unusable_request_id(mut req: Request) -> Request {
    let usable = req.headers().get(&REQUEST_ID).is_none_or(|id| {
        let bytes = id.as_bytes();
        (1..=MAX_REQUEST_ID_BYTES).contains(&bytes.len()) && bytes.iter().all(u8::is_ascii_graphic)
    });
    if !usable {
        req.headers_mut().remove(&REQUEST_ID);
    }
    req
}

/// The request's span: its id, method and path, as `Display` (none can hold a character to
/// escape, and `Debug`'s escaping costs more than the rest of the line).
pub(crate) fn span_for(req: &Request) -> Span {
    let id = req
        .extensions()
        .get::<RequestId>()
        .and_then(|id| id.header_value().to_str().ok())
        .unwrap_or("-");
    tracing::info_span!(
        "request",
        id = %id,
        method = %req.method(),
        path = %req.uri().path()
    )
}

/// The request's log line, within its span: the status and the time to answer.
pub(crate) fn log_answer<B>(response: &Response<B>, latency: Duration, _span: &Span) {
    let latency_us = u64::try_from(latency.as_micros()).unwrap_or(u64::MAX);
    tracing::info!(status = response.status().as_u16(), latency_us, "answered");
}
