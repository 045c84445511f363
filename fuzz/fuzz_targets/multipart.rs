//! The upload forms of `POST /inverse` and `POST /inspect`: the bytes are a
//! `multipart/form-data` body (boundary `B`), the first byte picks the route (and, for
//! `/inspect`, whether the points are asked for). Whatever the
//! parts hold — files, `markers`, options, a body cut anywhere — the answer is a 2xx or a
//! 4xx, never a 5xx, a panic or a hang.

#![no_main]

#[path = "common.rs"]
mod common;

use axum::body::Body;
use axum::http::Request;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|bytes: &[u8]| {
    let Some((&pick, body)) = bytes.split_first() else {
        return;
    };
    let path = match pick & 3 {
        0 | 2 => "/inverse",
        1 => "/inspect",
        _ => "/inspect?points=true",
    };
    let request = Request::builder()
        .method("POST")
        .uri(path)
        .header("content-type", "multipart/form-data; boundary=B")
        .header("accept", "application/json")
        .body(Body::from(body.to_vec()))
        .expect("a valid request");
    common::answer(request);
});
