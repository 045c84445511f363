//! `POST /simulate`: windows, samples, couple overrides and the inverse dynamics.

use approx::assert_relative_eq;
use nearimpact::Config;
use reqwest::StatusCode;
use serde_json::{json, Value};

use crate::common::{fields, num, ok_json, problem, spawn_app, spawn_app_with};

fn section_vii() -> Value {
    json!({"club_speed_mph": 100.0, "delta_m": 0.0784, "xi": 1.0, "y_frac": 0.5})
}

fn samples(sim: &Value) -> &Vec<Value> {
    sim["samples"].as_array().expect("samples")
}

fn at_zero(sim: &Value) -> &Value {
    samples(sim)
        .iter()
        .find(|s| num(s, "t_s") == 0.0)
        .expect("a sample at t = 0")
}

#[tokio::test]
async fn the_default_window_runs_from_minus_to_plus_10_ms_every_half_millisecond() {
    let app = spawn_app().await;
    let sim = ok_json(app.simulate(&json!({"swing": section_vii()})).await).await;
    let s = samples(&sim);
    // api.md defaults: −0.01 s to +0.01 s every 0.0005 s: 2 · 0.01 / 0.0005 + 1 = 41 samples.
    assert_eq!(s.len(), 41);
    assert_relative_eq!(num(&s[0], "t_s"), -0.01, epsilon = 1e-12);
    assert_relative_eq!(num(&s[40], "t_s"), 0.01, epsilon = 1e-12);
    for pair in s.windows(2) {
        assert_relative_eq!(
            num(&pair[1], "t_s") - num(&pair[0], "t_s"),
            0.0005,
            epsilon = 1e-12
        );
    }
    // The couples are the ones required at impact: the paper's Kα = −43.39 N m.
    assert_relative_eq!(num(&sim, "k_alpha_n_m"), -43.39, epsilon = 0.005);
}

#[tokio::test]
async fn the_sample_at_t_0_is_the_impact_state() {
    let app = spawn_app().await;
    let sim = ok_json(app.simulate(&json!({"swing": section_vii()})).await).await;
    let zero = at_zero(&sim);
    let impact = &sim["impact"];
    for key in [
        "theta_rad",
        "phi_rad",
        "alpha_rad",
        "theta_dot_rad_s",
        "phi_dot_rad_s",
        "theta_ddot_rad_s2",
        "phi_ddot_rad_s2",
        "hands_x_m",
        "hands_y_m",
        "head_x_m",
        "head_y_m",
        "cm_x_m",
        "cm_y_m",
        "force_x_n",
        "force_y_n",
        "force_n",
        "moment_of_force_n_m",
        "club_torque_n_m",
    ] {
        assert_relative_eq!(
            num(zero, key),
            num(impact, key),
            epsilon = 1e-9,
            max_relative = 1e-9
        );
    }
    assert_relative_eq!(num(zero, "head_speed_m_s"), 44.704, max_relative = 1e-9);
    assert_relative_eq!(num(zero, "head_offset_m"), 0.0, epsilon = 1e-9);
    // ... and the same state /couples gives.
    let couples = ok_json(app.post_couples(&json!({"swing": section_vii()})).await).await;
    assert_eq!(impact, &couples);
}

#[tokio::test]
async fn a_window_that_ends_at_impact_ends_with_the_impact_sample() {
    let app = spawn_app().await;
    let body = json!({"swing": section_vii(), "t_start_s": -0.005, "t_end_s": 0.0});
    let sim = ok_json(app.simulate(&body).await).await;
    let s = samples(&sim);
    assert_eq!(s.len(), 11);
    assert_eq!(num(s.last().unwrap(), "t_s"), 0.0);
}

#[tokio::test]
async fn the_simulated_head_path_has_radius_of_curvature_x_l_at_impact() {
    let app = spawn_app().await;
    let h = 1e-5;
    let body = json!({
        "swing": section_vii(), "t_start_s": -10.0 * h, "t_end_s": 10.0 * h, "sample_interval_s": h
    });
    let sim = ok_json(app.simulate(&body).await).await;
    let s = samples(&sim);
    let i = s.iter().position(|x| num(x, "t_s") == 0.0).unwrap();
    let (a, b, c) = (&s[i - 1], &s[i], &s[i + 1]);
    // Curvature by central differences of the sampled head positions:
    // κ = |x' y'' − y' x''| / (x'² + y'²)^(3/2).
    let d1 = |k: &str| (num(c, k) - num(a, k)) / (2.0 * h);
    let d2 = |k: &str| (num(c, k) - 2.0 * num(b, k) + num(a, k)) / (h * h);
    let (x1, y1, x2, y2) = (
        d1("head_x_m"),
        d1("head_y_m"),
        d2("head_x_m"),
        d2("head_y_m"),
    );
    let radius = (x1 * x1 + y1 * y1).powf(1.5) / (x1 * y2 - y1 * x2).abs();
    // model.md §5: ξ = 1, so R_c = x_L = 1.778 m.
    assert_relative_eq!(radius, 1.778, max_relative = 1e-3);
}

#[tokio::test]
async fn the_inverse_dynamics_recover_the_theorys_force_and_couple() {
    let app = spawn_app().await;
    let sim = ok_json(app.simulate(&json!({"swing": section_vii()})).await).await;
    let k_alpha = num(&sim, "k_alpha_n_m");
    for s in samples(&sim) {
        let force = num(s, "force_n");
        let inv_force = num(s, "inv_force_x_n").hypot(num(s, "inv_force_y_n"));
        assert_relative_eq!(inv_force, force, max_relative = 1e-3);
        assert_relative_eq!(num(s, "inv_k_alpha_n_m"), k_alpha, max_relative = 1e-3);
        // Theory, at every instant: Tα = Mα + Kα with the constant Kα.
        assert_relative_eq!(
            num(s, "club_torque_n_m"),
            num(s, "moment_of_force_n_m") + k_alpha,
            epsilon = 1e-9
        );
    }
}

#[tokio::test]
async fn energy_is_conserved_under_constant_couples() {
    let app = spawn_app().await;
    let sim = ok_json(app.simulate(&json!({"swing": section_vii()})).await).await;
    let e0 = num(at_zero(&sim), "energy_j");
    for s in samples(&sim) {
        assert_relative_eq!(num(s, "energy_j"), e0, max_relative = 1e-8);
    }
}

#[tokio::test]
async fn overridden_couples_drive_the_equations_of_motion() {
    let app = spawn_app().await;
    let (k_theta, k_alpha) = (300.0, 0.0);
    let body = json!({
        "swing": section_vii(),
        "couples": {"k_theta_n_m": k_theta, "k_alpha_n_m": k_alpha}
    });
    let sim = ok_json(app.simulate(&body).await).await;
    assert_eq!(num(&sim, "k_theta_n_m"), k_theta);
    assert_eq!(num(&sim, "k_alpha_n_m"), k_alpha);
    let model = ok_json(app.model().await).await;
    let (a, b, c) = (
        num(&model, "a_kg_m2"),
        num(&model, "b_kg_m2"),
        num(&model, "c_kg_m2"),
    );
    for s in samples(&sim) {
        // model.md §3 with Is = 0, solved here by Cramer's rule:
        //   A θ̈ + C cos α φ̈ = Kθ − Kα − C sin α φ̇²
        //   C cos α θ̈ + B φ̈ = Kα + C sin α θ̇²
        let alpha = num(s, "alpha_rad");
        let (td, pd) = (num(s, "theta_dot_rad_s"), num(s, "phi_dot_rad_s"));
        let r1 = k_theta - k_alpha - c * alpha.sin() * pd * pd;
        let r2 = k_alpha + c * alpha.sin() * td * td;
        let off = c * alpha.cos();
        let det = a * b - off * off;
        let theta_ddot = (r1 * b - off * r2) / det;
        let phi_ddot = (a * r2 - off * r1) / det;
        assert_relative_eq!(num(s, "theta_ddot_rad_s2"), theta_ddot, max_relative = 1e-9);
        assert_relative_eq!(num(s, "phi_ddot_rad_s2"), phi_ddot, max_relative = 1e-9);
    }
    // The motion still passes through the impact state's angles and rates at t = 0.
    let zero = at_zero(&sim);
    for key in ["theta_rad", "phi_rad", "theta_dot_rad_s", "phi_dot_rad_s"] {
        assert_relative_eq!(
            num(zero, key),
            num(&sim["impact"], key),
            max_relative = 1e-12
        );
    }
}

#[tokio::test]
async fn an_omitted_couple_keeps_its_impact_value() {
    let app = spawn_app().await;
    let body = json!({"swing": section_vii(), "couples": {"k_alpha_n_m": 0.0}});
    let sim = ok_json(app.simulate(&body).await).await;
    assert_eq!(num(&sim, "k_alpha_n_m"), 0.0);
    assert_eq!(num(&sim, "k_theta_n_m"), num(&sim["impact"], "k_theta_n_m"));
}

#[tokio::test]
async fn a_window_that_does_not_contain_impact_is_a_422() {
    let app = spawn_app().await;
    for (body, field) in [
        (
            json!({"swing": section_vii(), "t_start_s": 0.001}),
            "t_start_s",
        ),
        (
            json!({"swing": section_vii(), "t_end_s": -0.001}),
            "t_end_s",
        ),
        (
            json!({"swing": section_vii(), "sample_interval_s": 0.0}),
            "sample_interval_s",
        ),
        (
            json!({"swing": section_vii(), "sample_interval_s": -1e-4}),
            "sample_interval_s",
        ),
    ] {
        let doc = problem(app.simulate(&body).await, StatusCode::UNPROCESSABLE_ENTITY).await;
        assert_eq!(fields(&doc), [field], "{body}");
    }
}

#[tokio::test]
async fn a_window_over_1_s_is_a_422_naming_the_limit() {
    let app = spawn_app().await;
    let body = json!({"swing": section_vii(), "t_start_s": -0.6, "t_end_s": 0.6, "sample_interval_s": 0.01});
    let doc = problem(app.simulate(&body).await, StatusCode::UNPROCESSABLE_ENTITY).await;
    assert_eq!(doc["type"], "urn:nearimpact:problem:limit-exceeded");
    assert_eq!(fields(&doc), ["t_end_s"]);
    assert!(doc["errors"][0]["message"]
        .as_str()
        .unwrap()
        .contains("1 s"));
}

#[tokio::test]
async fn more_samples_than_the_limit_is_a_422_naming_the_limit_and_its_value() {
    let app = spawn_app_with(Config {
        max_samples: 100,
        ..Config::default()
    })
    .await;
    // 0.02 s / 0.0001 s + 1 = 201 samples.
    let body = json!({"swing": section_vii(), "sample_interval_s": 0.0001});
    let doc = problem(app.simulate(&body).await, StatusCode::UNPROCESSABLE_ENTITY).await;
    assert_eq!(fields(&doc), ["sample_interval_s"]);
    let message = doc["errors"][0]["message"].as_str().unwrap();
    assert!(message.contains("max_samples = 100"), "{message}");
    assert!(message.contains("201"), "{message}");
}

#[tokio::test]
async fn an_invalid_swing_or_model_in_a_simulation_is_named_under_its_object() {
    let app = spawn_app().await;
    let body = json!({"swing": {"club_speed_mph": 100, "y_frac": 2}});
    let doc = problem(app.simulate(&body).await, StatusCode::UNPROCESSABLE_ENTITY).await;
    assert_eq!(fields(&doc), ["swing.y_frac"]);
    let body = json!({"model": {"club_mass_kg": 0}, "swing": section_vii()});
    let doc = problem(app.simulate(&body).await, StatusCode::UNPROCESSABLE_ENTITY).await;
    assert_eq!(fields(&doc), ["model.club_mass_kg"]);
    let doc = problem(
        app.simulate(&json!({})).await,
        StatusCode::UNPROCESSABLE_ENTITY,
    )
    .await;
    assert_eq!(fields(&doc), ["swing"]);
}
