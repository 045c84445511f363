//! The simulation of model.md §5: the impact state as the `t = 0` sample, conservation of
//! energy, the curvature of the head's path, the inverse dynamics against the theory, the
//! paper's case, and totality over the whole input space (proptest).

use approx::assert_relative_eq;
use nearimpact_solver::simulate::{MAX_TOLERANCE, MIN_SAMPLES, MIN_TOLERANCE};
use nearimpact_solver::{
    simulate, Couples, ImpactState, LinePosition, Model, ModelParams, Sample, SimOptions,
    Simulation, SolverError, Swing, SwingParams,
};
use proptest::prelude::*;

/// The paper's section VII swing: 100 mph, `δ = 7.84 cm`, `ξ = 1`, `y = 0.5 y_max`.
fn paper_swing() -> Swing {
    Swing::new(SwingParams::default()).unwrap()
}

fn swing_with(xi: f64, y_frac: f64) -> Swing {
    Swing::new(SwingParams {
        xi,
        position: LinePosition::Fraction(y_frac),
        ..SwingParams::default()
    })
    .unwrap()
}

fn model_with_squaring(is_kg_m2: f64) -> Model {
    Model::new(ModelParams {
        squaring_inertia_kg_m2: is_kg_m2,
        ..ModelParams::default()
    })
    .unwrap()
}

fn run(model: &Model, swing: &Swing, opts: &SimOptions) -> Simulation {
    simulate(model, swing, opts).unwrap()
}

/// Five samples `h` apart centred on impact (`t = −2h … 2h`), at tolerance `1e-13`: the
/// window of the finite-difference checks near impact.
fn five_samples_around_impact(h: f64) -> SimOptions {
    SimOptions {
        t_start_s: -2.0 * h,
        t_end_s: 2.0 * h,
        sample_interval_s: h,
        tolerance: 1e-13,
        ..SimOptions::default()
    }
}

/// The sample at `t = 0`.
fn at_impact(sim: &Simulation) -> &Sample {
    sim.samples.iter().find(|s| s.t_s == 0.0).unwrap()
}

/// The kinetic energy of §3, written out here rather than taken from the crate, kg m²/s².
fn kinetic_energy_j(model: &Model, s: &Sample) -> f64 {
    let (a, b, c) = (model.a_kg_m2(), model.b_kg_m2(), model.c_kg_m2());
    let is = model.params().squaring_inertia_kg_m2;
    let alpha_dot = s.theta_dot_rad_s - s.phi_dot_rad_s;
    0.5 * a * s.theta_dot_rad_s.powi(2)
        + 0.5 * b * s.phi_dot_rad_s.powi(2)
        + c * s.theta_dot_rad_s * s.phi_dot_rad_s * s.alpha_rad.cos()
        + 0.5 * is * alpha_dot * alpha_dot
}

#[test]
fn the_sample_at_impact_is_the_impact_state() {
    for is in [0.0, 0.1] {
        let model = model_with_squaring(is);
        let sim = run(&model, &paper_swing(), &SimOptions::default());
        let (s, i): (&Sample, &ImpactState) = (at_impact(&sim), &sim.impact);
        assert_eq!(sim.samples[20].t_s, 0.0);
        assert_eq!(s.theta_rad, i.theta_rad);
        assert_eq!(s.phi_rad, i.phi_rad);
        assert_eq!(s.alpha_rad, i.alpha_rad);
        assert_eq!(s.theta_dot_rad_s, i.theta_dot_rad_s);
        assert_eq!(s.phi_dot_rad_s, i.phi_dot_rad_s);
        assert_eq!(s.theta_ddot_rad_s2, i.theta_ddot_rad_s2);
        assert_eq!(s.phi_ddot_rad_s2, i.phi_ddot_rad_s2);
        assert_eq!((s.hands_x_m, s.hands_y_m), (i.hands_x_m, i.hands_y_m));
        assert_eq!((s.head_x_m, s.head_y_m), (i.head_x_m, i.head_y_m));
        assert_eq!((s.cm_x_m, s.cm_y_m), (i.cm_x_m, i.cm_y_m));
        assert_eq!(s.head_speed_m_s, i.club_speed_m_s);
        assert_eq!((s.force_x_n, s.force_y_n), (i.force_x_n, i.force_y_n));
        assert_eq!(s.force_n, i.force_n);
        assert_eq!(s.moment_of_force_n_m, i.moment_of_force_n_m);
        assert_eq!(s.club_torque_n_m, i.club_torque_n_m);
        assert_eq!(
            sim.couples,
            Couples {
                k_theta_n_m: i.k_theta_n_m,
                k_alpha_n_m: i.k_alpha_n_m
            }
        );
    }
}

/// The equations of motion under the impact couples must give back, at `t = 0`, the
/// accelerations the impact kinematics (§2) required: the samples next to impact approach
/// the impact values as the interval shrinks.
#[test]
fn the_motion_leaves_impact_with_the_impact_accelerations() {
    const INTERVAL_S: f64 = 1e-7;
    // Over 1e-7 s the accelerations change by about jerk × 1e-7 s, a few parts in 1e6.
    const REL_TOL: f64 = 1e-4;
    for (xi, y_frac) in [(1.0, 0.5), (0.7, 0.1), (1.3, 0.9)] {
        let opts = five_samples_around_impact(INTERVAL_S);
        let sim = run(&Model::paper(), &swing_with(xi, y_frac), &opts);
        for s in [&sim.samples[1], &sim.samples[3]] {
            assert_relative_eq!(
                s.theta_ddot_rad_s2,
                sim.impact.theta_ddot_rad_s2,
                max_relative = REL_TOL,
                epsilon = 1e-3
            );
            assert_relative_eq!(
                s.phi_ddot_rad_s2,
                sim.impact.phi_ddot_rad_s2,
                max_relative = REL_TOL
            );
        }
    }
}

#[test]
fn samples_fall_on_whole_multiples_of_the_interval() {
    let sim = run(&Model::paper(), &paper_swing(), &SimOptions::default());
    assert_eq!(sim.samples.len(), 41);
    for (i, s) in sim.samples.iter().enumerate() {
        assert_eq!(s.t_s, (i as f64 - 20.0) * 0.0005);
    }
    // Window ends that are not multiples of the interval: k from −2 to 6.
    let opts = SimOptions {
        t_start_s: -0.0012,
        t_end_s: 0.0031,
        ..SimOptions::default()
    };
    let times: Vec<f64> = run(&Model::paper(), &paper_swing(), &opts)
        .samples
        .iter()
        .map(|s| s.t_s)
        .collect();
    let expected: Vec<f64> = (-2..=6).map(|k| k as f64 * 0.0005).collect();
    assert_eq!(times, expected);
}

#[test]
fn energy_is_conserved_to_the_integrators_tolerance() {
    // The integrator keeps the error of each step below `tolerance` relative to the state,
    // so the energy, relative to the kinetic energy that sets its scale, may drift by a small
    // multiple of it over the steps of a window (about 3× over ±0.1 s).
    const DRIFT_PER_TOLERANCE: f64 = 10.0;
    for is in [0.0, 0.05, 0.1] {
        let model = model_with_squaring(is);
        for (window_s, tolerance) in [(0.01, 1e-10), (0.1, 1e-10), (0.1, 1e-7)] {
            let opts = SimOptions {
                t_start_s: -window_s,
                t_end_s: window_s,
                sample_interval_s: window_s / 50.0,
                tolerance,
                ..SimOptions::default()
            };
            let sim = run(&model, &paper_swing(), &opts);
            let s0 = at_impact(&sim);
            let scale = kinetic_energy_j(&model, s0);
            for s in &sim.samples {
                assert!(
                    (s.energy_j - s0.energy_j).abs() <= DRIFT_PER_TOLERANCE * tolerance * scale,
                    "Is = {is}, t = {} s: energy {} J vs {} J at impact (tolerance {tolerance})",
                    s.t_s,
                    s.energy_j,
                    s0.energy_j
                );
            }
            // The energy is the one of §3, written out independently here.
            let k = sim.couples;
            assert_relative_eq!(
                s0.energy_j,
                kinetic_energy_j(&model, s0) - k.k_theta_n_m * s0.theta_rad
                    + k.k_alpha_n_m * s0.alpha_rad,
                max_relative = 1e-12
            );
            // Energy does change along the motion (the couples do work), so the test is
            // not vacuous: the kinetic energy at the ends differs from that at impact.
            let ke_end = kinetic_energy_j(&model, sim.samples.last().unwrap());
            assert!((ke_end - scale).abs() > 1e3 * DRIFT_PER_TOLERANCE * tolerance * scale);
        }
    }
}

/// Velocity and acceleration of the head at sample `i` by central differences of the sampled
/// positions: `((ẋ, ẏ), (ẍ, ÿ))`.
fn head_derivatives(samples: &[Sample], i: usize, h: f64) -> ((f64, f64), (f64, f64)) {
    let (a, b, c) = (&samples[i - 1], &samples[i], &samples[i + 1]);
    let v = (
        (c.head_x_m - a.head_x_m) / (2.0 * h),
        (c.head_y_m - a.head_y_m) / (2.0 * h),
    );
    let acc = (
        (a.head_x_m - 2.0 * b.head_x_m + c.head_x_m) / (h * h),
        (a.head_y_m - 2.0 * b.head_y_m + c.head_y_m) / (h * h),
    );
    (v, acc)
}

#[test]
fn the_head_path_has_radius_of_curvature_xi_x_l_at_impact() {
    // Central differences over 1e-5 s: truncation error ~ h² × (rate)² ~ 1e-7 relative;
    // the dense output's 1e-13 position error over h² adds ~1e-6 relative to ẍ.
    const INTERVAL_S: f64 = 1e-5;
    const REL_TOL: f64 = 1e-4;
    for xi in [0.6, 0.8, 1.0, 1.2, 1.4] {
        for y_frac in [0.2, 0.5, 0.8] {
            let opts = five_samples_around_impact(INTERVAL_S);
            let sim = run(&Model::paper(), &swing_with(xi, y_frac), &opts);
            let ((vx, vy), (ax, ay)) = head_derivatives(&sim.samples, 2, INTERVAL_S);
            let speed = vx.hypot(vy);
            let radius_m = speed.powi(3) / (vx * ay - vy * ax).abs();
            assert_relative_eq!(
                radius_m,
                xi * sim.impact.hub_to_line_m,
                max_relative = REL_TOL
            );
        }
    }
}

#[test]
fn the_papers_head_path_curves_about_the_hub() {
    // model.md §5: radius of curvature x_L = 1.778 m at impact (to the printed 4 digits).
    let h = 1e-5;
    let opts = five_samples_around_impact(h);
    let sim = run(&Model::paper(), &paper_swing(), &opts);
    let ((vx, vy), (ax, ay)) = head_derivatives(&sim.samples, 2, h);
    let radius_m = (vx * vx + vy * vy).powf(1.5) / (vx * ay - vy * ax).abs();
    assert!((radius_m - 1.778).abs() < 5e-4, "R_c = {radius_m} m");
}

#[test]
fn at_impact_the_head_is_on_the_line_moving_straight_down_it() {
    const INTERVAL_S: f64 = 1e-6;
    // Central difference of the velocity: error ~ h² |d³x/dt³| / 6 ≪ 1e-6 v.
    const REL_TOL: f64 = 1e-6;
    for (v, xi, y_frac) in [(44.704, 1.0, 0.5), (30.0, 0.7, 0.0), (60.0, 1.4, 1.0)] {
        let swing = Swing::new(SwingParams {
            club_speed_m_s: v,
            xi,
            position: LinePosition::Fraction(y_frac),
            ..SwingParams::default()
        })
        .unwrap();
        let opts = five_samples_around_impact(INTERVAL_S);
        let sim = run(&Model::paper(), &swing, &opts);
        let s = at_impact(&sim);
        assert!(
            s.head_offset_m.abs() < 1e-12,
            "offset {} m",
            s.head_offset_m
        );
        assert_relative_eq!(s.head_x_m, sim.impact.hub_to_line_m, max_relative = 1e-12);
        let ((vx, vy), _) = head_derivatives(&sim.samples, 2, INTERVAL_S);
        assert!(vx.abs() < REL_TOL * v, "ẋ = {vx} m/s");
        assert_relative_eq!(vy, v, max_relative = REL_TOL);
        // The head speed from the rates matches the finite-difference one at the neighbours.
        for i in [1, 3] {
            let ((vx, vy), _) = head_derivatives(&sim.samples, i, INTERVAL_S);
            assert_relative_eq!(
                sim.samples[i].head_speed_m_s,
                vx.hypot(vy),
                max_relative = REL_TOL
            );
        }
    }
}

/// The theory's torque balance `Tα = Mα + Kα` (§4) at every sample, for `Is = 0`, and
/// `Tα = Mα + Kα − Is (φ̈ − θ̈)` with the face-squaring extension.
#[test]
fn the_theory_balances_the_clubs_torque_at_every_sample() {
    const REL_TOL: f64 = 1e-9;
    for is in [0.0, 0.1] {
        let model = model_with_squaring(is);
        let sim = run(&model, &paper_swing(), &SimOptions::default());
        let k_alpha = sim.couples.k_alpha_n_m;
        for s in &sim.samples {
            let squaring = -is * (s.phi_ddot_rad_s2 - s.theta_ddot_rad_s2);
            assert_relative_eq!(
                s.club_torque_n_m,
                s.moment_of_force_n_m + k_alpha + squaring,
                max_relative = REL_TOL,
                epsilon = REL_TOL * s.moment_of_force_n_m.abs()
            );
        }
    }
}

/// The largest `|Mα|` of a simulation, N m: the scale of its torques, some of which cross
/// zero during the window.
fn moment_scale_n_m(sim: &Simulation) -> f64 {
    sim.samples
        .iter()
        .map(|s| s.moment_of_force_n_m.abs())
        .fold(0.0, f64::max)
}

/// Whether the inverse dynamics of `s` reproduce its theory within `rel_tol`: force
/// components relative to `|F|`, the couple relative to its own magnitude, the moment of
/// force and the club torque (which may cross zero) relative to `moment_scale`.
fn inverse_matches_theory(s: &Sample, moment_scale: f64, rel_tol: f64) -> Result<(), String> {
    let f = s.force_n;
    let k_felt = s.club_torque_n_m - s.moment_of_force_n_m;
    let checks = [
        ("F_x", s.inv_force_x_n, s.force_x_n, f),
        ("F_y", s.inv_force_y_n, s.force_y_n, f),
        (
            "M",
            s.inv_moment_of_force_n_m,
            s.moment_of_force_n_m,
            moment_scale,
        ),
        ("T", s.inv_club_torque_n_m, s.club_torque_n_m, moment_scale),
        // The couple the club feels: Kα, less the squaring torque when Is > 0.
        ("K", s.inv_k_alpha_n_m, k_felt, k_felt.abs()),
    ];
    for (what, inverse, theory, scale) in checks {
        if (inverse - theory).abs() > rel_tol * scale {
            return Err(format!(
                "t = {} s: {what} = {inverse} by inverse dynamics, {theory} by theory",
                s.t_s
            ));
        }
    }
    Ok(())
}

#[test]
fn inverse_dynamics_reproduce_the_theory_within_one_percent() {
    const REL_TOL: f64 = 0.01;
    for is in [0.0, 0.1] {
        let model = model_with_squaring(is);
        // The paper's swing: every sample, the two one-sided end samples included.
        let sim = run(&model, &paper_swing(), &SimOptions::default());
        for s in &sim.samples {
            inverse_matches_theory(s, moment_scale_n_m(&sim), REL_TOL).unwrap();
        }
        // Other swings: the interior samples. The one-sided differences at the two ends carry
        // about 11 times the truncation error of the central ones (h² f⁗ 11/12 against
        // h² f⁗ / 12), and `Kα = Tα − Mα` is a difference of larger numbers, so for swings
        // whose motion changes fast (ξ = 1.2 near the end of the line) the end samples'
        // couple is off by 1–2 % at the default 0.5 ms interval.
        for (xi, y_frac) in [(0.6, 0.0), (0.8, 0.2), (1.2, 0.8), (1.4, 1.0)] {
            let sim = run(&model, &swing_with(xi, y_frac), &SimOptions::default());
            let n = sim.samples.len();
            for s in &sim.samples[1..n - 1] {
                inverse_matches_theory(s, moment_scale_n_m(&sim), REL_TOL).unwrap();
            }
        }
    }
}

#[test]
fn a_finer_interval_brings_the_end_samples_within_one_percent_too() {
    const REL_TOL: f64 = 0.01;
    let opts = SimOptions {
        sample_interval_s: 0.0001,
        ..SimOptions::default()
    };
    for (xi, y_frac) in [(0.6, 0.0), (0.8, 0.2), (1.2, 0.8), (1.4, 1.0)] {
        let sim = run(&Model::paper(), &swing_with(xi, y_frac), &opts);
        for s in &sim.samples {
            inverse_matches_theory(s, moment_scale_n_m(&sim), REL_TOL).unwrap();
        }
    }
}

#[test]
fn the_papers_case_holds_the_negative_couple_and_a_260_n_force() {
    let sim = run(&Model::paper(), &paper_swing(), &SimOptions::default());
    // model.md §5: Kα = −43.39 N m, held constant along the simulation.
    assert!((sim.couples.k_alpha_n_m + 43.39).abs() < 0.01);
    for s in &sim.samples {
        assert_relative_eq!(s.inv_k_alpha_n_m, -43.39, max_relative = 0.01);
    }
    // The paper's "260 N" scale for the force at the hands at impact.
    let f = at_impact(&sim).force_n;
    assert!((250.0..=290.0).contains(&f), "|F| = {f} N");
    assert!((250.0..=290.0).contains(
        &at_impact(&sim)
            .inv_force_x_n
            .hypot(at_impact(&sim).inv_force_y_n)
    ));
}

/// An independent integration: a fixed-step classical Runge–Kutta of the equations of motion
/// as model.md §3 writes them (solved here by Cramer's rule), with steps small enough that
/// its own error is far below the comparison's tolerance.
#[test]
fn the_motion_agrees_with_an_independent_runge_kutta_integration() {
    const STEPS: usize = 20_000;
    const REL_TOL: f64 = 1e-8;
    let is = 0.05;
    let model = model_with_squaring(is);
    let sim = run(&model, &paper_swing(), &SimOptions::default());
    let k = sim.couples;
    let p = *model.params();
    let a = p.arm_inertia_kg_m2 + p.club_mass_kg * p.arm_length_m.powi(2);
    let b = p.club_inertia_cm_kg_m2 + p.club_mass_kg * p.club_cm_distance_m.powi(2);
    let c = p.club_mass_kg * p.arm_length_m * p.club_cm_distance_m;
    let deriv = |y: [f64; 4]| -> [f64; 4] {
        let (th, ph, td, pd) = (y[0], y[1], y[2], y[3]);
        let (sa, ca) = (th - ph).sin_cos();
        // A θ̈ + C cos α φ̈ + C sin α φ̇² = Kθ − Kα + Is (φ̈ − θ̈)
        // B φ̈ + C cos α θ̈ − C sin α θ̇² = Kα − Is (φ̈ − θ̈)
        let (m11, m12, r1) = (
            a + is,
            c * ca - is,
            k.k_theta_n_m - k.k_alpha_n_m - c * sa * pd * pd,
        );
        let (m21, m22, r2) = (c * ca - is, b + is, k.k_alpha_n_m + c * sa * td * td);
        let det = m11 * m22 - m12 * m21;
        [
            td,
            pd,
            (r1 * m22 - m12 * r2) / det,
            (m11 * r2 - m21 * r1) / det,
        ]
    };
    let i = sim.impact;
    for (end, t_end) in [
        (sim.samples.last().unwrap(), 0.01),
        (&sim.samples[0], -0.01),
    ] {
        let dt = t_end / STEPS as f64;
        let mut y = [i.theta_rad, i.phi_rad, i.theta_dot_rad_s, i.phi_dot_rad_s];
        for _ in 0..STEPS {
            let add = |y: [f64; 4], k: [f64; 4], f: f64| std::array::from_fn(|j| y[j] + f * k[j]);
            let k1 = deriv(y);
            let k2 = deriv(add(y, k1, dt / 2.0));
            let k3 = deriv(add(y, k2, dt / 2.0));
            let k4 = deriv(add(y, k3, dt));
            y = std::array::from_fn(|j| {
                y[j] + dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
            });
        }
        assert_eq!(end.t_s, t_end);
        assert_relative_eq!(end.theta_rad, y[0], max_relative = REL_TOL);
        assert_relative_eq!(end.phi_rad, y[1], max_relative = REL_TOL, epsilon = REL_TOL);
        assert_relative_eq!(end.theta_dot_rad_s, y[2], max_relative = REL_TOL);
        assert_relative_eq!(end.phi_dot_rad_s, y[3], max_relative = REL_TOL);
    }
}

#[test]
fn backward_only_and_forward_only_windows_work() {
    let model = Model::paper();
    let full = run(&model, &paper_swing(), &SimOptions::default());
    let before = run(
        &model,
        &paper_swing(),
        &SimOptions {
            t_end_s: 0.0,
            ..SimOptions::default()
        },
    );
    let after = run(
        &model,
        &paper_swing(),
        &SimOptions {
            t_start_s: 0.0,
            ..SimOptions::default()
        },
    );
    assert_eq!(before.samples.len(), 21);
    assert_eq!(after.samples.len(), 21);
    assert_eq!(before.samples.last().unwrap().t_s, 0.0);
    assert_eq!(after.samples[0].t_s, 0.0);
    // Each direction is integrated on its own, so the states are those of the full window.
    for (one_sided, offset) in [(&before, 0), (&after, 20)] {
        for (i, s) in one_sided.samples.iter().enumerate() {
            let f = &full.samples[i + offset];
            assert_eq!(
                (s.t_s, s.theta_rad, s.phi_dot_rad_s),
                (f.t_s, f.theta_rad, f.phi_dot_rad_s)
            );
            assert_relative_eq!(
                s.inv_k_alpha_n_m,
                f.k_alpha_from_theory(),
                max_relative = 0.01
            );
        }
    }
}

/// `Tα − Mα` from the theory fields.
trait TheoryCouple {
    fn k_alpha_from_theory(&self) -> f64;
}
impl TheoryCouple for Sample {
    fn k_alpha_from_theory(&self) -> f64 {
        self.club_torque_n_m - self.moment_of_force_n_m
    }
}

#[test]
fn caller_couples_drive_the_motion() {
    let model = Model::paper();
    let couples = Couples {
        k_theta_n_m: 200.0,
        k_alpha_n_m: 0.0,
    };
    let opts = SimOptions {
        couples: Some(couples),
        ..SimOptions::default()
    };
    let sim = run(&model, &paper_swing(), &opts);
    assert_eq!(sim.couples, couples);
    let s = at_impact(&sim);
    // Same state as the impact, different accelerations: without the negative couple the
    // club's torque is the moment of force alone (§4, Tα = Mα + Kα with Kα = 0).
    assert_eq!(s.phi_dot_rad_s, sim.impact.phi_dot_rad_s);
    assert_ne!(s.phi_ddot_rad_s2, sim.impact.phi_ddot_rad_s2);
    // Mα crosses zero in this window: measure against its largest value.
    let scale = moment_scale_n_m(&sim);
    for s in &sim.samples {
        assert!(
            (s.club_torque_n_m - s.moment_of_force_n_m).abs() <= 1e-9 * scale,
            "t = {}: Tα = {}, Mα = {}",
            s.t_s,
            s.club_torque_n_m,
            s.moment_of_force_n_m
        );
        assert!(s.inv_k_alpha_n_m.abs() < 0.01 * scale);
    }
}

#[test]
fn a_club_turning_through_the_wrap_of_its_angle_is_differentiated_across_it() {
    // Over 0.5 s under the impact couples the club swings back through φ = −π, where the
    // hands→head direction's atan2 jumps by a turn.
    let model = Model::paper();
    let opts = SimOptions {
        t_start_s: -0.25,
        t_end_s: 0.25,
        sample_interval_s: 1e-4,
        ..SimOptions::default()
    };
    let sim = run(&model, &paper_swing(), &opts);
    let pi = std::f64::consts::PI;
    assert!(sim.samples.iter().any(|s| s.phi_rad < -pi - 0.5));
    assert!(sim.samples.iter().any(|s| s.phi_rad > -pi + 0.5));
    for s in &sim.samples {
        assert_relative_eq!(
            s.inv_club_torque_n_m,
            s.club_torque_n_m,
            max_relative = 0.01,
            epsilon = 0.01
        );
    }
}

fn field_of(err: &SolverError) -> &'static str {
    match err {
        SolverError::InvalidParameter { parameter, .. } => parameter.name(),
        other => panic!("expected InvalidParameter, got {other:?}"),
    }
}

#[test]
fn invalid_options_name_their_field() {
    let (model, swing) = (Model::paper(), paper_swing());
    let base = SimOptions::default();
    let cases: Vec<(SimOptions, &str)> = vec![
        (
            SimOptions {
                t_start_s: f64::NAN,
                ..base
            },
            "t_start_s",
        ),
        (
            SimOptions {
                t_start_s: 0.001,
                ..base
            },
            "t_start_s",
        ),
        (
            SimOptions {
                t_end_s: f64::INFINITY,
                ..base
            },
            "t_end_s",
        ),
        (
            SimOptions {
                t_end_s: -0.001,
                ..base
            },
            "t_end_s",
        ),
        (
            SimOptions {
                sample_interval_s: 0.0,
                ..base
            },
            "sample_interval_s",
        ),
        (
            SimOptions {
                sample_interval_s: -1e-4,
                ..base
            },
            "sample_interval_s",
        ),
        (
            SimOptions {
                sample_interval_s: f64::NAN,
                ..base
            },
            "sample_interval_s",
        ),
        (
            SimOptions {
                tolerance: 1e-16,
                ..base
            },
            "tolerance",
        ),
        (
            SimOptions {
                tolerance: 1e-2,
                ..base
            },
            "tolerance",
        ),
        (
            SimOptions {
                tolerance: f64::NAN,
                ..base
            },
            "tolerance",
        ),
        (
            SimOptions {
                couples: Some(Couples {
                    k_theta_n_m: f64::NAN,
                    k_alpha_n_m: 0.0,
                }),
                ..base
            },
            "k_theta_n_m",
        ),
        (
            SimOptions {
                couples: Some(Couples {
                    k_theta_n_m: 0.0,
                    k_alpha_n_m: f64::NEG_INFINITY,
                }),
                ..base
            },
            "k_alpha_n_m",
        ),
        (
            SimOptions {
                max_window_s: f64::NAN,
                ..base
            },
            "max_window_s",
        ),
    ];
    for (opts, field) in cases {
        let err = simulate(&model, &swing, &opts).unwrap_err();
        assert_eq!(field_of(&err), field, "{opts:?}");
    }
    // The tolerance's bounds themselves are accepted.
    for tolerance in [MIN_TOLERANCE, MAX_TOLERANCE] {
        let opts = SimOptions { tolerance, ..base };
        assert_eq!(run(&model, &swing, &opts).samples.len(), 41);
    }
}

#[test]
fn fewer_than_four_samples_is_an_error_on_the_interval() {
    let (model, swing) = (Model::paper(), paper_swing());
    for (t_start_s, t_end_s, interval) in
        [(0.0, 0.0, 1e-3), (-0.001, 0.001, 0.001), (0.0, 0.01, 0.004)]
    {
        let opts = SimOptions {
            t_start_s,
            t_end_s,
            sample_interval_s: interval,
            ..SimOptions::default()
        };
        let err = simulate(&model, &swing, &opts).unwrap_err();
        assert_eq!(field_of(&err), "sample_interval_s");
    }
    // Four (MIN_SAMPLES) is enough.
    let opts = SimOptions {
        t_start_s: -0.001,
        t_end_s: 0.002,
        sample_interval_s: 0.001,
        ..SimOptions::default()
    };
    assert_eq!(run(&model, &swing, &opts).samples.len(), MIN_SAMPLES);
}

/// The `(limit, requested)` of the limit error `opts` must give on the paper's swing.
fn limit_exceeded(opts: &SimOptions) -> (usize, usize) {
    match simulate(&Model::paper(), &paper_swing(), opts) {
        Err(SolverError::LimitExceeded {
            limit, requested, ..
        }) => (limit, requested),
        other => panic!("{opts:?}: expected a limit error, got {other:?}"),
    }
}

#[test]
fn work_limits_are_enforced_before_any_work() {
    let too_long = SimOptions {
        t_start_s: -0.6,
        t_end_s: 0.6,
        ..SimOptions::default()
    };
    assert_eq!(limit_exceeded(&too_long), (1_000_000, 1_200_000));
    let too_many = SimOptions {
        sample_interval_s: 1e-9,
        ..SimOptions::default()
    };
    assert_eq!(limit_exceeded(&too_many), (200_000, 20_000_001));
    // An interval so small that the count overflows every integer type.
    let absurd = SimOptions {
        sample_interval_s: 5e-324,
        ..SimOptions::default()
    };
    assert_eq!(limit_exceeded(&absurd).0, 200_000);
    let capped = SimOptions {
        max_samples: 40,
        ..SimOptions::default()
    };
    assert_eq!(limit_exceeded(&capped), (40, 41));
}

#[test]
fn huge_couples_end_in_a_typed_error_not_a_hang() {
    let (model, swing) = (Model::paper(), paper_swing());
    for k in [1e9, 1e100, 1e300, f64::MAX] {
        let opts = SimOptions {
            couples: Some(Couples {
                k_theta_n_m: k,
                k_alpha_n_m: -k,
            }),
            ..SimOptions::default()
        };
        match simulate(&model, &swing, &opts) {
            Err(SolverError::Integration { t_s, .. }) => assert!(t_s.abs() <= 0.01),
            other => panic!("K = {k}: expected an integration error, got {other:?}"),
        }
    }
}

fn any_model() -> impl Strategy<Value = ModelParams> {
    (
        0.8..1.3f64,
        0.2..0.6f64,
        0.4..0.8f64,
        0.05..0.95f64,
        0.4..1.0f64,
        0.05..1.0f64,
        0.0..0.2f64,
    )
        .prop_map(|(r2, m2, cm_frac, inertia_frac, arm_frac, i1, is)| {
            let cm = cm_frac * r2;
            ModelParams {
                club_length_m: r2,
                club_mass_kg: m2,
                club_cm_distance_m: cm,
                club_inertia_cm_kg_m2: inertia_frac * m2 * cm * (r2 - cm),
                arm_length_m: arm_frac * r2,
                arm_inertia_kg_m2: i1,
                squaring_inertia_kg_m2: is,
            }
        })
}

fn any_swing() -> impl Strategy<Value = SwingParams> {
    (5.0..80.0f64, 0.01..0.3f64, 0.3..3.0f64, 0.0..=1.0f64).prop_map(|(v, delta, xi, y)| {
        SwingParams {
            club_speed_m_s: v,
            delta_m: delta,
            xi,
            position: LinePosition::Fraction(y),
        }
    })
}

fn any_couples() -> impl Strategy<Value = Option<Couples>> {
    prop_oneof![
        3 => Just(None),
        2 => (-2000.0..2000.0f64, -500.0..500.0f64)
            .prop_map(|(k_theta_n_m, k_alpha_n_m)| Some(Couples { k_theta_n_m, k_alpha_n_m })),
        1 => (-300.0..300.0f64, -300.0..300.0f64).prop_map(|(a, b)| Some(Couples {
            k_theta_n_m: a.signum() * 10f64.powf(a.abs()),
            k_alpha_n_m: b.signum() * 10f64.powf(b.abs()),
        })),
    ]
}

fn any_options() -> impl Strategy<Value = SimOptions> {
    (
        0.0..0.05f64,
        0.0..0.05f64,
        -5.0..-2.3f64,
        -14.0..-3.0f64,
        any_couples(),
    )
        .prop_map(|(before, after, log_h, log_tol, couples)| SimOptions {
            t_start_s: -before,
            t_end_s: after,
            sample_interval_s: 10f64.powf(log_h),
            tolerance: 10f64.powf(log_tol),
            couples,
            ..SimOptions::default()
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn any_valid_input_gives_finite_samples_or_a_typed_error(
        model in any_model(), swing in any_swing(), opts in any_options()
    ) {
        let model = Model::new(model).unwrap();
        let swing = Swing::new(swing).unwrap();
        let expected = ((-opts.t_start_s / opts.sample_interval_s * (1.0 + 1e-9)).floor()
            + (opts.t_end_s / opts.sample_interval_s * (1.0 + 1e-9)).floor()) as usize + 1;
        match simulate(&model, &swing, &opts) {
            Ok(sim) => {
                prop_assert_eq!(sim.samples.len(), expected);
                prop_assert!(sim.samples.len() >= 4);
                prop_assert!(sim.samples.iter().any(|s| s.t_s == 0.0));
                prop_assert!(sim.samples.windows(2).all(|w| w[0].t_s < w[1].t_s));
                for s in &sim.samples {
                    let numbers = [
                        s.t_s, s.theta_rad, s.phi_rad, s.alpha_rad, s.theta_dot_rad_s,
                        s.phi_dot_rad_s, s.theta_ddot_rad_s2, s.phi_ddot_rad_s2, s.hands_x_m,
                        s.hands_y_m, s.head_x_m, s.head_y_m, s.cm_x_m, s.cm_y_m,
                        s.head_speed_m_s, s.head_offset_m, s.force_x_n, s.force_y_n, s.force_n,
                        s.moment_of_force_n_m, s.club_torque_n_m, s.energy_j, s.inv_force_x_n,
                        s.inv_force_y_n, s.inv_moment_of_force_n_m, s.inv_club_torque_n_m,
                        s.inv_k_alpha_n_m,
                    ];
                    prop_assert!(numbers.iter().all(|x| x.is_finite()), "{:?}", s);
                }
            }
            Err(SolverError::InvalidParameter { parameter, .. }) => {
                let field = parameter.name();
                // Only the swing's geometry or too few samples can be rejected here.
                prop_assert!(
                    field == "delta_m" || (field == "sample_interval_s" && expected < 4),
                    "unexpected rejection of {}", field
                );
            }
            Err(SolverError::Singular { .. }) | Err(SolverError::Overflow { .. }) => {}
            Err(SolverError::Integration { t_s, .. }) => {
                prop_assert!(opts.couples.is_some(), "the impact couples failed to integrate");
                prop_assert!(t_s.is_finite());
            }
            Err(other) => prop_assert!(false, "unexpected error {:?}", other),
        }
    }

    #[test]
    fn invalid_options_are_rejected_with_their_field(
        field in 0..6usize, bad in prop_oneof![
            Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY), -1e300..1e300f64
        ]
    ) {
        let mut opts = SimOptions::default();
        let name = match field {
            0 => { opts.t_start_s = bad; "t_start_s" }
            1 => { opts.t_end_s = bad; "t_end_s" }
            2 => { opts.sample_interval_s = bad; "sample_interval_s" }
            3 => { opts.tolerance = bad; "tolerance" }
            4 => { opts.couples = Some(Couples { k_theta_n_m: bad, k_alpha_n_m: -40.0 }); "k_theta_n_m" }
            _ => { opts.couples = Some(Couples { k_theta_n_m: 300.0, k_alpha_n_m: bad }); "k_alpha_n_m" }
        };
        match simulate(&Model::paper(), &paper_swing(), &opts) {
            Err(SolverError::InvalidParameter { parameter, .. }) => {
                prop_assert_eq!(parameter.name(), name)
            }
            Err(SolverError::LimitExceeded { .. }) => {
                // A finite but far too long window, or far too many samples.
                prop_assert!(bad.is_finite());
            }
            Err(SolverError::Integration { .. }) => prop_assert!(field >= 4 && bad.is_finite()),
            Ok(sim) => {
                // A finite value that happens to be valid (e.g. a tolerance or couple in range).
                prop_assert!(bad.is_finite());
                prop_assert!(sim.samples.iter().all(|s| s.inv_k_alpha_n_m.is_finite()));
            }
            Err(other) => prop_assert!(false, "unexpected error {:?}", other),
        }
    }

    #[test]
    fn windows_and_sample_counts_over_the_limits_are_limit_errors(
        window in 0.001..10.0f64, samples in 10.0..1e6f64, max_samples in 4..50_000usize
    ) {
        let opts = SimOptions {
            t_start_s: -0.4 * window,
            t_end_s: 0.6 * window,
            sample_interval_s: window / samples,
            max_samples,
            ..SimOptions::default()
        };
        let over_window = window > opts.max_window_s * (1.0 + 1e-12);
        let count = (0.4 * samples * (1.0 + 1e-9)).floor() + (0.6 * samples * (1.0 + 1e-9)).floor() + 1.0;
        // Counts within a sample of the limit are rounding-sensitive; the test steers clear.
        prop_assume!((count - max_samples as f64).abs() > 2.0);
        prop_assume!((window - opts.max_window_s).abs() > 1e-9);
        let result = simulate(&Model::paper(), &paper_swing(), &opts);
        if over_window || count > max_samples as f64 {
            let is_limit = matches!(result, Err(SolverError::LimitExceeded { .. }));
            prop_assert!(is_limit, "{:?}", result.map(|s| s.samples.len()));
        } else {
            prop_assert!(result.is_ok());
        }
    }
}
