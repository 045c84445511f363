//! `POST /shots`: launch-monitor sessions (Open Connect messages and session CSVs) answered shot
//! by shot as `GET /couples` answers each speed, with the sensitivities; and
//! `sensitivity=true` on `GET` and `POST /couples`.

use approx::assert_relative_eq;
use nearimpact::Config;
use reqwest::{Method, StatusCode};
use serde_json::{json, Value};

use crate::common::{fields, num, ok_json, problem, spawn_app, spawn_app_with, TestApp};

/// Metres per second in one mile per hour, and in one kilometre per hour (both exact).
const M_S_PER_MPH: f64 = 0.44704;
const M_S_PER_KM_H: f64 = 1.0 / 3.6;

/// The examples of `examples/shots/`, written for the project.
const OPEN_CONNECT: &str = include_str!("../../examples/shots/open-connect-session.json");
const SESSION_MPH: &str = include_str!("../../examples/shots/session-mph.csv");
const SESSION_KM_H: &str = include_str!("../../examples/shots/session-kmh.csv");
const SESSION_NAMED: &str = include_str!("../../examples/shots/session-named-units.csv");

impl TestApp {
    async fn shots(&self, query: &str, content_type: &str, body: &str) -> reqwest::Response {
        self.send_raw(
            Method::POST,
            &format!("/shots{query}"),
            Some(content_type),
            body.to_string(),
        )
        .await
    }
}

/// The impact state `GET /couples` gives for this speed (m/s) and geometry query.
async fn couples_at(app: &TestApp, club_speed_m_s: f64, geometry: &str) -> Value {
    let sep = if geometry.is_empty() { "" } else { "&" };
    let query = format!("club_speed_m_s={club_speed_m_s}{sep}{geometry}");
    ok_json(app.get_couples(&query).await).await
}

/// Every field of `impact` is that of `GET /couples` for the same speed and geometry, to the
/// last digit.
async fn assert_impact_is_get_couples(app: &TestApp, shot: &Value, geometry: &str) {
    let v = num(shot, "club_speed_m_s");
    let expected = couples_at(app, v, geometry).await;
    let impact = shot["impact"].as_object().expect("an impact state");
    assert!(impact.len() > 30, "{impact:?}");
    for (key, value) in impact {
        match value {
            Value::Number(n) => assert_eq!(n.as_f64().unwrap(), num(&expected, key), "{key}"),
            other => assert_eq!(other, &expected[key], "{key}"),
        }
    }
}

#[tokio::test]
async fn an_open_connect_stream_answers_each_shot_counts_the_heartbeat_and_refuses_the_padded_shot()
{
    let app = spawn_app().await;
    let answer = ok_json(app.shots("", "application/json", OPEN_CONNECT).await).await;
    assert_eq!(answer["heartbeats"], 1, "{answer}");
    let shots = answer["shots"].as_array().unwrap();
    assert_eq!(shots.len(), 3, "three shots, the heartbeat aside: {answer}");
    assert_eq!(
        shots.iter().map(|s| s["shot"].clone()).collect::<Vec<_>>(),
        [json!(1), json!(2), json!(3)]
    );
    // Shot 1: 103.1 mph, as the message sent it.
    assert_relative_eq!(
        num(&shots[0], "club_speed_m_s"),
        103.1 * M_S_PER_MPH,
        max_relative = 1e-15
    );
    assert_eq!(
        shots[0]["used"],
        json!([{"field": "ClubData.Speed", "value": 103.1, "unit": "mph", "unit_from": "Open Connect v1"}])
    );
    let not_used = shots[0]["not_used"].as_array().unwrap();
    for name in ["BallData.Speed", "ClubData.AngleOfAttack", "ClubData.Loft"] {
        assert!(not_used.contains(&json!(name)), "{name} in {not_used:?}");
    }
    assert!(!not_used.contains(&json!("ClubData.Speed")));
    assert_impact_is_get_couples(&app, &shots[0], "").await;
    assert_impact_is_get_couples(&app, &shots[2], "").await;
    // Shot 2 says it has no club data and pads ClubData with zeros: an error, not 0 mph.
    assert_eq!(
        shots[1]["error"]["field"],
        "ShotDataOptions.ContainsClubData"
    );
    assert!(shots[1].get("impact").is_none(), "{}", shots[1]);
    assert!(shots[1].get("club_speed_m_s").is_none(), "{}", shots[1]);
}

#[tokio::test]
async fn a_session_csv_with_a_mph_units_row_is_read_in_mph_and_its_empty_speed_is_an_error() {
    let app = spawn_app().await;
    let geometry = "delta_in=3&xi=1.1&y_frac=0.4";
    let answer = ok_json(
        app.shots(&format!("?{geometry}"), "text/csv", SESSION_MPH)
            .await,
    )
    .await;
    let shots = answer["shots"].as_array().unwrap();
    assert_eq!(shots.len(), 4, "{answer}");
    assert_eq!(answer["heartbeats"], 0);
    for (shot, mph) in [(&shots[0], 101.3), (&shots[1], 104.8), (&shots[3], 82.6)] {
        assert_relative_eq!(
            num(shot, "club_speed_m_s"),
            mph * M_S_PER_MPH,
            max_relative = 1e-15
        );
        assert_eq!(shot["used"][0]["field"], "Club Speed");
        assert_eq!(shot["used"][0]["unit"], "mph");
        assert_eq!(shot["used"][0]["unit_from"], "units row");
        assert_impact_is_get_couples(&app, shot, geometry).await;
        // The query's geometry reached the model.
        assert_relative_eq!(
            num(&shot["impact"], "delta_m"),
            3.0 * 0.0254,
            max_relative = 1e-15
        );
        assert_relative_eq!(num(&shot["impact"], "xi"), 1.1);
        assert_relative_eq!(num(&shot["impact"], "y_frac"), 0.4, max_relative = 1e-15);
    }
    assert_eq!(shots[2]["shot"], 3);
    assert_eq!(shots[2]["error"]["field"], "Club Speed");
    let not_used = shots[0]["not_used"].as_array().unwrap();
    assert!(not_used.contains(&json!("Ball Speed")) && not_used.contains(&json!("Carry Distance")));
    assert!(!not_used.contains(&json!("Club Speed")));
}

#[tokio::test]
async fn a_km_h_units_row_and_a_unit_in_the_name_are_each_read_in_their_unit() {
    let app = spawn_app().await;
    let answer = ok_json(app.shots("", "text/csv", SESSION_KM_H).await).await;
    let first = &answer["shots"][0];
    assert_relative_eq!(
        num(first, "club_speed_m_s"),
        163.0 * M_S_PER_KM_H,
        max_relative = 1e-15
    );
    assert_eq!(first["used"][0]["unit"], "km/h");
    assert_impact_is_get_couples(&app, first, "").await;

    let answer = ok_json(app.shots("", "text/csv", SESSION_NAMED).await).await;
    let shots = answer["shots"].as_array().unwrap();
    assert_eq!(shots.len(), 3);
    assert_eq!(shots[1]["used"][0]["field"], "Club Speed (mph)");
    assert_eq!(shots[1]["used"][0]["unit_from"], "column name");
    assert_relative_eq!(
        num(&shots[1], "club_speed_m_s"),
        102.5 * M_S_PER_MPH,
        max_relative = 1e-15
    );
}

#[tokio::test]
async fn each_named_column_shape_is_found_and_a_bare_unit_needs_the_query() {
    let app = spawn_app().await;
    for (header, unit) in [
        ("Club Head Speed", "m/s"),
        ("ClubSpeed", "m/s"),
        ("club  speed", "m/s"),
        ("Club (mph)", "mph"),
        ("club_speed_mph", "mph"),
        ("club_speed_m_s", "m/s"),
    ] {
        let body = format!("Club,{header}\nDriver,45.0\n");
        let answer = ok_json(app.shots("?speed_unit=m/s", "text/csv", &body).await).await;
        let shot = &answer["shots"][0];
        assert_eq!(shot["used"][0]["field"], header, "{answer}");
        assert_eq!(shot["used"][0]["unit"], unit, "{answer}");
        let factor = if unit == "mph" { M_S_PER_MPH } else { 1.0 };
        assert_relative_eq!(
            num(shot, "club_speed_m_s"),
            45.0 * factor,
            max_relative = 1e-15
        );
    }
    // No unit anywhere: the query must say it.
    let refused = problem(
        app.shots("", "text/csv", "Club Speed\n101\n").await,
        StatusCode::UNPROCESSABLE_ENTITY,
    )
    .await;
    assert_eq!(fields(&refused), ["speed_unit"]);
    let answer = ok_json(
        app.shots("?speed_unit=mph", "text/csv", "Club Speed\n101\n")
            .await,
    )
    .await;
    assert_eq!(answer["shots"][0]["used"][0]["unit_from"], "speed_unit");
}

#[tokio::test]
async fn the_sensitivity_is_exact_and_obeys_the_speed_squared_identity() {
    let app = spawn_app().await;
    let answer = ok_json(app.shots("?delta_in=3", "text/csv", SESSION_NAMED).await).await;
    for shot in answer["shots"].as_array().unwrap() {
        let v = num(shot, "club_speed_m_s");
        for output in [
            "k_alpha_n_m",
            "k_theta_n_m",
            "force_n",
            "moment_of_force_n_m",
        ] {
            // model.md §2–4: every one scales with v² at fixed geometry.
            assert_relative_eq!(
                num(&shot["sensitivity"][output], "club_speed_m_s"),
                2.0 * num(&shot["impact"], output) / v,
                max_relative = 1e-12
            );
        }
        // ∂Kα/∂ξ against a central difference of GET /couples, 1e-4 either side: the
        // difference's h² error is about 1e-8 of the derivative, far inside 1e-6.
        let h = 1e-4;
        let up = couples_at(&app, v, &format!("delta_in=3&xi={}", 1.0 + h)).await;
        let down = couples_at(&app, v, &format!("delta_in=3&xi={}", 1.0 - h)).await;
        let central = (num(&up, "k_alpha_n_m") - num(&down, "k_alpha_n_m")) / (2.0 * h);
        assert_relative_eq!(
            num(&shot["sensitivity"]["k_alpha_n_m"], "xi"),
            central,
            max_relative = 1e-6
        );
    }
}

#[tokio::test]
async fn malformed_messages_and_rows_are_errors_of_their_shot_alone() {
    let app = spawn_app().await;
    let body = json!([
        {"ShotNumber": 7, "ClubData": {"Speed": "fast"}},
        {"ShotNumber": 8},
        {"ShotNumber": 9, "ClubData": {"Speed": -50.0}},
        "not a message",
        {"ShotNumber": 10, "ClubData": {"Speed": 95.0}, "ShotDataOptions": {"IsHeartBeat": "no"}},
        {"ShotNumber": -1, "ClubData": {"Speed": 95.0}},
        {"ClubData": {"Speed": 95.0}, "ShotDataOptions": {"ContainsClubData": true}},
        null,
        [1, 2],
        {"ShotNumber": 11, "ClubData": [95.0]}
    ]);
    let answer = ok_json(app.shots("", "application/json", &body.to_string()).await).await;
    let shots = answer["shots"].as_array().unwrap();
    let fields: Vec<&str> = shots
        .iter()
        .map(|s| s["error"]["field"].as_str().unwrap_or("(none)"))
        .collect();
    assert_eq!(
        fields,
        [
            "ClubData.Speed",
            "ClubData",
            "ClubData.Speed",
            "[3]",
            "ShotDataOptions.IsHeartBeat",
            "ShotNumber",
            "(none)",
            "[7]",
            "[8]",
            "ClubData"
        ],
        "{answer}"
    );
    // The last has no ShotNumber: its place in the array.
    assert_eq!(shots[6]["shot"], 7);
    assert!(shots[6]["impact"].is_object());

    let csv = "Club Speed,Carry\n[mph],[yds]\n101,240\nabc,230\n-3,1\n0,200\n99,238\n";
    let answer = ok_json(app.shots("", "text/csv", csv).await).await;
    let shots = answer["shots"].as_array().unwrap();
    assert_eq!(shots.len(), 5);
    for i in [1, 2, 3] {
        assert_eq!(shots[i]["error"]["field"], "Club Speed", "{}", shots[i]);
    }
    assert!(shots[0]["impact"].is_object() && shots[4]["impact"].is_object());
}

#[tokio::test]
async fn a_body_neither_json_nor_csv_and_geometry_the_model_cannot_use_are_refused_whole() {
    let app = spawn_app().await;
    let p = problem(
        app.send_raw(Method::POST, "/shots", Some("text/plain"), "101")
            .await,
        StatusCode::UNSUPPORTED_MEDIA_TYPE,
    )
    .await;
    assert!(p["detail"].as_str().unwrap().contains("text/csv"), "{p}");
    problem(
        app.shots("", "application/json", "{\"ShotNumber\": ").await,
        StatusCode::BAD_REQUEST,
    )
    .await;
    problem(
        app.send_raw(
            Method::POST,
            "/shots",
            Some("text/csv"),
            vec![0xff, 0xfe, 0x00],
        )
        .await,
        StatusCode::BAD_REQUEST,
    )
    .await;
    let p = problem(
        app.shots("", "application/json", "42").await,
        StatusCode::UNPROCESSABLE_ENTITY,
    )
    .await;
    assert_eq!(fields(&p), ["(body)"]);
    let p = problem(
        app.shots("", "text/csv", "Date,Ball Speed\n1,140\n").await,
        StatusCode::UNPROCESSABLE_ENTITY,
    )
    .await;
    assert_eq!(fields(&p), ["(header)"]);
    let p = problem(
        app.shots("", "text/csv", "Club Speed\n[ft/s]\n140\n").await,
        StatusCode::UNPROCESSABLE_ENTITY,
    )
    .await;
    assert_eq!(fields(&p), ["Club Speed"]);
    // Geometry: the query's names, once for the whole session.
    let p = problem(
        app.shots("?y_frac=1.5", "text/csv", SESSION_MPH).await,
        StatusCode::UNPROCESSABLE_ENTITY,
    )
    .await;
    assert_eq!(fields(&p), ["y_frac"]);
    let p = problem(
        app.shots("?y_in=40", "text/csv", SESSION_MPH).await,
        StatusCode::UNPROCESSABLE_ENTITY,
    )
    .await;
    assert_eq!(fields(&p), ["y_in"]);
    assert!(p["type"].as_str().unwrap().ends_with("infeasible"), "{p}");
    let p = problem(
        app.shots(
            "?delta_in=3&delta_m=0.07&figure=couples",
            "text/csv",
            SESSION_MPH,
        )
        .await,
        StatusCode::UNPROCESSABLE_ENTITY,
    )
    .await;
    assert!(fields(&p).contains(&"figure".to_string()), "{p}");
}

#[tokio::test]
async fn a_session_over_max_batch_is_a_422_naming_the_limit() {
    let app = spawn_app_with(Config {
        max_batch: 2,
        ..Config::default()
    })
    .await;
    let p = problem(
        app.shots("", "text/csv", SESSION_NAMED).await,
        StatusCode::UNPROCESSABLE_ENTITY,
    )
    .await;
    assert!(
        p["type"].as_str().unwrap().ends_with("limit-exceeded"),
        "{p}"
    );
    assert!(
        p["detail"].as_str().unwrap().contains("max_batch = 2"),
        "{p}"
    );
    let p = problem(
        app.shots("", "application/json", OPEN_CONNECT).await,
        StatusCode::UNPROCESSABLE_ENTITY,
    )
    .await;
    assert!(
        p["detail"].as_str().unwrap().contains("max_batch = 2"),
        "{p}"
    );
    // Within the limit, it answers.
    let two = "Club Speed (mph)\n100\n101\n";
    ok_json(app.shots("", "text/csv", two).await).await;
}

#[tokio::test]
async fn accept_text_csv_gives_one_row_per_shot_with_the_jsons_numbers() {
    let app = spawn_app().await;
    let json = ok_json(app.shots("", "application/json", OPEN_CONNECT).await).await;
    let response = app
        .client
        .post(app.url("/shots"))
        .header("content-type", "application/json")
        .header("accept", "text/csv")
        .body(OPEN_CONNECT)
        .send()
        .await
        .unwrap();
    assert_eq!(response.status(), StatusCode::OK);
    assert!(response.headers()["content-type"]
        .to_str()
        .unwrap()
        .starts_with("text/csv"));
    let text = response.text().await.unwrap();
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let header = reader.headers().unwrap().clone();
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 3, "{text}");
    let col = |name: &str| header.iter().position(|h| h == name).expect(name);
    let shots = json["shots"].as_array().unwrap();
    for (row, shot) in rows.iter().zip(shots) {
        assert_eq!(row[col("shot")], shot["shot"].to_string());
        match shot.get("impact") {
            Some(impact) => {
                let k: f64 = row[col("k_alpha_n_m")].parse().unwrap();
                assert_eq!(k, num(impact, "k_alpha_n_m"));
                let d: f64 = row[col("sensitivity.k_alpha_n_m.delta_m")].parse().unwrap();
                assert_eq!(d, num(&shot["sensitivity"]["k_alpha_n_m"], "delta_m"));
                assert_eq!(&row[col("error_field")], "");
            }
            None => {
                assert_eq!(&row[col("k_alpha_n_m")], "");
                assert_eq!(row[col("error_field")], shot["error"]["field"]);
            }
        }
    }
}

#[tokio::test]
async fn get_and_post_couples_give_the_same_sensitivity_block_with_sensitivity_true() {
    let app = spawn_app().await;
    let from_get = ok_json(
        app.get_couples("club_speed_mph=103.1&sensitivity=true")
            .await,
    )
    .await;
    let shots = ok_json(app.shots("", "application/json", OPEN_CONNECT).await).await;
    assert_eq!(from_get["sensitivity"], shots["shots"][0]["sensitivity"]);
    assert_eq!(
        from_get["k_alpha_n_m"],
        shots["shots"][0]["impact"]["k_alpha_n_m"]
    );
    // Without it, or with `false`, no block.
    let plain = ok_json(app.get_couples("club_speed_mph=103.1").await).await;
    assert!(plain.get("sensitivity").is_none());
    let off = ok_json(
        app.get_couples("club_speed_mph=103.1&sensitivity=false")
            .await,
    )
    .await;
    assert!(off.get("sensitivity").is_none());

    let swing = json!({"club_speed_mph": 103.1});
    let single = ok_json(
        app.post_json("/couples?sensitivity=true", &json!({"swing": swing}))
            .await,
    )
    .await;
    assert_eq!(single["sensitivity"], from_get["sensitivity"]);
    let batch = ok_json(
        app.post_json(
            "/couples?sensitivity=true",
            &json!({"swings": [swing, {"club_speed_mph": 100.0, "y_frac": 1.5}]}),
        )
        .await,
    )
    .await;
    assert_eq!(batch["results"][0]["sensitivity"], from_get["sensitivity"]);
    assert_eq!(batch["results"][1]["error"]["field"], "swings[1].y_frac");

    let p = problem(
        app.get_couples("club_speed_mph=100&sensitivity=yes").await,
        StatusCode::UNPROCESSABLE_ENTITY,
    )
    .await;
    assert_eq!(fields(&p), ["sensitivity"]);
}

#[tokio::test]
async fn a_couples_table_with_sensitivity_has_its_sixteen_columns() {
    let app = spawn_app().await;
    let json = ok_json(app.get_couples("club_speed_mph=100&sensitivity=true").await).await;
    for path in [
        "/couples?club_speed_mph=100&sensitivity=true",
        "/couples?sensitivity=true&club_speed_mph=100",
    ] {
        let text = app
            .client
            .get(app.url(path))
            .header("accept", "text/csv")
            .send()
            .await
            .unwrap()
            .text()
            .await
            .unwrap();
        let mut reader = csv::Reader::from_reader(text.as_bytes());
        let header = reader.headers().unwrap().clone();
        let row = reader.records().next().unwrap().unwrap();
        let partials: Vec<_> = header
            .iter()
            .filter(|h| h.starts_with("sensitivity."))
            .collect();
        assert_eq!(partials.len(), 16, "{text}");
        let at = header
            .iter()
            .position(|h| h == "sensitivity.force_n.y_frac")
            .unwrap();
        let value: f64 = row[at].parse().unwrap();
        assert_eq!(value, num(&json["sensitivity"]["force_n"], "y_frac"));
    }
}

#[tokio::test]
async fn a_speed_far_outside_golf_is_answered_with_a_warning_naming_the_shots_field() {
    let app = spawn_app().await;
    let body = json!({"ShotNumber": 4, "ClubData": {"Speed": 400.0}});
    let answer = ok_json(
        app.shots("?xi=5", "application/json", &body.to_string())
            .await,
    )
    .await;
    let shot = &answer["shots"][0];
    assert!(shot["impact"].is_object(), "{answer}");
    let warned: Vec<&str> = shot["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w["field"].as_str().unwrap())
        .collect();
    // 400 mph (golf: up to about 157) under the shot's name, ξ = 5 (golf: about 0.5–2) under
    // the query's.
    assert_eq!(warned, ["ClubData.Speed", "xi"], "{answer}");
}
