//! Problem details for the answers the handlers did not write.
//!
//! axum's method router answers a wrong method with a bare 405 and its `Allow`, Swagger UI's
//! router a missing asset with a bare 404, tower-http's timeout with an empty 503; no stock
//! layer turns such answers into the service's RFC 9457 documents, so [`as_problems`] does,
//! from the status and what it kept of the request. [`panicked`] is the handler
//! `CatchPanicLayer` calls: it logs the panic (within the request's span, so with its id) and
//! answers 500 without its details.

use std::any::Any;
use std::time::Duration;

use axum::extract::{Request, State};
use axum::http::{header, StatusCode};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};

use crate::error::ApiError;
use crate::Config;

/// What the problem documents of bare errors say about the limits.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Limits {
    request_timeout: Duration,
    body_limit_bytes: usize,
}

impl Limits {
    pub(crate) fn new(config: &Config) -> Self {
        Limits {
            request_timeout: config.request_timeout,
            body_limit_bytes: config.body_limit_bytes,
        }
    }
}

/// The middleware: an error answered with no body or a plain-text one gets the problem
/// document of its status; a problem document, or an answer of its own such as `/readyz`'s
/// 503, is left as it is.
pub(crate) async fn as_problems(
    State(limits): State<Limits>,
    req: Request,
    next: Next,
) -> Response {
    let method = req.method().clone();
    let uri = req.uri().clone();
    let response = next.run(req).await;
    let status = response.status();
    let has_own_body = response
        .headers()
        .get(header::CONTENT_TYPE)
        .is_some_and(|v| !v.as_bytes().starts_with(b"text/plain"));
    if !(status.is_client_error() || status.is_server_error()) || has_own_body {
        return response;
    }
    let path = uri.path().to_string();
    let err = match status {
        StatusCode::NOT_FOUND => ApiError::NotFound { path },
        StatusCode::METHOD_NOT_ALLOWED => ApiError::MethodNotAllowed {
            method: method.to_string(),
            path,
            allowed: response
                .headers()
                .get(header::ALLOW)
                .and_then(|v| v.to_str().ok())
                .map(str::to_string),
        },
        StatusCode::PAYLOAD_TOO_LARGE => ApiError::PayloadTooLarge {
            limit_bytes: limits.body_limit_bytes,
        },
        StatusCode::UNSUPPORTED_MEDIA_TYPE => ApiError::UnsupportedMediaType {
            found: None,
            expected: crate::error::JSON_BODY,
        },
        StatusCode::REQUEST_TIMEOUT | StatusCode::SERVICE_UNAVAILABLE => ApiError::Timeout {
            after: limits.request_timeout,
        },
        StatusCode::INTERNAL_SERVER_ERROR => ApiError::Internal,
        _ => return response,
    };
    err.into_response()
}

/// The answer to a request whose handling panicked. There should be none: this logs the
/// panic, which is a bug, and answers 500 without sending its details to the client.
pub(crate) fn panicked(panic: Box<dyn Any + Send + 'static>) -> Response {
    let message = panic
        .downcast_ref::<String>()
        .map(String::as_str)
        .or_else(|| panic.downcast_ref::<&str>().copied())
        .unwrap_or("(no message)");
    tracing::error!(panic = message, "a request handler panicked");
    ApiError::Internal.into_response()
}
