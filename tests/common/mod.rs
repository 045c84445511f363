//! The one helper every integration test uses: a real server on a free local port and a client
//! with one method per endpoint; and, for the tests of the compiled binary, that binary as a
//! child process with its log lines.

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{self, Receiver};
use std::thread;
use std::time::Duration;

use nearimpact::Config;
use reqwest::{Method, Response, StatusCode};
use serde_json::Value;

/// A running service and a client for it.
pub struct TestApp {
    /// `http://127.0.0.1:PORT`.
    pub base: String,
    pub client: reqwest::Client,
}

/// The service with the default configuration, on `127.0.0.1:0`.
pub async fn spawn_app() -> TestApp {
    spawn_app_with(Config::default()).await
}

/// The service with `config`, on `127.0.0.1:0`. It stops with the test's runtime.
pub async fn spawn_app_with(config: Config) -> TestApp {
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0")
        .await
        .expect("bind a free local port");
    let addr = listener.local_addr().expect("local address");
    tokio::spawn(nearimpact::run(
        listener,
        config,
        futures_util::stream::pending::<()>(),
    ));
    let client = reqwest::Client::builder()
        .timeout(Duration::from_secs(120))
        .build()
        .expect("build the HTTP client");
    TestApp {
        base: format!("http://{addr}"),
        client,
    }
}

impl TestApp {
    pub fn url(&self, path: &str) -> String {
        format!("{}{path}", self.base)
    }

    pub async fn healthz(&self) -> Response {
        self.get("/healthz").await
    }

    pub async fn openapi_json(&self) -> Response {
        self.get("/openapi.json").await
    }

    pub async fn docs(&self, path: &str) -> Response {
        self.get(&format!("/docs{path}")).await
    }

    pub async fn model(&self) -> Response {
        self.get("/model").await
    }

    /// `GET /couples?{query}`.
    pub async fn get_couples(&self, query: &str) -> Response {
        self.get(&format!("/couples?{query}")).await
    }

    pub async fn post_couples(&self, body: &Value) -> Response {
        self.post_json("/couples", body).await
    }

    pub async fn simulate(&self, body: &Value) -> Response {
        self.post_json("/simulate", body).await
    }

    pub async fn fit(&self, body: &Value) -> Response {
        self.post_json("/fit", body).await
    }

    /// `POST /inverse` of a JSON body.
    #[allow(dead_code)] // used by the recorded-swing tests only
    pub async fn inverse(&self, body: &Value) -> Response {
        self.post_json("/inverse", body).await
    }

    /// `POST /inverse` of a file as the form's `file` part, with `request` (when given) as
    /// its `request` part, asking for `accept`.
    #[allow(dead_code)] // used by the recorded-swing tests only
    pub async fn inverse_file(
        &self,
        file: Vec<u8>,
        request: Option<&Value>,
        accept: &str,
    ) -> Response {
        let mut form = reqwest::multipart::Form::new().part(
            "file",
            reqwest::multipart::Part::bytes(file).file_name("recording"),
        );
        if let Some(request) = request {
            form = form.text("request", request.to_string());
        }
        self.client
            .post(self.url("/inverse"))
            .header(reqwest::header::ACCEPT, accept)
            .multipart(form)
            .send()
            .await
            .expect("the server answers")
    }

    /// `POST /inspect` of a file as the form's `file` part, with `request` (when given) as
    /// its `request` part, with `query` (e.g. `?points=true`), asking for `accept`.
    #[allow(dead_code)] // used by the inspection tests only
    pub async fn inspect_file(
        &self,
        file: Vec<u8>,
        request: Option<&Value>,
        query: &str,
        accept: &str,
    ) -> Response {
        let mut form = reqwest::multipart::Form::new().part(
            "file",
            reqwest::multipart::Part::bytes(file).file_name("recording"),
        );
        if let Some(request) = request {
            form = form.text("request", request.to_string());
        }
        self.client
            .post(self.url(&format!("/inspect{query}")))
            .header(reqwest::header::ACCEPT, accept)
            .multipart(form)
            .send()
            .await
            .expect("the server answers")
    }

    /// `POST /inspect` of a file as the body itself, declared as `content_type`.
    #[allow(dead_code)] // used by the inspection tests only
    pub async fn inspect_body(&self, file: Vec<u8>, content_type: &str, query: &str) -> Response {
        self.send_raw(
            Method::POST,
            &format!("/inspect{query}"),
            Some(content_type),
            file,
        )
        .await
    }

    /// `POST /couples/sweep`.
    #[allow(dead_code)] // used by the tables-and-pictures tests only
    pub async fn sweep(&self, body: &Value) -> Response {
        self.post_json("/couples/sweep", body).await
    }

    /// A JSON `POST` to `path` (with its query) that asks for `accept`.
    #[allow(dead_code)] // used by the tables-and-pictures tests only
    pub async fn post_accepting(&self, path: &str, body: &Value, accept: &str) -> Response {
        self.client
            .post(self.url(path))
            .header(reqwest::header::ACCEPT, accept)
            .json(body)
            .send()
            .await
            .expect("the server answers")
    }

    pub async fn get(&self, path: &str) -> Response {
        self.client
            .get(self.url(path))
            .send()
            .await
            .expect("the server answers")
    }

    pub async fn post_json(&self, path: &str, body: &Value) -> Response {
        self.client
            .post(self.url(path))
            .json(body)
            .send()
            .await
            .expect("the server answers")
    }

    /// A request with a raw body and an optional `Content-Type`.
    pub async fn send_raw(
        &self,
        method: Method,
        path: &str,
        content_type: Option<&str>,
        body: impl Into<reqwest::Body>,
    ) -> Response {
        let mut request = self.client.request(method, self.url(path)).body(body);
        if let Some(content_type) = content_type {
            request = request.header(reqwest::header::CONTENT_TYPE, content_type);
        }
        request.send().await.expect("the server answers")
    }
}

/// The JSON body of a 200 answer.
pub async fn ok_json(response: Response) -> Value {
    let status = response.status();
    let text = response.text().await.expect("a body");
    assert_eq!(status, StatusCode::OK, "expected 200, got {status}: {text}");
    serde_json::from_str(&text).expect("a JSON body")
}

/// The problem document of an error answer, checked for its media type and shape.
pub async fn problem(response: Response, expected: StatusCode) -> Value {
    let status = response.status();
    let content_type = response
        .headers()
        .get(reqwest::header::CONTENT_TYPE)
        .map(|v| v.to_str().unwrap_or_default().to_string());
    let text = response.text().await.expect("a body");
    assert_eq!(status, expected, "body: {text}");
    assert_eq!(
        content_type.as_deref(),
        Some("application/problem+json"),
        "body: {text}"
    );
    let doc: Value = serde_json::from_str(&text).expect("a JSON problem document");
    assert_eq!(doc["status"], expected.as_u16(), "{doc}");
    for key in ["type", "title", "detail"] {
        assert!(doc[key].is_string(), "problem lacks `{key}`: {doc}");
    }
    assert!(doc["errors"].is_array(), "problem lacks `errors`: {doc}");
    doc
}

/// The `field` of each entry of a problem's `errors`.
pub fn fields(problem: &Value) -> Vec<String> {
    problem["errors"]
        .as_array()
        .map(|errors| {
            errors
                .iter()
                .map(|e| e["field"].as_str().unwrap_or_default().to_string())
                .collect()
        })
        .unwrap_or_default()
}

/// The number at `key` of a JSON object.
pub fn num(value: &Value, key: &str) -> f64 {
    value[key]
        .as_f64()
        .unwrap_or_else(|| panic!("`{key}` is not a number in {value}"))
}

/// The compiled `nearimpact` binary, started with `--bind 127.0.0.1:0` (unless `args` binds
/// elsewhere), `--log-format {log_format}`, `RUST_LOG=info` and then `args`; and its log
/// (stderr) lines as they come.
///
/// The log is read on a thread, so that a test waiting with `recv_timeout` fails on a silent
/// binary instead of hanging.
#[allow(dead_code)] // used by the tests of the compiled binary only
pub fn start_binary(log_format: &str, args: &[&str]) -> (Child, Receiver<String>) {
    // `args` may give its own `--bind`, which may be given once.
    let bind: &[&str] = match args.contains(&"--bind") {
        true => &[],
        false => &["--bind", "127.0.0.1:0"],
    };
    let mut child = Command::new(env!("CARGO_BIN_EXE_nearimpact"))
        .args(bind)
        .args(["--log-format", log_format])
        .args(args)
        .env("RUST_LOG", "info")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start the binary");
    let stderr = child.stderr.take().expect("the binary's stderr");
    let (tx, log) = mpsc::channel();
    thread::spawn(move || {
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    (child, log)
}

/// The address (`HOST:PORT`) of the binary's first text log line, `… listening on
/// http://HOST:PORT`.
#[allow(dead_code)] // used by the tests of the compiled binary only
pub fn listening_addr(first: &str) -> String {
    first
        .split("listening on http://")
        .nth(1)
        .unwrap_or_else(|| panic!("the first line says where it listens: {first}"))
        .trim()
        .to_string()
}

/// Sends SIGTERM to `child` (with `kill -TERM`, as a supervisor would).
#[allow(dead_code)] // used by the tests of the compiled binary only
pub fn sigterm(child: &Child) {
    send_signal(child, "TERM");
}

/// Sends the signal `name` (`TERM`, `INT`) to `child` with `kill`.
#[allow(dead_code)] // used by the tests of the compiled binary only
pub fn send_signal(child: &Child, name: &str) {
    let kill = Command::new("kill")
        .args([&format!("-{name}"), &child.id().to_string()])
        .status()
        .expect("run kill");
    assert!(kill.success());
}
