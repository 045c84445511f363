//! Fitting the model to measured forces and torques (model.md §6).

use crate::error::Result;
use crate::impact::ImpactState;
use crate::model::Model;

/// What was measured at impact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measured {
    /// `F0`, magnitude of the force at the hands, N (> 0).
    pub force_n: f64,
    /// `M0`, moment of force, N m (≠ 0).
    pub moment_of_force_n_m: f64,
    /// `K0`, the couple at the hands, N m (≠ 0).
    pub k_alpha_n_m: f64,
    /// Club-head speed, m/s (> 0).
    pub club_speed_m_s: f64,
}

impl Measured {
    /// MacKenzie's golfer, last frame before impact: 116.5 mph, 456 N, 55.8 N m, −59.1 N m.
    pub const MACKENZIE: Measured = Measured {
        force_n: 456.0,
        moment_of_force_n_m: 55.8,
        k_alpha_n_m: -59.1,
        club_speed_m_s: 116.5 * 0.44704,
    };
}

/// An evenly spaced range of `steps` values from `min` to `max` inclusive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// First value.
    pub min: f64,
    /// Last value (`≥ min`).
    pub max: f64,
    /// Number of values (`≥ 1`; 1 means `min` alone, which requires `min == max`).
    pub steps: usize,
}

/// Default cap on fit cells (δ values × ξ steps × y steps) per request.
pub const DEFAULT_MAX_FIT_CELLS: usize = 4_000_000;

/// The search box and options of a fit.
#[derive(Debug, Clone, PartialEq)]
pub struct FitSearch {
    /// The `δ` panels, m (default: 2, 3, 4, 5 in).
    pub delta_m: Vec<f64>,
    /// `ξ` range (default: 0.6 to 1.4 in 81 steps).
    pub xi: Range,
    /// `y / y_max` range (default: 0 to 1 in 101 steps).
    pub y_frac: Range,
    /// Polish each panel's best cell with a bounded Nelder–Mead inside the box (default: `true`).
    pub refine: bool,
    /// Keep only realizable states, `θ̈ ≤ 0` and `φ̈ ≥ 0` (default: `false`).
    pub realizable_only: bool,
    /// Return the whole error surface (default: `false`).
    pub include_grid: bool,
    /// Most cells allowed (default: [`DEFAULT_MAX_FIT_CELLS`]).
    pub max_cells: usize,
}

impl Default for FitSearch {
    fn default() -> Self {
        FitSearch {
            delta_m: vec![2.0 * 0.0254, 3.0 * 0.0254, 4.0 * 0.0254, 5.0 * 0.0254],
            xi: Range {
                min: 0.6,
                max: 1.4,
                steps: 81,
            },
            y_frac: Range {
                min: 0.0,
                max: 1.0,
                steps: 101,
            },
            refine: true,
            realizable_only: false,
            include_grid: false,
            max_cells: DEFAULT_MAX_FIT_CELLS,
        }
    }
}

/// One fitted state and how far it is from the measurement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fit {
    /// The model's impact state at the fitted `δ`, `ξ`, `y`.
    pub state: ImpactState,
    /// `E`, the root-mean-square fractional error of §6.
    pub error: f64,
    /// `(F − F0) / F0`.
    pub force_error: f64,
    /// `(m − m0) / m0` with `m = M / F`.
    pub moment_ratio_error: f64,
    /// `(K − K0) / K0`.
    pub couple_error: f64,
}

/// The error surface of one `δ` panel.
#[derive(Debug, Clone, PartialEq)]
pub struct ErrorGrid {
    /// The panel's `δ`, m.
    pub delta_m: f64,
    /// The `ξ` values (rows).
    pub xi: Vec<f64>,
    /// The `y / y_max` values (columns).
    pub y_frac: Vec<f64>,
    /// `log10(E)` per cell, row-major (`xi.len()` rows of `y_frac.len()`); `None` where the
    /// cell is excluded (unrealizable under `realizable_only`, or singular).
    pub log10_error: Vec<Option<f64>>,
}

/// The result of [`fit`].
#[derive(Debug, Clone, PartialEq)]
pub struct FitResult {
    /// The best fit over all panels.
    pub best: Fit,
    /// The best fit of each `δ` panel, in the order given.
    pub per_delta: Vec<Fit>,
    /// The error surfaces, when asked for.
    pub grid: Option<Vec<ErrorGrid>>,
    /// Number of grid cells evaluated.
    pub cells_evaluated: usize,
}

/// Searches the box for the impact state that best matches `measured`.
///
/// # Errors
/// [`crate::SolverError::InvalidParameter`] for a bad measurement or box,
/// [`crate::SolverError::LimitExceeded`] when the grid exceeds `max_cells`,
/// [`crate::SolverError::NoFeasibleCell`] when a panel has no admissible cell.
pub fn fit(model: &Model, measured: &Measured, search: &FitSearch) -> Result<FitResult> {
    let _ = (model, measured, search);
    todo!("issue 2: fit")
}
