//! # nearimpact
//!
//! An HTTP service for the forces and torques on a golf club near impact, from R. D. Grober's
//! double-pendulum model ("Forces and Torques Near to Impact in the Golf Swing", 2020), backed
//! by the `nearimpact-solver` crate; stateless. The routes are in [`routes`] (one file per
//! endpoint) and the OpenAPI document; the types several share in [`schema`]. Bad input is a
//! 422 naming each offending field as sent, in words, all at once ([`extract`]).
//!
//! ```no_run
//! # async fn serve() -> std::io::Result<()> {
//! let listener = tokio::net::TcpListener::bind("127.0.0.1:8080").await?;
//! let never = futures_util::stream::pending::<()>();
//! nearimpact::run(listener, nearimpact::Config::default(), never).await
//! # }
//! ```
//!
//! This file holds the router, the OpenAPI document, the middleware stack
//! ([`with_service_layers`]) and [`run`]; the connection loop is `serve`.

mod bare_errors;
pub mod bind;
pub mod config;
pub mod error;
pub mod extract;
pub mod logging;
pub mod metrics;
mod negotiate;
pub mod overload;
pub mod reading;
mod request_log;
mod respond;
pub mod routes;
pub mod schema;
mod serve;
pub mod strict;

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use axum::body::Bytes;
use axum::http::{header, HeaderValue, Method, StatusCode, Uri};
use axum::middleware::{from_fn, from_fn_with_state};
use axum::Router;
use futures_util::Stream;
use tower::ServiceBuilder;
use tower_http::catch_panic::CatchPanicLayer;
use tower_http::compression::CompressionLayer;
use tower_http::cors::{AllowOrigin, CorsLayer};
use tower_http::request_id::{MakeRequestUuid, PropagateRequestIdLayer, SetRequestIdLayer};
use tower_http::timeout::TimeoutLayer;
use tower_http::trace::TraceLayer;
use utoipa::OpenApi;
use utoipa_axum::router::OpenApiRouter;
use utoipa_swagger_ui::SwaggerUi;

pub use config::{Cli, Config, LogFormat};
pub use error::ApiError;

/// What every handler can see: the configuration, `GET /openapi.json`'s body, and the running
/// state.
#[derive(Debug)]
pub struct AppState {
    /// The configuration the service was built with.
    pub config: Config,
    openapi_json: Bytes,
    pub(crate) ops: Arc<Ops>,
}

/// The metrics, the admission gate and the shutdown state.
#[derive(Debug)]
pub(crate) struct Ops {
    pub(crate) metrics: Arc<metrics::Metrics>,
    pub(crate) gate: Arc<overload::Admission>,
    /// Set once shutdown has begun: `/readyz` then answers 503.
    pub(crate) draining: AtomicBool,
}

impl Ops {
    fn new(config: &Config) -> Arc<Self> {
        let gate = Arc::new(overload::Admission::new(
            config.heavy_running,
            config.heavy_queue_places(),
        ));
        Arc::new(Ops {
            metrics: Arc::new(metrics::Metrics::new(Arc::clone(&gate))),
            gate,
            draining: AtomicBool::new(false),
        })
    }
}

/// The parts of the OpenAPI document that are not a route: its description and tags.
#[derive(OpenApi)]
#[openapi(
    info(
        title = "nearimpact",
        version = env!("CARGO_PKG_VERSION"),
        description = "Forces and torques on a golf club near impact, from R. D. Grober's \
            double-pendulum model (\"Forces and Torques Near to Impact in the Golf Swing\", 2020).\n\n\
            SI units inside; every dimensional field names its unit as a suffix (`_m`, `_m_s`, \
            `_rad_s2`, `_n_m`, ...). Golfers' units are accepted on input: `club_speed_mph`, \
            `delta_in`, `y_in`, `y_frac`. Errors are RFC 9457 `application/problem+json` \
            documents naming each offending field.\n\n\
            Coordinates: the hub (mid-sternum) is the origin; x points from the hub \
            perpendicular to the target line, y along it in the direction the club head moves. \
            `θ` is the arms' angle and `φ` the club's, both from the x axis; `α = θ − φ`. \
            `Kθ` (at the hub) increases `θ`; `Kα` (at the hands) increases `φ` relative to `θ`.\n\n\
            Every rule on a request that JSON Schema can state is in this document: required \
            fields, bounds, exactly one speed unit, at most one unit of `δ` and of the position, \
            `swing` or `swings`. A request that keeps them all can still describe nothing the \
            model can compute — a ball past the end of the accessible line for the model's \
            lengths, the arms in line (`sin α ≈ 0`), a result beyond double precision: that is a \
            422 whose problem `type` is `urn:nearimpact:problem:infeasible`. More work than a \
            limit of the service allows is a 422 `urn:nearimpact:problem:limit-exceeded`; the \
            limits this document states are the defaults. Any other 422 \
            (`urn:nearimpact:problem:invalid-input`) is a request that breaks a rule stated here."
    ),
    servers(
        (url = "http://127.0.0.1:8080", description = "The service on its default address (`--bind`)"),
    ),
    tags(
        (name = "couples", description = "The state of the club at impact"),
        (name = "simulate", description = "The motion near impact"),
        (name = "fit", description = "Fitting the model to measured forces and torques"),
        (name = "inverse", description = "Recorded swings: the forces and torques of measured club motion, and the model held against them"),
        (name = "shots", description = "Launch-monitor shots: the couples of each shot's club speed under the golfer's geometry, and their sensitivities"),
        (name = "model", description = "The model's parameters"),
        (name = "service", description = "Health and this document"),
    ),
    components(schemas(error::Problem, error::FieldError, routes::shots::ShotsQuery))
)]
struct ApiDoc;

/// The router and the document, from one registration.
fn documented() -> (Router<Arc<AppState>>, utoipa::openapi::OpenApi) {
    let (router, mut doc) = OpenApiRouter::with_openapi(ApiDoc::openapi())
        .merge(routes::router())
        .split_for_parts();
    document_service_errors(&mut doc);
    routes::add_field_rules(&mut doc);
    routes::inverse::document(&mut doc);
    (router, doc)
}

/// Adds to every operation the 503 the middleware may answer (timeout, admission gate).
fn document_service_errors(doc: &mut utoipa::openapi::OpenApi) {
    use utoipa::openapi::header::HeaderBuilder;
    use utoipa::openapi::schema::{Object, Type};
    use utoipa::openapi::{Content, Ref, ResponseBuilder};
    let unavailable = ResponseBuilder::new()
        .description(
            "The request took longer than the request timeout (`timeout`), or the service has \
             no place left for heavy work (`overloaded`, with `Retry-After`: a batch, sweep, \
             simulation or fit)",
        )
        .content(
            error::PROBLEM_JSON,
            Content::new(Some(Ref::from_schema_name("Problem"))),
        )
        .header(
            "Retry-After",
            HeaderBuilder::new()
                .schema(Object::with_type(Type::Integer))
                .description(Some(
                    "Seconds to wait before retrying; sent with `overloaded`",
                ))
                .build(),
        )
        .build();
    for item in doc.paths.paths.values_mut() {
        let operations = [
            &mut item.get,
            &mut item.post,
            &mut item.put,
            &mut item.delete,
            &mut item.patch,
        ];
        for operation in operations.into_iter().flatten() {
            operation
                .responses
                .responses
                .entry("503".to_string())
                .or_insert_with(|| unavailable.clone().into());
        }
    }
}

/// The service's OpenAPI 3.1 document.
pub fn openapi() -> utoipa::openapi::OpenApi {
    documented().1
}

/// The OpenAPI document as served by `GET /openapi.json` and committed as
/// `openapi/openapi.json`: pretty-printed, with a trailing newline.
pub fn openapi_json() -> String {
    render_openapi(&openapi())
}

fn render_openapi(doc: &utoipa::openapi::OpenApi) -> String {
    // Serialising a document of strings, maps and numbers cannot fail.
    let mut json = serde_json::to_string_pretty(doc).unwrap_or_default();
    json.push('\n');
    json
}

/// The whole service: every route, `/docs`, the fallbacks and the middleware stack.
pub fn app(config: &Config) -> Router {
    service(config, &Ops::new(config))
}

/// The path of Swagger UI.
const DOCS_PATH: &str = "/docs";

/// The whole service as [`run`] serves it, with its running state `ops`.
fn service(config: &Config, ops: &Arc<Ops>) -> Router {
    let (router, doc) = documented();
    let state = Arc::new(AppState {
        config: config.clone(),
        openapi_json: Bytes::from(render_openapi(&doc)),
        ops: Arc::clone(ops),
    });
    // No validator: it would send the document to an outside service.
    let docs = SwaggerUi::new(DOCS_PATH)
        .config(utoipa_swagger_ui::Config::new(["/openapi.json"]).validator_url("none"));
    let router = router.merge(docs).fallback(not_found).with_state(state);
    layered(router, config, ops)
}

/// `router` in the middleware stack of [`app`], for a comparison server measured on the same.
pub fn with_service_layers(router: Router, config: &Config) -> Router {
    layered(router, config, &Ops::new(config))
}

/// The middleware stack, outermost first, around the router as a whole (so that it sees the
/// 405s and 404s as sent): request id, span and log line, metrics, problem details for bare
/// errors, panics, timeout, the admission gate's scope, gzip, CORS.
fn layered(router: Router, config: &Config, ops: &Ops) -> Router {
    let cors = (!config.cors_origins.is_empty()).then(|| cors(&config.cors_origins));
    let stack = ServiceBuilder::new()
        .map_request(request_log::drop_unusable_request_id)
        .layer(SetRequestIdLayer::new(
            request_log::REQUEST_ID,
            MakeRequestUuid,
        ))
        .layer(PropagateRequestIdLayer::new(request_log::REQUEST_ID))
        .layer(
            TraceLayer::new_for_http()
                .make_span_with(request_log::span_for)
                .on_request(())
                .on_response(request_log::log_answer)
                .on_body_chunk(())
                .on_eos(())
                .on_failure(()),
        )
        .layer(from_fn_with_state(Arc::clone(&ops.metrics), metrics::track))
        .layer(from_fn_with_state(
            bare_errors::Limits::new(config),
            bare_errors::as_problems,
        ))
        .layer(CatchPanicLayer::custom(bare_errors::panicked))
        .layer(TimeoutLayer::with_status_code(
            StatusCode::SERVICE_UNAVAILABLE,
            config.request_timeout,
        ))
        .layer(from_fn_with_state(Arc::clone(&ops.gate), overload::scope))
        .layer(CompressionLayer::new())
        .option_layer(cors);
    let router = router.route_layer(from_fn(metrics::tag_route));
    Router::new().fallback_service(stack.service(router))
}

/// CORS: the configured origins (`*` for any) may `GET` and `POST`.
fn cors(origins: &[String]) -> CorsLayer {
    let layer = CorsLayer::new()
        .allow_methods([Method::GET, Method::POST])
        .allow_headers([header::CONTENT_TYPE, header::ACCEPT]);
    if origins.iter().any(|o| o == "*") {
        layer.allow_origin(AllowOrigin::any())
    } else {
        // The command line checks that each origin is a valid header value.
        let list: Vec<HeaderValue> = origins
            .iter()
            .filter_map(|o| HeaderValue::from_str(o).ok())
            .collect();
        layer.allow_origin(AllowOrigin::list(list))
    }
}

/// 404 for every path no route matches.
async fn not_found(uri: Uri) -> ApiError {
    ApiError::NotFound {
        path: uri.path().to_string(),
    }
}

/// Serves [`app`] on `listener`; at `shutdown`'s first item drains, then closes (see `serve`:
/// `/readyz` 503 for `config.drain_delay`, then `config.shutdown_grace` for the requests in
/// flight). A stream that ends sends no more signals.
///
/// # Errors
/// None today: a failed `accept` is logged and retried.
///
/// # Example
/// ```no_run
/// # async fn serve() -> std::io::Result<()> {
/// let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await?;
/// // Every Ctrl-C is a signal: the first drains, a second ends the drain delay.
/// let signals = futures_util::stream::unfold((), |()| async {
///     tokio::signal::ctrl_c().await.ok().map(|()| ((), ()))
/// });
/// nearimpact::run(listener, nearimpact::Config::default(), signals).await
/// # }
/// ```
pub async fn run<S>(
    listener: tokio::net::TcpListener,
    config: Config,
    shutdown: S,
) -> std::io::Result<()>
where
    S: Stream + Send + 'static,
{
    let ops = Ops::new(&config);
    let app = service(&config, &ops);
    serve::serve(listener, app, ops, &config, shutdown).await
}

/// Serves `router`, as it is, on [`run`]'s connection loop, for comparison servers.
///
/// # Errors
/// As [`run`].
pub async fn serve_router<S>(
    listener: tokio::net::TcpListener,
    router: Router,
    config: Config,
    shutdown: S,
) -> std::io::Result<()>
where
    S: Stream + Send + 'static,
{
    serve::serve(listener, router, Ops::new(&config), &config, shutdown).await
}
