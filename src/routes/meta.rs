//! `GET /healthz`, `GET /model` and `GET /openapi.json`.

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
pub struct Health {
    /// Always `ok`.
    #[schema(example = "ok")]
    pub status: &'static str,
}

/// Liveness: answers 200 while the service accepts requests.
#[utoipa::path(
    get,
    path = "/healthz",
    tag = "service",
    responses((status = 200, description = "The service is up", body = Health))
)]
pub(crate) async fn healthz() -> Response {
    respond(&Health { status: "ok" })
}

/// The default model parameters and the derived inertial constants `A`, `B`, `C`.
#[utoipa::path(
    get,
    path = "/model",
    tag = "model",
    responses((status = 200, description = "The paper's Appendix A model", body = ModelDefaults))
)]
pub(crate) async fn model() -> Response {
    respond(&ModelDefaults::from(&Model::paper()))
}

/// This document: the OpenAPI 3.1 description of the service, byte for byte the committed
/// `openapi/openapi.json`.
#[utoipa::path(
    get,
    path = "/openapi.json",
    tag = "service",
    responses((status = 200, description = "The OpenAPI document", content_type = "application/json", body = Object))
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
