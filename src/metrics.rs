//! What the service has done, in the Prometheus text format (`GET /metrics`), by
//! prometheus-client. tower-http has no metrics layer, and the `route` label must be the
//! template the path matched (`unmatched` for none, so that clients cannot make up labels),
//! which only the router knows: [`track`], outside every other layer, gives the request a slot
//! that [`tag_route`] fills from inside the router, and reads it with the final status.

use std::sync::{Arc, OnceLock};
use std::time::Instant;

use axum::extract::{Extension, MatchedPath, Request, State};
use axum::http::Method;
use axum::middleware::Next;
use axum::response::Response;
use prometheus_client::encoding::EncodeLabelSet;
use prometheus_client::metrics::counter::Counter;
use prometheus_client::metrics::family::Family;
use prometheus_client::metrics::gauge::Gauge;
use prometheus_client::metrics::histogram::Histogram;
use prometheus_client::registry::Registry;

use crate::overload::Admission;

/// The `Content-Type` of `GET /metrics`: the Prometheus text format, version 0.0.4.
pub use prometheus_client::encoding::prometheus_text::CONTENT_TYPE;

/// Upper bounds of the latency histogram's buckets, s.
const LATENCY_BUCKETS_S: [f64; 15] = [
    0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 2.5, 5.0, 10.0, 30.0,
];

const UNMATCHED: &str = "unmatched";

#[derive(Debug, Clone, Hash, PartialEq, Eq, EncodeLabelSet)]
struct RequestLabels {
    method: &'static str,
    route: String,
    status: u16,
}

#[derive(Debug, Clone, Hash, PartialEq, Eq, EncodeLabelSet)]
struct RouteLabel {
    route: String,
}

#[derive(Debug, Clone, Hash, PartialEq, Eq, EncodeLabelSet)]
struct KindLabel {
    kind: &'static str,
}

type LatencyFamily = Family<RouteLabel, Histogram, fn() -> Histogram>;

/// The service's counters, gauges and histograms, and the gate they report on.
///
/// # Example
/// ```
/// use std::sync::Arc;
/// let gate = Arc::new(nearimpact::overload::Admission::new(2, 4));
/// let metrics = nearimpact::metrics::Metrics::new(gate);
/// metrics.count_fit_cells(32_724);
/// let text = metrics.render();
/// assert!(text.contains("nearimpact_fit_cells_evaluated_total 32724\n"));
/// assert!(text.contains("nearimpact_heavy_places{kind=\"queue\"} 4\n"));
/// ```
#[derive(Debug)]
pub struct Metrics {
    registry: Registry,
    requests: Family<RequestLabels, Counter>,
    latency: LatencyFamily,
    in_flight: Gauge,
    fit_cells: Counter,
    gate: Arc<Admission>,
    heavy_running: Gauge,
    heavy_waiting: Gauge,
}

impl Metrics {
    /// The registry of every series, reporting on `gate`.
    pub fn new(gate: Arc<Admission>) -> Self {
        let requests = Family::default();
        let latency: LatencyFamily =
            Family::new_with_constructor(|| Histogram::new(LATENCY_BUCKETS_S));
        let (in_flight, heavy_running, heavy_waiting) =
            (Gauge::default(), Gauge::default(), Gauge::default());
        let fit_cells = Counter::default();
        let places = Family::<KindLabel, Gauge>::default();
        for (kind, n) in [
            ("running", gate.running_places()),
            ("queue", gate.queue_places()),
        ] {
            places
                .get_or_create(&KindLabel { kind })
                .set(i64::try_from(n).unwrap_or(i64::MAX));
        }
        let mut registry = Registry::default();
        registry.register(
            "nearimpact_http_requests",
            "Requests answered, by method, route template and status",
            requests.clone(),
        );
        registry.register(
            "nearimpact_http_request_duration_seconds",
            "Time to answer a request (until its head is ready), by route template, s",
            latency.clone(),
        );
        registry.register(
            "nearimpact_http_requests_in_flight",
            "Requests being answered now",
            in_flight.clone(),
        );
        registry.register(
            "nearimpact_requests_shed",
            "Heavy requests answered 503 at once because the admission gate was full",
            gate.shed_counter().clone(),
        );
        registry.register(
            "nearimpact_heavy_running",
            "Heavy computations (batches, sweeps, simulations, fits, recorded swings) computing now",
            heavy_running.clone(),
        );
        registry.register(
            "nearimpact_heavy_waiting",
            "Heavy requests waiting for a turn now",
            heavy_waiting.clone(),
        );
        registry.register(
            "nearimpact_fit_cells_evaluated",
            "Grid cells evaluated by POST /fit",
            fit_cells.clone(),
        );
        registry.register(
            "nearimpact_heavy_places",
            "The admission gate's size: places to compute and places to wait",
            places,
        );
        Metrics {
            registry,
            requests,
            latency,
            in_flight,
            fit_cells,
            gate,
            heavy_running,
            heavy_waiting,
        }
    }

    /// Adds `cells` to the fit cells evaluated.
    pub fn count_fit_cells(&self, cells: usize) {
        self.fit_cells
            .inc_by(u64::try_from(cells).unwrap_or(u64::MAX));
    }

    /// Every series in the Prometheus text format, with the gate's state read now.
    pub fn render(&self) -> String {
        let now = |n: usize| i64::try_from(n).unwrap_or(i64::MAX);
        self.heavy_running.set(now(self.gate.running()));
        self.heavy_waiting.set(now(self.gate.waiting()));
        let mut out = String::with_capacity(4096);
        // Writing into a `String` cannot fail.
        let _ = prometheus_client::encoding::prometheus_text::encode(&mut out, &self.registry);
        out
    }
}

/// Where [`tag_route`] leaves the template of the route a request matched.
type RouteSlot = Arc<OnceLock<MatchedPath>>;

/// Leaves the request's route template in its slot, for [`track`] (matched routes only).
pub(crate) async fn tag_route(
    route: MatchedPath,
    slot: Option<Extension<RouteSlot>>,
    req: Request,
    next: Next,
) -> Response {
    if let Some(Extension(slot)) = slot {
        let _ = slot.set(route);
    }
    next.run(req).await
}

/// Counts the request: in flight while it is answered, then by method, route and status,
/// and its time to answer (until the response's head).
pub(crate) async fn track(
    State(metrics): State<Arc<Metrics>>,
    mut req: Request,
    next: Next,
) -> Response {
    let started = Instant::now();
    let method = method_label(req.method());
    let slot = RouteSlot::default();
    req.extensions_mut().insert(Arc::clone(&slot));
    metrics.in_flight.inc();
    // Dropped when the request is answered or abandoned (the client went away).
    let _in_flight = InFlight(&metrics.in_flight);
    let response = next.run(req).await;
    let route = slot
        .get()
        .map_or(UNMATCHED, MatchedPath::as_str)
        .to_string();
    metrics
        .latency
        .get_or_create(&RouteLabel {
            route: route.clone(),
        })
        .observe(started.elapsed().as_secs_f64());
    let status = response.status().as_u16();
    metrics
        .requests
        .get_or_create(&RequestLabels {
            method,
            route,
            status,
        })
        .inc();
    response
}

struct InFlight<'a>(&'a Gauge);

impl Drop for InFlight<'_> {
    fn drop(&mut self) {
        self.0.dec();
    }
}

/// The method as a label: a standard method, or `other`.
fn method_label(method: &Method) -> &'static str {
    const KNOWN: [&str; 9] = [
        "GET", "POST", "HEAD", "PUT", "DELETE", "PATCH", "OPTIONS", "TRACE", "CONNECT",
    ];
    KNOWN
        .into_iter()
        .find(|known| *known == method.as_str())
        .unwrap_or("other")
}
