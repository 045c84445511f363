//! The impact state against the paper's numbers and the identities that must hold for any
//! valid input (model.md §1–4, §7).

use approx::assert_relative_eq;
use nearimpact_solver::Parameter;
use nearimpact_solver::{
    accelerations, drag_couple_n_m, force_per_hand_n, impact, squaring_inertia_for, Couples,
    Geometry, ImpactState, LinePosition, Model, ModelParams, SolverError, Swing, SwingParams,
};
use proptest::prelude::*;

/// 100 mph in m/s (exact by definition of the mile and the hour).
const MPH_100: f64 = 44.704;
/// Tolerance for identities that hold exactly up to floating-point rounding.
const ROUNDING: f64 = 1e-9;

fn state(p: SwingParams) -> ImpactState {
    impact(&Model::paper(), &Swing::new(p).unwrap()).unwrap()
}

fn at_frac(y_frac: f64, xi: f64) -> ImpactState {
    state(SwingParams {
        position: LinePosition::Fraction(y_frac),
        xi,
        ..SwingParams::default()
    })
}

#[test]
fn the_derived_constants_match_model_md() {
    let m = Model::paper();
    assert_relative_eq!(m.a_kg_m2(), 0.43621, max_relative = 1e-4);
    assert_relative_eq!(m.b_kg_m2(), 0.23790, max_relative = 1e-4);
    assert_relative_eq!(m.c_kg_m2(), 0.19301, max_relative = 1e-4);
}

#[test]
fn the_target_line_is_70_inches_out_and_13_28_inches_long() {
    let g = Geometry::new(&Model::paper(), 0.0784).unwrap();
    assert_relative_eq!(g.hub_to_line_m(), 1.778, max_relative = 1e-4);
    assert_relative_eq!(g.y_max_m(), 0.33721, max_relative = 2e-5);
    assert_relative_eq!(g.y_max_m() / 0.0254, 13.28, max_relative = 5e-4);
}

#[test]
fn the_arms_move_together_at_the_start_of_the_line() {
    let s = at_frac(0.0, 1.0);
    assert_relative_eq!(s.theta_dot_rad_s, s.phi_dot_rad_s, max_relative = ROUNDING);
}

#[test]
fn the_arm_stops_and_the_club_points_along_x_at_the_end_of_the_line() {
    let s = at_frac(1.0, 1.0);
    assert!(s.theta_dot_rad_s.abs() < 1e-9 * s.phi_dot_rad_s.abs());
    assert!(s.phi_rad.abs() < 1e-9);
}

#[test]
fn a_circle_about_the_hub_at_the_start_of_the_line_is_a_rigid_rotation() {
    // With ξ = 1 and y = 0 the head moves on a circle of radius x_L about the hub: the whole
    // pendulum turns rigidly at ω = v / x_L with no angular acceleration, so the only force is
    // centripetal, Kθ = 0 and Kα = −C sin α ω² (§3 with θ̈ = φ̈ = 0, θ̇ = φ̇ = ω).
    let s = at_frac(0.0, 1.0);
    let m = Model::paper();
    let omega = MPH_100 / s.hub_to_line_m;
    assert_relative_eq!(s.theta_dot_rad_s, omega, max_relative = ROUNDING);
    let acc_scale = omega * omega;
    assert!(s.theta_ddot_rad_s2.abs() < ROUNDING * acc_scale);
    assert!(s.phi_ddot_rad_s2.abs() < ROUNDING * acc_scale);
    assert!(s.k_theta_n_m.abs() < 1e-9);
    assert_relative_eq!(
        s.k_alpha_n_m,
        -m.c_kg_m2() * s.alpha_rad.sin() * omega * omega,
        max_relative = ROUNDING
    );
    let r_cm = s.cm_x_m.hypot(s.cm_y_m);
    let mass = m.params().club_mass_kg;
    assert_relative_eq!(
        s.force_n,
        mass * omega * omega * r_cm,
        max_relative = ROUNDING
    );
    // ... pointing at the hub.
    assert_relative_eq!(
        s.force_x_n * s.cm_y_m,
        s.force_y_n * s.cm_x_m,
        epsilon = 1e-9
    );
    assert!(s.force_x_n * s.cm_x_m < 0.0);
}

#[test]
fn the_section_vii_swing_needs_a_negative_couple_of_43_39_n_m() {
    let s = at_frac(0.5, 1.0);
    assert_relative_eq!(s.k_alpha_n_m, -43.39, epsilon = 0.005);
    assert_relative_eq!(s.radius_of_curvature_m, 1.778, max_relative = 1e-4);
    assert!(s.realizable);
    // Fig. 12: "the magnitude of the force at impact is 260 N" (the paper rounds; the
    // force points roughly at the hub).
    assert!((250.0..290.0).contains(&s.force_n), "{}", s.force_n);
    assert!(s.force_x_n < 0.0);
}

#[test]
fn the_couple_is_negative_across_the_realizable_region() {
    for xi in [0.6, 0.8, 1.0, 1.2, 1.4] {
        for i in 0..=100 {
            let s = at_frac(i as f64 / 100.0, xi);
            if s.realizable {
                assert!(s.k_alpha_n_m < 0.0, "ξ = {xi}, y_frac = {}", s.y_frac);
            }
        }
    }
}

#[test]
fn the_euler_and_centrifugal_torques_exceed_the_required_torque() {
    // Fig. 9 / eq. 51: B φ̈ = Euler + centrifugal + Kα, and Euler + centrifugal > B φ̈.
    let b = Model::paper().b_kg_m2();
    for i in 0..=20 {
        let s = at_frac(i as f64 / 20.0, 1.0);
        let sum = s.euler_torque_n_m + s.centrifugal_torque_n_m;
        assert_relative_eq!(
            b * s.phi_ddot_rad_s2,
            sum + s.k_alpha_n_m,
            epsilon = ROUNDING * sum.abs().max(1.0)
        );
        assert!(sum > b * s.phi_ddot_rad_s2);
    }
}

#[test]
fn section_ix_estimates_match_the_paper() {
    assert_relative_eq!(force_per_hand_n(50.0, 1.0 / 6.0).unwrap(), 300.0);
    assert_relative_eq!(force_per_hand_n(-50.0, 1.0 / 6.0).unwrap(), 300.0);
    // 10 N of drag at the head, one club length from the hands: "about 10 N m".
    let k = drag_couple_n_m(10.0, ModelParams::PAPER.club_length_m).unwrap();
    assert!((9.0..12.0).contains(&k));
    // Face squaring supplying Kα ≈ −50 N m at 500 rad/s² needs Is ≈ 0.1 kg m².
    assert_relative_eq!(squaring_inertia_for(-50.0, 500.0).unwrap(), 0.1);
    assert!(force_per_hand_n(50.0, 0.0).is_err());
    assert!(drag_couple_n_m(-1.0, 1.0).is_err());
    assert!(squaring_inertia_for(-50.0, 0.0).is_err());
}

fn field_of(err: SolverError) -> &'static str {
    err.parameter().name()
}

#[test]
fn bad_geometry_is_a_typed_error_naming_the_field() {
    let m = Model::paper();
    let r1 = m.params().arm_length_m;
    for delta in [0.0, -0.01, 2.0 * r1, 3.0, f64::NAN, f64::INFINITY] {
        assert_eq!(field_of(Geometry::new(&m, delta).unwrap_err()), "delta_m");
    }
    let g = Geometry::new(&m, 0.0784).unwrap();
    assert!(matches!(
        g.pose(g.y_max_m() * 1.01),
        Err(SolverError::OffTargetLine { .. })
    ));
    assert!(matches!(
        g.pose(-0.001),
        Err(SolverError::OffTargetLine { .. })
    ));
    // Nearly full extension: the arms are almost aligned at y = 0 and sin α ≈ 0.
    let g = Geometry::new(&m, 1e-14).unwrap();
    assert!(matches!(g.pose(0.0), Err(SolverError::Singular { .. })));
}

#[test]
fn bad_swings_and_models_name_their_field() {
    let cases: [(SwingParams, &str); 6] = [
        (
            SwingParams {
                club_speed_m_s: 0.0,
                ..SwingParams::default()
            },
            "club_speed_m_s",
        ),
        (
            SwingParams {
                club_speed_m_s: f64::NAN,
                ..SwingParams::default()
            },
            "club_speed_m_s",
        ),
        (
            SwingParams {
                xi: 0.0,
                ..SwingParams::default()
            },
            "xi",
        ),
        (
            SwingParams {
                delta_m: f64::NEG_INFINITY,
                ..SwingParams::default()
            },
            "delta_m",
        ),
        (
            SwingParams {
                position: LinePosition::Fraction(1.5),
                ..SwingParams::default()
            },
            "y_frac",
        ),
        (
            SwingParams {
                position: LinePosition::Metres(-0.1),
                ..SwingParams::default()
            },
            "y_m",
        ),
    ];
    for (p, field) in cases {
        assert_eq!(Swing::new(p).unwrap_err().parameter().name(), field);
    }
    let off = Swing::new(SwingParams {
        position: LinePosition::Metres(0.5),
        ..SwingParams::default()
    })
    .unwrap();
    assert_eq!(
        impact(&Model::paper(), &off).unwrap_err().parameter(),
        Parameter::LinePosition
    );

    let d = ModelParams::PAPER;
    let models: [(ModelParams, &str); 6] = [
        (
            ModelParams {
                club_length_m: -1.0,
                ..d
            },
            "club_length_m",
        ),
        (
            ModelParams {
                club_mass_kg: f64::NAN,
                ..d
            },
            "club_mass_kg",
        ),
        (
            ModelParams {
                club_cm_distance_m: 1.2,
                ..d
            },
            "club_cm_distance_m",
        ),
        (
            ModelParams {
                club_inertia_cm_kg_m2: 0.2,
                ..d
            },
            "club_inertia_cm_kg_m2",
        ),
        (
            ModelParams {
                arm_inertia_kg_m2: 0.0,
                ..d
            },
            "arm_inertia_kg_m2",
        ),
        (
            ModelParams {
                squaring_inertia_kg_m2: -0.1,
                ..d
            },
            "squaring_inertia_kg_m2",
        ),
    ];
    for (p, field) in models {
        assert_eq!(Model::new(p).unwrap_err().parameter().name(), field);
    }
}

/// Valid models: the paper's club scaled within plausible ranges.
fn valid_model() -> impl Strategy<Value = Model> {
    (
        0.8f64..1.3,
        0.25f64..0.5,
        0.45f64..0.7,
        0.2f64..0.9,
        0.5f64..1.0,
        0.05f64..2.0,
        0.0f64..0.3,
    )
        .prop_map(|(r2, m2, cm_frac, inertia_frac, r1_frac, i1, is)| {
            let cm = cm_frac * r2;
            let max_inertia = m2 * cm * (r2 - cm);
            Model::new(ModelParams {
                club_length_m: r2,
                club_mass_kg: m2,
                club_cm_distance_m: cm,
                club_inertia_cm_kg_m2: inertia_frac * max_inertia,
                arm_length_m: r1_frac * r2,
                arm_inertia_kg_m2: i1,
                squaring_inertia_kg_m2: is,
            })
            .unwrap()
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn the_impact_state_obeys_the_constraints_and_the_equations_of_motion(
        model in valid_model(),
        v in 5.0f64..80.0,
        delta_frac in 0.01f64..0.3,
        xi in 0.3f64..3.0,
        y_frac in 0.0f64..=1.0,
    ) {
        let r1 = model.params().arm_length_m;
        let swing = Swing::new(SwingParams {
            club_speed_m_s: v,
            delta_m: delta_frac * r1,
            xi,
            position: LinePosition::Fraction(y_frac),
        }).unwrap();
        let s = match impact(&model, &swing) {
            Ok(s) => s,
            Err(SolverError::Singular { .. }) => return Ok(()),
            Err(e) => panic!("unexpected error {e}"),
        };
        let p = model.params();
        let (r2, cm) = (p.club_length_m, p.club_cm_distance_m);
        let (st, ct, sp, cp) = (s.theta_rad.sin(), s.theta_rad.cos(), s.phi_rad.sin(), s.phi_rad.cos());
        let tol = 1e-7;
        // The head is on the line at y.
        prop_assert!((s.head_x_m - s.hub_to_line_m).abs() < tol * s.hub_to_line_m);
        prop_assert!((s.head_y_m - s.y_m).abs() < tol * s.hub_to_line_m);
        // It moves straight down the line at v: ẋ = 0, ẏ = v (eq. 12).
        let (td, pd) = (s.theta_dot_rad_s, s.phi_dot_rad_s);
        let xd = -r1 * td * st - r2 * pd * sp;
        let yd = r1 * td * ct + r2 * pd * cp;
        prop_assert!(xd.abs() < tol * v);
        prop_assert!((yd - v).abs() < tol * v);
        // ... at peak speed on a path of radius ξ x_L: ÿ = 0, ẍ = −v² / (ξ x_L).
        let (tdd, pdd) = (s.theta_ddot_rad_s2, s.phi_ddot_rad_s2);
        let xdd = -r1 * (tdd * st + td * td * ct) - r2 * (pdd * sp + pd * pd * cp);
        let ydd = r1 * (tdd * ct - td * td * st) + r2 * (pdd * cp - pd * pd * sp);
        let a_scale = v * v / s.radius_of_curvature_m;
        prop_assert!((xdd + a_scale).abs() < tol * a_scale.max(xdd.abs()) * 10.0);
        prop_assert!(ydd.abs() < tol * 10.0 * (a_scale + r1 * td * td + r2 * pd * pd));
        // The couples reproduce the accelerations through the equations of motion (§3).
        let (tdd2, pdd2) = accelerations(
            &model,
            &Couples { k_theta_n_m: s.k_theta_n_m, k_alpha_n_m: s.k_alpha_n_m },
            (s.alpha_rad.sin(), s.alpha_rad.cos()),
            (td, pd),
        );
        let acc_scale = tdd.abs() + pdd.abs() + td * td + pd * pd;
        prop_assert!((tdd2 - tdd).abs() < tol * acc_scale);
        prop_assert!((pdd2 - pdd).abs() < tol * acc_scale);
        // F = M2 a_cm, with a_cm interpolated between the hands and the head (the club is rigid).
        let lambda = cm / r2;
        let a_hands = (-r1 * (tdd * st + td * td * ct), r1 * (tdd * ct - td * td * st));
        let a_cm = (a_hands.0 + lambda * (xdd - a_hands.0), a_hands.1 + lambda * (ydd - a_hands.1));
        let f_scale = p.club_mass_kg * (a_cm.0.abs() + a_cm.1.abs() + acc_scale * r2);
        prop_assert!((s.force_x_n - p.club_mass_kg * a_cm.0).abs() < tol * f_scale);
        prop_assert!((s.force_y_n - p.club_mass_kg * a_cm.1).abs() < tol * f_scale);
        // Eq. 51 in the hands' frame, with the squaring term of section IX.C.
        let b_pdd = model.b_kg_m2() * pdd;
        let rhs = s.euler_torque_n_m + s.centrifugal_torque_n_m + s.k_alpha_n_m + s.squaring_torque_n_m;
        prop_assert!((b_pdd - rhs).abs() < tol * (b_pdd.abs() + s.euler_torque_n_m.abs() + s.centrifugal_torque_n_m.abs() + 1.0));
    }

    #[test]
    fn the_club_torque_is_the_moment_of_force_plus_the_couple(
        model in valid_model(),
        v in 5.0f64..80.0,
        delta_frac in 0.01f64..0.3,
        xi in 0.3f64..3.0,
        y_frac in 0.0f64..=1.0,
    ) {
        // Tα = Mα + Kα holds for the paper's main model (Is = 0).
        let model = Model::new(ModelParams { squaring_inertia_kg_m2: 0.0, ..*model.params() }).unwrap();
        let swing = Swing::new(SwingParams {
            club_speed_m_s: v,
            delta_m: delta_frac * model.params().arm_length_m,
            xi,
            position: LinePosition::Fraction(y_frac),
        }).unwrap();
        if let Ok(s) = impact(&model, &swing) {
            let scale = s.moment_of_force_n_m.abs() + s.k_alpha_n_m.abs() + 1e-9;
            prop_assert!((s.club_torque_n_m - (s.moment_of_force_n_m + s.k_alpha_n_m)).abs() < 1e-9 * scale);
        }
    }

    #[test]
    fn no_input_panics_or_returns_a_non_finite_number(
        params in prop::array::uniform7(any::<f64>()),
        swing in prop::array::uniform4(any::<f64>()),
        in_metres in any::<bool>(),
        use_defaults in prop::array::uniform11(prop::bool::weighted(0.85)),
    ) {
        // Mix arbitrary bit patterns (NaN, ±inf, subnormals, huge values) with defaults so that
        // both the validation and the arithmetic behind it are reached.
        let d = ModelParams::PAPER;
        let pick = |i: usize, raw: f64, default: f64| if use_defaults[i] { default } else { raw };
        let mp = ModelParams {
            club_length_m: pick(0, params[0], d.club_length_m),
            club_mass_kg: pick(1, params[1], d.club_mass_kg),
            club_cm_distance_m: pick(2, params[2], d.club_cm_distance_m),
            club_inertia_cm_kg_m2: pick(3, params[3], d.club_inertia_cm_kg_m2),
            arm_length_m: pick(4, params[4], d.arm_length_m),
            arm_inertia_kg_m2: pick(5, params[5], d.arm_inertia_kg_m2),
            squaring_inertia_kg_m2: pick(6, params[6], d.squaring_inertia_kg_m2),
        };
        let ds = SwingParams::default();
        let y = pick(10, swing[3], 0.5);
        let sp = SwingParams {
            club_speed_m_s: pick(7, swing[0], ds.club_speed_m_s),
            delta_m: pick(8, swing[1], ds.delta_m),
            xi: pick(9, swing[2], ds.xi),
            position: if in_metres { LinePosition::Metres(y) } else { LinePosition::Fraction(y) },
        };
        if let (Ok(model), Ok(swing)) = (Model::new(mp), Swing::new(sp)) {
            if let Ok(s) = impact(&model, &swing) {
                let values = [
                    s.club_speed_m_s, s.delta_m, s.xi, s.y_m, s.y_frac, s.y_max_m, s.hub_to_line_m,
                    s.radius_of_curvature_m, s.theta_rad, s.phi_rad, s.alpha_rad, s.theta_dot_rad_s,
                    s.phi_dot_rad_s, s.theta_ddot_rad_s2, s.phi_ddot_rad_s2, s.k_theta_n_m,
                    s.k_alpha_n_m, s.force_x_n, s.force_y_n, s.force_n, s.moment_of_force_n_m,
                    s.club_torque_n_m, s.euler_torque_n_m, s.centrifugal_torque_n_m,
                    s.squaring_torque_n_m, s.hands_x_m, s.hands_y_m, s.head_x_m, s.head_y_m,
                    s.cm_x_m, s.cm_y_m,
                ];
                prop_assert!(values.iter().all(|v| v.is_finite()), "{s:?}");
            }
        }
    }
}
