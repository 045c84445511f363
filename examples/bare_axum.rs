//! The comparison server of the `GET /couples` throughput benchmark.
//!
//! It answers `GET /couples` with a fixed body: the exact bytes the service answers to
//! `GET /couples?club_speed_mph=100&xi=1&y_frac=0.5`, rendered once at start. Everything
//! else is the service's: the tokio runtime, axum and hyper, the service's own connection loop
//! (`nearimpact::serve_router`: the accept loop with its header-read timeout, connection cap
//! and write timeout), the same logging set-up and, unless `--no-layers` is given, the same
//! middleware stack. With the layers, the difference in throughput between the two is the
//! cost of the `/couples` handler itself: parsing the query, the physics, and serialising the
//! answer; without them (`--no-layers`, a bare axum handler), it is the cost of
//! the handler and of the middleware together.
//!
//! ```text
//! cargo run --release --example bare_axum -- --bind 127.0.0.1:8081
//! wrk -t1 -c32 -d10s 'http://127.0.0.1:8081/couples?club_speed_mph=100&xi=1&y_frac=0.5'
//! ```

use std::net::SocketAddr;

use axum::body::{Body, Bytes};
use axum::http::{header, Request};
use axum::response::IntoResponse;
use axum::routing::get;
use axum::Router;
use clap::Parser;
use tower::ServiceExt;

/// The query the body is rendered for.
const QUERY: &str = "/couples?club_speed_mph=100&xi=1&y_frac=0.5";

#[derive(Debug, Parser)]
struct Args {
    /// Address and port to listen on.
    #[arg(long, default_value = "127.0.0.1:8081")]
    bind: SocketAddr,
    /// Serve the fixed body from a bare router, without the service's middleware.
    #[arg(long)]
    no_layers: bool,
}

#[tokio::main]
async fn main() -> std::io::Result<()> {
    let args = Args::parse();
    let _log = nearimpact::logging::init(nearimpact::LogFormat::Text);

    let config = nearimpact::Config::default();
    let body = couples_body(&config).await?;
    tracing::info!(bytes = body.len(), "fixed body rendered from {QUERY}");

    let fixed = move || {
        let body = body.clone();
        async move { ([(header::CONTENT_TYPE, "application/json")], body).into_response() }
    };
    let router = Router::new().route("/couples", get(fixed));
    let app = if args.no_layers {
        router
    } else {
        nearimpact::with_service_layers(router, &config)
    };

    let listener = tokio::net::TcpListener::bind(args.bind).await?;
    tracing::info!("listening on http://{}", listener.local_addr()?);
    let stop = async {
        let _ = tokio::signal::ctrl_c().await;
    };
    nearimpact::serve_router(listener, app, config, futures_util::stream::once(stop)).await
}

/// The service's own answer to [`QUERY`], asked of the router in-process.
async fn couples_body(config: &nearimpact::Config) -> std::io::Result<Bytes> {
    let request = Request::get(QUERY)
        .body(Body::empty())
        .map_err(std::io::Error::other)?;
    let response = nearimpact::app(config)
        .oneshot(request)
        .await
        .map_err(std::io::Error::other)?;
    axum::body::to_bytes(response.into_body(), usize::MAX)
        .await
        .map_err(std::io::Error::other)
}
