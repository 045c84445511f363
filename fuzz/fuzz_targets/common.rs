//! The service in process, for the targets that send it requests: the whole stack `app`
//! builds (limits, timeout, problem details), with the lowered limits CI's schemathesis run
//! uses, so that a fuzzed request is bounded as a client's is; one request at a time on a
//! runtime of its own. Every answer must be a status below 500: a handler's panic is caught
//! by the stack and answered 500, so it is a finding here as well.

use std::sync::OnceLock;

use axum::body::Body;
use axum::http::{Request, StatusCode};
use axum::Router;
use http_body_util::BodyExt;
use tower::ServiceExt;

fn service() -> &'static (tokio::runtime::Runtime, Router) {
    static SERVICE: OnceLock<(tokio::runtime::Runtime, Router)> = OnceLock::new();
    SERVICE.get_or_init(|| {
        let runtime = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .expect("a runtime");
        let mut config = nearimpact::Config::default();
        config.max_batch = 200;
        config.max_samples = 20_000;
        config.max_fit_cells = 50_000;
        config.max_frames = 20_000;
        let router = runtime.block_on(async { nearimpact::app(&config) });
        (runtime, router)
    })
}

/// Sends `request`, reads the whole answer, and fails on a 5xx.
pub fn answer(request: Request<Body>) {
    let (runtime, router) = service();
    let target = format!("{} {}", request.method(), request.uri());
    runtime.block_on(async {
        let response = router.clone().oneshot(request).await.expect("infallible");
        let status = response.status();
        let body = response.into_body().collect().await.map(|b| b.to_bytes());
        assert!(
            status < StatusCode::INTERNAL_SERVER_ERROR,
            "{target}: {status} {:?}",
            body.as_ref()
                .map(|b| String::from_utf8_lossy(b).into_owned())
        );
        assert!(body.is_ok(), "{target}: the answer's body failed");
    });
}
