//! The service as a whole: health, compression, CORS, the timeout, and that no input yields
//! a 5xx or a number that is not finite.

use std::time::Duration;

use nearimpact::Config;
use proptest::prelude::*;
use proptest::test_runner::{Config as ProptestConfig, TestRunner};
use reqwest::{Method, StatusCode};
use serde_json::{json, Value};

use crate::common::{ok_json, problem, spawn_app, spawn_app_with};

#[tokio::test]
async fn healthz_answers_ok() {
    let app = spawn_app().await;
    assert_eq!(ok_json(app.healthz().await).await, json!({"status": "ok"}));
}

#[tokio::test]
async fn responses_are_gzipped_for_clients_that_accept_it() {
    let app = spawn_app().await;
    let response = app
        .client
        .get(app.url("/openapi.json"))
        .header(reqwest::header::ACCEPT_ENCODING, "gzip")
        .send()
        .await
        .unwrap();
    assert_eq!(response.status(), 200);
    assert_eq!(
        response.headers()[reqwest::header::CONTENT_ENCODING],
        "gzip"
    );
    let body = response.bytes().await.unwrap();
    // The gzip magic number; the document itself starts with `{`.
    assert_eq!(&body[..2], &[0x1f, 0x8b]);
}

#[tokio::test]
async fn cors_allows_the_configured_origin_and_no_other() {
    let origin = "https://dashboard.example";
    let app = spawn_app_with(Config {
        cors_origins: vec![origin.to_string()],
        ..Config::default()
    })
    .await;
    let preflight = |from: &'static str| {
        app.client
            .request(Method::OPTIONS, app.url("/couples"))
            .header(reqwest::header::ORIGIN, from)
            .header("access-control-request-method", "POST")
            .header("access-control-request-headers", "content-type")
            .send()
    };
    let allowed = preflight(origin).await.unwrap();
    assert_eq!(allowed.headers()["access-control-allow-origin"], origin);
    let other = preflight("https://elsewhere.example").await.unwrap();
    assert!(other.headers().get("access-control-allow-origin").is_none());

    let default = spawn_app().await;
    let response = default
        .client
        .get(default.url("/healthz"))
        .header(reqwest::header::ORIGIN, origin)
        .send()
        .await
        .unwrap();
    assert!(response
        .headers()
        .get("access-control-allow-origin")
        .is_none());
}

#[tokio::test]
async fn a_request_over_the_timeout_is_a_503_problem() {
    let app = spawn_app_with(Config {
        request_timeout: Duration::from_millis(1),
        ..Config::default()
    })
    .await;
    // A default fit (32724 cells and a refinement) takes far longer than 1 ms.
    let body = json!({"measured": {"force_n": 456.0, "moment_of_force_n_m": 55.8,
                                   "k_alpha_n_m": -59.1, "club_speed_mph": 116.5},
                      "include_grid": true});
    let doc = problem(app.fit(&body).await, StatusCode::SERVICE_UNAVAILABLE).await;
    assert_eq!(doc["type"], "urn:nearimpact:problem:timeout");
}

/// Every number in a JSON document, with its path; `null` where a number might have been.
fn assert_all_finite(value: &Value, path: &str) {
    match value {
        Value::Null => panic!("null at {path}: a non-finite number was serialised"),
        Value::Number(n) => assert!(n.as_f64().is_some_and(f64::is_finite), "{path}"),
        Value::Array(items) => {
            for (i, item) in items.iter().enumerate() {
                assert_all_finite(item, &format!("{path}[{i}]"));
            }
        }
        Value::Object(map) => {
            for (key, item) in map {
                assert_all_finite(item, &format!("{path}.{key}"));
            }
        }
        Value::Bool(_) | Value::String(_) => {}
    }
}

/// Numbers of every kind a client might send in a query: ordinary, tiny, huge, negative,
/// zero, and the non-finite spellings `f64::from_str` accepts.
fn any_query_number() -> impl Strategy<Value = String> {
    prop_oneof![
        (0.0..200.0f64).prop_map(|x| x.to_string()),
        (-1.0..2.0f64).prop_map(|x| x.to_string()),
        any::<f64>().prop_map(|x| format!("{x:e}")),
        prop::sample::select(vec![
            "NaN", "inf", "-inf", "0", "-0", "1e-320", "1e308", "x"
        ])
        .prop_map(str::to_string),
    ]
}

#[test]
fn no_query_yields_a_5xx_or_a_number_that_is_not_finite() {
    let runtime = tokio::runtime::Runtime::new().unwrap();
    let app = runtime.block_on(spawn_app());
    let keys = [
        "club_speed_m_s",
        "club_speed_mph",
        "delta_m",
        "delta_in",
        "xi",
        "y_m",
        "y_in",
        "y_frac",
    ];
    let params = prop::collection::vec(
        (prop::sample::select(keys.to_vec()), any_query_number()),
        0..5,
    );
    let mut runner = TestRunner::new(ProptestConfig {
        cases: 300,
        ..ProptestConfig::default()
    });
    runner
        .run(&params, |params| {
            let query: Vec<String> = params.iter().map(|(k, v)| format!("{k}={v}")).collect();
            let query = query.join("&");
            let (status, body) = runtime.block_on(async {
                let response = app.get_couples(&query).await;
                let status = response.status();
                (status, response.text().await.unwrap())
            });
            let value: Value = serde_json::from_str(&body).expect("a JSON body");
            match status {
                StatusCode::OK => assert_all_finite(&value, "$"),
                StatusCode::UNPROCESSABLE_ENTITY => {
                    prop_assert!(
                        !value["errors"].as_array().unwrap().is_empty(),
                        "{query}: {body}"
                    );
                }
                other => prop_assert!(false, "{query}: {other} {body}"),
            }
            Ok(())
        })
        .unwrap();
}

#[test]
fn no_model_yields_a_5xx_or_a_number_that_is_not_finite() {
    let runtime = tokio::runtime::Runtime::new().unwrap();
    let app = runtime.block_on(spawn_app());
    let value = || {
        prop_oneof![
            (1e-3..10.0f64),
            any::<f64>().prop_filter("JSON has only finite numbers", |x| x.is_finite()),
        ]
    };
    let models = (
        value(),
        value(),
        value(),
        value(),
        value(),
        value(),
        value(),
    );
    let mut runner = TestRunner::new(ProptestConfig {
        cases: 200,
        ..ProptestConfig::default()
    });
    runner
        .run(&models, |(l, m, cm, i, r1, i1, is)| {
            let body = json!({
                "model": {"club_length_m": l, "club_mass_kg": m, "club_cm_distance_m": cm,
                          "club_inertia_cm_kg_m2": i, "arm_length_m": r1, "arm_inertia_kg_m2": i1,
                          "squaring_inertia_kg_m2": is},
                "swings": [{"club_speed_mph": 100.0}, {"club_speed_m_s": 1e150, "xi": 1e-150}]
            });
            let (status, text) = runtime.block_on(async {
                let response = app.post_couples(&body).await;
                (response.status(), response.text().await.unwrap())
            });
            let value: Value = serde_json::from_str(&text).expect("a JSON body");
            match status {
                StatusCode::OK => {
                    for entry in value["results"].as_array().unwrap() {
                        if entry.get("error").is_none() {
                            assert_all_finite(entry, "$");
                        }
                    }
                }
                StatusCode::UNPROCESSABLE_ENTITY => {}
                other => prop_assert!(false, "{body}: {other} {text}"),
            }
            Ok(())
        })
        .unwrap();
}

#[tokio::test]
async fn a_panicking_handler_is_caught_and_answered_with_a_500_problem() {
    // No route of the service panics; this one does on purpose, behind the same middleware.
    async fn panics() -> &'static str {
        panic!("deliberate panic in a test handler")
    }
    let router = axum::Router::new().route("/panic", axum::routing::get(panics));
    let app = nearimpact::with_service_layers(router, &Config::default());
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let addr = listener.local_addr().unwrap();
    tokio::spawn(async move { axum::serve(listener, app).await });
    let response = reqwest::get(format!("http://{addr}/panic")).await.unwrap();
    let doc = problem(response, StatusCode::INTERNAL_SERVER_ERROR).await;
    assert_eq!(doc["type"], "urn:nearimpact:problem:internal");
    assert!(
        !doc["detail"].as_str().unwrap().contains("deliberate"),
        "no details leak"
    );
}
