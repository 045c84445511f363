//! `POST /inspect`: what a recording file holds, read as `POST /inverse` reads it.
//!
//! Expectations come from the example swing's JSON form (the same motion in metres), from
//! files laid out from the specification (`tests/support/c3d_writer.rs`) with coordinates
//! from a formula, and from the C3D specification's rules; the peer readers' view of the real
//! corpus is `tests/peers.rs`.

use reqwest::StatusCode;
use serde_json::{json, Value};

use crate::c3d_writer::{coordinate, grid, write, Spec, Value as Param};
use crate::common::{fields, ok_json, problem, spawn_app, TestApp};

const UNREADABLE: &str = "urn:nearimpact:problem:unreadable-file";
const INFEASIBLE: &str = "urn:nearimpact:problem:infeasible";
const INVALID: &str = "urn:nearimpact:problem:invalid-input";

fn example(name: &str) -> Vec<u8> {
    let path = format!("{}/examples/recordings/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read(&path).unwrap_or_else(|e| panic!("read {path}: {e}"))
}

async fn inspect_c3d(app: &TestApp, file: Vec<u8>, query: &str) -> Value {
    ok_json(
        app.inspect_body(file, "application/octet-stream", query)
            .await,
    )
    .await
}

fn strings(value: &Value) -> Vec<&str> {
    value
        .as_array()
        .expect("an array")
        .iter()
        .map(|v| v.as_str().expect("a string"))
        .collect()
}

#[tokio::test]
async fn the_example_swing_holds_its_four_labels_and_the_json_form_s_points_in_mm() {
    let app = spawn_app().await;
    let doc = inspect_c3d(&app, example("swing.c3d"), "?points=true").await;
    assert_eq!(doc["format"], "c3d");
    assert_eq!(doc["processor"], "intel");
    assert_eq!(doc["units"], "mm");
    assert_eq!(doc["rate_hz"], 1000.0);
    assert_eq!(strings(&doc["labels"]), ["LGRIP", "RGRIP", "HEAD", "STRN"]);
    let json: Value = serde_json::from_slice(&example("swing.json")).unwrap();
    let head_m = json["motion"]["head_m"].as_array().unwrap();
    assert_eq!(doc["frames"], head_m.len());
    assert_eq!(doc["valid_frames"], json!([41, 41, 41, 41]));
    assert_eq!(doc["descriptions"], json!([null, null, null, null]));
    assert_eq!(doc["analog"], Value::Null);
    assert_eq!(doc["warnings"], json!([]));
    let head = doc["points"][2].as_array().unwrap();
    for (ours, metres) in head.iter().zip(head_m) {
        for axis in 0..3 {
            let mm = ours[axis].as_f64().unwrap();
            let m = metres[axis].as_f64().unwrap();
            // The file stores single-precision floats.
            assert!(
                (mm * 1e-3 - m).abs() <= 1e-6 * m.abs().max(1.0),
                "{mm} mm, {m} m"
            );
        }
    }
    // Without points=true, no points.
    let doc = inspect_c3d(&app, example("swing.c3d"), "").await;
    assert!(doc.get("points").is_none(), "{doc}");
}

#[tokio::test]
async fn the_form_s_request_part_takes_units_and_residuals_and_the_warnings_say_why() {
    let app = spawn_app().await;
    let mut spec = Spec::new(&["A", "B"], grid(2, 5));
    spec.valid_word = Some(-1);
    spec.units = None;
    let file = write(&spec);
    let doc = ok_json(
        app.inspect_file(file.clone(), None, "", "application/json")
            .await,
    )
    .await;
    assert_eq!(doc["units"], Value::Null);
    assert_eq!(doc["valid_frames"], json!([0, 0]));
    assert_eq!(doc["warnings"][0]["code"], "every_point_invalid", "{doc}");
    let request = json!({"units": "cm", "residuals": "ignore"});
    let doc = ok_json(
        app.inspect_file(file, Some(&request), "?labels=B", "application/json")
            .await,
    )
    .await;
    assert_eq!(doc["units"], "cm");
    assert_eq!(doc["valid_frames"], json!([5, 5]));
    assert_eq!(strings(&doc["points_labels"]), ["B"]);
    let expected = coordinate(1, 4);
    for axis in 0..3 {
        let c = doc["points"][0][4][axis].as_f64().unwrap();
        assert!((c - f64::from(expected[axis])).abs() < 1e-3, "{doc}");
    }
}

#[tokio::test]
async fn accept_text_csv_gives_the_points_with_empty_cells_where_invalid() {
    let app = spawn_app().await;
    let mut frames = grid(2, 3);
    frames[1][0] = None;
    let mut spec = Spec::new(&["LGRIP", "HEAD"], frames);
    spec.rate = 200.0;
    let response = app.inspect_file(write(&spec), None, "", "text/csv").await;
    assert_eq!(response.status(), StatusCode::OK);
    let text = response.text().await.unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(
        lines[0],
        "frame,t_s,LGRIP_x,LGRIP_y,LGRIP_z,HEAD_x,HEAD_y,HEAD_z"
    );
    assert_eq!(lines.len(), 4);
    let row: Vec<&str> = lines[2].split(',').collect();
    assert_eq!(&row[..5], ["1", "0.005", "", "", ""]);
    let head_x: f64 = row[5].parse().unwrap();
    assert!((head_x - f64::from(coordinate(1, 1)[0])).abs() < 1e-3);
}

#[tokio::test]
async fn a_csv_table_is_read_with_its_roles_as_labels_in_metres() {
    let app = spawn_app().await;
    let doc = ok_json(
        app.inspect_body(example("swing.csv"), "text/csv", "?points=true")
            .await,
    )
    .await;
    assert_eq!(doc["format"], "csv");
    assert_eq!(strings(&doc["labels"]), ["hands", "head", "hub"]);
    assert_eq!(doc["units"], "m");
    assert_eq!(doc["frames"], 41);
    assert!(doc.get("processor").is_none());
    assert_eq!(
        doc["points"][1][0],
        json!([-0.2558694, -0.4073798, 0.62818])
    );
    // As a table, its own times and numbers.
    let response = app
        .inspect_file(example("swing.csv"), None, "", "text/csv")
        .await;
    let text = response.text().await.unwrap();
    let row: Vec<&str> = text.lines().nth(2).unwrap().split(',').collect();
    assert_eq!(&row[..2], ["1", "0.001"]);
    assert_eq!(&row[5..8], ["-0.2348806", "-0.3840786", "0.6026887"]);
}

#[tokio::test]
async fn a_broken_file_is_an_unreadable_file_naming_the_part() {
    let app = spawn_app().await;
    let c3d = example("swing.c3d");
    let mut backwards = c3d.clone();
    let word = 516 + 2 + usize::from(backwards[516]);
    backwards[word..word + 2].copy_from_slice(&(-4i16).to_le_bytes());
    let cases: [(Vec<u8>, &str); 4] = [
        (c3d[..c3d.len() / 2].to_vec(), "frame"),
        (c3d[..300].to_vec(), "the header"),
        (backwards, "the parameter section at byte 516"),
        (
            (0..4096u32).map(|i| (i * 7919 % 251) as u8).collect(),
            "not a C3D file",
        ),
    ];
    for (file, words) in cases {
        let response = app.inspect_body(file, "application/octet-stream", "").await;
        let doc = problem(response, StatusCode::UNPROCESSABLE_ENTITY).await;
        assert_eq!(doc["type"], UNREADABLE, "{doc}");
        assert_eq!(fields(&doc), ["file"], "{doc}");
        assert!(
            doc["errors"][0]["message"]
                .as_str()
                .unwrap()
                .contains(words),
            "{words}: {doc}"
        );
    }
}

#[tokio::test]
async fn a_label_the_file_lacks_an_unknown_query_or_a_wrong_type_is_refused() {
    let app = spawn_app().await;
    let response = app
        .inspect_body(
            example("swing.c3d"),
            "application/octet-stream",
            "?labels=HEAD,TOE",
        )
        .await;
    let doc = problem(response, StatusCode::UNPROCESSABLE_ENTITY).await;
    assert_eq!(doc["type"], INFEASIBLE);
    assert_eq!(fields(&doc), ["labels"]);
    assert!(doc["errors"][0]["message"]
        .as_str()
        .unwrap()
        .contains("\"LGRIP\""));

    let response = app
        .inspect_body(
            example("swing.c3d"),
            "application/octet-stream",
            "?frames=3",
        )
        .await;
    let doc = problem(response, StatusCode::UNPROCESSABLE_ENTITY).await;
    assert_eq!(
        (doc["type"].as_str(), fields(&doc)),
        (Some(INVALID), vec!["frames".to_string()])
    );

    let response = app
        .inspect_body(example("swing.c3d"), "application/json", "")
        .await;
    problem(response, StatusCode::UNSUPPORTED_MEDIA_TYPE).await;

    let request = json!({"markers": {"hands": ["LGRIP"], "head": ["HEAD"]}});
    let response = app
        .inspect_file(example("swing.c3d"), Some(&request), "", "application/json")
        .await;
    let doc = problem(response, StatusCode::UNPROCESSABLE_ENTITY).await;
    assert_eq!(fields(&doc), ["markers"], "{doc}");
}

/// The example swing's points in mm, per frame: grip, head, sternum.
fn swing_frames() -> Vec<Vec<Option<[f32; 3]>>> {
    let json: Value = serde_json::from_slice(&example("swing.json")).unwrap();
    let motion = &json["motion"];
    (0..41)
        .map(|f| {
            ["hands_m", "head_m", "hub_m"]
                .iter()
                .map(|k| {
                    let p = &motion[k][f];
                    Some([0, 1, 2].map(|a| (p[a].as_f64().unwrap() * 1000.0) as f32))
                })
                .collect()
        })
        .collect()
}

#[tokio::test]
async fn inverse_takes_residuals_ignore_for_a_file_whose_every_point_is_flagged_invalid() {
    let app = spawn_app().await;
    let mut spec = Spec::new(&["GRIP", "TIP", "STRN"], swing_frames());
    spec.rate = 1000.0;
    spec.valid_word = Some(-1);
    let file = write(&spec);
    let markers = json!({"hands": ["GRIP"], "head": ["TIP"], "hub": ["STRN"]});
    // As the specification reads it, the file holds no point.
    let response = app
        .inverse_file(
            file.clone(),
            Some(&json!({"markers": markers})),
            "application/json",
        )
        .await;
    problem(response, StatusCode::UNPROCESSABLE_ENTITY).await;
    let request = json!({"markers": markers, "residuals": "ignore"});
    let doc = ok_json(
        app.inverse_file(file, Some(&request), "application/json")
            .await,
    )
    .await;
    assert_eq!(doc["source"]["frames"], 41);
    assert_eq!(doc["source"]["warnings"][0]["code"], "every_point_invalid");
    // The same swing as the example's file, to its single precision.
    let example = ok_json(
        app.inverse_file(
            example("swing.c3d"),
            Some(&json!({"markers": {"hands": ["LGRIP", "RGRIP"], "head": ["HEAD"], "hub": ["STRN"]}})),
            "application/json",
        )
        .await,
    )
    .await;
    let (a, b) = (
        doc["impact"]["k_alpha_n_m"].as_f64().unwrap(),
        example["impact"]["k_alpha_n_m"].as_f64().unwrap(),
    );
    assert!((a - b).abs() < 1e-3 * b.abs(), "{a} against {b}");
}

#[tokio::test]
async fn inverse_reports_the_reader_s_warnings_and_lists_labels_with_descriptions() {
    let app = spawn_app().await;
    // The example swing, with POINT:FRAMES one past the frames it holds.
    let mut spec = Spec::new(&["GRIP", "TIP", "STRN"], swing_frames());
    spec.rate = 1000.0;
    spec.omit = vec![("POINT".into(), "FRAMES".into())];
    spec.extra = vec![
        (
            "POINT".into(),
            "FRAMES".into(),
            Param::Int(vec![42], vec![]),
        ),
        (
            "POINT".into(),
            "DESCRIPTIONS".into(),
            Param::Strings(vec![
                "club grip".into(),
                "club tip".into(),
                "sternum".into(),
            ]),
        ),
    ];
    let file = write(&spec);
    let response = app
        .inverse_file(file.clone(), None, "application/json")
        .await;
    let doc = problem(response, StatusCode::UNPROCESSABLE_ENTITY).await;
    let message = doc["errors"][0]["message"].as_str().unwrap();
    assert!(
        message.contains("\"GRIP\" (club grip), \"TIP\" (club tip)"),
        "{message}"
    );

    let request = json!({"markers": {"hands": ["GRIP"], "head": ["TIP"], "hub": ["STRN"]}});
    let doc = ok_json(
        app.inverse_file(file, Some(&request), "application/json")
            .await,
    )
    .await;
    assert_eq!(doc["source"]["frames"], 41);
    assert_eq!(
        doc["source"]["warnings"][0]["code"], "frame_count_disagrees",
        "{}",
        doc["source"]
    );
}
