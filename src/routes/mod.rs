//! The routes, one file each, registered through utoipa-axum so that the router and the
//! OpenAPI document come from one registration and cannot drift.

pub mod couples;
pub mod fit;
pub mod inverse;
pub mod meta;
pub mod ops;
pub(crate) mod page;
pub mod simulate;
pub mod sweep;

use std::sync::Arc;

use axum::extract::DefaultBodyLimit;
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

use crate::error::ApiError;
use crate::AppState;

/// Every route: the documented API, and the page (`page`), which is not API and so is left
/// out of the document.
pub(crate) fn router() -> OpenApiRouter<Arc<AppState>> {
    OpenApiRouter::new()
        .routes(routes!(meta::healthz))
        .routes(routes!(meta::version))
        .routes(routes!(meta::openapi_json))
        .routes(routes!(meta::model))
        .routes(routes!(ops::readyz))
        .routes(routes!(ops::metrics))
        .routes(routes!(couples::get_couples, couples::post_couples))
        .routes(routes!(sweep::sweep))
        .routes(routes!(simulate::simulate))
        .routes(routes!(fit::fit))
        .merge(
            // A recording may be larger than the other routes' bodies; axum's `Multipart`
            // reads its limit from this layer, the JSON form from the same constant.
            OpenApiRouter::new()
                .routes(routes!(inverse::inverse))
                .layer(DefaultBodyLimit::max(crate::config::UPLOAD_LIMIT_BYTES)),
        )
        .merge(page::router())
}

/// Runs CPU-heavy work on tokio's blocking pool, off the threads that serve requests, once
/// the admission gate (`overload`) gives it a turn.
///
/// # Errors
/// [`ApiError::Overloaded`] at once if the gate is full; [`ApiError::Internal`] if the work
/// panicked (a bug; the panic is logged).
pub(crate) async fn run_blocking<T, F>(work: F) -> Result<T, ApiError>
where
    F: FnOnce() -> T + Send + 'static,
    T: Send + 'static,
{
    let permit = crate::overload::admit().await?;
    // The place goes with the computation: a request cut off by its timeout leaves its
    // computation running, and the place stays taken until it ends. Once it has ended, the
    // place is held until the response has been sent.
    // The request's span goes with it too, so that lines logged there carry the request's id.
    let span = tracing::Span::current();
    let work = move || (span.in_scope(work), permit);
    let (value, permit) = tokio::task::spawn_blocking(work).await.map_err(|err| {
        tracing::error!(error = %err, "a blocking computation failed");
        ApiError::Internal
    })?;
    if let Some(permit) = permit {
        crate::overload::hold_until_sent(permit);
    }
    Ok(value)
}
