//! `POST /inverse` in process (target: one second of a 3-D recording at 1000 Hz,
//! default filter, answered in JSON in ≤ 2 ms over HTTP; `bench/inverse.sh` measures that).
//!
//! * `analyze` — the solver's analysis alone, of the recording as the route hands it over;
//! * `request` — the whole request through the service's router and middleware, without a
//!   socket: the JSON parsed, the analysis, the response serialised.

#[path = "../tests/support/recording_json.rs"]
mod recording_json;

use axum::body::Body;
use axum::http::Request;
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use http_body_util::BodyExt;
use nearimpact_solver::recorded::{analyze, InverseOptions};
use tower::ServiceExt;

fn bench_inverse(c: &mut Criterion) {
    let rec = recording_json::one_second_recording();
    let options = InverseOptions::default();
    c.bench_function(
        "inverse/analyze 1 s at 1000 Hz, 3-D, hub, auto filter",
        |b| b.iter(|| analyze(black_box(&rec.recording), &options).expect("an analysis")),
    );

    let body = recording_json::one_second_at_1000_hz().to_string();
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .expect("a runtime");
    let app = nearimpact::app(&nearimpact::Config::default());
    c.bench_function("inverse/request 1 s at 1000 Hz, JSON in and out", |b| {
        b.iter(|| {
            runtime.block_on(async {
                let request = Request::post("/inverse")
                    .header("content-type", "application/json")
                    .body(Body::from(body.clone()))
                    .expect("a request");
                let response = app.clone().oneshot(request).await.expect("an answer");
                assert_eq!(response.status(), 200);
                response
                    .into_body()
                    .collect()
                    .await
                    .expect("a body")
                    .to_bytes()
            })
        })
    });
}

criterion_group!(benches, bench_inverse);
criterion_main!(benches);
