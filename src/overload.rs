//! Admission of CPU-heavy work (a batch, sweep, simulation, fit, recorded swing): at most
//! `running` compute at once and `queue` more wait; a request finding every place taken gets a
//! 503 with `Retry-After` at once. A place is held until the computation ends and its answer
//! has been written, so that neither cores nor answer memory are promised twice. The gate
//! reaches `routes::run_blocking` and `routes::run_on_rayon` through a task-local set by
//! [`scope`]; no stock layer holds a place until the response's body has been written.

use std::cell::RefCell;
use std::pin::Pin;
use std::sync::Arc;
use std::task::{Context, Poll};

use axum::body::{Body, Bytes};
use axum::extract::{Request, State};
use axum::middleware::Next;
use axum::response::Response;
use prometheus_client::metrics::counter::Counter;
use tokio::sync::{OwnedSemaphorePermit, Semaphore};

use crate::error::ApiError;

/// Seconds a shed client is asked to wait before retrying (the `Retry-After` header).
pub const RETRY_AFTER_S: u64 = 1;

/// How many heavy computations may run at once by default: one per core the process may use.
pub fn default_heavy_running() -> usize {
    std::thread::available_parallelism().map_or(1, usize::from)
}

/// How many heavy computations may wait for a turn by default: two per running place, enough
/// to keep the cores busy without a backlog the request timeout would cut off anyway.
pub fn default_heavy_queue() -> usize {
    2 * default_heavy_running()
}

/// The gate: `running` places to compute and `queue` places to wait.
///
/// # Example
/// ```
/// # tokio::runtime::Runtime::new().unwrap().block_on(async {
/// use nearimpact::overload::Admission;
/// let gate = Admission::new(1, 0);
/// let first = gate.admit().await.expect("a free place");
/// assert!(gate.admit().await.is_err(), "no place left: shed");
/// drop(first);
/// assert!(gate.admit().await.is_ok());
/// assert_eq!(gate.shed_total(), 1);
/// # });
/// ```
#[derive(Debug)]
pub struct Admission {
    /// One permit per place, running or waiting; one per place to compute.
    places: Arc<Semaphore>,
    running: Arc<Semaphore>,
    running_places: usize,
    queue_places: usize,
    shed: Counter,
}

/// A place at the gate, held while the computation runs; dropping it lets the next one in.
#[derive(Debug)]
pub struct Permit {
    _running: OwnedSemaphorePermit,
    _place: OwnedSemaphorePermit,
}

impl Admission {
    /// A gate with `running` places to compute (at least 1) and `queue` places to wait.
    pub fn new(running: usize, queue: usize) -> Self {
        let running = running.max(1);
        let places = running.saturating_add(queue).min(Semaphore::MAX_PERMITS);
        Admission {
            places: Arc::new(Semaphore::new(places)),
            running: Arc::new(Semaphore::new(running)),
            running_places: running,
            queue_places: places - running,
            shed: Counter::default(),
        }
    }

    /// Takes a place and waits for a turn to compute.
    ///
    /// # Errors
    /// [`ApiError::Overloaded`] at once when every place, running and waiting, is taken.
    pub async fn admit(&self) -> Result<Permit, ApiError> {
        let Ok(place) = Arc::clone(&self.places).try_acquire_owned() else {
            self.shed.inc();
            return Err(ApiError::Overloaded {
                retry_after_s: RETRY_AFTER_S,
            });
        };
        // The semaphore is never closed, so waiting on it cannot fail.
        let running = Arc::clone(&self.running)
            .acquire_owned()
            .await
            .map_err(|_| ApiError::Internal)?;
        Ok(Permit {
            _running: running,
            _place: place,
        })
    }

    /// Heavy computations running now.
    pub fn running(&self) -> usize {
        self.running_places - self.running.available_permits()
    }

    /// Heavy requests waiting for a turn now.
    pub fn waiting(&self) -> usize {
        let admitted = self.running_places + self.queue_places - self.places.available_permits();
        admitted.saturating_sub(self.running())
    }

    /// The places to compute.
    pub fn running_places(&self) -> usize {
        self.running_places
    }

    /// The places to wait.
    pub fn queue_places(&self) -> usize {
        self.queue_places
    }

    /// Heavy requests answered with a 503 since the start.
    pub fn shed_total(&self) -> u64 {
        self.shed.get()
    }

    pub(crate) fn shed_counter(&self) -> &Counter {
        &self.shed
    }
}

/// The gate, and the places a request's computations finished with, kept until its response
/// has been sent (one task reads it at a time: no lock).
#[derive(Debug)]
struct Scope {
    gate: Arc<Admission>,
    held: RefCell<Vec<Permit>>,
}

tokio::task_local! {
    static SCOPE: Scope;
}

/// The middleware: the request's handling with the gate in reach, and a response body that
/// keeps the places its computations held until it has been sent.
pub(crate) async fn scope(
    State(gate): State<Arc<Admission>>,
    req: Request,
    next: Next,
) -> Response {
    let scope = Scope {
        gate,
        held: RefCell::new(Vec::new()),
    };
    let mut handling = std::pin::pin!(SCOPE.scope(scope, next.run(req)));
    let response = handling.as_mut().await;
    let held = handling
        .as_mut()
        .take_value()
        .map(|scope| scope.held.into_inner())
        .unwrap_or_default();
    release_after_body(response, held)
}

/// A place at the gate of the request being handled; `None` outside the middleware.
///
/// # Errors
/// [`ApiError::Overloaded`] when the gate is full.
pub(crate) async fn admit() -> Result<Option<Permit>, ApiError> {
    let Ok(gate) = SCOPE.try_with(|scope| Arc::clone(&scope.gate)) else {
        return Ok(None);
    };
    gate.admit().await.map(Some)
}

/// Keeps `permit` until the response of the request being handled has been sent (a fit's
/// error surface is tens of MB: they would pile up behind slow clients); outside the
/// middleware the place is given back at once.
pub(crate) fn hold_until_sent(permit: Permit) {
    let _ = SCOPE.try_with(|scope| {
        scope.held.borrow_mut().push(permit);
    });
}

/// The most of an answer handed to the connection at a time, bytes: a held place is given
/// back once all but the last piece has been written.
const PIECE_BYTES: usize = 64 * 1024;

/// `response` with `held` kept until its body has been written or dropped.
fn release_after_body(response: Response, held: Vec<Permit>) -> Response {
    if held.is_empty() {
        return response;
    }
    response.map(|inner| {
        Body::new(HoldingBody {
            inner,
            rest: Bytes::new(),
            _held: held,
        })
    })
}

/// A response body that keeps the places of the computations that made it, handing its data
/// on in pieces (a whole answer would be queued, and the body dropped, at once).
struct HoldingBody {
    inner: Body,
    rest: Bytes,
    _held: Vec<Permit>,
}

impl http_body::Body for HoldingBody {
    type Data = Bytes;
    type Error = axum::Error;

    fn poll_frame(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
    ) -> Poll<Option<Result<http_body::Frame<Bytes>, axum::Error>>> {
        if self.rest.is_empty() {
            match Pin::new(&mut self.inner).poll_frame(cx) {
                Poll::Ready(Some(Ok(frame))) => match frame.into_data() {
                    Ok(data) => self.rest = data,
                    Err(other) => return Poll::Ready(Some(Ok(other))),
                },
                other => return other,
            }
        }
        let len = self.rest.len().min(PIECE_BYTES);
        let piece = self.rest.split_to(len);
        Poll::Ready(Some(Ok(http_body::Frame::data(piece))))
    }

    fn is_end_stream(&self) -> bool {
        self.rest.is_empty() && self.inner.is_end_stream()
    }

    fn size_hint(&self) -> http_body::SizeHint {
        let inner = self.inner.size_hint();
        let rest = self.rest.len() as u64;
        let mut hint = http_body::SizeHint::new();
        hint.set_lower(inner.lower() + rest);
        if let Some(upper) = inner.upper() {
            hint.set_upper(upper + rest);
        }
        hint
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[tokio::test]
    async fn waiting_requests_take_their_turn_and_the_rest_are_shed() {
        let gate = Arc::new(Admission::new(1, 2));
        let running = gate.admit().await.unwrap();
        // Two requests wait for the running one...
        let waiting: Vec<_> = (0..2)
            .map(|_| {
                let gate = Arc::clone(&gate);
                tokio::spawn(async move { gate.admit().await.map(drop) })
            })
            .collect();
        while gate.waiting() < 2 {
            tokio::task::yield_now().await;
        }
        assert_eq!((gate.running(), gate.waiting()), (1, 2));
        // ...and a fourth finds no place.
        let shed = gate.admit().await.unwrap_err();
        assert_eq!(shed.status(), 503);
        assert_eq!(gate.shed_total(), 1);
        drop(running);
        for w in waiting {
            assert!(w.await.unwrap().is_ok());
        }
        assert_eq!((gate.running(), gate.waiting()), (0, 0));
    }

    #[tokio::test]
    async fn a_cancelled_waiting_request_gives_its_place_back() {
        let gate = Arc::new(Admission::new(1, 1));
        let running = gate.admit().await.unwrap();
        let waiter = {
            let gate = Arc::clone(&gate);
            tokio::spawn(async move { gate.admit().await.map(drop) })
        };
        while gate.waiting() < 1 {
            tokio::task::yield_now().await;
        }
        waiter.abort();
        let _ = waiter.await;
        assert_eq!(gate.waiting(), 0);
        // Its place is free again: one more may wait.
        let again = {
            let gate = Arc::clone(&gate);
            tokio::spawn(async move { gate.admit().await.map(drop) })
        };
        while gate.waiting() < 1 {
            tokio::task::yield_now().await;
        }
        assert_eq!(gate.shed_total(), 0);
        drop(running);
        assert!(again.await.unwrap().is_ok());
    }

    #[tokio::test]
    async fn without_a_gate_in_scope_work_is_admitted_and_within_one_its_place_is_held() {
        use axum::body::Body;
        use http_body_util::BodyExt;
        use tower::ServiceExt;
        assert!(admit().await.unwrap().is_none());
        let gate = Arc::new(Admission::new(1, 0));
        async fn heavy() -> String {
            let permit = admit().await.unwrap().expect("a gate in scope");
            hold_until_sent(permit);
            "x".repeat(3 * PIECE_BYTES)
        }
        let app = axum::Router::new()
            .route("/", axum::routing::get(heavy))
            .layer(axum::middleware::from_fn_with_state(
                Arc::clone(&gate),
                scope,
            ));
        let request = axum::http::Request::new(Body::empty());
        let response = app.oneshot(request).await.unwrap();
        // The handler is done, but its place is held until its answer has been sent.
        assert_eq!(gate.running(), 1);
        let body = response.into_body().collect().await.unwrap().to_bytes();
        assert_eq!(body.len(), 3 * PIECE_BYTES);
        assert_eq!(gate.running(), 0);
    }
}
