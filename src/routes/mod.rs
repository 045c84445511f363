//! The routes, one file each, registered through utoipa-axum so that the router and the
//! OpenAPI document come from one registration and cannot drift.

pub mod couples;
pub mod fit;
pub mod inspect;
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
                .routes(routes!(inspect::inspect))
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
    run_heavy(Runner::Blocking, work).await
}

/// [`run_blocking`], on rayon's pool instead: for work that splits itself across the cores
/// with rayon, which then starts on the pool's threads at once instead of being handed over
/// from a blocking thread and back (tens of microseconds each way on this machine; see
/// `POST /inverse` in BENCHMARKS.md). The gate admits no more such work than it does
/// blocking work, so the pool's queue stays as short as the gate's.
///
/// # Errors
/// As [`run_blocking`].
pub(crate) async fn run_on_rayon<T, F>(work: F) -> Result<T, ApiError>
where
    F: FnOnce() -> T + Send + 'static,
    T: Send + 'static,
{
    run_heavy(Runner::Rayon, work).await
}

/// Where [`run_heavy`] runs its work.
enum Runner {
    Blocking,
    Rayon,
}

async fn run_heavy<T, F>(runner: Runner, work: F) -> Result<T, ApiError>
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
    let failed = |err: &dyn std::fmt::Display| {
        tracing::error!(error = %err, "a heavy computation failed");
        ApiError::Internal
    };
    let (value, permit) = match runner {
        Runner::Blocking => tokio::task::spawn_blocking(work)
            .await
            .map_err(|err| failed(&err))?,
        Runner::Rayon => {
            let (done, answer) = tokio::sync::oneshot::channel();
            rayon::spawn(move || {
                // A request that timed out has dropped `answer`; its result goes with it.
                let _ = done.send(std::panic::catch_unwind(std::panic::AssertUnwindSafe(work)));
            });
            answer
                .await
                .map_err(|err| failed(&err))?
                .map_err(|_| failed(&"the computation panicked"))?
        }
    };
    if let Some(permit) = permit {
        crate::overload::hold_until_sent(permit);
    }
    Ok(value)
}

/// Adds to the document the rules between fields that `#[derive(ToSchema)]` cannot state.
pub(crate) fn add_field_rules(doc: &mut utoipa::openapi::OpenApi) {
    let rules: [(&str, &[crate::schema::rules::Rule]); 6] = [
        ("SwingSpec", crate::schema::swing::SWING_RULES),
        ("CouplesRequest", couples::COUPLES_RULES),
        ("SweepSwingSpec", sweep::SWEEP_SWING_RULES),
        ("MeasuredSpec", fit::MEASURED_RULES),
        ("FitSearchSpec", fit::FIT_SEARCH_RULES),
        ("MotionSpec", inverse::request::MOTION_RULES),
    ];
    for (name, rules) in rules {
        crate::schema::rules::add_rules(doc, name, rules);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_documents_descriptions_state_each_range() {
        use crate::schema::golf::{
            ARM_LENGTH, CLUB_CM_DISTANCE, CLUB_LENGTH, CLUB_MASS, CLUB_SPEED, DELTA, XI,
        };
        let doc = serde_json::to_value(crate::openapi()).unwrap();
        let schemas = &doc["components"]["schemas"];
        let stated = [
            (CLUB_SPEED, "SwingSpec", "club_speed_m_s"),
            (CLUB_SPEED, "SwingSpec", "club_speed_mph"),
            (CLUB_SPEED, "SweepSwingSpec", "club_speed_mph"),
            (CLUB_SPEED, "MeasuredSpec", "club_speed_mph"),
            (DELTA, "SwingSpec", "delta_m"),
            (DELTA, "SwingSpec", "delta_in"),
            (DELTA, "SweepSwingSpec", "delta_m"),
            (DELTA, "FitSearchSpec", "delta_in"),
            (DELTA, "FitSearchSpec", "delta_m"),
            (XI, "SwingSpec", "xi"),
            (XI, "SweepRequest", "xi"),
            (XI, "FitSearchSpec", "xi"),
            (CLUB_LENGTH, "ModelSpec", "club_length_m"),
            (CLUB_MASS, "ModelSpec", "club_mass_kg"),
            (CLUB_CM_DISTANCE, "ModelSpec", "club_cm_distance_m"),
            (ARM_LENGTH, "ModelSpec", "arm_length_m"),
        ];
        for (range, schema, field) in stated {
            let description = schemas[schema]["properties"][field]["description"]
                .as_str()
                .unwrap_or_default()
                .replace('\n', " ");
            // The range without its "about": the descriptions say "about" or "Real golf:".
            let span = range.span.trim_start_matches("about ");
            assert!(
                description.contains(span),
                "{schema}.{field}: {description}"
            );
        }
    }

    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn both_runners_answer_with_the_works_value() {
        for runner in [Runner::Blocking, Runner::Rayon] {
            let sum = run_heavy(runner, || (1..=100u64).sum::<u64>()).await;
            assert_eq!(sum.ok(), Some(5050));
        }
    }

    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn work_that_panics_is_an_internal_error_on_both_runners() {
        for runner in [Runner::Blocking, Runner::Rayon] {
            let answer = run_heavy(runner, || -> u64 { panic!("deliberate panic in a test") });
            assert!(matches!(answer.await, Err(ApiError::Internal)));
        }
        // The pool survives a panic: its threads take the next work.
        assert_eq!(run_on_rayon(|| 7).await.ok(), Some(7));
    }
}
