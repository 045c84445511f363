//! Every way a request can be wrong, with its status and the field it names.

use reqwest::{Method, StatusCode};
use serde_json::{json, Value};

use crate::common::{fields, problem, spawn_app};

const UNPROCESSABLE: StatusCode = StatusCode::UNPROCESSABLE_ENTITY;

/// The fields a 422 names for `POST /couples` with `body`.
async fn couples_422(body: Value) -> Vec<String> {
    let app = spawn_app().await;
    fields(&problem(app.post_couples(&body).await, UNPROCESSABLE).await)
}

/// The fields a 422 names for `GET /couples?{query}`.
async fn query_422(query: &str) -> Vec<String> {
    let app = spawn_app().await;
    fields(&problem(app.get_couples(query).await, UNPROCESSABLE).await)
}

#[tokio::test]
async fn malformed_json_is_a_400_that_points_at_the_line_and_column() {
    let app = spawn_app().await;
    let body = "{\"swing\": {\"club_speed_mph\": 100,\n  }}";
    let response = app
        .send_raw(Method::POST, "/couples", Some("application/json"), body)
        .await;
    let doc = problem(response, StatusCode::BAD_REQUEST).await;
    let detail = doc["detail"].as_str().unwrap();
    assert!(detail.contains("line 2 column 3"), "{detail}");
}

#[tokio::test]
async fn an_empty_or_truncated_json_body_is_a_400() {
    let app = spawn_app().await;
    for body in [
        "",
        "{\"swing\": {",
        "{\"swing\": {\"club_speed_mph\": 100}} trailing",
    ] {
        let response = app
            .send_raw(Method::POST, "/simulate", Some("application/json"), body)
            .await;
        problem(response, StatusCode::BAD_REQUEST).await;
    }
}

#[tokio::test]
async fn a_body_without_a_json_content_type_is_a_415() {
    let app = spawn_app().await;
    let body = r#"{"swing": {"club_speed_mph": 100}}"#;
    for content_type in [
        None,
        Some("text/plain"),
        Some("application/x-www-form-urlencoded"),
    ] {
        let response = app
            .send_raw(Method::POST, "/couples", content_type, body)
            .await;
        problem(response, StatusCode::UNSUPPORTED_MEDIA_TYPE).await;
    }
    // A charset parameter is fine.
    let response = app
        .send_raw(
            Method::POST,
            "/couples",
            Some("application/json; charset=utf-8"),
            body,
        )
        .await;
    assert_eq!(response.status(), StatusCode::OK);
}

#[tokio::test]
async fn a_body_over_8_mib_is_a_413() {
    let app = spawn_app().await;
    // Well-formed JSON, so only its size is wrong: 9 MiB of spaces inside an object.
    let mut body = String::from("{\"swings\": [");
    body.push_str(&" ".repeat(9 * 1024 * 1024));
    body.push_str("]}");
    for path in ["/couples", "/simulate", "/fit"] {
        let response = app
            .send_raw(Method::POST, path, Some("application/json"), body.clone())
            .await;
        problem(response, StatusCode::PAYLOAD_TOO_LARGE).await;
    }
}

#[tokio::test]
async fn an_unknown_route_is_a_404_problem() {
    let app = spawn_app().await;
    for path in ["/nope", "/couples/unknown", "/docs/no-such-asset.js"] {
        let doc = problem(app.get(path).await, StatusCode::NOT_FOUND).await;
        assert_eq!(doc["type"], "urn:nearimpact:problem:not-found");
    }
}

#[tokio::test]
async fn a_wrong_method_is_a_405_problem_that_lists_the_allowed_ones() {
    let app = spawn_app().await;
    for (method, path) in [
        (Method::DELETE, "/couples"),
        (Method::GET, "/simulate"),
        (Method::GET, "/fit"),
        (Method::POST, "/healthz"),
    ] {
        let response = app.send_raw(method, path, None, "").await;
        let allow = response
            .headers()
            .get(reqwest::header::ALLOW)
            .map(|v| v.to_str().unwrap().to_string());
        problem(response, StatusCode::METHOD_NOT_ALLOWED).await;
        assert!(allow.is_some(), "{path} has an Allow header");
    }
}

#[tokio::test]
async fn an_unknown_field_is_a_422_naming_it() {
    let typo = json!({"swing": {"club_speed_mph": 100, "xii": 1.0}});
    assert_eq!(couples_422(typo).await, ["swing.xii"]);
    let top = json!({"swing": {"club_speed_mph": 100}, "modle": {}});
    assert_eq!(couples_422(top).await, ["modle"]);
    let model = json!({"model": {"club_lenght_m": 1.0}, "swing": {"club_speed_mph": 100}});
    assert_eq!(couples_422(model).await, ["model.club_lenght_m"]);
    assert_eq!(query_422("club_speed_mph=100&xii=1").await, ["xii"]);
}

#[tokio::test]
async fn a_string_where_a_number_belongs_is_a_422_naming_the_field() {
    let body = json!({"swings": [
        {"club_speed_mph": 100}, {"club_speed_mph": 100}, {"club_speed_mph": 100},
        {"club_speed_mph": 100, "y_frac": "half"}
    ]});
    assert_eq!(couples_422(body).await, ["swings[3].y_frac"]);
    assert_eq!(query_422("club_speed_mph=fast").await, ["club_speed_mph"]);
}

#[tokio::test]
async fn a_missing_speed_is_a_422_naming_it() {
    assert_eq!(
        couples_422(json!({"swing": {"xi": 1.0}})).await,
        ["swing.club_speed_m_s"]
    );
    assert_eq!(query_422("xi=1").await, ["club_speed_m_s"]);
}

#[tokio::test]
async fn two_fields_of_one_unit_group_is_a_422_naming_both() {
    let speed = json!({"swing": {"club_speed_mph": 100, "club_speed_m_s": 44.704}});
    assert_eq!(
        couples_422(speed).await,
        ["swing.club_speed_m_s", "swing.club_speed_mph"]
    );
    let delta = json!({"swing": {"club_speed_mph": 100, "delta_m": 0.0762, "delta_in": 3}});
    assert_eq!(
        couples_422(delta).await,
        ["swing.delta_m", "swing.delta_in"]
    );
    assert_eq!(
        query_422("club_speed_mph=100&y_frac=0.5&y_in=3").await,
        ["y_in", "y_frac"]
    );
}

#[tokio::test]
async fn nan_and_infinity_in_a_query_are_422() {
    assert_eq!(query_422("club_speed_mph=100&xi=NaN").await, ["xi"]);
    assert_eq!(query_422("club_speed_mph=100&xi=inf").await, ["xi"]);
    assert_eq!(query_422("club_speed_mph=-inf").await, ["club_speed_mph"]);
    assert_eq!(query_422("club_speed_mph=100&y_frac=NaN").await, ["y_frac"]);
    assert_eq!(
        query_422("club_speed_mph=100&delta_in=infinity").await,
        ["delta_in"]
    );
}

#[tokio::test]
async fn a_negative_length_in_the_model_is_a_422_naming_it() {
    let body = json!({"model": {"arm_length_m": -0.7}, "swing": {"club_speed_mph": 100}});
    assert_eq!(couples_422(body).await, ["model.arm_length_m"]);
    let off_club = json!({"model": {"club_cm_distance_m": 2.0}, "swing": {"club_speed_mph": 100}});
    assert_eq!(couples_422(off_club).await, ["model.club_cm_distance_m"]);
}

#[tokio::test]
async fn y_past_the_end_of_the_line_is_a_422() {
    // y_max = 0.337 m = 13.28 in with the defaults.
    let metres = json!({"swing": {"club_speed_mph": 100, "y_m": 0.34}});
    assert_eq!(couples_422(metres).await, ["swing.y_m"]);
    let inches = json!({"swing": {"club_speed_mph": 100, "y_in": 13.5}});
    assert_eq!(couples_422(inches).await, ["swing.y_in"]);
    assert_eq!(
        query_422("club_speed_mph=100&y_frac=1.01").await,
        ["y_frac"]
    );
    assert_eq!(query_422("club_speed_mph=100&y_m=-0.01").await, ["y_m"]);
}

#[tokio::test]
async fn a_speed_xi_or_delta_out_of_range_is_a_422_naming_it() {
    assert_eq!(query_422("club_speed_mph=0").await, ["club_speed_mph"]);
    assert_eq!(query_422("club_speed_mph=100&xi=-1").await, ["xi"]);
    assert_eq!(query_422("club_speed_mph=100&delta_m=0").await, ["delta_m"]);
    // δ ≥ 2 R1 = 1.5288 m leaves no accessible line.
    assert_eq!(
        query_422("club_speed_mph=100&delta_in=61").await,
        ["delta_in"]
    );
}

#[tokio::test]
async fn aligned_arms_are_a_422_not_a_singular_answer() {
    // With δ = 1e-13 m the whole line lies at full extension: sin α ≈ 1e-6 and below.
    let fields = query_422("club_speed_mph=100&delta_m=1e-13&y_frac=0").await;
    assert_eq!(fields, ["delta_m"]);
}

#[tokio::test]
async fn inputs_too_large_for_double_precision_are_a_422_not_a_5xx() {
    assert_eq!(query_422("club_speed_m_s=1e200").await, ["club_speed_m_s"]);
    let tiny_xi = json!({"swing": {"club_speed_mph": 100, "xi": 1e-310}});
    let named = couples_422(tiny_xi).await;
    assert_eq!(named.len(), 1);
    assert!(named[0].starts_with("swing"), "{named:?}");
    let huge_club = json!({
        "model": {"club_length_m": 1e300, "club_cm_distance_m": 1e299, "arm_length_m": 1e300},
        "swing": {"club_speed_mph": 100, "delta_m": 1e299}
    });
    let app = spawn_app().await;
    let status = app.post_couples(&huge_club).await.status();
    assert!(
        status == StatusCode::OK || status == UNPROCESSABLE,
        "{status}"
    );
}
