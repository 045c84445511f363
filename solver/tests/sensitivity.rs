//! The exact partial derivatives of `sensitivity` held against what must be true of them: central
//! differences of `impact` itself, the speed-squared scaling of model.md §2–4, the `1/ξ`
//! dependence of the couples, and no panic or non-finite number on any valid input.

use nearimpact_solver::{
    impact, sensitivity, ImpactState, LinePosition, Model, Partials, Sensitivity, Swing,
    SwingParams,
};
use proptest::prelude::*;

/// The target agreement with the truth: within 1e-6 relative.
const TARGET_RELATIVE: f64 = 1e-6;

/// How far one computed value of `impact` may be from the exact one, relative: about fifty
/// operations on terms up to ten times the result, `50 · 10 · ε` rounded up (see the central
/// differences' test).
const VALUE_ROUNDING: f64 = 1e3 * EPS;

/// Double-precision unit roundoff.
const EPS: f64 = f64::EPSILON;

/// Swings across the paper's box (δ 2–5 in, ξ 0.6–1.4, y over the line) at 80–130 mph.
fn swings() -> Vec<SwingParams> {
    let mut out = Vec::new();
    for &club_speed_m_s in &[35.8, 44.704, 58.1] {
        for &delta_m in &[0.0508, 0.0784, 0.127] {
            for &xi in &[0.6, 1.0, 1.4] {
                for &y_frac in &[0.05, 0.5, 0.95] {
                    out.push(SwingParams {
                        club_speed_m_s,
                        delta_m,
                        xi,
                        position: LinePosition::Fraction(y_frac),
                    });
                }
            }
        }
    }
    out
}

fn state_at(p: SwingParams) -> ImpactState {
    impact(&Model::paper(), &Swing::new(p).unwrap()).unwrap()
}

fn sens_at(p: SwingParams) -> Sensitivity {
    sensitivity(&Model::paper(), &Swing::new(p).unwrap()).unwrap()
}

/// The four outputs in the order of [`blocks`].
fn outputs(s: &ImpactState) -> [f64; 4] {
    [
        s.k_alpha_n_m,
        s.k_theta_n_m,
        s.force_n,
        s.moment_of_force_n_m,
    ]
}

fn blocks(s: &Sensitivity) -> [Partials; 4] {
    [
        s.k_alpha_n_m,
        s.k_theta_n_m,
        s.force_n,
        s.moment_of_force_n_m,
    ]
}

/// The swing with input `i` (v, δ, ξ, y_frac) moved by `h`.
fn moved(p: SwingParams, i: usize, h: f64) -> SwingParams {
    let LinePosition::Fraction(y) = p.position else {
        unreachable!("the swings here are given by y_frac")
    };
    match i {
        0 => SwingParams {
            club_speed_m_s: p.club_speed_m_s + h,
            ..p
        },
        1 => SwingParams {
            delta_m: p.delta_m + h,
            ..p
        },
        2 => SwingParams { xi: p.xi + h, ..p },
        _ => SwingParams {
            position: LinePosition::Fraction(y + h),
            ..p
        },
    }
}

fn input(p: SwingParams, i: usize) -> f64 {
    match (i, p.position) {
        (0, _) => p.club_speed_m_s,
        (1, _) => p.delta_m,
        (2, _) => p.xi,
        (_, LinePosition::Fraction(y)) => y,
        (_, LinePosition::Metres(y)) => y,
    }
}

fn partial(b: &Partials, i: usize) -> f64 {
    [b.club_speed_m_s, b.delta_m, b.xi, b.y_frac][i]
}

/// Central difference of output `k` along input `i` with step `h`.
fn central(p: SwingParams, i: usize, k: usize, h: f64) -> f64 {
    (outputs(&state_at(moved(p, i, h)))[k] - outputs(&state_at(moved(p, i, -h)))[k]) / (2.0 * h)
}

/// Against central differences of `impact`. The difference `D(h)` errs by its truncation,
/// `h² f'''/6 + O(h⁴)`, and by the rounding of the two values over `2h`. The truncation is
/// measured rather than guessed: `D(2h)` errs four times as much, so `|D(2h) − D(h)| / 3`
/// estimates `D(h)`'s. The rounding is bounded: each value comes out of some fifty operations
/// and the couples are differences of terms up to ten times their size (the Euler and
/// centrifugal torques exceed `B φ̈`, model.md §3), so each is within `VALUE_ROUNDING · |f|`
/// and the difference within `VALUE_ROUNDING · |f| / h`. The tolerance is three times the
/// truncation estimate plus that bound. With `h` = 1e-4 of the input's scale (the line for
/// `y_frac`) the truncation is up to 1e-5 of the derivative near the line's ends; the 1e-6
/// target is asserted against the extrapolated difference, whose error is O(h⁴).
#[test]
fn the_partials_agree_with_central_differences_of_impact() {
    let (mut cases, mut at_target) = (0, 0);
    for p in swings() {
        let exact = blocks(&sens_at(p));
        let f = outputs(&state_at(p));
        for i in 0..4 {
            let h = 1e-4 * input(p, i).max(if i == 3 { 1.0 } else { 0.0 });
            // y_frac near the line's ends: keep both points on it.
            let h = if i == 3 { h.min(0.04) } else { h };
            for k in 0..4 {
                let d_h = central(p, i, k, h);
                let d_2h = central(p, i, k, 2.0 * h);
                let truncation = (d_2h - d_h).abs() / 3.0;
                let rounding = VALUE_ROUNDING * f[k].abs() / h;
                let tolerance = 3.0 * truncation + rounding;
                let d = partial(&exact[k], i);
                assert!(
                    (d - d_h).abs() <= tolerance,
                    "output {k}, input {i} at {p:?}: exact {d}, central {d_h}, tolerance {tolerance}"
                );
                // The target, against the difference with its h² term removed (Richardson:
                // `(4 D(h) − D(2h)) / 3` errs by O(h⁴)), wherever rounding resolves it.
                let extrapolated = (4.0 * d_h - d_2h) / 3.0;
                cases += 1;
                if 2.0 * rounding < 0.1 * TARGET_RELATIVE * d.abs() {
                    at_target += 1;
                    assert!(
                        (d - extrapolated).abs() <= TARGET_RELATIVE * d.abs(),
                        "output {k}, input {i} at {p:?}: exact {d}, extrapolated {extrapolated}"
                    );
                }
            }
        }
    }
    // Only derivatives near zero escape the relative target.
    assert!(
        at_target * 10 >= cases * 9,
        "{at_target} of {cases} held to the target"
    );
}

/// model.md §2: `θ̇`, `φ̇` are proportional to `v` and `ẍ = −v²/(ξ x_L)`, so `θ̈`, `φ̈` are
/// proportional to `v²` at fixed geometry. §3's `Kθ`, `Kα` are linear in `θ̈`, `φ̈`, `θ̇²`, `φ̇²`,
/// §4's `F` (eqs. 52–55) too, so `|F|` and `Mα` (linear in `F`) scale as `v²` as well: each of
/// the four has `∂/∂v = 2 · value / v` exactly.
#[test]
fn every_output_scales_with_speed_squared() {
    for p in swings() {
        let f = outputs(&state_at(p));
        let s = blocks(&sens_at(p));
        for k in 0..4 {
            let identity = 2.0 * f[k] / p.club_speed_m_s;
            let d = s[k].club_speed_m_s;
            assert!(
                (d - identity).abs() <= 1e-12 * identity.abs(),
                "output {k} at {p:?}: {d} against 2K/v = {identity}"
            );
        }
    }
}

/// `ξ` enters only through `ẍ = −v²/(ξ x_L)`, and `Kα`, `Kθ` and `Mα` are linear in `ẍ`: each
/// is `a + b/ξ`, so `∂/∂ξ = −b/ξ²` with `b` given exactly (to rounding) by the values at any two
/// other curvatures.
#[test]
fn the_couples_and_moment_go_as_one_over_xi() {
    for p in swings() {
        let s = blocks(&sens_at(p));
        let (xi1, xi2) = (0.5 * p.xi, 2.0 * p.xi);
        let f1 = outputs(&state_at(SwingParams { xi: xi1, ..p }));
        let f2 = outputs(&state_at(SwingParams { xi: xi2, ..p }));
        for k in [0, 1, 3] {
            let b = (f1[k] - f2[k]) / (1.0 / xi1 - 1.0 / xi2);
            let want = -b / (p.xi * p.xi);
            // b is a difference of two values of size |f|: its rounding is ε |f|.
            let tolerance = 1e-12 * want.abs() + 10.0 * EPS * f1[k].abs().max(f2[k].abs());
            assert!(
                (s[k].xi - want).abs() <= tolerance,
                "output {k} at {p:?}: {} against {want}",
                s[k].xi
            );
        }
    }
}

/// A swing given by `y_m` is differentiated at its `y_frac`: the same numbers.
#[test]
fn a_swing_by_y_m_has_the_partials_of_its_y_frac() {
    let model = Model::paper();
    let by_frac = SwingParams::default();
    let y_m = state_at(by_frac).y_m;
    let by_m = SwingParams {
        position: LinePosition::Metres(y_m),
        ..by_frac
    };
    let (a, b) = (sens_at(by_frac), sens_at(by_m));
    for (x, y) in blocks(&a).iter().zip(blocks(&b).iter()) {
        for i in 0..4 {
            let (u, v) = (partial(x, i), partial(y, i));
            assert!((u - v).abs() <= 1e-12 * u.abs().max(1.0), "{u} vs {v}");
        }
    }
    // And a swing the model cannot answer has no sensitivity either.
    let off = Swing::new(SwingParams {
        position: LinePosition::Metres(1.0),
        ..by_frac
    })
    .unwrap();
    assert_eq!(
        sensitivity(&model, &off).unwrap_err(),
        impact(&model, &off).unwrap_err()
    );
}

proptest! {
    /// Over the whole valid input space: every partial finite, or the error `impact` gives.
    #[test]
    fn no_panic_and_finite_partials_or_impacts_error(
        v in 1.0f64..100.0,
        delta in 0.001f64..1.5,
        xi in 0.05f64..20.0,
        y_frac in 0.0f64..=1.0,
    ) {
        let model = Model::paper();
        let swing = Swing::new(SwingParams {
            club_speed_m_s: v,
            delta_m: delta,
            xi,
            position: LinePosition::Fraction(y_frac),
        }).unwrap();
        match (impact(&model, &swing), sensitivity(&model, &swing)) {
            (Ok(_), Ok(s)) => {
                for b in blocks(&s) {
                    for i in 0..4 {
                        prop_assert!(partial(&b, i).is_finite(), "{:?}", s);
                    }
                }
            }
            (Err(a), Err(b)) => prop_assert_eq!(a, b),
            (a, b) => prop_assert!(false, "impact {:?}, sensitivity {:?}", a, b),
        }
    }
}
