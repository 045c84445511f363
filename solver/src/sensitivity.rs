//! How strongly each input of a swing moves the couples, the force and its moment at impact:
//! exact partial derivatives of §1–4's closed form, by the complex step.
//!
//! The impact state is a composition of arithmetic and square roots of the swing's four inputs
//! `(v, δ, ξ, y_frac)`, analytic wherever [`impact`] answers. For such a function
//! `f(x + i h) = f(x) + i h f'(x) − h² f''(x)/2 − i h³ f'''(x)/6 + …`, so
//! `Im f(x + i h) / h = f'(x) + O(h²)` with no subtraction: with `h = 1e-20 · x` the step's
//! error is far below the last bit of `f'`, and the derivative is exact to rounding (Squire
//! and Trapp 1998; Martins, Sturdza and Alonso 2003). The closed form is therefore written out
//! once more here over complex numbers, and held to the real one: a test checks that the real
//! part of every output is [`impact`]'s value.
//!
//! The derivatives are taken with the other three inputs held: in particular `∂/∂δ` holds
//! `y_frac`, so the head stays at the same fraction of the accessible line as `δ` (and with it
//! `y_max`) changes, and a swing given by `y_m` is differentiated at its `y_frac = y_m / y_max`.

use num_complex::Complex64 as C;

use crate::error::Result;
use crate::geometry::Geometry;
use crate::impact::{impact, LinePosition, Swing};
use crate::model::Model;

/// The partial derivatives of one output with respect to the swing's four inputs.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Partials {
    /// Per m/s of club-head speed `v`.
    pub club_speed_m_s: f64,
    /// Per m of `δ`, at fixed `y_frac`.
    pub delta_m: f64,
    /// Per unit of `ξ`.
    pub xi: f64,
    /// Per unit of `y_frac` (per whole accessible line).
    pub y_frac: f64,
}

/// The partial derivatives of `Kα`, `Kθ`, `|F|` and `Mα` at one swing.
///
/// Each block is in the output's unit per the input's unit: `k_alpha_n_m.delta_m` is N m per m.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sensitivity {
    /// `∂Kα/∂·`, N m per input unit.
    pub k_alpha_n_m: Partials,
    /// `∂Kθ/∂·`, N m per input unit.
    pub k_theta_n_m: Partials,
    /// `∂|F|/∂·`, N per input unit.
    pub force_n: Partials,
    /// `∂Mα/∂·`, N m per input unit.
    pub moment_of_force_n_m: Partials,
}

/// The step of the complex step, relative to the input: small enough that its `O(h²)` error is
/// below rounding, large enough that `h · f'` is far from underflow.
const RELATIVE_STEP: f64 = 1e-20;

/// The partial derivatives of `Kα`, `Kθ`, `|F|` and `Mα` with respect to `club_speed_m_s`,
/// `delta_m`, `xi` and `y_frac` at `swing` (see the module's notes for what is held).
///
/// # Errors
/// Those of [`impact`] for the same model and swing: where there is no impact state there is
/// no derivative.
///
/// # Example
/// ```
/// use nearimpact_solver::{impact, sensitivity, Model, Swing, SwingParams};
/// let (model, swing) = (Model::paper(), Swing::new(SwingParams::default())?);
/// let s = sensitivity(&model, &swing)?;
/// let k = impact(&model, &swing)?.k_alpha_n_m;
/// // Couples scale with the speed squared at fixed geometry: ∂Kα/∂v = 2 Kα / v.
/// assert!((s.k_alpha_n_m.club_speed_m_s - 2.0 * k / 44.704).abs() < 1e-12 * k.abs());
/// # Ok::<(), nearimpact_solver::SolverError>(())
/// ```
pub fn sensitivity(model: &Model, swing: &Swing) -> Result<Sensitivity> {
    let state = impact(model, swing)?;
    let p = swing.params();
    let y_frac = match p.position {
        LinePosition::Fraction(f) => f,
        // `impact` has accepted the swing, so the geometry exists and `y_max > 0`.
        LinePosition::Metres(y) => y / Geometry::new(model, p.delta_m)?.y_max_m(),
    };
    let x = [state.club_speed_m_s, state.delta_m, state.xi, y_frac];
    let mut d = [[0.0; 4]; 4];
    for (i, column) in d.iter_mut().enumerate() {
        // y_frac may be 0: step on the scale of the whole line there.
        let h = RELATIVE_STEP * x[i].abs().max(1.0);
        let mut z = x.map(|v| C::new(v, 0.0));
        z[i].im = h;
        let outputs = closed_form(model, z);
        for (out, value) in column.iter_mut().zip(outputs) {
            *out = value.im / h;
        }
    }
    let partials = |k: usize| Partials {
        club_speed_m_s: d[0][k],
        delta_m: d[1][k],
        xi: d[2][k],
        y_frac: d[3][k],
    };
    Ok(Sensitivity {
        k_alpha_n_m: partials(0),
        k_theta_n_m: partials(1),
        force_n: partials(2),
        moment_of_force_n_m: partials(3),
    })
}

/// The principal square root of `z` with `Re z > 0` (every root the closed form takes: sums
/// of squares, `2 R1 δ − δ²` and the discriminant `Q²(Q² + S² − P²)`, positive inside the
/// model's range): `s = sqrt((|z| + Re z) / 2)`, `Im √z = Im z / 2s`, with no angle
/// (num-complex's general `sqrt` goes through polar form: an `atan2`, a `sin` and a `cos`
/// each time). Elsewhere, num-complex's.
fn sqrt(z: C) -> C {
    if z.re <= 0.0 {
        return z.sqrt();
    }
    let s = (0.5 * (z.norm() + z.re)).sqrt();
    C::new(s, z.im / (2.0 * s))
}

/// `[Kα, Kθ, |F|, Mα]` at `[v, δ, ξ, y_frac]`: §1's pose, §2's kinematics, §3's couples and
/// §4's force and moment, line for line as in `geometry`, `impact` and `dynamics`.
fn closed_form(model: &Model, [v, delta, xi, y_frac]: [C; 4]) -> [C; 4] {
    let p = model.params();
    let (r1, r2) = (p.arm_length_m, p.club_length_m);
    let (a, b, c) = (model.a_kg_m2(), model.b_kg_m2(), model.c_kg_m2());
    let is = p.squaring_inertia_kg_m2;

    // §1: the target line and the pose on it ("+" root).
    let x_l = -delta + (r1 + r2);
    let y_max = sqrt(delta * (2.0 * r1) - delta * delta);
    let y = y_frac * y_max;
    let pp = x_l * x_l + y * y + (r1 * r1 - r2 * r2);
    let q = x_l * (2.0 * r1);
    let s = y * (2.0 * r1);
    let n = q * q + s * s;
    let root = sqrt(n - pp * pp);
    let sin_theta = (pp * s + q * root) / n;
    let cos_theta = (pp * q - s * root) / n;
    let sin_phi = (y - sin_theta * r1) / r2;
    let cos_phi = (x_l - cos_theta * r1) / r2;
    let sin_alpha = sin_theta * cos_phi - cos_theta * sin_phi;
    let cos_alpha = cos_theta * cos_phi + sin_theta * sin_phi;

    // §2, eq. 15 and the accelerations with ÿ = 0, ẍ = −v² / (ξ x_L).
    let td = -v * sin_phi / sin_alpha / r1;
    let pd = v * sin_theta / sin_alpha / r2;
    let x_ddot = -v * v / (xi * x_l);
    let c1 = td * td * r1;
    let c2 = pd * pd * r2;
    let tdd = (-cos_phi * x_ddot - cos_alpha * c1 - c2) / sin_alpha / r1;
    let pdd = (cos_theta * x_ddot + c1 + cos_alpha * c2) / sin_alpha / r2;

    // §3, the couples that produce this motion.
    let c_cos = cos_alpha * c;
    let c_sin = sin_alpha * c;
    let k_theta = (c_cos + a) * tdd + (c_cos + b) * pdd + c_sin * (pd * pd - td * td);
    let k_alpha = c_cos * tdd + pdd * b - c_sin * td * td + (pdd - tdd) * is;

    // §4, eqs. 52–55, and the moment about the centre of mass.
    let arm = p.club_mass_kg * p.arm_length_m;
    let club = p.club_mass_kg * p.club_cm_distance_m;
    let fx = (-tdd * sin_theta - td * td * cos_theta) * arm
        + (-pdd * sin_phi - pd * pd * cos_phi) * club;
    let fy =
        (tdd * cos_theta - td * td * sin_theta) * arm + (pdd * cos_phi - pd * pd * sin_phi) * club;
    let force = sqrt(fx * fx + fy * fy);
    let l = p.club_cm_distance_m;
    let moment = -cos_phi * l * fy + sin_phi * l * fx;
    [k_alpha, k_theta, force, moment]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::impact::SwingParams;

    /// The complex form's real part is the solver's value: the two closed forms agree.
    #[test]
    fn the_complex_closed_form_is_the_real_one() {
        let model = Model::paper();
        for &(delta_m, xi, y_frac) in &[(0.0784, 1.0, 0.5), (0.05, 0.7, 0.0), (0.127, 1.4, 1.0)] {
            let swing = Swing::new(SwingParams {
                club_speed_m_s: 50.0,
                delta_m,
                xi,
                position: LinePosition::Fraction(y_frac),
            })
            .unwrap();
            let state = impact(&model, &swing).unwrap();
            let z = [50.0, delta_m, xi, y_frac].map(|v| C::new(v, 0.0));
            let [k_alpha, k_theta, force, moment] = closed_form(&model, z);
            for (got, want) in [
                (k_alpha.re, state.k_alpha_n_m),
                (k_theta.re, state.k_theta_n_m),
                (force.re, state.force_n),
                (moment.re, state.moment_of_force_n_m),
            ] {
                assert!(
                    (got - want).abs() <= 1e-12 * want.abs().max(1.0),
                    "{got} vs {want}"
                );
            }
        }
    }
}
