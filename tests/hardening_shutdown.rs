//! The compiled binary's shutdown: on SIGTERM it closes its listener, lets the requests in
//! flight finish within the grace period, and exits 0; and its log lines carry request ids.

// Only the child-process helpers of the shared module are used here.
#[allow(dead_code)]
mod common;

use std::io::{Read, Write};
use std::net::TcpStream;
use std::process::Child;
use std::sync::mpsc::Receiver;
use std::thread;
use std::time::{Duration, Instant};

use common::{listening_addr, sigterm, start_binary};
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

/// One HTTP/1.1 request on its own connection; the status and the body. Blocking, so that the
/// tests need no runtime.
fn request(addr: &str, method: &str, path: &str, body: Option<&Value>) -> (u16, String) {
    let mut stream = TcpStream::connect(addr).expect("connect");
    stream.set_read_timeout(Some(PATIENCE)).unwrap();
    let body = body.map(Value::to_string).unwrap_or_default();
    write!(
        stream,
        "{method} {path} HTTP/1.1\r\nHost: {addr}\r\nContent-Type: application/json\r\n\
         Content-Length: {}\r\nConnection: close\r\n\r\n{body}",
        body.len()
    )
    .unwrap();
    let mut answer = String::new();
    stream.read_to_string(&mut answer).expect("read the answer");
    let status = answer
        .get(9..12)
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("not an HTTP answer: {answer}"));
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

#[test]
fn a_fit_in_flight_at_sigterm_is_answered_then_the_binary_exits_0() {
    let server = Server::start(&["--shutdown-grace-s", "60"]);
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
    server.log_until("draining");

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
    let server = Server::start(&["--shutdown-grace-s", "1"]);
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
    let server = Server::start(&[]);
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
