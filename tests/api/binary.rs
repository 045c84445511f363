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
