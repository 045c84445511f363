//! The service's front: the one layer every request and its answer go through.
//!
//! One hand-written service rather than a stack of tower layers, each of which would cost its
//! own allocations, clones and dynamic calls on every request. In order, it
//!
//! * gives the request its id: the client's `X-Request-Id` if it is a sensible one, else a
//!   new one; the id goes into the response, its log line and any line logged on its behalf;
//! * runs the request's handling in its [`Scope`], where heavy work finds the admission gate
//!   and leaves the places to hold until the answer has been sent;
//! * sends it through gzip compression only if the client says it accepts an encoding;
//! * catches a panic of the handling (a bug, logged with the request id, answered 500 without
//!   its details);
//! * cuts the handling off after the request timeout (503 `timeout`), arming a timer only for
//!   a request that is not answered on its first poll: an impact state is computed at once;
//! * gives errors answered outside the handlers (axum's 405 with its `Allow`, a 404 inside
//!   `/docs`) the same problem details as the handlers' own;
//! * counts the request in the metrics under its route template and writes its one log line.

use std::convert::Infallible;
use std::future::Future;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::pin::Pin;
use std::sync::atomic::Ordering;
use std::sync::Arc;
use std::task::{Context, Poll};
use std::time::{Duration, Instant};

use axum::body::Body;
use axum::extract::Request;
use axum::http::{header, HeaderValue, Method, StatusCode, Uri};
use axum::response::{IntoResponse, Response};
use axum::routing::future::RouteFuture;
use axum::Router;
use pin_project_lite::pin_project;
use tokio::task::futures::TaskLocalFuture;
use tokio::time::Sleep;
use tower::Service;
use tower_http::compression::{self, Compression, DefaultPredicate};

use crate::error::ApiError;
use crate::metrics::{method_label, request_id, REQUEST_ID};
use crate::overload::{self, release_after_body, Scope};
use crate::{Config, Ops};

/// The label of requests whose path no route template matches.
const UNMATCHED: &str = "unmatched";

/// The front around a router: see the module's documentation.
#[derive(Clone)]
pub(crate) struct Front {
    shared: Arc<Shared>,
}

/// What every request's front shares.
struct Shared {
    router: Router,
    gzip: Compression<Router>,
    ops: Arc<Ops>,
    routes: RouteTemplates,
    request_timeout: Duration,
    body_limit_bytes: usize,
}

impl Front {
    /// The front of `router`, whose routes are `templates` (for the metrics' labels).
    pub(crate) fn new(
        router: Router,
        templates: RouteTemplates,
        config: &Config,
        ops: Arc<Ops>,
    ) -> Self {
        Front {
            shared: Arc::new(Shared {
                gzip: Compression::new(router.clone()),
                router,
                ops,
                routes: templates,
                request_timeout: config.request_timeout,
                body_limit_bytes: config.body_limit_bytes,
            }),
        }
    }
}

impl Service<Request> for Front {
    type Response = Response;
    type Error = Infallible;
    type Future = Answer;

    fn poll_ready(&mut self, _cx: &mut Context<'_>) -> Poll<Result<(), Infallible>> {
        // A router is always ready.
        Poll::Ready(Ok(()))
    }

    fn call(&mut self, req: Request) -> Answer {
        let started = Instant::now();
        let shared = Arc::clone(&self.shared);
        let id = request_id(&req);
        let route = shared.routes.find(req.uri().path());
        let method = req.method().clone();
        let uri = req.uri().clone();
        let gzip = req.headers().contains_key(header::ACCEPT_ENCODING);
        shared.ops.metrics.in_flight.fetch_add(1, Ordering::Relaxed);
        // The id goes with the scope, where log lines written on the request's behalf find
        // it, and comes back with it for the response.
        let scope = Scope::new(id, Arc::clone(&shared.ops.gate));
        // `Router::poll_ready` is always ready, so the router is called without it. Calling
        // sets the handling up; a panic there is caught as one in the handling would be.
        let handling = catch_unwind(AssertUnwindSafe(|| {
            if gzip {
                Handling::Gzip {
                    future: shared.gzip.clone().call(req),
                }
            } else {
                Handling::Plain {
                    future: shared.router.clone().call(req),
                }
            }
        }))
        .unwrap_or_else(|panic| Handling::Panicked {
            message: Some(panic_message(&*panic)),
        });
        Answer {
            handling: overload::within(scope, handling),
            timer: None,
            request: Some(Observed {
                shared,
                started,
                method,
                uri,
                route,
            }),
        }
    }
}

pin_project! {
    /// A request's handling, with or without compression.
    #[project = HandlingProj]
    enum Handling {
        Plain { #[pin] future: RouteFuture<Infallible> },
        Gzip { #[pin] future: compression::ResponseFuture<RouteFuture<Infallible>, DefaultPredicate> },
        // Calling the router panicked; the message is taken when the answer is polled.
        Panicked { message: Option<String> },
    }
}

/// How a request's handling ended.
enum Handled {
    Answered(Response),
    Panicked(String),
    TimedOut(Duration),
}

impl Future for Handling {
    type Output = Handled;

    fn poll(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<Handled> {
        match self.project() {
            HandlingProj::Plain { future } => future
                .poll(cx)
                .map(|answered| Handled::Answered(answered.unwrap_or_else(|never| match never {}))),
            HandlingProj::Gzip { future } => future.poll(cx).map(|answered| {
                let response = answered.unwrap_or_else(|never| match never {});
                Handled::Answered(response.map(Body::new))
            }),
            HandlingProj::Panicked { message } => {
                Poll::Ready(Handled::Panicked(message.take().unwrap_or_default()))
            }
        }
    }
}

/// What the front keeps of a request until it is answered.
struct Observed {
    shared: Arc<Shared>,
    started: Instant,
    method: Method,
    uri: Uri,
    /// The index of its route template, if one matched.
    route: Option<usize>,
}

impl Drop for Observed {
    /// Answered or abandoned (the client went away), the request is no longer in flight.
    fn drop(&mut self) {
        self.shared
            .ops
            .metrics
            .in_flight
            .fetch_sub(1, Ordering::Relaxed);
    }
}

impl Observed {
    /// The answer as sent: with problem details for a bare error, counted, logged, and with
    /// the request id.
    fn finish(self, response: Response, id: HeaderValue) -> Response {
        let mut response = problem_for_bare_error(response, &self.method, &self.uri, &self.shared);
        let latency = self.started.elapsed();
        let status = response.status().as_u16();
        let route = self.shared.routes.label(self.route);
        self.shared
            .ops
            .metrics
            .record(method_label(&self.method), route, status, latency);
        let latency_us = u64::try_from(latency.as_micros()).unwrap_or(u64::MAX);
        tracing::info!(
            id = id_text(&id),
            method = self.method.as_str(),
            path = self.uri.path(),
            status,
            latency_us,
            "answered"
        );
        response.headers_mut().insert(REQUEST_ID, id);
        response
    }
}

/// A request id as text: it is visible ASCII (checked or made), so this cannot fail.
fn id_text(id: &HeaderValue) -> &str {
    id.to_str().unwrap_or_default()
}

pin_project! {
    /// The front's future: the handling in its scope, the timer once armed, and the request
    /// until it is answered.
    pub(crate) struct Answer {
        #[pin]
        handling: TaskLocalFuture<Scope, Handling>,
        timer: Option<Pin<Box<Sleep>>>,
        request: Option<Observed>,
    }
}

impl Future for Answer {
    type Output = Result<Response, Infallible>;

    fn poll(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<Self::Output> {
        let mut this = self.project();
        let Some(request) = this.request.as_ref() else {
            // Polled again after it was answered: a caller's bug, answered as one.
            return Poll::Ready(Ok(ApiError::Internal.into_response()));
        };
        let polled = catch_unwind(AssertUnwindSafe(|| this.handling.as_mut().poll(cx)));
        let outcome = match polled {
            Ok(Poll::Ready(handled)) => handled,
            Err(panic) => Handled::Panicked(panic_message(&*panic)),
            Ok(Poll::Pending) => {
                let after = request.shared.request_timeout;
                let timer = this.timer.get_or_insert_with(|| {
                    let left = after.saturating_sub(request.started.elapsed());
                    Box::pin(tokio::time::sleep(left))
                });
                if timer.as_mut().poll(cx).is_pending() {
                    return Poll::Pending;
                }
                Handled::TimedOut(after)
            }
        };
        // The scope is only ever taken here, once.
        let (id, held) = this.handling.as_mut().take_value().map_or_else(
            || (HeaderValue::from_static("-"), Vec::new()),
            Scope::into_parts,
        );
        let response = match outcome {
            Handled::Answered(response) => release_after_body(response, held),
            Handled::Panicked(message) => panicked(id_text(&id), &message),
            Handled::TimedOut(after) => ApiError::Timeout { after }.into_response(),
        };
        match this.request.take() {
            Some(request) => Poll::Ready(Ok(request.finish(response, id))),
            None => Poll::Ready(Ok(response)),
        }
    }
}

/// The answer to a request whose handling panicked. There should be none: this logs the
/// panic, which is a bug, and answers 500 without sending its details to the client.
fn panicked(id: &str, message: &str) -> Response {
    tracing::error!(id, panic = message, "a request handler panicked");
    ApiError::Internal.into_response()
}

fn panic_message(panic: &(dyn std::any::Any + Send)) -> String {
    panic
        .downcast_ref::<String>()
        .cloned()
        .or_else(|| panic.downcast_ref::<&str>().map(|s| (*s).to_string()))
        .unwrap_or_else(|| "(no message)".to_string())
}

/// Errors answered by axum or by middleware (405 from the method router, a 404 inside
/// `/docs`) come with an empty or plain-text body; this gives them the same problem details
/// as the handlers' errors.
fn problem_for_bare_error(
    response: Response,
    method: &Method,
    uri: &Uri,
    shared: &Shared,
) -> Response {
    let status = response.status();
    if !(status.is_client_error() || status.is_server_error()) {
        return response;
    }
    // A bare error has no body or a plain-text one; a problem document, or an answer of
    // its own such as `/readyz`'s 503, is left as it is.
    let has_own_body = response
        .headers()
        .get(header::CONTENT_TYPE)
        .is_some_and(|v| !v.as_bytes().starts_with(b"text/plain"));
    if has_own_body {
        return response;
    }
    let err = match status {
        StatusCode::NOT_FOUND => ApiError::NotFound {
            path: uri.path().to_string(),
        },
        StatusCode::METHOD_NOT_ALLOWED => ApiError::MethodNotAllowed {
            method: method.to_string(),
            path: uri.path().to_string(),
            allowed: response
                .headers()
                .get(header::ALLOW)
                .and_then(|v| v.to_str().ok())
                .map(str::to_string),
        },
        StatusCode::PAYLOAD_TOO_LARGE => ApiError::PayloadTooLarge {
            limit_bytes: shared.body_limit_bytes,
        },
        StatusCode::UNSUPPORTED_MEDIA_TYPE => ApiError::UnsupportedMediaType {
            found: None,
            expected: crate::error::JSON_BODY,
        },
        StatusCode::REQUEST_TIMEOUT | StatusCode::SERVICE_UNAVAILABLE => ApiError::Timeout {
            after: shared.request_timeout,
        },
        StatusCode::INTERNAL_SERVER_ERROR => ApiError::Internal,
        _ => return response,
    };
    err.into_response()
}

/// The route templates of a router (`/couples`, `/docs/{*rest}`), for the metrics' `route`
/// label: a request counts under the template its path matches, whether or not the route
/// takes its method, and under [`UNMATCHED`] when none does, so that clients cannot make up
/// labels.
#[derive(Debug, Clone, Default)]
pub(crate) struct RouteTemplates {
    templates: Vec<Box<str>>,
}

impl RouteTemplates {
    /// The templates, as axum writes them: `{name}` for a segment, `{*name}` for the rest.
    pub(crate) fn new<I: IntoIterator<Item = S>, S: Into<Box<str>>>(templates: I) -> Self {
        let mut templates: Vec<Box<str>> = templates.into_iter().map(Into::into).collect();
        // A literal template wins over one with parameters, as in axum's router.
        templates.sort_by_key(|t| t.contains('{'));
        RouteTemplates { templates }
    }

    /// The index of the template `path` matches.
    fn find(&self, path: &str) -> Option<usize> {
        self.templates
            .iter()
            .position(|t| **t == *path || (t.contains('{') && matches(t, path)))
    }

    /// The label of the template found by [`RouteTemplates::find`].
    fn label(&self, found: Option<usize>) -> &str {
        found
            .and_then(|i| self.templates.get(i))
            .map_or(UNMATCHED, |t| t)
    }
}

/// Whether `path` matches the route `template`.
fn matches(template: &str, path: &str) -> bool {
    let mut wanted = template.split('/');
    let mut given = path.split('/');
    loop {
        match (wanted.next(), given.next()) {
            (None, None) => return true,
            // A catch-all takes the rest of the path, which must not be empty.
            (Some(w), Some(g)) if w.starts_with("{*") => {
                return !g.is_empty() || given.next().is_some()
            }
            (Some(w), Some(g)) if w.starts_with('{') => {
                if g.is_empty() {
                    return false;
                }
            }
            (Some(w), Some(g)) if w == g => {}
            _ => return false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_count_under_the_template_they_match() {
        let routes = RouteTemplates::new([
            "/docs/{*rest}",
            "/couples",
            "/couples/sweep",
            "/docs",
            "/docs/",
            "/shots/{id}",
        ]);
        let label = |path| routes.label(routes.find(path));
        assert_eq!(label("/couples"), "/couples");
        assert_eq!(label("/couples/sweep"), "/couples/sweep");
        assert_eq!(label("/couples/"), UNMATCHED);
        assert_eq!(label("/couples/sweep/x"), UNMATCHED);
        assert_eq!(label("/docs"), "/docs");
        assert_eq!(label("/docs/"), "/docs/");
        assert_eq!(label("/docs/index.css"), "/docs/{*rest}");
        assert_eq!(label("/docs/a/b"), "/docs/{*rest}");
        assert_eq!(label("/shots/17"), "/shots/{id}");
        assert_eq!(label("/shots/"), UNMATCHED);
        assert_eq!(label("/shots/17/x"), UNMATCHED);
        assert_eq!(label("/"), UNMATCHED);
        assert_eq!(label(""), UNMATCHED);
    }
}
