//! `GET /readyz` and `GET /metrics`: for the orchestrator and the monitoring that run the
//! service.

use std::sync::atomic::Ordering;
use std::sync::Arc;

use axum::extract::State;
use axum::http::{header, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use serde::Serialize;
use utoipa::ToSchema;

use crate::respond::respond;
use crate::AppState;

/// Whether the service takes new requests, and how busy its heavy work is.
#[derive(Debug, Clone, Serialize, ToSchema)]
#[schema(example = json!({"status": "ready", "heavy_running": 1, "heavy_waiting": 0,
                          "heavy_running_places": 2, "heavy_queue_places": 4}))]
pub struct Readiness {
    /// `ready`, or `draining` from the first shutdown signal on.
    #[schema(example = "ready")]
    pub status: &'static str,
    /// Heavy computations (batches, sweeps, simulations, fits) computing now.
    pub heavy_running: usize,
    /// Heavy requests waiting for a turn now.
    pub heavy_waiting: usize,
    /// Heavy computations that may run at once (`--heavy-running`).
    pub heavy_running_places: usize,
    /// Heavy requests that may wait (`--heavy-queue`); past running + waiting, heavy
    /// requests get a 503.
    pub heavy_queue_places: usize,
}

/// Readiness: 200 while the service takes new requests, 503 from the first shutdown signal on.
///
/// During the drain delay that follows (`--drain-delay-s`) the service still accepts
/// connections and answers every request as usual, so that a load balancer has time to take
/// it out of rotation before its listener closes. A full admission gate does not make the
/// service unready: light requests are still answered, and heavy ones get a 503 of their own.
#[utoipa::path(
    get,
    path = "/readyz",
    operation_id = "readyz",
    tag = "service",
    responses(
        (status = 200, description = "The service takes new requests", body = Readiness),
        (status = 503, description = "The service is shutting down", body = Readiness),
    )
)]
pub(crate) async fn readyz(State(state): State<Arc<AppState>>) -> Response {
    let gate = &state.ops.gate;
    let draining = state.ops.draining.load(Ordering::Acquire);
    let readiness = Readiness {
        status: if draining { "draining" } else { "ready" },
        heavy_running: gate.running(),
        heavy_waiting: gate.waiting(),
        heavy_running_places: gate.running_places(),
        heavy_queue_places: gate.queue_places(),
    };
    let mut response = respond(&readiness);
    if draining {
        *response.status_mut() = StatusCode::SERVICE_UNAVAILABLE;
    }
    response
}

/// The service's metrics, in the Prometheus text format.
///
/// Requests by method, route template and status; a latency histogram by route; requests in
/// flight; heavy requests shed, running and waiting; fit cells evaluated.
#[utoipa::path(
    get,
    path = "/metrics",
    operation_id = "metrics",
    tag = "service",
    responses(
        (status = 200, description = "Prometheus text exposition format 0.0.4",
         content_type = "text/plain; version=0.0.4; charset=utf-8", body = String,
         example = json!("# HELP nearimpact_http_requests_in_flight Requests being answered now.\n# TYPE nearimpact_http_requests_in_flight gauge\nnearimpact_http_requests_in_flight 1\n")),
    )
)]
pub(crate) async fn metrics(State(state): State<Arc<AppState>>) -> Response {
    (
        [(
            header::CONTENT_TYPE,
            HeaderValue::from_static("text/plain; version=0.0.4; charset=utf-8"),
        )],
        state.ops.metrics.render(),
    )
        .into_response()
}
