//! The coach's page at `GET /`: served from the binary with its content types, caching
//! validators and a Content-Security-Policy that forbids other origins; assets that refer to
//! no other origin and hold no inline code; left out of the OpenAPI document but counted in
//! the metrics under its own routes; and, last, the page itself in a real browser
//! (`tests/browser/page.test.mjs`).

#[allow(dead_code)] // each test binary uses its own part of the shared test code
#[path = "common/mod.rs"]
mod common;

use std::collections::BTreeSet;
use std::io::Write;
use std::path::{Path, PathBuf};

use common::{ok_json, problem, spawn_app, TestApp};
use reqwest::{header, StatusCode};

/// The page's own files, as the repository holds them.
const WEB: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/web");

/// What the page may weigh, all files together, uncompressed: it is for phones too. Raised
/// from 80 KiB with "A recorded swing" (its section; a C3D file's labels are the service's,
/// from `POST /inspect`); and from 100 KiB with "A launch-monitor session" (its section, and
/// the plot of Kα against club speed drawn on the page, as the service draws no figure of a
/// session, and the recorded golfer's geometry taken into it); and to 112 KiB with a recorded
/// swing's words following its standard errors (the sign of Kα said only where two standard
/// errors tell it, the model's agreement counted in them): 111.5 KB, 36.4 KB compressed.
const BUDGET_BYTES: usize = 112 * 1024;

/// The paths the page refers to: `src` and `href` attributes of the HTML, module imports
/// (`from "./x.js"`) of the scripts.
fn references(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for needle in ["src=\"", "href=\"", "from \""] {
        for (i, _) in text.match_indices(needle) {
            let rest = &text[i + needle.len()..];
            if let Some(end) = rest.find('"') {
                out.push(rest[..end].to_string());
            }
        }
    }
    out
}

/// Every path of the page, found by following its references from `/`, with its answer's
/// content type and body.
async fn crawl(app: &TestApp) -> Vec<(String, String, String)> {
    let mut seen = BTreeSet::new();
    let mut queue = vec!["/".to_string()];
    let mut out = Vec::new();
    while let Some(path) = queue.pop() {
        if !seen.insert(path.clone()) {
            continue;
        }
        let response = app.get(&path).await;
        assert_eq!(response.status(), StatusCode::OK, "{path}");
        let content_type = response.headers()[header::CONTENT_TYPE]
            .to_str()
            .unwrap()
            .to_string();
        let body = response.text().await.unwrap();
        for reference in references(&body) {
            // `/docs` is the API's documentation, linked from the page's footer; `#…` a
            // place on the page.
            if reference == "/docs" || reference.starts_with('#') {
                continue;
            }
            let resolved = match reference.strip_prefix("./") {
                Some(file) => format!("/page/{file}"),
                None => reference,
            };
            queue.push(resolved);
        }
        out.push((path, content_type, body));
    }
    out
}

#[tokio::test]
async fn the_page_is_served_at_the_root_as_html_with_a_policy_that_forbids_other_origins() {
    let app = spawn_app().await;
    let response = app.get("/").await;
    assert_eq!(response.status(), StatusCode::OK);
    let headers = response.headers().clone();
    assert_eq!(headers[header::CONTENT_TYPE], "text/html; charset=utf-8");
    let csp = headers[header::CONTENT_SECURITY_POLICY].to_str().unwrap();
    let directives: Vec<&str> = csp.split(';').map(str::trim).collect();
    assert!(directives.contains(&"default-src 'self'"), "{csp}");
    assert!(directives.contains(&"img-src 'self' blob:"), "{csp}");
    assert!(directives.contains(&"frame-ancestors 'none'"), "{csp}");
    // No directive lets in inline code, eval, or any other origin.
    for word in [
        "unsafe-inline",
        "unsafe-eval",
        "*",
        "http:",
        "https:",
        "data:",
    ] {
        assert!(
            !csp.split_whitespace().any(|w| w.trim_matches(';') == word)
                && !csp.contains(&format!("'{word}'")),
            "{csp} allows {word}"
        );
    }
    assert_eq!(headers[header::X_CONTENT_TYPE_OPTIONS], "nosniff");
    assert_eq!(headers["referrer-policy"], "no-referrer");
    assert_eq!(headers[header::CACHE_CONTROL], "no-cache");
    let html = response.text().await.unwrap();
    assert!(html.starts_with("<!doctype html>"), "{html}");
    assert!(html.contains("<html lang=\"en\">"));
    assert!(html.contains("name=\"viewport\""));
}

#[tokio::test]
async fn every_file_the_page_loads_is_served_with_its_content_type() {
    let app = spawn_app().await;
    let files = crawl(&app).await;
    let paths: Vec<&str> = files.iter().map(|(p, _, _)| p.as_str()).collect();
    for expected in [
        "/",
        "/page/style.css",
        "/page/icon.svg",
        "/page/app.js",
        "/page/swing.js",
        "/page/fit.js",
        "/page/recorded.js",
        "/page/shots.js",
    ] {
        assert!(paths.contains(&expected), "{expected} in {paths:?}");
    }
    for (path, content_type, _) in &files {
        let expected = match Path::new(path).extension().and_then(|e| e.to_str()) {
            None => "text/html; charset=utf-8",
            Some("js") => "text/javascript; charset=utf-8",
            Some("css") => "text/css; charset=utf-8",
            Some("svg") => "image/svg+xml",
            Some(other) => panic!("{path}: an unexpected kind of file, .{other}"),
        };
        assert_eq!(content_type, expected, "{path}");
    }
    // Every file of web/ is served: none is left behind, none is served that is not there.
    let on_disk = std::fs::read_dir(WEB).unwrap().count();
    assert_eq!(files.len(), on_disk, "{paths:?}");
}

#[tokio::test]
async fn the_files_refer_to_no_other_origin_and_hold_no_inline_code() {
    let app = spawn_app().await;
    for (path, _, body) in crawl(&app).await {
        // An SVG names its XML namespace with a URL, which is no request.
        let text = body.replace("xmlns=\"http://www.w3.org/2000/svg\"", "");
        for origin in ["http://", "https://", "\"//", "'//", "`//", "url("] {
            assert!(
                !text.contains(origin),
                "{path} refers to {origin}…, which could be another origin"
            );
        }
        for reference in references(&text) {
            assert!(
                ["/", "./", "#"].iter().any(|p| reference.starts_with(p)),
                "{path} refers to {reference}"
            );
        }
        if path == "/" {
            // The policy forbids inline scripts, inline styles and handlers in attributes; so
            // does the page.
            for (i, _) in text.match_indices("<script") {
                let tag = &text[i..i + text[i..].find('>').unwrap()];
                assert!(tag.contains(" src=\""), "an inline script: {tag}");
            }
            assert!(!text.contains("<style"), "an inline style sheet");
            assert!(!text.contains(" style=\""), "an inline style");
            assert!(
                !text
                    .split_whitespace()
                    .any(|w| w.starts_with("on") && w.contains("=\"")),
                "an event handler attribute"
            );
        }
    }
}

/// `GET path` with one more request header.
async fn get_with(
    app: &TestApp,
    path: &str,
    name: header::HeaderName,
    value: &str,
) -> reqwest::Response {
    app.client
        .get(app.url(path))
        .header(name, value)
        .send()
        .await
        .expect("the server answers")
}

#[tokio::test]
async fn an_unchanged_file_is_a_304_for_its_etag() {
    let app = spawn_app().await;
    for path in ["/", "/page/app.js"] {
        let response = app.get(path).await;
        let etag = response.headers()[header::ETAG].clone();
        assert!(etag.to_str().unwrap().starts_with("W/\""), "{etag:?}");
        let again = get_with(&app, path, header::IF_NONE_MATCH, etag.to_str().unwrap()).await;
        assert_eq!(again.status(), StatusCode::NOT_MODIFIED, "{path}");
        assert_eq!(again.headers()[header::ETAG], etag);
        assert!(again.bytes().await.unwrap().is_empty());
        let other = get_with(&app, path, header::IF_NONE_MATCH, "W/\"another\"").await;
        assert_eq!(other.status(), StatusCode::OK, "{path}");
    }
    // Different files, different validators.
    let a = app.get("/").await.headers()[header::ETAG].clone();
    let b = app.get("/page/app.js").await.headers()[header::ETAG].clone();
    assert_ne!(a, b);
}

#[tokio::test]
async fn the_page_is_compressed_for_clients_that_ask_and_is_light() {
    let app = spawn_app().await;
    let mut total = 0;
    let mut compressed = 0;
    for (path, _, body) in crawl(&app).await {
        total += body.len();
        let gzip = get_with(&app, &path, header::ACCEPT_ENCODING, "gzip").await;
        assert_eq!(gzip.status(), StatusCode::OK, "{path}");
        if gzip.headers().get(header::CONTENT_ENCODING).is_some() {
            assert_eq!(gzip.headers()[header::CONTENT_ENCODING], "gzip", "{path}");
        }
        compressed += gzip.bytes().await.unwrap().len();
    }
    // Written past the test harness's capture, so that `cargo test` shows the page's weight.
    let _ = writeln!(
        std::io::stderr(),
        "the page weighs {total} bytes, {compressed} bytes gzip-compressed"
    );
    assert!(total <= BUDGET_BYTES, "{total} bytes");
    assert!(compressed < total / 2, "{compressed} of {total} bytes");
}

#[test]
fn the_page_knows_the_services_upload_limit() {
    // The page says a file is too large before sending it, with the service's own limit.
    let page = std::fs::read_to_string(Path::new(WEB).join("recorded.js")).unwrap();
    let line = page
        .lines()
        .find(|l| l.starts_with("const UPLOAD_LIMIT_BYTES = "))
        .expect("recorded.js states the upload limit");
    let bytes: usize = line
        .trim_start_matches("const UPLOAD_LIMIT_BYTES = ")
        .trim_end_matches(';')
        .split('*')
        .map(|factor| factor.trim().parse::<usize>().unwrap())
        .product();
    assert_eq!(bytes, nearimpact::config::UPLOAD_LIMIT_BYTES, "{line}");
}

#[tokio::test]
async fn the_page_is_not_api_so_the_openapi_document_leaves_it_out() {
    let app = spawn_app().await;
    let doc = ok_json(app.openapi_json().await).await;
    let paths = doc["paths"].as_object().unwrap();
    assert!(!paths.contains_key("/"));
    assert!(!paths.keys().any(|p| p.starts_with("/page")), "{paths:?}");
}

#[tokio::test]
async fn page_requests_count_under_their_own_routes_and_errors_are_problems() {
    let app = spawn_app().await;
    app.get("/").await;
    app.get("/page/app.js").await;
    problem(
        app.get("/page/no-such-file.js").await,
        StatusCode::NOT_FOUND,
    )
    .await;
    problem(
        app.post_json("/", &serde_json::json!({})).await,
        StatusCode::METHOD_NOT_ALLOWED,
    )
    .await;
    let metrics = app.get("/metrics").await.text().await.unwrap();
    for series in [
        r#"nearimpact_http_requests_total{method="GET",route="/",status="200"} 1"#,
        r#"nearimpact_http_requests_total{method="GET",route="/page/app.js",status="200"} 1"#,
        r#"nearimpact_http_requests_total{method="GET",route="unmatched",status="404"} 1"#,
        r#"nearimpact_http_requests_total{method="POST",route="/",status="405"} 1"#,
    ] {
        assert!(metrics.lines().any(|l| l == series), "{series}\n{metrics}");
    }
}

// ---------------------------------------------------------------------------------------
// In a real browser

/// Set to `require` (as `.ci/run` does), a missing browser, Node or its packages fails the
/// test instead of skipping it.
const REQUIRE: &str = "NEARIMPACT_BROWSER_TESTS";

/// Why the browser test cannot run here, if it cannot.
fn missing_browser(chromium: &Path, browser_tests: &Path) -> Option<String> {
    let node = std::process::Command::new("node").arg("--version").output();
    if !node.is_ok_and(|o| o.status.success()) {
        return Some("node is not installed".into());
    }
    if !browser_tests.join("node_modules/playwright-core").is_dir() {
        return Some(format!(
            "its packages are not installed: run `npm ci` in {}",
            browser_tests.display()
        ));
    }
    if !chromium.is_file() {
        return Some(format!(
            "no browser at {} (apt-get install chromium chromium-driver)",
            chromium.display()
        ));
    }
    None
}

#[tokio::test(flavor = "multi_thread")]
async fn the_page_works_in_a_real_browser() {
    let browser_tests = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/browser");
    let chromium = PathBuf::from(
        std::env::var_os("NEARIMPACT_CHROMIUM").unwrap_or_else(|| "/usr/bin/chromium".into()),
    );
    if let Some(reason) = missing_browser(&chromium, &browser_tests) {
        let required = std::env::var(REQUIRE).is_ok_and(|v| v == "require");
        assert!(!required, "{REQUIRE}=require, but {reason}");
        // Past the harness's capture, so that a skip is seen.
        let _ = writeln!(
            std::io::stderr(),
            "the_page_works_in_a_real_browser: skipped, {reason}"
        );
        return;
    }
    // The committed screenshots are rewritten on purpose only, as the OpenAPI document is.
    let screenshots = if std::env::var_os("UPDATE_SCREENSHOTS").is_some() {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/screenshots")
    } else {
        Path::new(env!("CARGO_TARGET_TMPDIR")).join("screenshots")
    };
    let app = spawn_app().await;
    let output = tokio::process::Command::new("node")
        .arg("page.test.mjs")
        .current_dir(&browser_tests)
        .env("NEARIMPACT_BASE_URL", &app.base)
        .env("NEARIMPACT_SCREENSHOTS", &screenshots)
        .env("NEARIMPACT_CHROMIUM", &chromium)
        .kill_on_drop(true)
        .output();
    let output = tokio::time::timeout(std::time::Duration::from_secs(600), output)
        .await
        .expect("the browser tests finish within 10 minutes")
        .expect("run node");
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    println!("{stdout}");
    assert!(
        output.status.success(),
        "the browser tests failed ({}):\n{stdout}\n{stderr}",
        output.status
    );
    assert!(stdout.contains(" passed, 0 failed"), "{stdout}");
}
