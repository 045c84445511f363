//! # nearimpact
//!
//! An HTTP service for the forces and torques on a golf club near impact, from R. D. Grober's
//! double-pendulum model ("Forces and Torques Near to Impact in the Golf Swing", 2020), backed
//! by the `nearimpact-solver` crate. It is stateless: every answer depends on the request alone.
//!
//! * `GET /couples`, `POST /couples` — the impact state of one swing or of a batch: the couples
//!   at the hub and at the hands, the force at the hands and its moment, the torques.
//! * `POST /couples/sweep` — the impact state along the target line for several `ξ`: the
//!   curves of the paper's Figs. 4–9.
//! * `POST /simulate` — the motion near impact under constant couples, with the forces
//!   recovered from the motion by inverse dynamics.
//! * `POST /fit` — the impact state that best matches a measured force, moment and couple.
//! * `GET /model`, `GET /healthz`, `GET /openapi.json`, `GET /docs`.
//!
//! ```no_run
//! # async fn serve() -> std::io::Result<()> {
//! let listener = tokio::net::TcpListener::bind("127.0.0.1:8080").await?;
//! nearimpact::run(listener, nearimpact::Config::default(), std::future::pending()).await
//! # }
//! ```
//!
//! ## Layout
//!
//! * [`config`] — the configuration and the binary's command line.
//! * [`routes`] — one file per endpoint: its request and response types and its handler.
//! * [`schema`] — the types several routes share: `model`, `swing`, `ImpactState`.
//! * [`error`] — the one error type, rendered as RFC 9457 problem details.
//! * [`extract`] — JSON and query extractors whose rejections are that error type.
//! * `negotiate` — the `Accept` header and `?figure=`: JSON, CSV tables, SVG and PNG figures.
//! * this file — the router, the middleware stack, the OpenAPI document, and [`run`].

pub mod config;
pub mod error;
pub mod extract;
pub mod logging;
pub mod metrics;
mod negotiate;
pub mod overload;
mod respond;
pub mod routes;
pub mod schema;
mod serve;
pub mod strict;

use std::any::Any;
use std::future::Future;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use axum::body::{Body, Bytes};
use axum::extract::{DefaultBodyLimit, Request, State};
use axum::http::{header, HeaderValue, Method, StatusCode, Uri};
use axum::middleware::{self, Next};
use axum::response::{IntoResponse, Response};
use axum::Router;
use tower_http::catch_panic::CatchPanicLayer;
use tower_http::compression::CompressionLayer;
use tower_http::cors::{AllowOrigin, CorsLayer};
use tower_http::timeout::TimeoutLayer;
use utoipa::OpenApi;
use utoipa_axum::router::OpenApiRouter;
use utoipa_swagger_ui::SwaggerUi;

pub use config::{Cli, Config, LogFormat};
pub use error::ApiError;

/// What every handler can see: the configuration and the rendered OpenAPI document.
#[derive(Debug)]
pub struct AppState {
    /// The configuration the service was built with.
    pub config: Config,
    /// `GET /openapi.json`'s body.
    openapi_json: Bytes,
    /// The metrics, the admission gate and the shutdown state.
    pub(crate) ops: Arc<Ops>,
}

/// The service's running state, shared by the middleware, `/metrics`, `/readyz` and the
/// connection loop.
#[derive(Debug)]
pub(crate) struct Ops {
    pub(crate) metrics: metrics::Metrics,
    pub(crate) gate: Arc<overload::Admission>,
    /// Set once shutdown has begun: `/readyz` then answers 503.
    pub(crate) draining: AtomicBool,
}

impl Ops {
    fn new(config: &Config) -> Arc<Self> {
        Arc::new(Ops {
            metrics: metrics::Metrics::default(),
            gate: Arc::new(overload::Admission::new(
                config.heavy_running,
                config.heavy_queue,
            )),
            draining: AtomicBool::new(false),
        })
    }
}

/// The parts of the OpenAPI document that are not a route: its description and tags.
#[derive(OpenApi)]
#[openapi(
    info(
        title = "nearimpact",
        description = "Forces and torques on a golf club near impact, from R. D. Grober's \
            double-pendulum model (\"Forces and Torques Near to Impact in the Golf Swing\", 2020).\n\n\
            SI units inside; every dimensional field names its unit as a suffix (`_m`, `_m_s`, \
            `_rad_s2`, `_n_m`, ...). Golfers' units are accepted on input: `club_speed_mph`, \
            `delta_in`, `y_in`, `y_frac`. Errors are RFC 9457 `application/problem+json` \
            documents naming each offending field.\n\n\
            Coordinates: the hub (mid-sternum) is the origin; x points from the hub \
            perpendicular to the target line, y along it in the direction the club head moves. \
            `θ` is the arms' angle and `φ` the club's, both from the x axis; `α = θ − φ`. \
            `Kθ` (at the hub) increases `θ`; `Kα` (at the hands) increases `φ` relative to `θ`."
    ),
    tags(
        (name = "couples", description = "The state of the club at impact"),
        (name = "simulate", description = "The motion near impact"),
        (name = "fit", description = "Fitting the model to measured forces and torques"),
        (name = "model", description = "The model's parameters"),
        (name = "service", description = "Health and this document"),
    ),
    components(schemas(error::Problem, error::FieldError))
)]
struct ApiDoc;

/// The router and the document, from one registration.
fn documented() -> (Router<Arc<AppState>>, utoipa::openapi::OpenApi) {
    let (router, mut doc) = OpenApiRouter::with_openapi(ApiDoc::openapi())
        .merge(routes::router())
        .split_for_parts();
    document_service_errors(&mut doc);
    (router, doc)
}

/// Adds to every operation the 503 that the middleware may answer for any request (the
/// request timeout; the admission gate for heavy work), unless the route documents its own.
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
///
/// # Example
/// ```
/// let doc = nearimpact::openapi();
/// assert!(doc.paths.paths.contains_key("/couples"));
/// ```
pub fn openapi() -> utoipa::openapi::OpenApi {
    documented().1
}

/// The OpenAPI document as served by `GET /openapi.json` and committed as
/// `openapi/openapi.json`: pretty-printed, with a trailing newline.
///
/// # Example
/// ```
/// let json = nearimpact::openapi_json();
/// assert!(json.starts_with("{\n") && json.ends_with("}\n"));
/// ```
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
///
/// # Example
/// ```
/// let app = nearimpact::app(&nearimpact::Config::default());
/// # let _ = app;
/// ```
pub fn app(config: &Config) -> Router {
    app_with_ops(config, Ops::new(config))
}

fn app_with_ops(config: &Config, ops: Arc<Ops>) -> Router {
    let (router, doc) = documented();
    let state = Arc::new(AppState {
        config: config.clone(),
        openapi_json: Bytes::from(render_openapi(&doc)),
        ops: Arc::clone(&ops),
    });
    // The document is served by our own route, so the UI is only pointed at it; the
    // validator would send the document to an outside service.
    let docs = SwaggerUi::new("/docs")
        .config(utoipa_swagger_ui::Config::new(["/openapi.json"]).validator_url("none"));
    let router = router
        .merge(docs)
        .fallback(not_found)
        .layer(DefaultBodyLimit::max(config.body_limit_bytes))
        // Inside the router, where the matched route is known, for the metrics' labels.
        .layer(middleware::from_fn(metrics::tag_route))
        .with_state(state);
    service_layers(router, config, ops)
}

/// Wraps `router` in the middleware every response goes through, outermost first: the
/// request id, its log span and one log line per request, the metrics and the admission
/// gate's scope, gzip,
/// CORS, problem details for errors produced outside the handlers, the request timeout, and a
/// catch for panics. [`app`] uses it; it is public so that a comparison server can be
/// measured on exactly the same stack.
///
/// # Example
/// ```
/// use axum::{routing::get, Router};
/// let config = nearimpact::Config::default();
/// let bare = Router::new().route("/ping", get(|| async { "pong" }));
/// let app = nearimpact::with_service_layers(bare, &config);
/// # let _ = app;
/// ```
pub fn with_service_layers(router: Router, config: &Config) -> Router {
    service_layers(router, config, Ops::new(config))
}

fn service_layers(router: Router, config: &Config, ops: Arc<Ops>) -> Router {
    // One stack of layers around the whole router, composed statically: a layer added to a
    // `Router` boxes the service again (one more allocation and dynamic call per request
    // each). Around the whole router, the layers see its final answers too, such as the 405
    // with its `Allow` header. Without configured origins there is nothing for CORS to say,
    // and its layer is left out.
    let cors = (!config.cors_origins.is_empty()).then(|| cors(&config.cors_origins));
    let stack = tower::ServiceBuilder::new()
        // The request id, the log span and line, the metrics and the gate's scope.
        .layer(middleware::from_fn_with_state(ops, metrics::observe))
        .layer(CompressionLayer::new())
        .option_layer(cors)
        .layer(middleware::from_fn_with_state(
            Arc::new(config.clone()),
            problem_for_bare_errors,
        ))
        .layer(TimeoutLayer::with_status_code(
            StatusCode::SERVICE_UNAVAILABLE,
            config.request_timeout,
        ))
        .layer(CatchPanicLayer::custom(panic_response))
        .service(router);
    Router::new().fallback_service(stack)
}

/// CORS for browser dashboards: the configured origins (`*` for any) may `GET` and `POST`.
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

/// Errors answered by axum or by middleware (405 from the method router, 503 from the
/// timeout, a 404 inside `/docs`) come with an empty or plain-text body; this gives them the
/// same problem details as the handlers' errors.
async fn problem_for_bare_errors(
    State(config): State<Arc<Config>>,
    req: Request,
    next: Next,
) -> Response {
    let method = req.method().clone();
    let uri = req.uri().clone();
    let response = next.run(req).await;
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
            limit_bytes: config.body_limit_bytes,
        },
        StatusCode::UNSUPPORTED_MEDIA_TYPE => ApiError::UnsupportedMediaType { found: None },
        StatusCode::REQUEST_TIMEOUT | StatusCode::SERVICE_UNAVAILABLE => ApiError::Timeout {
            after: config.request_timeout,
        },
        StatusCode::INTERNAL_SERVER_ERROR => ApiError::Internal,
        _ => return response,
    };
    err.into_response()
}

/// The answer to a request whose handler panicked. There should be none: this logs the
/// panic, which is a bug, and answers 500 without sending its details to the client.
fn panic_response(panic: Box<dyn Any + Send + 'static>) -> Response<Body> {
    let message = panic
        .downcast_ref::<String>()
        .map(String::as_str)
        .or_else(|| panic.downcast_ref::<&str>().copied())
        .unwrap_or("(no message)");
    tracing::error!(panic = message, "a request handler panicked");
    ApiError::Internal.into_response()
}

/// Serves [`app`] on `listener` until `shutdown` completes; then closes the listener, turns
/// `/readyz` to 503, lets the requests in flight finish for up to `config.shutdown_grace`,
/// and returns.
///
/// Each client has `config.header_read_timeout` to send a request's head, and at most
/// `config.max_connections` connections are open at once.
///
/// # Errors
/// None today: a failed `accept` is logged and retried, since it is either one client's
/// problem or a shortage of file descriptors that passes.
///
/// # Example
/// ```no_run
/// # async fn serve() -> std::io::Result<()> {
/// let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await?;
/// let stop = async { let _ = tokio::signal::ctrl_c().await; };
/// nearimpact::run(listener, nearimpact::Config::default(), stop).await
/// # }
/// ```
pub async fn run<F>(
    listener: tokio::net::TcpListener,
    config: Config,
    shutdown: F,
) -> std::io::Result<()>
where
    F: Future<Output = ()> + Send + 'static,
{
    let ops = Ops::new(&config);
    let app = app_with_ops(&config, Arc::clone(&ops));
    serve::serve(listener, app, ops, &config, shutdown).await
}

/// Serves `router`, as it is, on the service's connection loop (the one [`run`] uses: its
/// header-read timeout, connection cap, write timeout and shutdown), with `config`'s limits.
/// For comparison servers, which must be measured on the same set-up as the service.
///
/// # Errors
/// As [`run`]: none today.
///
/// # Example
/// ```no_run
/// # async fn serve() -> std::io::Result<()> {
/// use axum::{routing::get, Router};
/// let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await?;
/// let bare = Router::new().route("/ping", get(|| async { "pong" }));
/// nearimpact::serve_router(listener, bare, nearimpact::Config::default(), std::future::pending()).await
/// # }
/// ```
pub async fn serve_router<F>(
    listener: tokio::net::TcpListener,
    router: Router,
    config: Config,
    shutdown: F,
) -> std::io::Result<()>
where
    F: Future<Output = ()> + Send + 'static,
{
    serve::serve(listener, router, Ops::new(&config), &config, shutdown).await
}
