//! Every upload kept from a fault the fuzzer found (`fuzz/regressions/multipart/`), sent as
//! the `multipart` target sends it, to a real server on `127.0.0.1:0`: each must be answered
//! below 500.

#[allow(dead_code)] // each test binary uses its own part of the shared helper
#[path = "common/mod.rs"]
mod common;

use std::path::Path;

use common::spawn_app;
use reqwest::StatusCode;

fn inputs(target: &str) -> Vec<(String, Vec<u8>)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz/regressions")
        .join(target);
    let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .map(|entries| {
            entries
                .flatten()
                .filter(|e| e.path().is_file())
                .map(|e| {
                    let bytes = std::fs::read(e.path()).expect("a kept input");
                    (e.file_name().to_string_lossy().into_owned(), bytes)
                })
                .collect()
        })
        .unwrap_or_default();
    files.sort();
    files
}

#[tokio::test]
async fn every_upload_kept_from_the_fuzzer_is_answered_below_500() {
    let kept = inputs("multipart");
    assert!(
        !kept.is_empty(),
        "fuzz/regressions/multipart holds the inputs"
    );
    let app = spawn_app().await;
    for (name, bytes) in kept {
        let Some((&pick, body)) = bytes.split_first() else {
            continue;
        };
        // As the `multipart` target picks the route.
        let path = match pick & 3 {
            0 | 2 => "/inverse",
            1 => "/inspect",
            _ => "/inspect?points=true",
        };
        let response = app
            .client
            .post(app.url(path))
            .header("content-type", "multipart/form-data; boundary=B")
            .body(body.to_vec())
            .send()
            .await
            .expect("an answer");
        let status = response.status();
        let text = response.text().await.unwrap_or_default();
        assert!(
            status < StatusCode::INTERNAL_SERVER_ERROR,
            "{name}: POST {path} answered {status}: {text}"
        );
    }
}
