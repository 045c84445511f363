//! `GET /healthz`, `GET /version`, `GET /model` and `GET /openapi.json`.

use std::sync::Arc;

use axum::extract::State;
use axum::http::{header, HeaderValue};
use axum::response::{IntoResponse, Response};
use nearimpact_solver::Model;
use serde::Serialize;
use utoipa::ToSchema;

use crate::respond::respond;
use crate::schema::ModelDefaults;
use crate::AppState;

/// The answer of a live service.
#[derive(Debug, Clone, Serialize, ToSchema)]
#[schema(example = json!({"status": "ok"}))]
pub struct Health {
    /// Always `ok`.
    #[schema(example = "ok")]
    pub status: &'static str,
}

/// Liveness: 200 while the service accepts requests.
#[utoipa::path(
    get,
    path = "/healthz",
    operation_id = "healthz",
    tag = "service",
    responses((status = 200, description = "The service is up", body = Health))
)]
pub(crate) async fn healthz() -> Response {
    respond(&Health { status: "ok" })
}

/// What is running: the package and its version, and the commit it was built from.
#[derive(Debug, Clone, Serialize, ToSchema)]
#[schema(example = json!({"name": "nearimpact", "version": env!("CARGO_PKG_VERSION")}))]
pub struct Version {
    /// Always `nearimpact`.
    #[schema(example = "nearimpact")]
    pub name: &'static str,
    /// The package's version (`Cargo.toml`; the OpenAPI document's `info.version`).
    pub version: &'static str,
    /// The git commit the binary was built from, 40 hexadecimal digits; absent when the
    /// build had no git repository and was not told (`NEARIMPACT_GIT_COMMIT` at build time).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub commit: Option<&'static str>,
}

/// This build's [`Version`].
pub const VERSION: Version = Version {
    name: env!("CARGO_PKG_NAME"),
    version: env!("CARGO_PKG_VERSION"),
    commit: option_env!("NEARIMPACT_GIT_COMMIT"),
};

/// What is running: the version, and the git commit the binary was built from.
#[utoipa::path(
    get,
    path = "/version",
    operation_id = "version",
    tag = "service",
    responses((status = 200, description = "The running build", body = Version))
)]
pub(crate) async fn version() -> Response {
    respond(&VERSION)
}

/// The default model parameters and the derived inertial constants `A`, `B`, `C`.
#[utoipa::path(
    get,
    path = "/model",
    operation_id = "model",
    tag = "model",
    responses((status = 200, description = "The paper's Appendix A model", body = ModelDefaults))
)]
pub(crate) async fn model() -> Response {
    respond(&ModelDefaults::from(&Model::paper()))
}

/// This document.
///
/// The OpenAPI 3.1 description of the service, byte for byte the committed
/// `openapi/openapi.json`.
#[utoipa::path(
    get,
    path = "/openapi.json",
    operation_id = "openapi",
    tag = "service",
    responses((status = 200, description = "The OpenAPI document", content_type = "application/json", body = Object,
               example = json!({"openapi": "3.1.0", "info": {"title": "nearimpact", "version": env!("CARGO_PKG_VERSION")}})))
)]
pub(crate) async fn openapi_json(State(state): State<Arc<AppState>>) -> Response {
    (
        [(
            header::CONTENT_TYPE,
            HeaderValue::from_static("application/json"),
        )],
        state.openapi_json.clone(),
    )
        .into_response()
}
