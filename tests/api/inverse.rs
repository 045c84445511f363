//! `POST /inverse`: a recorded swing in three forms, the model's own motion read back, the
//! values at impact posted to `/fit`, tables and pictures, and every bad recording.
//!
//! Expected values come from the model itself (its impact state for the swing the recording
//! was made from, model.md §8: the inverse dynamics of the model's motion give back the
//! model's values), from api.md (names, figures, limits), and from identities (the three forms
//! of one recording agree; the CSV holds the JSON's numbers).

use nearimpact::Config;
use nearimpact_solver::recorded::testing::{Embedding, SyntheticHub, SyntheticSwing};
use reqwest::StatusCode;
use serde_json::{json, Map, Value};

use crate::common::{fields, num, ok_json, problem, spawn_app, spawn_app_with, TestApp};
use crate::recording_json::motion_json;

const INFEASIBLE: &str = "urn:nearimpact:problem:infeasible";
const UNREADABLE: &str = "urn:nearimpact:problem:unreadable-file";
const INVALID: &str = "urn:nearimpact:problem:invalid-input";
const LIMIT: &str = "urn:nearimpact:problem:limit-exceeded";

fn example(name: &str) -> Vec<u8> {
    let path = format!("{}/examples/recordings/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn example_json() -> Value {
    serde_json::from_slice(&example("swing.json")).expect("swing.json is JSON")
}

/// The markers of `swing.c3d` (examples/recordings/README.md).
fn c3d_markers() -> Value {
    json!({"markers": {"hands": ["LGRIP", "RGRIP"], "head": ["HEAD"], "hub": ["STRN"]}})
}

/// A recording of the model's motion as the JSON form's `motion`, and the truth.
fn motion_of(swing: &SyntheticSwing) -> (Value, nearimpact_solver::ImpactState) {
    let rec = swing.record().expect("a recording of the model's motion");
    (motion_json(&rec), rec.truth)
}

async fn inverse_ok(app: &TestApp, body: &Value) -> Value {
    ok_json(app.inverse(body).await).await
}

/// The problem of a 422, checked for its type and the field it names.
async fn refused(app: &TestApp, body: &Value, kind: &str, field: &str) -> Value {
    let doc = problem(app.inverse(body).await, StatusCode::UNPROCESSABLE_ENTITY).await;
    assert_eq!(doc["type"], kind, "{doc}");
    assert!(fields(&doc).iter().any(|f| f == field), "no {field}: {doc}");
    doc
}

/// The problem of a 422 to an upload of `file` with the `request` part `options`, checked
/// for its type and for naming `field` alone.
async fn refused_file(
    app: &TestApp,
    file: Vec<u8>,
    options: Option<&Value>,
    kind: &str,
    field: &str,
) -> Value {
    let response = app.inverse_file(file, options, "application/json").await;
    let doc = problem(response, StatusCode::UNPROCESSABLE_ENTITY).await;
    assert_eq!(doc["type"], kind, "{doc}");
    assert_eq!(fields(&doc), [field], "{doc}");
    doc
}

fn message(doc: &Value) -> String {
    doc["errors"][0]["message"]
        .as_str()
        .unwrap_or_default()
        .to_string()
}

/// `|a − b| ≤ rel · |b|`.
fn close(what: &str, a: f64, b: f64, rel: f64) {
    assert!(
        (a - b).abs() <= rel * b.abs(),
        "{what}: {a} against {b} ({:.3} %)",
        100.0 * (a - b) / b
    );
}

// The three forms of one recording

#[tokio::test]
async fn the_example_swing_gives_one_answer_as_json_csv_and_c3d() {
    let app = spawn_app().await;
    let from_json = inverse_ok(&app, &example_json()).await;
    let from_csv = ok_json(
        app.inverse_file(example("swing.csv"), None, "application/json")
            .await,
    )
    .await;
    let from_c3d = ok_json(
        app.inverse_file(example("swing.c3d"), Some(&c3d_markers()), "*/*")
            .await,
    )
    .await;
    assert_eq!(from_json["source"]["format"], "json");
    assert_eq!(from_csv["source"]["format"], "csv");
    assert_eq!(from_c3d["source"]["format"], "c3d");
    assert_eq!(from_c3d["source"]["units"], "mm");
    // The C3D file's event at its last frame (examples/recordings/README.md), on the clock of
    // the file's first frame: frame 40 at 1000 Hz.
    let event = &from_c3d["source"]["events"][0];
    assert_eq!(event["label"], "Impact");
    close("event time", num(event, "time_s"), 0.040, 1e-6);

    // The CSV holds the JSON's numbers: everything but the source is the same to the bit.
    let without_source = |v: &Value| {
        let mut v = v.clone();
        v.as_object_mut().unwrap().remove("source");
        v
    };
    assert_eq!(without_source(&from_csv), without_source(&from_json));

    // The C3D file holds single-precision millimetres: every value at impact agrees within
    // the two recordings' combined standard error (both are of the noise of rounding).
    let (a, b) = (&from_json["impact"], &from_c3d["impact"]);
    assert_eq!(a["t_s"], b["t_s"]);
    assert_eq!(a["detected_by"], b["detected_by"]);
    for key in [
        "force_n",
        "moment_of_force_n_m",
        "k_alpha_n_m",
        "club_torque_n_m",
    ] {
        let se = num(&a["uncertainty"], key).hypot(num(&b["uncertainty"], key));
        let (x, y) = (num(a, key), num(b, key));
        assert!(
            (x - y).abs() <= 2.0 * se,
            "{key}: {x} (JSON) and {y} (C3D) differ by more than 2 SE = {}",
            2.0 * se
        );
    }
    let frames = |v: &Value| v["frames"].as_array().unwrap().clone();
    assert_eq!(frames(&from_json).len(), 41);
    assert_eq!(frames(&from_c3d).len(), 41);
    for (f, g) in frames(&from_json).iter().zip(frames(&from_c3d)) {
        assert_eq!(f["t_s"], g["t_s"]);
        // f32 mm carry 7 significant digits, 0.1 µm at 2 m from the lab's origin; the plane
        // and axes fitted to them turn by about a microradian, which moves a point 1.5 m from
        // the hub by a few µm.
        for key in ["hands_x_m", "hands_y_m", "head_x_m", "head_y_m"] {
            assert!((num(f, key) - num(&g, key)).abs() < 1e-5, "{key}: {f} {g}");
        }
    }
}

// The model's own motion

#[tokio::test]
async fn the_models_own_motion_gives_the_models_values_and_its_negative_couple() {
    let app = spawn_app().await;
    // The tolerances: 0.5 % through impact, 1 % cut at impact (noise-free, 1000 Hz,
    // in a tilted lab with the hub away from the origin).
    for (after_s, tolerance) in [(0.05, 0.005), (0.0, 0.01)] {
        let swing = SyntheticSwing {
            after_s,
            ..SyntheticSwing::default()
        };
        let (motion, truth) = motion_of(&swing);
        let answer = inverse_ok(&app, &json!({"motion": motion})).await;
        let impact = &answer["impact"];
        assert!(num(impact, "k_alpha_n_m") < 0.0, "Kα is negative");
        for (key, expected) in [
            ("force_n", truth.force_n),
            ("moment_of_force_n_m", truth.moment_of_force_n_m),
            ("k_alpha_n_m", truth.k_alpha_n_m),
            ("club_speed_m_s", truth.club_speed_m_s),
        ] {
            close(key, num(impact, key), expected, tolerance);
        }
        // The identified swing is the one the recording was made from (0.5 %).
        let id = &answer["identified"];
        for (key, expected) in [
            ("delta_m", truth.delta_m),
            ("xi", truth.xi),
            ("y_m", truth.y_m),
            ("arm_length_m", 0.7644),
            ("club_length_m", 1.092),
        ] {
            close(key, num(id, key), expected, 0.005);
        }
        // ... and the model's state for it is the truth, so the two agree.
        let model = &answer["model"];
        close(
            "model Kα",
            num(model, "k_alpha_n_m"),
            truth.k_alpha_n_m,
            0.01,
        );
        assert!(num(&answer["agreement"], "error") < tolerance);
        assert!(impact["basis"].is_string());
        // 3-D in a plane: the fitted plane holds the points to rounding.
        assert!(num(&answer["plane"], "rms_out_of_plane_m") < 1e-9);
        assert!(num(&answer["club"], "length_range_m") < 1e-6);
    }
}

#[tokio::test]
async fn a_swing_in_the_plane_mirrored_and_without_a_hub_still_shows_a_negative_couple() {
    let app = spawn_app().await;
    let swing = SyntheticSwing {
        embedding: Embedding::Plane {
            angle_rad: 2.0,
            mirrored: true,
            hub_m: [0.3, -0.4],
        },
        hub: SyntheticHub::None,
        ..SyntheticSwing::default()
    };
    let (motion, truth) = motion_of(&swing);
    let answer = inverse_ok(&app, &json!({"motion": motion})).await;
    close(
        "Kα",
        num(&answer["impact"], "k_alpha_n_m"),
        truth.k_alpha_n_m,
        0.005,
    );
    assert_eq!(answer["source"]["dimensions"], 2);
    assert!(answer.get("plane").is_none(), "no plane in 2-D");
    // Without a hub marker the hub comes from the hands: the mirrored plane's hub found,
    // the swing identified about it, and the frames carry the arm's angles.
    let hands = &answer["provenance"]["hands_hub"];
    let hub_x = hands["centre_m"][0].as_f64().unwrap_or(f64::NAN);
    close("hub x", hub_x, 0.3, 1e-4);
    for key in ["identified", "model", "agreement"] {
        assert!(
            answer.get(key).is_some(),
            "{key} about the hub from the hands"
        );
    }
    close(
        "δ",
        num(&answer["identified"], "delta_m"),
        truth.delta_m,
        1e-3,
    );
    assert!(answer["frames"][0].get("theta_rad").is_some());
}

// The estimator at impact and what rests on what

fn names(list: &Value) -> Vec<&str> {
    list.as_array()
        .map(|a| a.iter().filter_map(Value::as_str).collect())
        .unwrap_or_default()
}

#[tokio::test]
async fn the_pendulum_fit_is_the_default_with_a_hub_and_says_what_is_model_based() {
    let app = spawn_app().await;
    let (motion, truth) = motion_of(&SyntheticSwing::default());
    for requested in [None, Some("pendulum_fit")] {
        let mut body = json!({"motion": motion});
        if let Some(r) = requested {
            body["impact_estimator"] = json!(r);
        }
        let answer = inverse_ok(&app, &body).await;
        let p = &answer["provenance"];
        assert_eq!(p["requested"], requested.unwrap_or("auto"));
        assert_eq!(p["estimator"], "pendulum_fit", "{p}");
        assert_eq!(answer["impact"]["estimator"], "pendulum_fit");
        for basis in [&p["impact"], &p["identified"], &answer["impact"]["basis"]] {
            assert_eq!(basis, "model_based");
        }
        assert!(p.get("fallback").is_none());
        let model_based = names(&p["model_based"]);
        let model_free = names(&p["model_free"]);
        for block in ["impact", "identified", "pendulum", "model", "agreement"] {
            assert!(model_based.contains(&block), "{block}: {p}");
        }
        for block in [
            "frames",
            "plane",
            "axes",
            "club",
            "filter",
            "gaps",
            "hub_motion",
        ] {
            assert!(model_free.contains(&block), "{block}: {p}");
        }
        // Every block of the answer is in exactly one of the lists.
        for block in [
            "frames",
            "impact",
            "identified",
            "pendulum",
            "hub_motion",
            "model",
        ] {
            assert!(answer.get(block).is_some(), "{block}");
            assert!(model_based.contains(&block) != model_free.contains(&block));
        }
        // The fit of the model's own motion (noise-free, 1000 Hz, through impact) is the
        // model's state (0.5 %, the tolerance through impact).
        let fit = &answer["pendulum"];
        for (key, expected) in [
            ("k_alpha_n_m", truth.k_alpha_n_m),
            ("force_n", truth.force_n),
            ("moment_of_force_n_m", truth.moment_of_force_n_m),
            ("club_torque_n_m", truth.club_torque_n_m),
            ("club_speed_m_s", truth.club_speed_m_s),
            ("theta_ddot_rad_s2", truth.theta_ddot_rad_s2),
            ("phi_ddot_rad_s2", truth.phi_ddot_rad_s2),
            ("arm_length_m", 0.7644),
            ("club_length_m", 1.092),
        ] {
            close(key, num(fit, key), expected, 0.005);
        }
        // Tα − Mα, the couple the club feels, is Kα for the paper's club (Is = 0).
        close(
            "Tα − Mα",
            num(fit, "club_couple_n_m"),
            num(fit, "club_torque_n_m") - num(fit, "moment_of_force_n_m"),
            1e-9,
        );
        close(
            "Tα − Mα = Kα",
            num(fit, "club_couple_n_m"),
            num(fit, "k_alpha_n_m"),
            1e-6,
        );
        assert!(num(&fit["uncertainty"], "k_alpha_n_m") >= 0.0);
        assert!(num(fit, "frames_used") > 0.0);
        // The values at impact are the fit's.
        close(
            "Kα at impact",
            num(&answer["impact"], "k_alpha_n_m"),
            num(fit, "k_alpha_n_m"),
            1e-9,
        );
        // A hub at rest.
        let hub = &answer["hub_motion"];
        assert!(num(hub, "speed_m_s") < 1e-9, "{hub}");
        assert!(num(hub, "acceleration_magnitude_m_s2") < 1e-6, "{hub}");
    }
}

#[tokio::test]
async fn the_local_polynomial_is_model_free_and_without_a_hub_the_hub_comes_from_the_hands() {
    let app = spawn_app().await;
    let (motion, truth) = motion_of(&SyntheticSwing::default());
    let answer = inverse_ok(
        &app,
        &json!({"motion": motion, "impact_estimator": "local_polynomial"}),
    )
    .await;
    let p = &answer["provenance"];
    assert_eq!(p["estimator"], "local_polynomial");
    assert_eq!(answer["impact"]["basis"], "model_free");
    assert_eq!(p["identified"], "model_free");
    assert!(answer.get("pendulum").is_none());
    assert!(
        answer.get("hub_motion").is_some(),
        "the hub's motion is model-free"
    );
    let model_free = names(&p["model_free"]);
    for block in ["frames", "impact", "identified", "hub_motion"] {
        assert!(model_free.contains(&block), "{block}: {p}");
    }
    assert_eq!(names(&p["model_based"]), ["model", "agreement"]);
    close(
        "Kα",
        num(&answer["impact"], "k_alpha_n_m"),
        truth.k_alpha_n_m,
        0.005,
    );

    // Without a hub, auto swings the pendulum about the hub estimated from the hands, and
    // says so; the pendulum fit asked for by name wants a recorded hub.
    let swing = SyntheticSwing {
        hub: SyntheticHub::None,
        ..SyntheticSwing::default()
    };
    let (motion, truth) = motion_of(&swing);
    let answer = inverse_ok(&app, &json!({"motion": motion})).await;
    let p = &answer["provenance"];
    assert_eq!(p["estimator"], "pendulum_fit", "{p}");
    assert_eq!(p["hub"], "hands", "{p}");
    let hands = &p["hands_hub"];
    assert_eq!(hands["used"], true, "{p}");
    assert!(hands.get("marker_distance_m").is_none(), "{p}");
    assert!(num(hands, "last_frame") > num(hands, "first_frame"), "{p}");
    close("arm from the hands", num(hands, "radius_m"), 0.7644, 1e-4);
    close(
        "Kα",
        num(&answer["impact"], "k_alpha_n_m"),
        truth.k_alpha_n_m,
        0.005,
    );
    let local = json!({"motion": motion, "impact_estimator": "local_polynomial"});
    let answer = inverse_ok(&app, &local).await;
    assert_eq!(answer["provenance"]["hub"], "none");
    assert!(answer.get("hub_motion").is_none());
    let body = json!({"motion": motion, "impact_estimator": "pendulum_fit"});
    let doc = refused(&app, &body, INFEASIBLE, "impact_estimator").await;
    assert!(message(&doc).contains("motion.hub_m"), "{doc}");
    let options = json!({"impact_estimator": "pendulum_fit"});
    let doc = refused_file(
        &app,
        csv_without_hub(),
        Some(&options),
        INFEASIBLE,
        "impact_estimator",
    )
    .await;
    assert!(message(&doc).contains("hub_* columns"), "{doc}");
    // A C3D file with no hub among the chosen markers: the markers' option is named.
    let options = json!({
        "markers": {"hands": ["LGRIP", "RGRIP"], "head": ["HEAD"]},
        "impact_estimator": "pendulum_fit",
    });
    let doc = refused_file(
        &app,
        example("swing.c3d"),
        Some(&options),
        INFEASIBLE,
        "impact_estimator",
    )
    .await;
    assert!(message(&doc).contains("markers.hub"), "{doc}");
    let body = json!({"motion": motion, "impact_estimator": "pendulum"});
    refused(&app, &body, INVALID, "impact_estimator").await;
}

#[tokio::test]
async fn the_answer_says_how_its_couples_were_fitted_and_checks_the_hub_marker_against_the_hands() {
    let app = spawn_app().await;
    let (motion, _) = motion_of(&SyntheticSwing {
        noise_m: 2e-4,
        after_s: 0.0,
        ..SyntheticSwing::default()
    });
    let answer = inverse_ok(&app, &json!({"motion": motion, "impact_t_s": 0.0})).await;
    let p = &answer["provenance"];
    assert_eq!(p["couples"], "linear", "{p}");
    assert!(num(p, "misfit_factor") >= 1.0, "{p}");
    assert_eq!(p["hub"], "marker");
    let hands = &p["hands_hub"];
    assert_eq!(hands["used"], false);
    let se = hands["centre_se_m"][0].as_f64().unwrap_or(f64::NAN);
    assert!(num(hands, "marker_distance_m") < 5.0 * se, "{hands}");
    let check = &p["model_free_check"];
    assert_eq!(check["estimator"], "local_polynomial");
    assert!(num(&check["uncertainty"], "k_alpha_n_m") > 0.0, "{check}");
    assert!(answer["warnings"].is_array(), "{answer}");
}

/// `swing.csv` without its hub columns.
fn csv_without_hub() -> Vec<u8> {
    let text = String::from_utf8(example("swing.csv")).expect("swing.csv is text");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let keep: Vec<usize> = (0..header.len())
        .filter(|&i| !header[i].starts_with("hub_"))
        .collect();
    let row = |cells: Vec<&str>| keep.iter().map(|&i| cells[i]).collect::<Vec<_>>().join(",");
    std::iter::once(row(header.clone()))
        .chain(lines.map(|l| row(l.split(',').collect())))
        .collect::<Vec<_>>()
        .join("\n")
        .into_bytes()
}

#[tokio::test]
async fn a_moving_hub_is_measured_and_one_accelerating_past_a_g_falls_back_or_is_refused() {
    let app = spawn_app().await;
    // The hub drifting at 1 m/s across the line: its motion read back, the loads unchanged.
    let swing = SyntheticSwing {
        hub_velocity_m_s: [0.6, 0.8],
        ..SyntheticSwing::default()
    };
    let (motion, truth) = motion_of(&swing);
    let answer = inverse_ok(&app, &json!({"motion": motion})).await;
    assert_eq!(answer["provenance"]["estimator"], "pendulum_fit");
    let hub = &answer["hub_motion"];
    close("hub speed", num(hub, "speed_m_s"), 1.0, 1e-6);
    assert!(num(hub, "acceleration_magnitude_m_s2") < 1e-6, "{hub}");
    assert!(num(hub, "last_frame") > num(hub, "first_frame"));
    close(
        "Kα",
        num(&answer["impact"], "k_alpha_n_m"),
        truth.k_alpha_n_m,
        0.005,
    );

    // Accelerating at 2 g: auto falls back to the local polynomial and says why ...
    let swing = SyntheticSwing {
        hub_acceleration_m_s2: [19.62, 0.0],
        ..SyntheticSwing::default()
    };
    let (motion, _) = motion_of(&swing);
    let answer = inverse_ok(&app, &json!({"motion": motion})).await;
    let p = &answer["provenance"];
    assert_eq!(p["estimator"], "local_polynomial", "{p}");
    assert_eq!(p["fallback"]["estimator"], "pendulum_fit");
    assert_eq!(p["fallback"]["field"], "motion.hub_m");
    assert!(p["fallback"]["reason"]
        .as_str()
        .unwrap_or_default()
        .contains("m/s²"));
    close(
        "hub acceleration",
        num(&answer["hub_motion"], "acceleration_magnitude_m_s2"),
        19.62,
        1e-6,
    );
    // ... and the pendulum fit asked for is refused, naming the hub.
    let body = json!({"motion": motion, "impact_estimator": "pendulum_fit"});
    refused(&app, &body, INFEASIBLE, "motion.hub_m").await;
}

// The values at impact, posted to /fit

#[tokio::test]
async fn the_impact_block_posts_to_fit_as_its_measurement_as_it_is() {
    let app = spawn_app().await;
    let answer = inverse_ok(&app, &example_json()).await;
    let impact = answer["impact"].clone();
    let search = json!({"delta_m": [0.0784], "xi": {"min": 0.9, "max": 1.1, "steps": 21}, "y_frac": {"min": 0.4, "max": 0.6, "steps": 21}});
    let fit = ok_json(
        app.fit(&json!({"measured": impact, "search": search}))
            .await,
    )
    .await;
    // The recording is the paper's section VII swing (examples/recordings/README.md): the
    // fit finds it back, ξ = 1, y / y_max = 0.5, and matches the recording's numbers.
    let best = &fit["best"];
    close("ξ", num(best, "xi"), 1.0, 0.01);
    close("y/y_max", num(best, "y_frac"), 0.5, 0.02);
    assert!(num(best, "error") < 0.005, "{best}");
    // An unknown field in `measured` is still refused.
    let mut typo = impact.clone();
    typo["force_newtons"] = json!(1.0);
    let doc = problem(
        app.fit(&json!({"measured": typo})).await,
        StatusCode::UNPROCESSABLE_ENTITY,
    )
    .await;
    assert_eq!(doc["type"], INVALID);
    assert_eq!(fields(&doc), ["measured.force_newtons"]);
}

// Tables and pictures

#[tokio::test]
async fn accept_text_csv_gives_the_frames_with_the_json_names_and_numbers() {
    let app = spawn_app().await;
    let body = example_json();
    let json_answer = inverse_ok(&app, &body).await;
    let response = app.post_accepting("/inverse", &body, "text/csv").await;
    assert_eq!(response.status(), 200);
    assert!(response.headers()["content-type"]
        .to_str()
        .unwrap()
        .starts_with("text/csv"));
    let text = response.text().await.unwrap();
    let lines: Vec<&str> = text.split("\r\n").filter(|l| !l.is_empty()).collect();
    let frames = json_answer["frames"].as_array().unwrap();
    assert_eq!(lines.len(), frames.len() + 1);
    let header: Vec<&str> = lines[0].split(',').collect();
    let keys: Vec<&String> = frames[0].as_object().unwrap().keys().collect();
    assert_eq!(header, keys);
    for (line, frame) in lines[1..].iter().zip(frames) {
        for (cell, key) in line.split(',').zip(&header) {
            let value = &frame[*key];
            match value {
                Value::Number(n) => assert_eq!(cell.parse::<f64>().unwrap(), n.as_f64().unwrap()),
                Value::Bool(b) => assert_eq!(cell, b.to_string()),
                Value::Null => assert!(cell.is_empty()),
                other => panic!("{key}: {other}"),
            }
        }
    }
}

#[tokio::test]
async fn the_three_figures_draw_from_any_form_with_torques_the_default() {
    let app = spawn_app().await;
    let body = example_json();
    let svg = app.post_accepting("/inverse", &body, "image/svg+xml").await;
    assert_eq!(svg.status(), 200);
    assert_eq!(
        svg.headers()["content-disposition"],
        "inline; filename=\"torques.svg\""
    );
    let text = svg.text().await.unwrap();
    assert!(text.contains("Fig. 14"), "torques is the default figure");
    for (figure, title) in [("forces", "Fig. 13"), ("path", "Figs. 10–12")] {
        let response = app
            .post_accepting(&format!("/inverse?figure={figure}"), &body, "image/svg+xml")
            .await;
        assert_eq!(response.status(), 200, "{figure}");
        assert!(response.text().await.unwrap().contains(title), "{figure}");
    }
    // A file upload draws too, as a PNG of the asked size.
    let png = app
        .inverse_file(example("swing.csv"), None, "image/png")
        .await;
    assert_eq!(png.status(), 200);
    let bytes = png.bytes().await.unwrap();
    let decoder = png::Decoder::new(&bytes[..]);
    let info = decoder.read_info().unwrap();
    assert_eq!((info.info().width, info.info().height), (1000, 700));
    // The figure names are this route's.
    let response = app
        .post_accepting("/inverse?figure=error_map", &body, "image/png")
        .await;
    let doc = problem(response, StatusCode::UNPROCESSABLE_ENTITY).await;
    assert_eq!(fields(&doc), ["figure"]);
    assert!(message(&doc).contains("torques, forces, path"), "{doc}");
}

// Bad recordings: api.md's list, each a 422 naming the problem

/// The example swing with `edit` applied to its `motion`.
fn edited(edit: impl FnOnce(&mut Map<String, Value>)) -> Value {
    let mut body = example_json();
    edit(body["motion"].as_object_mut().unwrap());
    body
}

fn array(motion: &mut Map<String, Value>, key: &str) -> Vec<Value> {
    motion[key].as_array().unwrap().clone()
}

#[tokio::test]
async fn fewer_frames_than_the_method_needs_is_infeasible() {
    let app = spawn_app().await;
    let body = edited(|m| {
        for key in ["t_s", "hands_m", "head_m", "hub_m"] {
            let short: Vec<Value> = array(m, key).into_iter().take(5).collect();
            m.insert(key.into(), Value::Array(short));
        }
    });
    let doc = refused(&app, &body, INFEASIBLE, "motion").await;
    assert!(message(&doc).contains("5 frame(s) where at least"), "{doc}");
}

#[tokio::test]
async fn time_that_does_not_increase_or_is_unevenly_sampled_is_infeasible() {
    let app = spawn_app().await;
    let backwards = edited(|m| {
        let mut t = array(m, "t_s");
        t[10] = t[9].clone();
        m.insert("t_s".into(), Value::Array(t));
    });
    let doc = refused(&app, &backwards, INFEASIBLE, "motion.t_s").await;
    assert!(message(&doc).contains("motion.t_s[10]"), "{doc}");
    let uneven = edited(|m| {
        let mut t = array(m, "t_s");
        t[20] = json!(t[20].as_f64().unwrap() + 0.0004);
        m.insert("t_s".into(), Value::Array(t));
    });
    let doc = refused(&app, &uneven, INFEASIBLE, "motion.t_s").await;
    assert!(message(&doc).contains("frames 19 and 20"), "{doc}");
}

#[tokio::test]
async fn arrays_of_different_lengths_are_infeasible_naming_the_array() {
    let app = spawn_app().await;
    let body = edited(|m| {
        let mut head = array(m, "head_m");
        head.pop();
        m.insert("head_m".into(), Value::Array(head));
    });
    let doc = refused(&app, &body, INFEASIBLE, "motion.head_m").await;
    assert!(message(&doc).contains("40 entries"), "{doc}");
}

#[tokio::test]
async fn a_gap_too_long_to_fill_names_the_marker_and_the_frames_and_a_short_one_is_filled() {
    let app = spawn_app().await;
    let gap = |first: usize, last: usize| {
        edited(move |m| {
            let mut head = array(m, "head_m");
            for p in &mut head[first..=last] {
                *p = Value::Null;
            }
            m.insert("head_m".into(), Value::Array(head));
        })
    };
    // 12 frames at 1000 Hz: more than the 10 ms filled.
    let doc = refused(&app, &gap(10, 21), INFEASIBLE, "motion.head_m").await;
    assert!(message(&doc).contains("frames 10 to 21"), "{doc}");
    // 3 frames: filled, and said so.
    let answer = inverse_ok(&app, &gap(10, 12)).await;
    assert_eq!(answer["gaps"]["longest_filled_frames"], 3);
    assert_eq!(
        answer["gaps"]["filled"],
        json!([{"marker": "motion.head_m", "first_frame": 10, "last_frame": 12}])
    );
    assert_eq!(answer["frames"][11]["filled"], true);
    assert_eq!(answer["frames"][13]["filled"], false);
}

#[tokio::test]
async fn a_club_whose_length_varies_too_much_to_be_rigid_is_infeasible() {
    let app = spawn_app().await;
    let body = edited(|m| {
        let mut head = array(m, "head_m");
        // The head marker slips 5 cm along x from frame 20 on.
        for p in &mut head[20..] {
            p[0] = json!(p[0].as_f64().unwrap() + 0.05);
        }
        m.insert("head_m".into(), Value::Array(head));
    });
    let doc = refused(&app, &body, INFEASIBLE, "club").await;
    assert!(
        message(&doc).contains("a marker slipped or is mislabelled"),
        "{doc}"
    );
}

#[tokio::test]
async fn the_club_option_takes_a_tolerance_or_takes_the_club_as_rigid_with_a_warning() {
    let app = spawn_app().await;
    // The head marker 4 cm off along x from frame 20 on: beyond the default 2 cm.
    let body = |club: Value| {
        let mut b = edited(|m| {
            let mut head = array(m, "head_m");
            for p in &mut head[20..] {
                p[0] = json!(p[0].as_f64().unwrap() + 0.04);
            }
            m.insert("head_m".into(), Value::Array(head));
        });
        b["club"] = club;
        b
    };
    refused(&app, &body(json!({})), INFEASIBLE, "club").await;
    // A wider tolerance takes it, and says what it allowed.
    let answer = inverse_ok(&app, &body(json!({"tolerance_m": 0.08}))).await;
    close(
        "tolerance",
        num(&answer["club"], "max_length_range_m"),
        0.08,
        1e-12,
    );
    assert_eq!(answer["club"]["rigid"], false);
    // Taken as rigid: its length the median distance, the spread a warning.
    let answer = inverse_ok(&app, &body(json!({"rigid": true}))).await;
    let club = &answer["club"];
    assert_eq!(club["rigid"], true);
    assert!(num(club, "length_range_m") > 0.02, "{club}");
    assert!(num(club, "last_frame") >= num(club, "first_frame"));
    let codes: Vec<&str> = answer["warnings"]
        .as_array()
        .map(|w| w.iter().filter_map(|w| w["code"].as_str()).collect())
        .unwrap_or_default();
    assert!(codes.contains(&"club_length_spread"), "{codes:?}");
    // A tolerance of 0 or less, or an option that is not there, is named.
    for bad in [json!({"tolerance_m": 0}), json!({"tolerance_m": -1})] {
        let doc = refused(&app, &body(bad), INFEASIBLE, "club.tolerance_m").await;
        assert!(message(&doc).contains("greater than 0"), "{doc}");
    }
    refused(&app, &body(json!({"stiff": true})), INVALID, "club.stiff").await;
}

#[tokio::test]
async fn points_of_two_and_three_coordinates_mixed_are_infeasible_and_four_are_invalid() {
    let app = spawn_app().await;
    let mixed = edited(|m| {
        let mut head = array(m, "head_m");
        head[3] = json!([1.0, 2.0]);
        m.insert("head_m".into(), Value::Array(head));
    });
    let doc = refused(&app, &mixed, INFEASIBLE, "motion.head_m").await;
    assert!(
        message(&doc).contains("motion.head_m[3] has 2 coordinates"),
        "{doc}"
    );
    let four = edited(|m| {
        let mut head = array(m, "head_m");
        head[12] = json!([1.0, 2.0, 3.0, 4.0]);
        m.insert("head_m".into(), Value::Array(head));
    });
    refused(&app, &four, INVALID, "motion.head_m[12]").await;
}

#[tokio::test]
async fn one_clock_exactly_and_no_unknown_fields() {
    let app = spawn_app().await;
    let both = edited(|m| {
        m.insert("frame_rate_hz".into(), json!(1000.0));
    });
    let doc = refused(&app, &both, INVALID, "motion.t_s").await;
    assert_eq!(fields(&doc), ["motion.t_s", "motion.frame_rate_hz"]);
    let neither = edited(|m| {
        m.remove("t_s");
    });
    refused(&app, &neither, INVALID, "motion.t_s").await;
    // The rate instead of the times gives the same frames (t = i / rate).
    let by_rate = edited(|m| {
        m.remove("t_s");
        m.insert("frame_rate_hz".into(), json!(1000.0));
    });
    let a = inverse_ok(&app, &by_rate).await;
    let b = inverse_ok(&app, &example_json()).await;
    assert_eq!(a["impact"], b["impact"]);
    let unknown = edited(|m| {
        m.insert("grip_m".into(), json!([]));
    });
    refused(&app, &unknown, INVALID, "motion.grip_m").await;
    let rate_out_of_bounds = edited(|m| {
        m.remove("t_s");
        m.insert("frame_rate_hz".into(), json!(5.0));
    });
    refused(&app, &rate_out_of_bounds, INVALID, "motion.frame_rate_hz").await;
    let mut cutoff = example_json();
    cutoff["filter"] = json!({"cutoff_hz": 900.0});
    let doc = refused(&app, &cutoff, INFEASIBLE, "filter.cutoff_hz").await;
    assert!(message(&doc).contains("Nyquist"), "{doc}");
    cutoff["filter"] = json!("smooth");
    refused(&app, &cutoff, INVALID, "filter").await;
}

#[tokio::test]
async fn an_impact_time_outside_the_recording_is_infeasible_and_a_given_one_is_used() {
    let app = spawn_app().await;
    let mut body = example_json();
    body["impact_t_s"] = json!(0.5);
    refused(&app, &body, INFEASIBLE, "impact_t_s").await;
    body["impact_t_s"] = json!(0.03);
    let answer = inverse_ok(&app, &body).await;
    assert_eq!(answer["impact"]["detected_by"], "given");
    assert_eq!(answer["impact"]["t_s"], json!(0.03));
    body["impact_t_s"] = Value::Null;
    let answer = inverse_ok(&app, &body).await;
    assert_eq!(answer["impact"]["detected_by"], "peak_speed");
}

#[tokio::test]
async fn gravity_in_the_lab_adds_the_clubs_weight_to_the_force() {
    let app = spawn_app().await;
    let without = inverse_ok(&app, &example_json()).await;
    let mut body = example_json();
    body["gravity_m_s2"] = json!([0.0, 0.0, -9.81]);
    let with = inverse_ok(&app, &body).await;
    // F = M2 (a − g): the difference of the two forces is M2 g's in-plane part, whose size
    // is M2 · 9.81 · sin of the plane's 60° tilt (examples/recordings/README.md): the frames'
    // force components differ by it at every frame.
    let (f, g) = (&without["frames"][10], &with["frames"][10]);
    let dx = num(g, "force_x_n") - num(f, "force_x_n");
    let dy = num(g, "force_y_n") - num(f, "force_y_n");
    close(
        "|M2 g| in the plane",
        dx.hypot(dy),
        0.382 * 9.81 * 60f64.to_radians().sin(),
        1e-6,
    );
    let mut wrong = example_json();
    wrong["gravity_m_s2"] = json!([0.0, -9.81]);
    refused(&app, &wrong, INFEASIBLE, "gravity_m_s2").await;
}

// Files

#[tokio::test]
async fn a_c3d_label_not_in_the_file_is_named_with_the_labels_it_has() {
    let app = spawn_app().await;
    let request = json!({"markers": {"hands": ["LGRIP", "RGRP"], "head": ["HEAD"]}});
    let doc = refused_file(
        &app,
        example("swing.c3d"),
        Some(&request),
        INFEASIBLE,
        "markers.hands[1]",
    )
    .await;
    let labels = r#""LGRIP", "RGRIP", "HEAD", "STRN""#;
    assert!(message(&doc).contains(labels), "{doc}");
    // Without markers the answer lists them too.
    let response = app
        .inverse_file(example("swing.c3d"), None, "application/json")
        .await;
    let doc = problem(response, StatusCode::UNPROCESSABLE_ENTITY).await;
    assert_eq!(fields(&doc), ["markers"]);
    assert!(message(&doc).contains(labels), "{doc}");
}

#[tokio::test]
async fn a_truncated_or_malformed_file_is_an_unreadable_file_naming_the_file() {
    let app = spawn_app().await;
    let c3d = example("swing.c3d");
    let markers = c3d_markers();
    let cases: [(&str, Vec<u8>, Option<&Value>); 3] = [
        ("truncated", c3d[..c3d.len() / 2].to_vec(), Some(&markers)),
        (
            "not a C3D file",
            (0..4096u32).map(|i| (i * 7919 % 251) as u8).collect(),
            Some(&markers),
        ),
        ("is not a recording column", b"time,x\n0,1\n".to_vec(), None),
    ];
    for (words, file, request) in cases {
        let doc = refused_file(&app, file, request, UNREADABLE, "file").await;
        assert!(doc["errors"].to_string().contains(words), "{words}: {doc}");
        assert_eq!(doc["title"], "Unreadable file", "{doc}");
    }
}

#[tokio::test]
async fn a_csv_table_takes_a_rate_and_refuses_what_belongs_to_c3d() {
    let app = spawn_app().await;
    // The example table without its t_s column, and its rate in the request.
    let csv = String::from_utf8(example("swing.csv")).unwrap();
    let without_t: String = csv
        .lines()
        .map(|l| l.split_once(',').unwrap().1.to_string() + "\n")
        .collect();
    let by_rate = ok_json(
        app.inverse_file(
            without_t.clone().into_bytes(),
            Some(&json!({"frame_rate_hz": 1000.0})),
            "application/json",
        )
        .await,
    )
    .await;
    let by_times = ok_json(
        app.inverse_file(example("swing.csv"), None, "application/json")
            .await,
    )
    .await;
    assert_eq!(by_rate["impact"], by_times["impact"]);
    for (request, field) in [
        (json!({}), "file"),
        (c3d_markers(), "markers"),
        (json!({"units": "mm"}), "units"),
    ] {
        let file = without_t.clone().into_bytes();
        refused_file(&app, file, Some(&request), INFEASIBLE, field).await;
    }
    // A C3D file's rate is its own.
    let response = app
        .inverse_file(
            example("swing.c3d"),
            Some(&json!({"markers": c3d_markers()["markers"], "frame_rate_hz": 500.0})),
            "application/json",
        )
        .await;
    let doc = problem(response, StatusCode::UNPROCESSABLE_ENTITY).await;
    assert_eq!(fields(&doc), ["frame_rate_hz"]);
}

#[tokio::test]
async fn the_form_has_a_file_part_and_a_request_part_and_nothing_else() {
    let app = spawn_app().await;
    let send = |form: reqwest::multipart::Form| {
        app.client.post(app.url("/inverse")).multipart(form).send()
    };
    use reqwest::multipart::{Form, Part};
    let cases = [
        (Form::new().text("request", "{}"), "file"),
        (
            Form::new()
                .part("file", Part::bytes(example("swing.csv")))
                .text("notes", "hello"),
            "notes",
        ),
        (
            Form::new()
                .part("file", Part::bytes(example("swing.csv")))
                .part("file", Part::bytes(example("swing.csv"))),
            "file",
        ),
        (
            Form::new()
                .part("file", Part::bytes(example("swing.csv")))
                .text("request", r#"{"filter": "auto", "colour": "red"}"#),
            "colour",
        ),
    ];
    for (form, field) in cases {
        let doc = problem(send(form).await.unwrap(), StatusCode::UNPROCESSABLE_ENTITY).await;
        assert_eq!(doc["type"], INVALID, "{doc}");
        assert_eq!(fields(&doc), [field], "{doc}");
    }
    // A broken form is a 400, another media type a 415 naming both the route reads.
    let broken = app
        .send_raw(
            reqwest::Method::POST,
            "/inverse",
            Some("multipart/form-data; boundary=X"),
            "--X\r\nContent-Disposition: form-data; name=\"file\"\r\n\r\nabc",
        )
        .await;
    let doc = problem(broken, StatusCode::BAD_REQUEST).await;
    assert_eq!(doc["type"], "urn:nearimpact:problem:malformed-body");
    let other = app
        .send_raw(
            reqwest::Method::POST,
            "/inverse",
            Some("text/csv"),
            "t_s\n0\n",
        )
        .await;
    let doc = problem(other, StatusCode::UNSUPPORTED_MEDIA_TYPE).await;
    assert!(doc["detail"]
        .as_str()
        .unwrap()
        .contains("multipart/form-data"));
}

// Limits

#[tokio::test]
async fn more_frames_than_max_frames_is_a_limit_in_every_form() {
    let app = spawn_app_with(Config {
        max_frames: 40,
        ..Config::default()
    })
    .await;
    let doc = refused(&app, &example_json(), LIMIT, "motion.t_s").await;
    assert!(doc["errors"][0]["message"]
        .as_str()
        .unwrap()
        .contains("max_frames = 40"));
    for (file, request) in [("swing.csv", None), ("swing.c3d", Some(c3d_markers()))] {
        refused_file(&app, example(file), request.as_ref(), LIMIT, "file").await;
    }
}

#[tokio::test]
async fn the_upload_limit_is_32_mib_for_this_route_and_8_mib_for_the_others() {
    let app = spawn_app().await;
    // A body over 8 MiB (spaces after the example) is read; one over 32 MiB is refused.
    let mut padded = example("swing.json");
    padded.extend(std::iter::repeat_n(b' ', 9 * 1024 * 1024));
    let response = app
        .send_raw(
            reqwest::Method::POST,
            "/inverse",
            Some("application/json"),
            padded.clone(),
        )
        .await;
    assert_eq!(response.status(), 200);
    let response = app
        .send_raw(
            reqwest::Method::POST,
            "/simulate",
            Some("application/json"),
            padded,
        )
        .await;
    problem(response, StatusCode::PAYLOAD_TOO_LARGE).await;
    let mut huge = example("swing.json");
    huge.extend(std::iter::repeat_n(b' ', 33 * 1024 * 1024));
    let response = app
        .send_raw(
            reqwest::Method::POST,
            "/inverse",
            Some("application/json"),
            huge.clone(),
        )
        .await;
    let doc = problem(response, StatusCode::PAYLOAD_TOO_LARGE).await;
    assert!(
        doc["detail"].as_str().unwrap().contains("33554432"),
        "{doc}"
    );
    let response = app.inverse_file(huge, None, "application/json").await;
    problem(response, StatusCode::PAYLOAD_TOO_LARGE).await;
}
