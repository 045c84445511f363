//! The compiled binary's shutdown: on SIGTERM it drains for the drain delay (`/readyz` 503,
//! new connections still served, answers closing their connections), then closes its
//! listener, lets the requests in flight finish within the grace period, and exits 0; a second
//! signal ends the delay; and its log lines carry request ids.

// Only the child-process helpers of the shared module are used here.
#[allow(dead_code)]
mod common;

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::process::Child;
use std::sync::mpsc::Receiver;
use std::thread;
use std::time::{Duration, Instant};

use common::{listening_addr, send_signal, sigterm, start_binary};
use serde_json::{json, Value};

/// How long the binary may take to start, to answer and to stop before a test fails instead
/// of hanging.
const PATIENCE: Duration = Duration::from_secs(60);

/// The running binary, its address, and its log lines as they come.
struct Server {
    child: Child,
    addr: String,
    log: Receiver<String>,
}

impl Server {
    fn start(args: &[&str]) -> Server {
        let (child, log) = start_binary("text", args);
        let first = log.recv_timeout(PATIENCE).expect("a line at start");
        let addr = listening_addr(&first);
        Server { child, addr, log }
    }

    fn terminate(&self) {
        sigterm(&self.child);
    }

    /// The exit code, waiting at most `PATIENCE`.
    fn exit_code(mut self) -> (Option<i32>, Vec<String>) {
        let started = Instant::now();
        loop {
            if let Some(status) = self.child.try_wait().expect("wait for the binary") {
                return (status.code(), self.log.try_iter().collect());
            }
            assert!(started.elapsed() < PATIENCE, "the binary did not exit");
            thread::sleep(Duration::from_millis(20));
        }
    }

    /// The log lines until one contains `needle` (that one included).
    fn log_until(&self, needle: &str) -> Vec<String> {
        let mut lines = Vec::new();
        loop {
            let line = self
                .log
                .recv_timeout(PATIENCE)
                .unwrap_or_else(|_| panic!("no log line with `{needle}` after {lines:?}"));
            let found = line.contains(needle);
            lines.push(line);
            if found {
                return lines;
            }
        }
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        // A failed assertion must not leave the binary running.
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Writes one HTTP/1.1 request on `stream`, with `Connection: close` if `close`.
fn send(stream: &mut TcpStream, method: &str, path: &str, body: Option<&Value>, close: bool) {
    let body = body.map(Value::to_string).unwrap_or_default();
    let connection = if close { "Connection: close\r\n" } else { "" };
    write!(
        stream,
        "{method} {path} HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n\
         Content-Length: {}\r\n{connection}\r\n{body}",
        body.len()
    )
    .unwrap();
}

/// The status code of an answer that starts with `answer`.
fn status_of(answer: &str) -> u16 {
    answer
        .get(9..12)
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("not an HTTP answer: {answer:?}"))
}

/// One HTTP/1.1 request on its own connection; the status and the body. Blocking, so that the
/// tests need no runtime.
fn request(addr: &str, method: &str, path: &str, body: Option<&Value>) -> (u16, String) {
    let mut stream = TcpStream::connect(addr).expect("connect");
    stream.set_read_timeout(Some(PATIENCE)).unwrap();
    send(&mut stream, method, path, body, true);
    let mut answer = String::new();
    stream.read_to_string(&mut answer).expect("read the answer");
    let status = status_of(&answer);
    let body = answer
        .split_once("\r\n\r\n")
        .map(|(_, body)| body.to_string())
        .unwrap_or_default();
    (status, body)
}

/// Waits until `GET /readyz` says a heavy computation is running.
fn wait_until_computing(addr: &str) {
    let started = Instant::now();
    loop {
        let (_, body) = request(addr, "GET", "/readyz", None);
        let ready: Value = serde_json::from_str(&body).expect("a JSON readiness");
        if ready["heavy_running"] == 1 {
            return;
        }
        assert!(started.elapsed() < PATIENCE, "the fit never started");
        thread::sleep(Duration::from_millis(5));
    }
}

/// An answer read off a connection that stays open: its status, its headers (names in lower
/// case) and its body.
struct Answer {
    status: u16,
    headers: Vec<(String, String)>,
    body: String,
}

impl Answer {
    fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_str())
    }
}

/// A connection for several requests, with reads bounded by `PATIENCE`.
fn keep_alive(addr: &str) -> TcpStream {
    let stream = TcpStream::connect(addr).expect("connect");
    stream.set_read_timeout(Some(PATIENCE)).unwrap();
    stream
}

/// One HTTP/1.1 request on `stream`, asking nothing of the connection (HTTP/1.1 keeps it
/// open by default), and its answer, whose body has a `Content-Length`.
fn ask(stream: &mut TcpStream, method: &str, path: &str, body: Option<&Value>) -> Answer {
    send(stream, method, path, body, false);
    // The server sends nothing past this answer, so the reader buffers nothing of the next.
    let mut reader = BufReader::new(&*stream);
    let mut status_line = String::new();
    reader.read_line(&mut status_line).expect("a status line");
    let status = status_of(&status_line);
    let mut headers = Vec::new();
    loop {
        let mut line = String::new();
        reader.read_line(&mut line).expect("a header line");
        let line = line.trim_end();
        if line.is_empty() {
            break;
        }
        let (name, value) = line.split_once(':').expect("a header");
        headers.push((name.to_ascii_lowercase(), value.trim().to_string()));
    }
    let mut answer = Answer {
        status,
        headers,
        body: String::new(),
    };
    let length: usize = answer
        .header("content-length")
        .and_then(|v| v.parse().ok())
        .expect("a Content-Length");
    let mut bytes = vec![0; length];
    reader.read_exact(&mut bytes).expect("the body");
    answer.body = String::from_utf8(bytes).expect("a text body");
    answer
}

/// Whether the server has closed `stream`: a read sees its end (or a reset).
fn closed_by_server(stream: &mut TcpStream) -> bool {
    let mut byte = [0; 1];
    match stream.read(&mut byte) {
        Ok(0) => true,
        Ok(_) => false,
        Err(err) => err.kind() == std::io::ErrorKind::ConnectionReset,
    }
}

/// The section VII swing of the paper (100 mph, `ξ = 1`, half way along the line), whose
/// couple at the hands is −43.39 N m (docs/model.md).
const SECTION_VII: &str = "/couples?club_speed_mph=100&xi=1&y_frac=0.5";

#[test]
fn a_fit_in_flight_at_sigterm_is_answered_then_the_binary_exits_0() {
    let server = Server::start(&["--drain-delay-s", "0", "--shutdown-grace-s", "60"]);
    let addr = server.addr.clone();
    // At the default cell limit: 4 δ × 1000 ξ × 1000 y = 4,000,000 cells, with the error
    // surface, so that the answer is still being computed when SIGTERM arrives.
    let fit = json!({
        "measured": {"force_n": 456.0, "moment_of_force_n_m": 55.8, "k_alpha_n_m": -59.1,
                     "club_speed_mph": 116.5},
        "search": {"delta_in": [2.0, 3.0, 4.0, 5.0],
                   "xi": {"min": 0.6, "max": 1.4, "steps": 1000},
                   "y_frac": {"min": 0.0, "max": 1.0, "steps": 1000}},
        "include_grid": true
    });
    let in_flight = {
        let addr = addr.clone();
        thread::spawn(move || request(&addr, "POST", "/fit", Some(&fit)))
    };
    wait_until_computing(&addr);
    server.terminate();
    server.log_until("the listener is closed");

    // The listener is closed: a new connection is refused...
    let refused = TcpStream::connect(&addr);
    assert!(
        refused.is_err(),
        "a new connection was accepted after SIGTERM"
    );
    // ...while the fit in flight is answered in full.
    let (status, body) = in_flight.join().expect("the client thread");
    assert_eq!(status, 200, "{}", &body[..body.len().min(500)]);
    let answer: Value = serde_json::from_str(&body).expect("a whole JSON answer");
    assert_eq!(answer["cells_evaluated"], 4_000_000);
    assert_eq!(answer["grid"].as_array().map(Vec::len), Some(4));

    let (code, log) = server.exit_code();
    assert_eq!(code, Some(0), "{log:?}");
    assert!(
        log.iter()
            .any(|l| l.contains("every request in flight was answered")),
        "{log:?}"
    );
}

#[test]
fn a_request_still_open_when_the_grace_period_ends_is_dropped_and_the_binary_exits_0() {
    let server = Server::start(&["--drain-delay-s", "0", "--shutdown-grace-s", "1"]);
    // A request whose body never comes: it stays in flight until the request timeout (30 s
    // by default), far past the grace period.
    let mut stalled = TcpStream::connect(&server.addr).expect("connect");
    stalled.set_read_timeout(Some(PATIENCE)).unwrap();
    write!(
        stalled,
        "POST /fit HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n\
         Content-Length: 100\r\n\r\n{{"
    )
    .unwrap();
    // Its log line is written only with the answer; the in-flight gauge shows it arrived.
    let started = Instant::now();
    loop {
        let (_, metrics) = request(&server.addr, "GET", "/metrics", None);
        // This `GET /metrics` and the stalled request.
        if metrics.contains("nearimpact_http_requests_in_flight 2\n") {
            break;
        }
        assert!(
            started.elapsed() < PATIENCE,
            "the stalled request never arrived"
        );
        thread::sleep(Duration::from_millis(5));
    }
    server.terminate();
    let (code, log) = server.exit_code();
    assert_eq!(code, Some(0), "{log:?}");
    assert!(
        log.iter().any(|l| l.contains("grace period is over")),
        "{log:?}"
    );
    // The stalled client's connection was closed without an answer.
    let mut rest = String::new();
    let read = stalled.read_to_string(&mut rest);
    assert!(read.is_err() || rest.is_empty(), "{rest}");
}

#[test]
fn every_log_line_of_a_request_carries_its_id() {
    let server = Server::start(&["--drain-delay-s", "0"]);
    let mut stream = TcpStream::connect(&server.addr).expect("connect");
    write!(
        stream,
        "GET /couples?xi=-1 HTTP/1.1\r\nHost: x\r\nX-Request-Id: trace-7f3a\r\n\
         Connection: close\r\n\r\n"
    )
    .unwrap();
    let mut answer = String::new();
    stream.read_to_string(&mut answer).unwrap();
    assert!(
        answer
            .to_ascii_lowercase()
            .contains("x-request-id: trace-7f3a"),
        "{answer}"
    );
    let line = server.log_until("/couples").pop().unwrap();
    for part in ["trace-7f3a", "GET", "422"] {
        assert!(line.contains(part), "{line}");
    }
    server.terminate();
    assert_eq!(server.exit_code().0, Some(0));
}

#[test]
fn during_the_drain_delay_new_connections_are_served_readyz_is_503_and_answers_close_their_connections(
) {
    // A delay far longer than the test's patience: the binary exits in time only because the
    // second signal ends the delay.
    let server = Server::start(&["--drain-delay-s", "600"]);
    let addr = server.addr.clone();
    let mut opened_before = keep_alive(&addr);
    let first = ask(&mut opened_before, "GET", "/healthz", None);
    assert_eq!(first.status, 200);
    assert_eq!(first.header("connection"), None, "{:?}", first.headers);

    server.terminate();
    server.log_until("draining");

    // A connection opened after SIGTERM is accepted and served as usual; its answer closes it.
    let mut opened_after = keep_alive(&addr);
    let couples = ask(&mut opened_after, "GET", SECTION_VII, None);
    assert_eq!(couples.status, 200, "{}", couples.body);
    let state: Value = serde_json::from_str(&couples.body).expect("an impact state");
    let k_alpha = state["k_alpha_n_m"].as_f64().expect("k_alpha_n_m");
    assert!((k_alpha + 43.39).abs() < 0.01, "{k_alpha}");
    assert_eq!(couples.header("connection"), Some("close"));
    assert!(closed_by_server(&mut opened_after));

    // Readiness turns 503 while every other route answers as usual, heavy work included.
    let (status, body) = request(&addr, "GET", "/readyz", None);
    assert_eq!(status, 503, "{body}");
    let readiness: Value = serde_json::from_str(&body).expect("a JSON readiness");
    assert_eq!(readiness["status"], "draining");
    assert_eq!(request(&addr, "GET", "/healthz", None).0, 200);
    let fit = json!({"measured": {"force_n": 456.0, "moment_of_force_n_m": 55.8,
                                  "k_alpha_n_m": -59.1, "club_speed_mph": 116.5}});
    let (status, body) = request(&addr, "POST", "/fit", Some(&fit));
    assert_eq!(status, 200, "{body}");

    // The connection opened before SIGTERM is not cut: its next request is answered, and
    // that answer closes it.
    let model = ask(&mut opened_before, "GET", "/model", None);
    assert_eq!(model.status, 200, "{}", model.body);
    assert_eq!(model.header("connection"), Some("close"));
    assert!(closed_by_server(&mut opened_before));

    // A second signal, SIGINT this time, ends the delay: the listener closes, the binary
    // exits 0.
    send_signal(&server.child, "INT");
    server.log_until("the drain delay is cut short");
    server.log_until("the listener is closed");
    assert!(
        TcpStream::connect(&addr).is_err(),
        "a new connection was accepted after the drain delay"
    );
    let (code, log) = server.exit_code();
    assert_eq!(code, Some(0), "{log:?}");
}

#[test]
fn when_the_drain_delay_runs_out_the_listener_closes_idle_connections_are_closed_and_the_binary_exits_0(
) {
    let server = Server::start(&["--drain-delay-s", "1"]);
    let addr = server.addr.clone();
    let mut idle = keep_alive(&addr);
    assert_eq!(ask(&mut idle, "GET", "/healthz", None).status, 200);

    send_signal(&server.child, "INT");
    let lines = server.log_until("the listener is closed");
    assert!(
        !lines.iter().any(|l| l.contains("cut short")),
        "one signal, yet the delay was cut short: {lines:?}"
    );
    assert!(
        TcpStream::connect(&addr).is_err(),
        "a new connection was accepted after the drain delay"
    );
    // A connection left idle through the delay is closed with the listener.
    assert!(closed_by_server(&mut idle));
    let (code, log) = server.exit_code();
    assert_eq!(code, Some(0), "{log:?}");
}

/// An HTTP/2 connection over plain TCP (prior knowledge), driven on its own task; the task's
/// handle ends when the connection does.
async fn http2_connect(
    addr: &str,
) -> (
    h2::client::SendRequest<axum::body::Bytes>,
    tokio::task::JoinHandle<Result<(), h2::Error>>,
) {
    let tcp = tokio::net::TcpStream::connect(addr).await.expect("connect");
    let (client, connection) = h2::client::handshake(tcp)
        .await
        .expect("an HTTP/2 handshake");
    (client, tokio::spawn(connection))
}

/// The status of `GET path` on an HTTP/2 connection.
async fn http2_get(
    client: &mut h2::client::SendRequest<axum::body::Bytes>,
    addr: &str,
    path: &str,
) -> Result<u16, h2::Error> {
    let request = axum::http::Request::get(format!("http://{addr}{path}"))
        .body(())
        .unwrap();
    let (response, _) = client.clone().ready().await?.send_request(request, true)?;
    Ok(response.await?.status().as_u16())
}

/// Whether `connection` ends within `PATIENCE` (the server's GOAWAY with no error, then the
/// end of the stream).
async fn ends_cleanly(connection: tokio::task::JoinHandle<Result<(), h2::Error>>) -> bool {
    match tokio::time::timeout(PATIENCE, connection).await {
        Ok(Ok(Ok(()))) => true,
        Ok(Ok(Err(err))) => err.is_go_away() && err.reason() == Some(h2::Reason::NO_ERROR),
        Ok(Err(_)) | Err(_) => false,
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn during_the_drain_delay_http2_connections_are_sent_goaway_and_new_ones_are_served() {
    let server = Server::start(&["--drain-delay-s", "600"]);
    let addr = server.addr.clone();
    let (mut used, used_connection) = http2_connect(&addr).await;
    assert_eq!(http2_get(&mut used, &addr, "/healthz").await.unwrap(), 200);

    server.terminate();
    tokio::task::block_in_place(|| server.log_until("draining"));

    // The connection that carried a request before SIGTERM is told to go away.
    assert!(
        ends_cleanly(used_connection).await,
        "no GOAWAY for the used connection"
    );
    // A new one is served as usual, and told to go away after its first request.
    let (mut fresh, fresh_connection) = http2_connect(&addr).await;
    assert_eq!(
        http2_get(&mut fresh, &addr, SECTION_VII).await.unwrap(),
        200
    );
    assert!(
        ends_cleanly(fresh_connection).await,
        "no GOAWAY for the new connection"
    );

    send_signal(&server.child, "TERM");
    let (code, log) = tokio::task::block_in_place(|| server.exit_code());
    assert_eq!(code, Some(0), "{log:?}");
}
