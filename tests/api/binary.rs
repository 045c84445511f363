//! The compiled binary: it binds, says where, serves, logs each request, and exits 0 on
//! SIGTERM.

use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::thread;
use std::time::Duration;

use crate::common::{listening_addr, sigterm, start_binary};

/// How long the binary may take to start and to stop.
const PATIENCE: Duration = Duration::from_secs(30);

#[tokio::test]
async fn the_binary_serves_until_sigterm_and_then_exits_0() {
    let (mut child, lines) = start_binary("text", &[]);
    let listening = lines
        .recv_timeout(PATIENCE)
        .expect("the binary logs a line at start");
    let addr = listening_addr(&listening);

    let client = reqwest::Client::new();
    let health = client
        .get(format!("http://{addr}/healthz"))
        .send()
        .await
        .expect("the binary answers");
    assert_eq!(health.status(), 200);
    assert_eq!(health.text().await.unwrap(), r#"{"status":"ok"}"#);

    let request_log = lines
        .recv_timeout(PATIENCE)
        .expect("a log line for the request");
    for part in ["GET", "/healthz", "200"] {
        assert!(request_log.contains(part), "{request_log}");
    }

    sigterm(&child);
    let (done_tx, done) = mpsc::channel();
    thread::spawn(move || {
        let _ = done_tx.send(child.wait());
    });
    let status = done
        .recv_timeout(PATIENCE)
        .expect("the binary stops after SIGTERM")
        .expect("wait for the binary");
    assert_eq!(status.code(), Some(0), "exit status after SIGTERM");
}

#[test]
fn the_healthcheck_mode_fails_when_nothing_listens() {
    // Port 9 (discard) on loopback: nothing of ours listens there.
    let status = Command::new(env!("CARGO_BIN_EXE_nearimpact"))
        .args(["--healthcheck", "--bind", "127.0.0.1:9"])
        .stderr(Stdio::null())
        .status()
        .expect("run the binary");
    assert_eq!(status.code(), Some(1));
}

#[tokio::test]
async fn the_healthcheck_mode_succeeds_against_a_live_server() {
    let app = crate::common::spawn_app().await;
    let port = app.base.rsplit(':').next().unwrap().to_string();
    let status = tokio::task::spawn_blocking(move || {
        Command::new(env!("CARGO_BIN_EXE_nearimpact"))
            .args(["--healthcheck", "--bind", &format!("0.0.0.0:{port}")])
            .status()
            .expect("run the binary")
    })
    .await
    .unwrap();
    assert_eq!(status.code(), Some(0));
}

#[test]
fn the_binary_logs_json_lines_when_asked() {
    let (mut child, lines) = start_binary("json", &[]);
    let first = lines.recv_timeout(PATIENCE).expect("a line at start");
    // SIGTERM at once, as a supervisor may: the handler is already installed.
    sigterm(&child);
    let status = child.wait().expect("wait for the binary");
    let record: serde_json::Value = serde_json::from_str(&first).expect("a JSON log line");
    let message = record["fields"]["message"].as_str().unwrap_or_default();
    assert!(
        message.starts_with("listening on http://127.0.0.1:"),
        "{first}"
    );
    assert_eq!(status.code(), Some(0));
}

#[test]
fn help_opens_with_what_the_program_is_and_version_prints_it() {
    let run = |flag: &str| {
        let output = Command::new(env!("CARGO_BIN_EXE_nearimpact"))
            .arg(flag)
            .output()
            .expect("run the binary");
        assert!(output.status.success(), "{flag}");
        String::from_utf8(output.stdout).expect("UTF-8")
    };
    let help = run("--help");
    assert_eq!(
        help.lines().next(),
        Some("HTTP service for the forces and torques on a golf club near impact (Grober 2020)"),
        "{help}"
    );
    assert!(!help.contains("# Example"), "{help}");
    assert_eq!(
        run("--version").trim(),
        format!("nearimpact {}", env!("CARGO_PKG_VERSION"))
    );
}

#[tokio::test]
async fn the_binary_binds_a_host_name() {
    let (mut child, lines) = start_binary("text", &["--bind", "localhost:0"]);
    let listening = lines
        .recv_timeout(PATIENCE)
        .expect("the binary logs a line at start");
    // `localhost` is a loopback address, IPv4 or IPv6 by the system's resolver.
    let addr: std::net::SocketAddr = listening_addr(&listening)
        .parse()
        .unwrap_or_else(|e| panic!("{listening}: {e}"));
    assert!(addr.ip().is_loopback(), "{listening}");
    let health = reqwest::get(format!("http://{addr}/healthz"))
        .await
        .expect("the binary answers");
    assert_eq!(health.status(), 200);
    sigterm(&child);
    assert_eq!(child.wait().expect("wait for the binary").code(), Some(0));
}

#[test]
fn a_port_taken_is_named_with_its_address_and_the_option_to_change_it() {
    let taken = std::net::TcpListener::bind("127.0.0.1:0").expect("a free port");
    let addr = taken.local_addr().unwrap();
    let output = Command::new(env!("CARGO_BIN_EXE_nearimpact"))
        .args(["--bind", &addr.to_string()])
        .env("RUST_LOG", "info")
        .output()
        .expect("run the binary");
    let log = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{log}");
    assert!(
        log.contains(&format!(
            "could not listen on {addr}: the address is already in use"
        )),
        "{log}"
    );
    assert!(log.contains("--bind HOST:PORT"), "{log}");
    // A server that never started did not stop.
    assert!(!log.contains("stopped"), "{log}");
    assert!(!log.contains("listening on"), "{log}");
}

#[test]
fn a_bind_without_a_port_or_with_an_unknown_name_is_refused_in_words() {
    let run = |bind: &str| {
        let output = Command::new(env!("CARGO_BIN_EXE_nearimpact"))
            .args(["--bind", bind])
            .output()
            .expect("run the binary");
        let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
        (output.status.code(), stderr)
    };
    let (code, stderr) = run("localhost");
    assert_eq!(code, Some(2), "{stderr}");
    assert!(
        stderr.contains("`localhost` has no port: give HOST:PORT"),
        "{stderr}"
    );
    // `.invalid` never resolves (RFC 6761).
    let (code, stderr) = run("nowhere.invalid:8080");
    assert_eq!(code, Some(1), "{stderr}");
    assert!(
        stderr.contains(
            "could not listen on nowhere.invalid:8080: `nowhere.invalid` does not resolve"
        ),
        "{stderr}"
    );
}

#[tokio::test]
async fn version_says_what_is_running_and_the_commit_it_was_built_from() {
    let app = crate::common::spawn_app().await;
    let answer = crate::common::ok_json(app.get("/version").await).await;
    assert_eq!(answer["name"], "nearimpact");
    assert_eq!(answer["version"], env!("CARGO_PKG_VERSION"));
    // The test binary and the service were built from this checkout, after its last commit.
    let head = Command::new("git")
        .args(["rev-parse", "--verify", "HEAD"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .ok()
        .filter(|out| out.status.success())
        .map(|out| String::from_utf8_lossy(&out.stdout).trim().to_string());
    match head {
        Some(head) => assert_eq!(answer["commit"], head.as_str(), "{answer}"),
        // No git here: the build could not ask it either (unless told at build time).
        None => assert!(
            answer.get("commit").is_none() || option_env!("NEARIMPACT_GIT_COMMIT").is_some(),
            "{answer}"
        ),
    }
}
