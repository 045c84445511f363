//! Problem details for the answers no handler wrote (axum's 405, Swagger UI's 404,
//! tower-http's empty 503), and [`panicked`], `CatchPanicLayer`'s handler: logged, a bare 500.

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

/// The middleware: an error with no body or a plain-text one gets the problem document of its
/// status; any other body (a problem, `/readyz`'s 503) is left.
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

/// The answer to a request whose handling panicked (a bug): logged, 500 without details.
pub(crate) fn panicked(panic: Box<dyn Any + Send + 'static>) -> Response {
    let message = panic
        .downcast_ref::<String>()
        .map(String::as_str)
        .or_else(|| panic.downcast_ref::<&str>().copied())
        .unwrap_or("(no message)");
    tracing::error!(panic = message, "a request handler panicked");
    ApiError::Internal.into_response()
}
