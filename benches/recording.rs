//! Reading recordings: a 10 MB C3D file read for a swing's four markers, the same file
//! through `POST /inspect` in process (target: ≤ 20 ms), and a CSV table of the same length.
//!
//! The C3D file is laid out from the specification by the tests' writer: 40 floating-point
//! markers and 16 analog channels at 1000 Hz, 14,900 frames (14.9 s), 10.5 MB.

#[path = "../tests/support/c3d_writer.rs"]
mod c3d_writer;

use std::fmt::Write as _;

use axum::body::Body;
use axum::http::Request;
use c3d_writer::{grid, write, Spec};
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use http_body_util::BodyExt;
use nearimpact_recording::c3d::{read_c3d, C3dOptions, Markers};
use nearimpact_recording::csv::{read_csv, CsvOptions};
use tower::ServiceExt;

const MARKERS: usize = 40;
const FRAMES: usize = 14_900;

fn ten_megabytes() -> Vec<u8> {
    let labels: Vec<String> = (0..MARKERS).map(|i| format!("M{i}")).collect();
    let refs: Vec<&str> = labels.iter().map(String::as_str).collect();
    let mut spec = Spec::new(&refs, grid(MARKERS, FRAMES));
    spec.rate = 1000.0;
    spec.analog_channels = 16;
    write(&spec)
}

fn table(frames: usize) -> String {
    let mut text = String::from(
        "t_s,hands_x_m,hands_y_m,hands_z_m,head_x_m,head_y_m,head_z_m,hub_x_m,hub_y_m,hub_z_m\n",
    );
    for i in 0..frames {
        let t = i as f64 / 1000.0;
        let _ = writeln!(
            text,
            "{t},{},{},{},{},{},{},1.2,-0.45,1.56",
            0.77 + t,
            -0.24 + 0.5 * t,
            0.75 - t,
            -0.25 + 3.0 * t,
            -0.40 + 2.0 * t,
            0.41 - 4.0 * t
        );
    }
    text
}

fn bench_recording(c: &mut Criterion) {
    let bytes = ten_megabytes();
    eprintln!("C3D file: {} bytes", bytes.len());
    let options = C3dOptions::new(Markers {
        hands: vec!["M0".into(), "M1".into()],
        head: vec!["M2".into()],
        hub: Some(vec!["M3".into()]),
    });
    let mut group = c.benchmark_group("recording");
    group.sample_size(30);
    group.bench_function("c3d_10mb_four_markers", |b| {
        b.iter(|| read_c3d(black_box(&bytes), &options).map(|r| r.t_s.len()))
    });

    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .expect("a runtime");
    let app = nearimpact::app(&nearimpact::Config::default());
    let body = axum::body::Bytes::from(bytes.clone());
    group.bench_function("inspect_10mb_c3d_in_process", |b| {
        b.iter(|| {
            runtime.block_on(async {
                let request = Request::post("/inspect")
                    .header("content-type", "application/octet-stream")
                    .body(Body::from(body.clone()))
                    .expect("a request");
                let response = app.clone().oneshot(request).await.expect("an answer");
                assert_eq!(response.status(), 200);
                response
                    .into_body()
                    .collect()
                    .await
                    .expect("a body")
                    .to_bytes()
                    .len()
            })
        })
    });

    let text = table(FRAMES);
    eprintln!("CSV table: {} bytes", text.len());
    group.bench_function("csv_14900_frames", |b| {
        b.iter(|| read_csv(black_box(text.as_bytes()), &CsvOptions::default()).map(|r| r.t_s.len()))
    });
    group.finish();
}

criterion_group!(benches, bench_recording);
criterion_main!(benches);
