//! Tables and pictures over HTTP: `POST /couples/sweep`, and the CSV, SVG and PNG answers that
//! `Accept` selects on the batch `/couples`, `/couples/sweep`, `/simulate` and `/fit`.
//!
//! Expected values come from api.md (the media types, the figure names and defaults, the
//! limits), from model.md (the paper's numbers), or from identities: a CSV table holds the
//! same numbers as the JSON answer, a sweep's row is the `/couples` answer for its swing, the
//! default figure is the documented one.

#[allow(dead_code)] // each test binary uses its own part of the shared helper
#[path = "common/mod.rs"]
mod common;

use common::{fields, num, ok_json, problem, spawn_app, spawn_app_with, TestApp};
use nearimpact::Config;
use reqwest::{Response, StatusCode};
use serde_json::{json, Value};

/// The sweep of the OpenAPI example: ξ = 0.8, 1.0, 1.2 at 100 mph, δ = 0.0784 m, y / y_max
/// from 0 to 1 in 51 steps.
fn sweep_body() -> Value {
    json!({
        "swing": {"club_speed_mph": 100.0, "delta_m": 0.0784},
        "xi": [0.8, 1.0, 1.2],
        "y_frac": {"min": 0.0, "max": 1.0, "steps": 51}
    })
}

/// The paper's section VII simulation (defaults: ±10 ms every 0.5 ms).
fn simulate_body() -> Value {
    json!({"swing": {"club_speed_mph": 100.0, "delta_m": 0.0784, "xi": 1.0, "y_frac": 0.5}})
}

/// MacKenzie's golfer on a small box, so that the tests stay quick: 2 δ × 5 ξ × 6 y cells.
fn fit_body(include_grid: bool) -> Value {
    json!({
        "measured": {"force_n": 456.0, "moment_of_force_n_m": 55.8, "k_alpha_n_m": -59.1, "club_speed_mph": 116.5},
        "search": {
            "delta_in": [2.0, 3.0],
            "xi": {"min": 0.8, "max": 1.2, "steps": 5},
            "y_frac": {"min": 0.0, "max": 1.0, "steps": 6}
        },
        "refine": false,
        "include_grid": include_grid
    })
}

/// A batch with a good swing, a swing off the line and another good swing.
fn batch_body() -> Value {
    json!({"swings": [
        {"club_speed_mph": 100.0, "xi": 1.0, "y_frac": 0.5},
        {"club_speed_mph": 100.0, "y_frac": 1.5},
        {"club_speed_m_s": 52.08, "delta_in": 3.0, "xi": 0.9, "y_frac": 0.25}
    ]})
}

/// The figure names of api.md, per endpoint, the default first.
const FIGURES: [(&str, &[&str]); 3] = [
    (
        "/couples/sweep",
        &[
            "couples",
            "geometry",
            "angular_speeds",
            "angular_accelerations",
            "handle_torques",
        ],
    ),
    ("/simulate", &["path", "forces", "torques"]),
    ("/fit", &["error_map"]),
];

fn body_for(path: &str) -> Value {
    match path {
        "/couples/sweep" => sweep_body(),
        "/simulate" => simulate_body(),
        _ => fit_body(false),
    }
}

/// The body of a 200 answer, checked for its media type (the part before any `;`).
async fn ok_bytes(response: Response, media_type: &str) -> Vec<u8> {
    let status = response.status();
    let content_type = header(&response, "content-type");
    let vary = header(&response, "vary");
    let bytes = response.bytes().await.expect("a body").to_vec();
    assert_eq!(
        status,
        StatusCode::OK,
        "{}",
        String::from_utf8_lossy(&bytes[..bytes.len().min(500)])
    );
    assert_eq!(content_type.split(';').next().unwrap().trim(), media_type);
    assert!(vary.to_ascii_lowercase().contains("accept"), "Vary: {vary}");
    bytes
}

fn header(response: &Response, name: &str) -> String {
    response
        .headers()
        .get(name)
        .map(|v| v.to_str().unwrap_or_default().to_string())
        .unwrap_or_default()
}

async fn ok_csv(response: Response) -> String {
    String::from_utf8(ok_bytes(response, "text/csv").await).expect("UTF-8 CSV")
}

/// A CSV table parsed by an RFC 4180 reader: its header and its records.
fn parse_csv(text: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .from_reader(text.as_bytes());
    let header = reader
        .headers()
        .expect("a header row")
        .iter()
        .map(str::to_string)
        .collect();
    let records = reader
        .records()
        .map(|r| {
            r.expect("a well-formed record")
                .iter()
                .map(str::to_string)
                .collect()
        })
        .collect();
    (header, records)
}

/// A CSV field holds exactly the JSON value: the same f64 (both print the shortest string
/// that reads back to it), the same boolean or string, empty for null.
fn assert_same_value(cell: &str, value: &Value, context: &str) {
    match value {
        Value::Number(n) => {
            let parsed: f64 = cell
                .parse()
                .unwrap_or_else(|_| panic!("{context}: `{cell}` is not a number"));
            assert_eq!(parsed, n.as_f64().unwrap(), "{context}");
        }
        Value::Bool(b) => assert_eq!(cell, b.to_string(), "{context}"),
        Value::String(s) => assert_eq!(cell, s, "{context}"),
        Value::Null => assert_eq!(cell, "", "{context}"),
        other => panic!("{context}: a JSON row holds {other}"),
    }
}

/// The table has the objects' keys as header, in their JSON order, and one record per object
/// with the same values.
fn assert_table_is_json(text: &str, objects: &[Value]) {
    let (header, records) = parse_csv(text);
    assert_eq!(records.len(), objects.len(), "one record per JSON row");
    let keys: Vec<String> = objects[0].as_object().unwrap().keys().cloned().collect();
    assert_eq!(header, keys, "the header is the JSON field names");
    for (i, (record, object)) in records.iter().zip(objects).enumerate() {
        let object = object.as_object().unwrap();
        assert_eq!(object.len(), header.len(), "row {i}");
        for (name, cell) in header.iter().zip(record) {
            assert_same_value(cell, &object[name], &format!("row {i}, {name}"));
        }
    }
}

// ---------------------------------------------------------------------------------------
// POST /couples/sweep
// ---------------------------------------------------------------------------------------

#[tokio::test]
async fn a_sweep_has_one_row_per_point_xi_outer_and_y_inner() {
    let app = spawn_app().await;
    let body = ok_json(app.sweep(&sweep_body()).await).await;
    let rows = body["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 3 * 51);
    assert_eq!(body["skipped"], json!([]));
    for (i, row) in rows.iter().enumerate() {
        let (curve, point) = (i / 51, i % 51);
        assert_eq!(num(row, "xi"), [0.8, 1.0, 1.2][curve], "row {i}");
        let y_frac = point as f64 / 50.0;
        assert!((num(row, "y_frac") - y_frac).abs() < 1e-12, "row {i}");
        // 100 mph is 44.704 m/s exactly; δ as given.
        assert!((num(row, "club_speed_m_s") - 44.704).abs() < 1e-12);
        assert_eq!(num(row, "delta_m"), 0.0784);
        // The line's geometry is that of model.md §2 (x_L = R1 + R2 − δ, R_c = ξ x_L).
        assert!((num(row, "hub_to_line_m") - (0.7644 + 1.092 - 0.0784)).abs() < 1e-12);
        let r_c = num(row, "xi") * num(row, "hub_to_line_m");
        assert!((num(row, "radius_of_curvature_m") - r_c).abs() < 1e-12);
    }
}

#[tokio::test]
async fn a_sweep_row_is_the_couples_answer_for_its_swing() {
    let app = spawn_app().await;
    let body = ok_json(app.sweep(&sweep_body()).await).await;
    // Row 2 × 51 + 15: ξ = 1.2, y / y_max = 15 / 50 = 0.3.
    let row = &body["rows"][2 * 51 + 15];
    let single = ok_json(
        app.post_couples(&json!({"swing": {"club_speed_mph": 100.0, "delta_m": 0.0784, "xi": 1.2, "y_frac": 0.3}}))
            .await,
    )
    .await;
    assert_eq!(*row, single);
}

#[tokio::test]
async fn a_marked_swing_is_the_couples_answer_and_its_dot_is_named_in_the_figure() {
    let app = spawn_app().await;
    // ξ = 1.1 is none of the sweep's curves: the mark is a swing of its own.
    let mut body = sweep_body();
    body["mark"] = json!({"xi": 1.1, "y_frac": 0.3});
    let answer = ok_json(app.sweep(&body).await).await;
    let single = ok_json(
        app.post_couples(&json!({"swing": {"club_speed_mph": 100.0, "delta_m": 0.0784, "xi": 1.1, "y_frac": 0.3}}))
            .await,
    )
    .await;
    assert_eq!(answer["mark"], single);
    assert_eq!(answer["rows"].as_array().unwrap().len(), 3 * 51);
    for name in ["couples", "angular_accelerations"] {
        let url = format!("/couples/sweep?figure={name}");
        let svg = ok_bytes(
            app.post_accepting(&url, &body, "image/svg+xml").await,
            "image/svg+xml",
        )
        .await;
        let texts = svg_texts(&svg);
        assert!(
            texts
                .iter()
                .any(|t| t == "this swing: ξ = 1.1, y/y_max = 0.3"),
            "{name}: {texts:?}"
        );
    }
    // Without a mark, the answer has none.
    let plain = ok_json(app.sweep(&sweep_body()).await).await;
    assert!(plain.get("mark").is_none(), "{plain}");
}

#[tokio::test]
async fn an_invalid_mark_is_a_422_naming_its_field() {
    let app = spawn_app().await;
    for (mark, field) in [
        (json!({"xi": 1.0, "y_frac": 1.5}), "mark.y_frac"),
        (json!({"xi": -1.0, "y_frac": 0.5}), "mark.xi"),
        // The mark is a point of the sweep's axes: no other unit of position.
        (json!({"xi": 1.0, "y_frac": 0.5, "y_in": 3.0}), "mark.y_in"),
    ] {
        let mut body = sweep_body();
        body["mark"] = mark;
        let doc = problem(app.sweep(&body).await, StatusCode::UNPROCESSABLE_ENTITY).await;
        assert_eq!(fields(&doc), [field], "{body}: {doc}");
    }
}

#[tokio::test]
async fn the_sweep_has_the_papers_couple_at_the_middle_of_the_line() {
    // model.md §5: 100 mph, ξ = 1, y = 0.5 y_max, defaults otherwise: Kα = −43.4 N m.
    let app = spawn_app().await;
    let body = ok_json(app.sweep(&sweep_body()).await).await;
    let row = &body["rows"][51 + 25];
    assert_eq!((num(row, "xi"), num(row, "y_frac")), (1.0, 0.5));
    assert!((num(row, "k_alpha_n_m") + 43.4).abs() < 0.05, "{row}");
}

#[tokio::test]
async fn the_sweep_takes_golfers_units_and_defaults_the_points_along_the_line() {
    let app = spawn_app().await;
    let body = ok_json(
        app.sweep(&json!({"swing": {"club_speed_m_s": 44.704, "delta_in": 3.0}, "xi": [1.0]}))
            .await,
    )
    .await;
    let rows = body["rows"].as_array().unwrap();
    // The default is 0 to 1 in 101 steps.
    assert_eq!(rows.len(), 101);
    assert_eq!(num(&rows[0], "y_frac"), 0.0);
    assert_eq!(num(&rows[100], "y_frac"), 1.0);
    assert!((num(&rows[0], "delta_m") - 3.0 * 0.0254).abs() < 1e-15);
}

#[tokio::test]
async fn a_sweep_over_the_batch_limit_is_a_422_naming_it() {
    let app = spawn_app_with(Config {
        max_batch: 100,
        ..Config::default()
    })
    .await;
    // 3 ξ × 51 points = 153 rows > 100.
    let doc = problem(
        app.sweep(&sweep_body()).await,
        StatusCode::UNPROCESSABLE_ENTITY,
    )
    .await;
    assert_eq!(doc["type"], "urn:nearimpact:problem:limit-exceeded");
    assert!(
        doc["detail"].as_str().unwrap().contains("max_batch = 100"),
        "{doc}"
    );
    assert_eq!(fields(&doc), ["y_frac.steps"]);
    // Steps whose product overflows are over the limit too, not a crash.
    let huge = json!({"swing": {"club_speed_mph": 100.0}, "xi": [1.0, 1.1],
                      "y_frac": {"min": 0.0, "max": 1.0, "steps": usize::MAX}});
    problem(app.sweep(&huge).await, StatusCode::UNPROCESSABLE_ENTITY).await;
}

#[tokio::test]
async fn invalid_sweeps_name_the_offending_field() {
    let app = spawn_app().await;
    let cases = [
        (
            json!({"swing": {"club_speed_mph": 100.0}, "xi": []}),
            vec!["xi"],
        ),
        (
            json!({"swing": {"club_speed_mph": 100.0}, "xi": [1.0, -1.0, 0.0]}),
            vec!["xi[1]", "xi[2]"],
        ),
        (
            json!({"swing": {"club_speed_mph": 100.0}, "xi": [1.0], "y_frac": {"min": 0.0, "max": 1.5, "steps": 3}}),
            vec!["y_frac.max"],
        ),
        (
            json!({"swing": {"club_speed_mph": 100.0}, "xi": [1.0], "y_frac": {"min": 0.8, "max": 0.2, "steps": 3}}),
            vec!["y_frac.max"],
        ),
        (
            json!({"swing": {"club_speed_mph": 100.0}, "xi": [1.0], "y_frac": {"min": 0.0, "max": 1.0, "steps": 0}}),
            vec!["y_frac.steps"],
        ),
        (
            json!({"swing": {"club_speed_mph": 100.0}, "xi": [1.0], "y_frac": {"min": 0.0, "max": 1.0, "steps": 1}}),
            vec!["y_frac.steps"],
        ),
        // ξ and y are the sweep's axes, not the swing's.
        (
            json!({"swing": {"club_speed_mph": 100.0, "xi": 1.0}, "xi": [1.0]}),
            vec!["swing.xi"],
        ),
        (
            json!({"swing": {"delta_m": 0.0784}, "xi": [1.0]}),
            vec!["swing.club_speed_m_s"],
        ),
        (
            json!({"swing": {"club_speed_mph": 100.0, "club_speed_m_s": 44.7}, "xi": [1.0]}),
            vec!["swing.club_speed_m_s", "swing.club_speed_mph"],
        ),
        // δ past the arms' reach leaves no accessible line (model.md §2: y_max² = 2 R1 δ − δ²).
        (
            json!({"swing": {"club_speed_mph": 100.0, "delta_m": 2.0}, "xi": [1.0]}),
            vec!["swing.delta_m"],
        ),
        (
            json!({"model": {"club_length_m": -1.0}, "swing": {"club_speed_mph": 100.0}, "xi": [1.0]}),
            vec!["model.club_length_m"],
        ),
    ];
    for (body, expected) in cases {
        let doc = problem(app.sweep(&body).await, StatusCode::UNPROCESSABLE_ENTITY).await;
        let mut got = fields(&doc);
        got.sort();
        assert_eq!(got, expected, "{body}: {doc}");
    }
}

#[tokio::test]
async fn points_without_an_impact_state_are_skipped_and_listed() {
    let app = spawn_app().await;
    // ξ = 1e-308 puts the path's radius of curvature near zero: the accelerations v² / R_c
    // overflow double precision at every point of that curve, and only there.
    let body = json!({"swing": {"club_speed_mph": 100.0}, "xi": [1.0, 1e-308],
                      "y_frac": {"min": 0.0, "max": 1.0, "steps": 11}});
    let answer = ok_json(app.sweep(&body).await).await;
    let rows = answer["rows"].as_array().unwrap();
    let skipped = answer["skipped"].as_array().unwrap();
    assert_eq!(rows.len(), 11);
    assert!(rows.iter().all(|r| num(r, "xi") == 1.0));
    assert_eq!(skipped.len(), 11);
    for (i, point) in skipped.iter().enumerate() {
        assert_eq!(num(point, "xi"), 1e-308);
        assert!((num(point, "y_frac") - i as f64 / 10.0).abs() < 1e-12);
        assert!(!point["message"].as_str().unwrap().is_empty());
    }
    // The table and the figure hold the points that have a state.
    let csv = ok_csv(
        app.post_accepting("/couples/sweep", &body, "text/csv")
            .await,
    )
    .await;
    assert_eq!(parse_csv(&csv).1.len(), 11);
    ok_bytes(
        app.post_accepting("/couples/sweep", &body, "image/png")
            .await,
        "image/png",
    )
    .await;
    // With no point left there is nothing to answer with.
    let none = json!({"swing": {"club_speed_mph": 100.0}, "xi": [1e-308]});
    let doc = problem(app.sweep(&none).await, StatusCode::UNPROCESSABLE_ENTITY).await;
    assert_eq!(fields(&doc), ["swing"]);
}

// ---------------------------------------------------------------------------------------
// CSV
// ---------------------------------------------------------------------------------------

#[tokio::test]
async fn the_csv_of_a_sweep_holds_its_json_rows() {
    let app = spawn_app().await;
    let json = ok_json(app.sweep(&sweep_body()).await).await;
    let csv = ok_csv(
        app.post_accepting("/couples/sweep", &sweep_body(), "text/csv")
            .await,
    )
    .await;
    assert_table_is_json(&csv, json["rows"].as_array().unwrap());
    // RFC 4180 lines end in CRLF.
    assert!(csv.ends_with("\r\n") && csv.lines().all(|l| !l.is_empty()));
}

#[tokio::test]
async fn the_csv_of_a_batch_has_one_row_per_swing_with_errors_in_place() {
    let app = spawn_app().await;
    let json = ok_json(app.post_couples(&batch_body()).await).await;
    let results = json["results"].as_array().unwrap();
    let csv = ok_csv(
        app.post_accepting("/couples", &batch_body(), "text/csv")
            .await,
    )
    .await;
    let (header, records) = parse_csv(&csv);
    assert_eq!(records.len(), 3, "one row per swing, in order");
    let state_keys: Vec<String> = results[0].as_object().unwrap().keys().cloned().collect();
    assert_eq!(header[..state_keys.len()], state_keys[..]);
    assert_eq!(header[state_keys.len()..], ["error_field", "error_message"]);
    for (i, (record, entry)) in records.iter().zip(results).enumerate() {
        let cell = |name: &str| &record[header.iter().position(|h| h == name).unwrap()];
        match entry.get("error") {
            None => {
                for key in &state_keys {
                    assert_same_value(cell(key), &entry[key], &format!("swing {i}, {key}"));
                }
                assert!(cell("error_field").is_empty() && cell("error_message").is_empty());
            }
            Some(error) => {
                assert_eq!(cell("error_field"), error["field"].as_str().unwrap());
                assert_eq!(cell("error_message"), error["message"].as_str().unwrap());
                assert!(state_keys.iter().all(|k| cell(k).is_empty()), "swing {i}");
            }
        }
    }
    assert_eq!(records[1][header.len() - 2], "swings[1].y_frac");
    // An empty batch is the header alone.
    let empty = ok_csv(
        app.post_accepting("/couples", &json!({"swings": []}), "text/csv")
            .await,
    )
    .await;
    let (empty_header, empty_records) = parse_csv(&empty);
    assert_eq!(empty_header, header);
    assert!(empty_records.is_empty());
}

#[tokio::test]
async fn one_swing_is_a_one_row_table_by_post_and_by_get() {
    let app = spawn_app().await;
    let swing = json!({"club_speed_mph": 100.0, "xi": 1.0, "y_frac": 0.5});
    let state = ok_json(app.post_couples(&json!({"swing": swing})).await).await;
    let posted = ok_csv(
        app.post_accepting("/couples", &json!({"swing": swing}), "text/csv")
            .await,
    )
    .await;
    assert_table_is_json(&posted, std::slice::from_ref(&state));
    let got = app
        .client
        .get(app.url("/couples?club_speed_mph=100&xi=1&y_frac=0.5"))
        .header("accept", "text/csv")
        .send()
        .await
        .unwrap();
    assert_eq!(ok_csv(got).await, posted);
}

#[tokio::test]
async fn the_csv_of_a_simulation_is_its_samples() {
    let app = spawn_app().await;
    let json = ok_json(app.simulate(&simulate_body()).await).await;
    let samples = json["samples"].as_array().unwrap();
    // −10 ms to +10 ms every 0.5 ms.
    assert_eq!(samples.len(), 41);
    let csv = ok_csv(
        app.post_accepting("/simulate", &simulate_body(), "text/csv")
            .await,
    )
    .await;
    assert_table_is_json(&csv, samples);
}

#[tokio::test]
async fn the_csv_of_a_fit_is_its_grid_cells_whatever_include_grid_says() {
    let app = spawn_app().await;
    let json = ok_json(app.fit(&fit_body(true)).await).await;
    // The cells of the JSON surface, panel by panel, ξ rows of y cells.
    let mut cells = Vec::new();
    for panel in json["grid"].as_array().unwrap() {
        let xi = panel["xi"].as_array().unwrap();
        let y_frac = panel["y_frac"].as_array().unwrap();
        for (i, row) in panel["log10_error"].as_array().unwrap().iter().enumerate() {
            for (j, e) in row.as_array().unwrap().iter().enumerate() {
                cells.push(json!({"delta_m": panel["delta_m"], "xi": xi[i],
                                  "y_frac": y_frac[j], "log10_error": e}));
            }
        }
    }
    assert_eq!(cells.len(), 2 * 5 * 6);
    for include_grid in [true, false] {
        let csv = ok_csv(
            app.post_accepting("/fit", &fit_body(include_grid), "text/csv")
                .await,
        )
        .await;
        assert_table_is_json(&csv, &cells);
    }
    // The best cell of the JSON is one of the table's, with E = 10^log10_error.
    let best = &json["best"];
    let best_cell = cells
        .iter()
        .find(|c| {
            num(c, "delta_m") == num(best, "delta_m")
                && num(c, "xi") == num(best, "xi")
                && (num(c, "y_frac") - num(best, "y_frac")).abs() < 1e-12
        })
        .expect("the best cell is in the table");
    let e = 10f64.powf(num(best_cell, "log10_error"));
    assert!((e - num(best, "error")).abs() < 1e-9 * num(best, "error"));
}

// ---------------------------------------------------------------------------------------
// Figures
// ---------------------------------------------------------------------------------------

/// The texts of an SVG document, which must be well-formed XML with an `svg` root.
fn svg_texts(bytes: &[u8]) -> Vec<String> {
    let text = std::str::from_utf8(bytes).expect("UTF-8 SVG");
    let doc = roxmltree::Document::parse(text).expect("well-formed XML");
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| n.text().unwrap_or_default().trim().to_string())
        .collect()
}

/// The width, height and pixels of a PNG, decoded in full.
fn decode_png(bytes: &[u8]) -> (u32, u32) {
    let decoder = png::Decoder::new(bytes);
    let mut reader = decoder.read_info().expect("a PNG header");
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).expect("the PNG's pixels");
    // Not a blank image: a figure has ink of more than one colour.
    let pixels = &buf[..info.buffer_size()];
    assert!(pixels.iter().any(|&b| b != pixels[0]), "a blank image");
    (info.width, info.height)
}

async fn figure(app: &TestApp, path: &str, query: &str, accept: &str) -> Vec<u8> {
    let url = format!("{path}?{query}");
    let media = accept.split(';').next().unwrap().trim();
    ok_bytes(
        app.post_accepting(&url, &body_for(path), accept).await,
        media,
    )
    .await
}

#[tokio::test]
async fn every_figure_of_every_endpoint_renders_as_svg_and_png() {
    let app = spawn_app().await;
    for (path, names) in FIGURES {
        for name in names {
            let query = format!("figure={name}");
            let svg = figure(&app, path, &query, "image/svg+xml").await;
            let texts = svg_texts(&svg);
            // A title naming the paper's figure.
            assert!(
                texts.iter().any(|t| t.contains("(Fig")),
                "{path} {name}: {texts:?}"
            );
            let png = figure(&app, path, &query, "image/png").await;
            assert_eq!(decode_png(&png), (1000, 700), "{path} {name}");
        }
    }
}

#[tokio::test]
async fn without_figure_each_endpoint_draws_its_documented_default() {
    let app = spawn_app().await;
    for (path, names) in FIGURES {
        let default = figure(&app, path, "", "image/svg+xml").await;
        let named = figure(&app, path, &format!("figure={}", names[0]), "image/svg+xml").await;
        assert!(
            default == named,
            "{path}: the default is not `{}`",
            names[0]
        );
    }
}

#[tokio::test]
async fn the_same_request_draws_the_same_bytes() {
    let app = spawn_app().await;
    let a = figure(&app, "/simulate", "figure=path", "image/png").await;
    let b = figure(&app, "/simulate", "figure=path", "image/png").await;
    assert!(a == b);
}

#[tokio::test]
async fn svg_figures_carry_axis_labels_with_units_legends_and_the_inputs() {
    let app = spawn_app().await;
    // Inputs that are not the defaults, to see them in the title: 90 mph, δ = 3 in.
    let body = json!({"swing": {"club_speed_mph": 90.0, "delta_in": 3.0}, "xi": [0.8, 1.0, 1.2],
                      "y_frac": {"min": 0.0, "max": 1.0, "steps": 21}});
    let response = app
        .post_accepting("/couples/sweep?figure=couples", &body, "image/svg+xml")
        .await;
    let texts = svg_texts(&ok_bytes(response, "image/svg+xml").await);
    let has = |s: &str| texts.iter().any(|t| t.contains(s));
    for expected in [
        "y / y_max",
        "Kα, at the hands (N m)",
        "Kθ, at the hub (N m)",
        "ξ = 0.8",
        "ξ = 1.0",
        "ξ = 1.2",
        "90 mph",
        "3 in",
    ] {
        assert!(has(expected), "couples: no {expected:?} in {texts:?}");
    }
    let texts = svg_texts(&figure(&app, "/simulate", "figure=forces", "image/svg+xml").await);
    let has = |s: &str| texts.iter().any(|t| t.contains(s));
    for expected in ["(N)", "(ms)", "theory", "inverse dynamics", "100 mph"] {
        assert!(has(expected), "forces: no {expected:?} in {texts:?}");
    }
    let texts = svg_texts(&figure(&app, "/fit", "", "image/svg+xml").await);
    let has = |s: &str| texts.iter().any(|t| t.contains(s));
    for expected in [
        "y / y_max",
        "ξ",
        "log₁₀ E",
        "116.5 mph",
        "456 N",
        "δ = 2 in",
        "δ = 3 in",
    ] {
        assert!(has(expected), "error map: no {expected:?} in {texts:?}");
    }
}

#[tokio::test]
async fn png_figures_have_the_asked_size_within_the_bounds() {
    let app = spawn_app().await;
    for (query, size) in [
        ("", (1000, 700)),
        ("width=640&height=480", (640, 480)),
        ("width=200&height=200", (200, 200)),
        ("width=4000&height=200", (4000, 200)),
    ] {
        let png = figure(&app, "/couples/sweep", query, "image/png").await;
        assert_eq!(decode_png(&png), size, "{query}");
    }
    let response = app
        .post_accepting("/simulate?figure=torques", &simulate_body(), "image/png")
        .await;
    assert_eq!(
        header(&response, "content-disposition"),
        "inline; filename=\"torques.png\""
    );
}

// ---------------------------------------------------------------------------------------
// Negotiation and its errors
// ---------------------------------------------------------------------------------------

#[tokio::test]
async fn json_is_the_answer_to_no_accept_any_type_and_json() {
    let app = spawn_app().await;
    let plain = ok_json(app.sweep(&sweep_body()).await).await;
    for accept in [
        "*/*",
        "application/json",
        "application/*",
        "text/html, */*;q=0.1",
    ] {
        let response = app
            .post_accepting("/couples/sweep", &sweep_body(), accept)
            .await;
        let bytes = ok_bytes(response, "application/json").await;
        let body: Value = serde_json::from_slice(&bytes).unwrap();
        assert_eq!(body, plain, "{accept}");
    }
}

#[tokio::test]
async fn q_values_choose_the_representation() {
    let app = spawn_app().await;
    let cases = [
        ("application/json;q=0.4, text/csv;q=0.8", "text/csv"),
        ("text/csv;q=0.5, image/png", "image/png"),
        ("image/png;q=0.5, image/svg+xml;q=0.6", "image/svg+xml"),
        ("image/*, image/svg+xml;q=0", "image/png"),
        ("*/*;q=0.2, application/json;q=0", "text/csv"),
    ];
    for (accept, media) in cases {
        let response = app
            .post_accepting("/simulate", &simulate_body(), accept)
            .await;
        ok_bytes(response, media).await;
    }
}

#[tokio::test]
async fn an_accept_the_route_cannot_serve_is_a_406_listing_what_it_can() {
    let app = spawn_app().await;
    let figures = "application/json, text/csv, image/svg+xml, image/png";
    for path in ["/couples/sweep", "/simulate", "/fit"] {
        for accept in [
            "text/html",
            "application/xml",
            "application/json;q=0, text/csv;q=0, image/*;q=0",
        ] {
            let response = app.post_accepting(path, &body_for(path), accept).await;
            let doc = problem(response, StatusCode::NOT_ACCEPTABLE).await;
            assert_eq!(doc["type"], "urn:nearimpact:problem:not-acceptable");
            assert!(
                doc["detail"].as_str().unwrap().contains(figures),
                "{path}: {doc}"
            );
        }
    }
    // The batch and single /couples answer in JSON and CSV only.
    for body in [batch_body(), json!({"swing": {"club_speed_mph": 100.0}})] {
        let response = app.post_accepting("/couples", &body, "image/png").await;
        let doc = problem(response, StatusCode::NOT_ACCEPTABLE).await;
        assert!(
            doc["detail"]
                .as_str()
                .unwrap()
                .contains("application/json, text/csv"),
            "{doc}"
        );
    }
    let get = app
        .client
        .get(app.url("/couples?club_speed_mph=100"))
        .header("accept", "image/svg+xml")
        .send()
        .await
        .unwrap();
    problem(get, StatusCode::NOT_ACCEPTABLE).await;
}

#[tokio::test]
async fn an_unknown_figure_is_a_422_listing_the_endpoints_names() {
    let app = spawn_app().await;
    for (path, names) in FIGURES {
        // A name of another endpoint is as unknown here as a typo.
        for bad in [
            "bogus",
            "Couples",
            if path == "/simulate" {
                "error_map"
            } else {
                "path"
            },
        ] {
            let url = format!("{path}?figure={bad}");
            let response = app.post_accepting(&url, &body_for(path), "image/png").await;
            let doc = problem(response, StatusCode::UNPROCESSABLE_ENTITY).await;
            assert_eq!(fields(&doc), ["figure"], "{url}");
            let message = doc["errors"][0]["message"].as_str().unwrap();
            for name in names {
                assert!(message.contains(name), "{url}: {message}");
            }
        }
    }
}

#[tokio::test]
async fn sizes_out_of_bounds_are_422s_naming_width_or_height() {
    let app = spawn_app().await;
    let cases = [
        ("width=199", vec!["width"]),
        ("width=4001", vec!["width"]),
        ("height=0", vec!["height"]),
        ("height=-700", vec!["height"]),
        ("width=wide", vec!["width"]),
        ("width=1e3", vec!["width"]),
        ("width=10&height=99999999999", vec!["width", "height"]),
        ("width=800&width=900", vec!["width"]),
        ("colour=red", vec!["colour"]),
    ];
    for (query, expected) in cases {
        let url = format!("/simulate?{query}");
        let response = app
            .post_accepting(&url, &simulate_body(), "image/png")
            .await;
        let doc = problem(response, StatusCode::UNPROCESSABLE_ENTITY).await;
        assert_eq!(fields(&doc), expected, "{query}: {doc}");
    }
    // Checked whatever the Accept, so that a typo shows before an image is asked for.
    let response = app
        .post_accepting("/fit?width=5", &fit_body(false), "application/json")
        .await;
    problem(response, StatusCode::UNPROCESSABLE_ENTITY).await;
    // /couples draws no figures and takes no query parameters.
    let response = app
        .post_accepting("/couples?figure=couples", &batch_body(), "text/csv")
        .await;
    let doc = problem(response, StatusCode::UNPROCESSABLE_ENTITY).await;
    assert_eq!(fields(&doc), ["figure"]);
}

#[tokio::test]
async fn the_openapi_document_lists_the_media_types_and_figure_names() {
    let doc: Value = serde_json::from_str(&nearimpact::openapi_json()).unwrap();
    let paths = &doc["paths"];
    for (path, names) in FIGURES {
        let operation = &paths[path]["post"];
        let content = operation["responses"]["200"]["content"]
            .as_object()
            .unwrap();
        let media: Vec<&String> = content.keys().collect();
        assert_eq!(
            media,
            ["application/json", "text/csv", "image/svg+xml", "image/png"],
            "{path}"
        );
        assert!(operation["responses"]["406"].is_object(), "{path}");
        let params = operation["parameters"].as_array().unwrap();
        let figure = params.iter().find(|p| p["name"] == "figure").unwrap();
        assert_eq!(figure["schema"]["enum"], json!(names), "{path}");
        for side in ["width", "height"] {
            let p = params.iter().find(|p| p["name"] == side).unwrap();
            assert_eq!(
                (
                    p["schema"]["minimum"].as_u64(),
                    p["schema"]["maximum"].as_u64()
                ),
                (Some(200), Some(4000))
            );
        }
    }
    for method in ["get", "post"] {
        let content = paths["/couples"][method]["responses"]["200"]["content"]
            .as_object()
            .unwrap();
        let media: Vec<&String> = content.keys().collect();
        assert_eq!(media, ["application/json", "text/csv"], "{method} /couples");
    }
    let example = &doc["components"]["schemas"]["SweepRequest"]["example"];
    assert_eq!(*example, sweep_body());
    assert_eq!(
        doc["components"]["schemas"]["SweepSwingSpec"]["additionalProperties"],
        false
    );
}
