//! Every route's request as a client sends it: the first byte picks the route and the
//! representation asked for, the bytes up to the first NUL are the query string, the rest is
//! the body. Whatever they hold, the answer is a 2xx or a 4xx, never a 5xx, a panic or a hang.

#![no_main]

#[path = "common.rs"]
mod common;

use axum::body::Body;
use axum::http::Request;
use libfuzzer_sys::fuzz_target;

/// Method, path and content type of each route that reads a query or a body.
const ROUTES: &[(&str, &str, &str)] = &[
    ("GET", "/couples", "application/json"),
    ("POST", "/couples", "application/json"),
    ("POST", "/couples/sweep", "application/json"),
    ("POST", "/simulate", "application/json"),
    ("POST", "/fit", "application/json"),
    ("POST", "/shots", "application/json"),
    ("POST", "/shots", "text/csv"),
    ("POST", "/inverse", "application/json"),
    ("POST", "/inspect", "text/csv"),
    ("GET", "/model", "application/json"),
];

/// The representations a client may ask for; figures are left to the renderer's own tests.
const ACCEPT: &[&str] = &[
    "application/json",
    "text/csv",
    "*/*",
    "application/problem+json",
];

fuzz_target!(|bytes: &[u8]| {
    let Some((&pick, rest)) = bytes.split_first() else {
        return;
    };
    let (method, path, content_type) = ROUTES[usize::from(pick & 0x0f) % ROUTES.len()];
    let accept = ACCEPT[usize::from(pick >> 4) % ACCEPT.len()];
    let (query, body) = match rest.iter().position(|&b| b == 0) {
        Some(end) => (&rest[..end], &rest[end + 1..]),
        None => (&rest[..0], rest),
    };
    // The query as it would arrive in a request line: bytes a URI cannot hold are
    // percent-encoded, as a client's library does.
    let query: String = query
        .iter()
        .map(|&b| match b {
            b'!'..=b'~' if b != b'#' => char::from(b).to_string(),
            _ => format!("%{b:02X}"),
        })
        .collect();
    let uri = if query.is_empty() {
        path.to_string()
    } else {
        format!("{path}?{query}")
    };
    let Ok(request) = Request::builder()
        .method(method)
        .uri(uri)
        .header("content-type", content_type)
        .header("accept", accept)
        .body(Body::from(body.to_vec()))
    else {
        return;
    };
    common::answer(request);
});
