//! The service under load and misuse: request ids, metrics, readiness, the admission gate for
//! heavy work, and the limits on slow clients. Each test starts the real service on
//! `127.0.0.1:0`.
//!
//! Expected values come from the requests the tests make (three `GET /healthz` are counted as
//! three), from the configuration they set (a gate of one running place and one waiting place
//! sheds the third heavy request), or from the definition of a quantity (a fit over 2 δ × 3 ξ
//! × 4 y evaluates 24 cells).

#[allow(dead_code)] // each test binary uses its own part of the shared helper
#[path = "common/mod.rs"]
mod common;

use std::time::Duration;

use common::{ok_json, problem, spawn_app, spawn_app_with, TestApp};
use nearimpact::Config;
use reqwest::StatusCode;
use serde_json::{json, Value};
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::TcpStream;

/// How long a test waits for something that must happen, before failing instead of hanging.
const PATIENCE: Duration = Duration::from_secs(60);

/// MacKenzie's golfer (the paper's section VIII) searched over `delta_in` × `xi_steps` ×
/// `y_steps` grid cells.
fn fit_body(delta_in: &[f64], xi_steps: usize, y_steps: usize) -> Value {
    json!({
        "measured": {"force_n": 456.0, "moment_of_force_n_m": 55.8, "k_alpha_n_m": -59.1,
                     "club_speed_mph": 116.5},
        "search": {"delta_in": delta_in,
                   "xi": {"min": 0.6, "max": 1.4, "steps": xi_steps},
                   "y_frac": {"min": 0.0, "max": 1.0, "steps": y_steps}}
    })
}

/// A fit at the default cell limit: 4 δ × 1000 ξ × 1000 y = 4,000,000 cells, which takes the
/// service a while.
fn big_fit() -> Value {
    fit_body(&[2.0, 3.0, 4.0, 5.0], 1000, 1000)
}

/// The value of the sample whose name and labels are `series` in a Prometheus text body.
fn sample(metrics: &str, series: &str) -> Option<f64> {
    metrics
        .lines()
        .find_map(|line| line.strip_prefix(series)?.strip_prefix(' '))
        .and_then(|value| value.parse().ok())
}

async fn metrics_text(app: &TestApp) -> String {
    let response = app.get("/metrics").await;
    assert_eq!(response.status(), StatusCode::OK);
    assert_eq!(
        response.headers()["content-type"],
        "text/plain; version=0.0.4; charset=utf-8"
    );
    response.text().await.unwrap()
}

async fn readiness(app: &TestApp) -> Value {
    ok_json(app.get("/readyz").await).await
}

/// Polls `/readyz` until `key` reaches `value`.
async fn wait_for_gate(app: &TestApp, key: &str, value: u64) {
    tokio::time::timeout(PATIENCE, async {
        loop {
            if readiness(app).await[key] == value {
                return;
            }
            tokio::time::sleep(Duration::from_millis(5)).await;
        }
    })
    .await
    .unwrap_or_else(|_| panic!("`{key}` never reached {value}"));
}

/// Whether `id` has the shape of a UUID: 8-4-4-4-12 hexadecimal digits.
fn is_uuid(id: &str) -> bool {
    let groups: Vec<&str> = id.split('-').collect();
    groups.iter().map(|g| g.len()).eq([8, 4, 4, 4, 12])
        && groups
            .iter()
            .all(|g| g.chars().all(|c| c.is_ascii_hexdigit()))
}

#[tokio::test]
async fn every_response_carries_a_request_id_generated_or_echoed() {
    let app = spawn_app().await;
    let id_of = |response: &reqwest::Response| {
        response.headers()["x-request-id"]
            .to_str()
            .unwrap()
            .to_string()
    };
    let first = id_of(&app.healthz().await);
    let second = id_of(&app.healthz().await);
    assert!(is_uuid(&first), "{first}");
    assert_ne!(first, second, "each request gets its own id");

    // Errors carry it too: a 404, a 422, a 405.
    for response in [
        app.get("/nowhere").await,
        app.get_couples("xi=-1").await,
        app.send_raw(reqwest::Method::DELETE, "/fit", None, "")
            .await,
    ] {
        assert!(is_uuid(&id_of(&response)), "{}", response.status());
    }

    let sent = |id: &str| {
        app.client
            .get(app.url("/healthz"))
            .header("x-request-id", id)
            .send()
    };
    assert_eq!(id_of(&sent("trace-42").await.unwrap()), "trace-42");
    // An id with a space, or longer than 128 bytes, is not echoed: a new one is made.
    let spaced = id_of(&sent("two words").await.unwrap());
    assert!(is_uuid(&spaced), "{spaced}");
    let long = id_of(&sent(&"x".repeat(129)).await.unwrap());
    assert!(is_uuid(&long), "{long}");
    assert_eq!(
        id_of(&sent(&"x".repeat(128)).await.unwrap()),
        "x".repeat(128)
    );
}

#[tokio::test]
async fn metrics_count_requests_by_route_template_and_status() {
    let app = spawn_app().await;
    for _ in 0..3 {
        assert_eq!(app.healthz().await.status(), StatusCode::OK);
    }
    assert_eq!(
        app.get_couples("club_speed_mph=100").await.status(),
        StatusCode::OK
    );
    problem(
        app.get_couples("xi=-1").await,
        StatusCode::UNPROCESSABLE_ENTITY,
    )
    .await;
    problem(app.get("/nowhere").await, StatusCode::NOT_FOUND).await;
    // Swagger UI's assets count under its catch-all template, whatever the file.
    assert_eq!(
        app.get("/docs/swagger-initializer.js").await.status(),
        StatusCode::OK
    );
    problem(
        app.get("/docs/no-such-file.js").await,
        StatusCode::NOT_FOUND,
    )
    .await;
    let brew = reqwest::Method::from_bytes(b"BREW").unwrap();
    problem(
        app.send_raw(brew, "/healthz", None, "").await,
        StatusCode::METHOD_NOT_ALLOWED,
    )
    .await;
    // 2 δ × 3 ξ × 4 y = 24 cells.
    let fit = ok_json(app.fit(&fit_body(&[2.0, 3.0], 3, 4)).await).await;
    assert_eq!(fit["cells_evaluated"], 24);

    let text = metrics_text(&app).await;
    let requests = |method: &str, route: &str, status: u16| {
        sample(
            &text,
            &format!(
                "nearimpact_http_requests_total{{method=\"{method}\",route=\"{route}\",status=\"{status}\"}}"
            ),
        )
    };
    assert_eq!(requests("GET", "/healthz", 200), Some(3.0), "{text}");
    assert_eq!(requests("GET", "/couples", 200), Some(1.0));
    assert_eq!(requests("GET", "/couples", 422), Some(1.0));
    assert_eq!(requests("GET", "unmatched", 404), Some(1.0));
    assert_eq!(requests("GET", "/docs/{*rest}", 200), Some(1.0), "{text}");
    assert_eq!(requests("GET", "/docs/{*rest}", 404), Some(1.0), "{text}");
    // A method no route takes is counted as `other`, and its 405 under the route its path
    // matched.
    assert_eq!(requests("other", "/healthz", 405), Some(1.0), "{text}");
    assert_eq!(requests("POST", "/fit", 200), Some(1.0));
    let healthz_latency = |suffix: &str| {
        sample(
            &text,
            &format!("nearimpact_http_request_duration_seconds{suffix}{{route=\"/healthz\"}}"),
        )
    };
    // Three `GET`s and the `BREW`.
    assert_eq!(healthz_latency("_count"), Some(4.0));
    assert!(healthz_latency("_sum").unwrap() > 0.0);
    let all_healthz =
        "nearimpact_http_request_duration_seconds_bucket{route=\"/healthz\",le=\"+Inf\"}";
    assert_eq!(sample(&text, all_healthz), Some(4.0));
    assert_eq!(
        sample(&text, "nearimpact_fit_cells_evaluated_total"),
        Some(24.0)
    );
    // The one request in flight is this `GET /metrics`.
    assert_eq!(
        sample(&text, "nearimpact_http_requests_in_flight"),
        Some(1.0)
    );
    assert_eq!(sample(&text, "nearimpact_requests_shed_total"), Some(0.0));
}

#[tokio::test]
async fn readyz_reports_ready_and_the_size_of_the_gate() {
    let app = spawn_app_with(Config {
        heavy_running: 3,
        heavy_queue: Some(5),
        ..Config::default()
    })
    .await;
    let ready = readiness(&app).await;
    assert_eq!(
        ready,
        json!({"status": "ready", "heavy_running": 0, "heavy_waiting": 0,
               "heavy_running_places": 3, "heavy_queue_places": 5})
    );
    let text = metrics_text(&app).await;
    assert_eq!(
        sample(&text, "nearimpact_heavy_places{kind=\"running\"}"),
        Some(3.0)
    );
    assert_eq!(
        sample(&text, "nearimpact_heavy_places{kind=\"queue\"}"),
        Some(5.0)
    );
}

#[tokio::test]
async fn heavy_requests_past_the_gate_are_shed_at_once_while_light_ones_are_answered() {
    let app = std::sync::Arc::new(
        spawn_app_with(Config {
            heavy_running: 1,
            heavy_queue: Some(1),
            ..Config::default()
        })
        .await,
    );
    let spawn_fit = || {
        let app = std::sync::Arc::clone(&app);
        tokio::spawn(async move {
            let response = app.fit(&big_fit()).await;
            (response.status(), response.text().await.unwrap())
        })
    };
    // One fit computes, one waits: the gate is full.
    let running = spawn_fit();
    wait_for_gate(&app, "heavy_running", 1).await;
    let waiting = spawn_fit();
    wait_for_gate(&app, "heavy_waiting", 1).await;

    // Every kind of heavy request is shed...
    let simulate = json!({"swing": {"club_speed_mph": 100.0}});
    let batch = json!({"swings": [{"club_speed_mph": 100.0}, {"club_speed_mph": 90.0}]});
    let sweep = json!({"swing": {"club_speed_mph": 100.0}, "xi": [1.0]});
    for shed in [
        app.fit(&fit_body(&[3.0], 2, 2)).await,
        app.simulate(&simulate).await,
        app.post_couples(&batch).await,
        app.sweep(&sweep).await,
    ] {
        assert_eq!(shed.headers()["retry-after"], "1");
        let doc = problem(shed, StatusCode::SERVICE_UNAVAILABLE).await;
        assert_eq!(doc["type"], "urn:nearimpact:problem:overloaded");
    }
    // ...without waiting for a place: the request queued ahead of them still waits.
    assert!(!waiting.is_finished());

    // Light requests are answered meanwhile.
    assert_eq!(app.healthz().await.status(), StatusCode::OK);
    assert_eq!(readiness(&app).await["status"], "ready");
    ok_json(app.get_couples("club_speed_mph=100").await).await;
    let single = json!({"swing": {"club_speed_mph": 100.0}});
    ok_json(app.post_couples(&single).await).await;
    let text = metrics_text(&app).await;
    assert_eq!(sample(&text, "nearimpact_requests_shed_total"), Some(4.0));
    assert_eq!(sample(&text, "nearimpact_heavy_running"), Some(1.0));
    assert_eq!(sample(&text, "nearimpact_heavy_waiting"), Some(1.0));
    assert!(!waiting.is_finished());

    // The admitted fits both finish, in turn.
    for fit in [running, waiting] {
        let (status, body) = tokio::time::timeout(PATIENCE, fit).await.unwrap().unwrap();
        assert_eq!(status, StatusCode::OK, "{body}");
        let fit: Value = serde_json::from_str(&body).unwrap();
        assert_eq!(fit["cells_evaluated"], 4_000_000);
    }
    assert_eq!(readiness(&app).await["heavy_running"], 0);
}

/// The address of `app`, for raw connections.
fn addr(app: &TestApp) -> String {
    app.base.trim_start_matches("http://").to_string()
}

/// Everything the server sends on `stream` until it closes the connection.
async fn read_to_close(stream: &mut TcpStream) -> String {
    let mut answer = Vec::new();
    let read = tokio::time::timeout(PATIENCE, stream.read_to_end(&mut answer)).await;
    assert!(read.is_ok(), "the server kept the connection open");
    String::from_utf8_lossy(&answer).into_owned()
}

#[tokio::test]
async fn a_client_that_trickles_its_head_is_disconnected() {
    let app = spawn_app_with(Config {
        header_read_timeout: Duration::from_millis(500),
        ..Config::default()
    })
    .await;
    let mut stream = TcpStream::connect(addr(&app)).await.unwrap();
    // Half a head, then nothing: the final blank line never comes.
    stream
        .write_all(b"GET /healthz HTTP/1.1\r\nHost: x\r\n")
        .await
        .unwrap();
    let answer = read_to_close(&mut stream).await;
    // hyper either closes the connection silently or says 408 first.
    assert!(
        answer.is_empty() || answer.starts_with("HTTP/1.1 408"),
        "{answer}"
    );
    assert_eq!(app.healthz().await.status(), StatusCode::OK);
}

#[tokio::test]
async fn a_client_that_stalls_its_body_gets_a_503_after_the_request_timeout() {
    let app = spawn_app_with(Config {
        request_timeout: Duration::from_millis(500),
        ..Config::default()
    })
    .await;
    let mut stream = TcpStream::connect(addr(&app)).await.unwrap();
    // A body of 100 bytes is announced; 10 are sent.
    stream
        .write_all(
            b"POST /fit HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n\
              Content-Length: 100\r\nConnection: close\r\n\r\n{\"measured",
        )
        .await
        .unwrap();
    let answer = read_to_close(&mut stream).await;
    assert!(answer.starts_with("HTTP/1.1 503"), "{answer}");
    assert!(
        answer.contains("urn:nearimpact:problem:timeout"),
        "{answer}"
    );
}

#[tokio::test]
async fn connections_past_the_cap_wait_until_one_closes() {
    let app = spawn_app_with(Config {
        max_connections: 1,
        ..Config::default()
    })
    .await;
    let request = b"GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n";
    let mut first = TcpStream::connect(addr(&app)).await.unwrap();
    first.write_all(request).await.unwrap();
    let mut buffer = [0u8; 1024];
    let n = first.read(&mut buffer).await.unwrap();
    assert!(buffer[..n].starts_with(b"HTTP/1.1 200"));
    // The first connection stays open (keep-alive), so the second is not served...
    let mut second = TcpStream::connect(addr(&app)).await.unwrap();
    second.write_all(request).await.unwrap();
    let early = tokio::time::timeout(Duration::from_millis(300), second.read(&mut buffer)).await;
    assert!(early.is_err(), "served past the connection cap");
    // ...until the first closes.
    drop(first);
    let n = tokio::time::timeout(PATIENCE, second.read(&mut buffer))
        .await
        .expect("served once the first connection closed")
        .unwrap();
    assert!(buffer[..n].starts_with(b"HTTP/1.1 200"));
}

#[tokio::test]
async fn a_body_of_more_objects_than_any_batch_needs_is_refused_before_it_is_parsed() {
    let app = spawn_app_with(Config {
        max_batch: 100,
        ..Config::default()
    })
    .await;
    // 100 swings and the request around them: within the limit, answered.
    let swings = vec![json!({"club_speed_mph": 100.0}); 100];
    let batch = ok_json(app.post_couples(&json!({ "swings": swings })).await).await;
    assert_eq!(batch["results"].as_array().map(Vec::len), Some(100));
    // 100 + 64 objects in all is the most a body may hold; 165 are refused, whatever the
    // endpoint, before any of them is parsed.
    let empty = vec![json!({}); 164];
    for path in ["/couples", "/fit", "/simulate", "/couples/sweep"] {
        let doc = problem(
            app.post_json(path, &json!({ "swings": empty })).await,
            StatusCode::UNPROCESSABLE_ENTITY,
        )
        .await;
        assert_eq!(
            doc["type"], "urn:nearimpact:problem:limit-exceeded",
            "{path}"
        );
        assert_eq!(doc["errors"][0]["field"], "(body)");
        assert!(doc["detail"].as_str().unwrap().contains("max_batch = 100"));
    }
    // With one object fewer (164 in all) the body is parsed, and the batch limit answers.
    let doc = problem(
        app.post_couples(&json!({ "swings": vec![json!({}); 163] }))
            .await,
        StatusCode::UNPROCESSABLE_ENTITY,
    )
    .await;
    assert_eq!(doc["errors"][0]["field"], "swings");
}

#[tokio::test]
async fn a_client_that_stops_reading_a_large_answer_is_cut_off_and_frees_its_place() {
    let app = spawn_app_with(Config {
        heavy_running: 1,
        heavy_queue: Some(0),
        request_timeout: Duration::from_secs(3),
        ..Config::default()
    })
    .await;
    // The error surface of 4 δ × 500 ξ × 500 y = 1,000,000 cells: tens of MB of JSON, far
    // more than the sockets' buffers hold.
    let mut fit = fit_body(&[2.0, 3.0, 4.0, 5.0], 500, 500);
    fit["include_grid"] = json!(true);
    let body = fit.to_string();
    let mut stream = TcpStream::connect(addr(&app)).await.unwrap();
    stream
        .write_all(
            format!(
                "POST /fit HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n\
                 Content-Length: {}\r\n\r\n{body}",
                body.len()
            )
            .as_bytes(),
        )
        .await
        .unwrap();
    // Wait until the fit has been computed and its answer started (the middleware counts a
    // request when its head is ready), without reading a byte of it.
    let answered =
        "nearimpact_http_requests_total{method=\"POST\",route=\"/fit\",status=\"200\"} 1";
    tokio::time::timeout(PATIENCE, async {
        while !metrics_text(&app).await.contains(answered) {
            tokio::time::sleep(Duration::from_millis(10)).await;
        }
    })
    .await
    .expect("the fit is answered");
    // The computation is over, but its place is kept while its answer is unsent...
    let shed = app.fit(&fit_body(&[3.0], 2, 2)).await;
    problem(shed, StatusCode::SERVICE_UNAVAILABLE).await;
    // ...until the client has read nothing for the request timeout and is cut off.
    wait_for_gate(&app, "heavy_running", 0).await;
    ok_json(app.fit(&fit_body(&[3.0], 2, 2)).await).await;
    let mut received = Vec::new();
    let _ = tokio::time::timeout(PATIENCE, stream.read_to_end(&mut received)).await;
    let text = String::from_utf8_lossy(&received);
    let (head, rest) = text.split_once("\r\n\r\n").expect("the head was sent");
    let length: usize = head
        .lines()
        .find_map(|l| l.strip_prefix("content-length: "))
        .and_then(|v| v.trim().parse().ok())
        .expect("a content length");
    assert!(rest.len() < length, "the whole answer was sent");
}
