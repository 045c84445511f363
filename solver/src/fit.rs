//! Fitting the model to measured forces and torques (model.md §6).
//!
//! Given a measured force `F0`, moment of force `M0` and couple `K0` at a measured club-head
//! speed, [`fit`] searches a box — a list of `δ` values × a `ξ` range × a `y / y_max` range —
//! for the impact state with the smallest root-mean-square fractional error
//!
//! ```text
//! E = sqrt( ( ((F − F0)/F0)² + ((m − m0)/m0)² + ((K − K0)/K0)² ) / 3 ),   m = M/F, m0 = M0/F0
//! ```
//!
//! with `F = |F|`, `M = Mα` and `K = Kα` of the impact state (§3–4). It returns the best cell
//! of each `δ` panel and overall, optionally the whole error surface (the paper's Fig. 15), and
//! optionally polishes each panel's best cell with a bounded Nelder–Mead search.
//!
//! ```
//! use nearimpact_solver::{fit, FitSearch, Measured, Model};
//! let result = fit(&Model::paper(), &Measured::MACKENZIE, &FitSearch::default())?;
//! assert_eq!(result.per_delta.len(), 4);
//! assert!(result.best.error < 0.034); // the paper's best panel printed 3.4 %
//! # Ok::<(), nearimpact_solver::SolverError>(())
//! ```
//!
//! ## Why the grid is cheap
//!
//! At one `δ` and one `y` the pose and the angular speeds (eq. 15) do not depend on `ξ`; `ξ`
//! enters only through `ẍ = −v² / (ξ x_L)`, and linearly (§2). So `θ̈`, `φ̈`, the force
//! components (eqs. 52–55), `Mα` and `Kα` are all affine in `u = 1/ξ`. Each `(δ, y)` column is
//! reduced once to a dozen coefficients (at unit speed: at a fixed pose the accelerations,
//! force and couples all scale as `v²`), after which a cell costs a few multiply-adds, one
//! square root and one division, and the loop vectorises. Columns are shared among threads
//! with rayon.
//!
//! The best cell of each panel is then recomputed along the same path as
//! [`crate::impact()`], so the state reported is exactly the one a caller gets for that swing.
//!
//! ## Refinement
//!
//! With [`FitSearch::refine`], argmin's Nelder–Mead starts from each panel's best cell and
//! moves `ξ` and `y / y_max` continuously inside the search box (points outside it are
//! evaluated at the nearest point of the box plus a penalty that grows with the distance, and
//! under `realizable_only` unrealizable states cost more than any admissible one). The
//! polished point replaces the grid's only when it is admissible and strictly better, so
//! refinement never makes a panel worse.

use crate::error::Parameter;
use argmin::core::{CostFunction, Executor, State};
use argmin::solver::neldermead::NelderMead;
use rayon::prelude::*;

use crate::dynamics::{club_force, couples_for, moment_of_force_n_m, AngularMotion};
use crate::error::{finite, positive, Result, SolverError};
use crate::geometry::{Geometry, Pose};
use crate::impact::{impact_at, impact_kinematics, ImpactState, REALIZABLE_TOL};
use crate::model::Model;

/// What was measured at impact.
///
/// Build one literally and check it with [`Measured::validate`] (or let [`fit`] do it).
///
/// # Example
/// ```
/// use nearimpact_solver::Measured;
/// let golfer = Measured { force_n: 500.0, ..Measured::MACKENZIE };
/// assert!(golfer.validate().is_ok());
/// ```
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

    /// Checks that the measurement can be fitted: the three fractional errors of §6 must be
    /// defined.
    ///
    /// # Errors
    /// [`SolverError::InvalidParameter`] naming `force_n`, `moment_of_force_n_m`,
    /// `k_alpha_n_m` or `club_speed_m_s` when
    /// * a value is NaN or infinite;
    /// * `force_n ≤ 0` or `club_speed_m_s ≤ 0`;
    /// * `moment_of_force_n_m` or `k_alpha_n_m` is 0;
    /// * a value is so small that dividing by it overflows (`F0`, `K0`), or the ratio
    ///   `m0 = M0 / F0` or its reciprocal overflows (reported on `moment_of_force_n_m`).
    ///
    /// # Example
    /// ```
    /// use nearimpact_solver::{Measured, Parameter};
    /// let no_couple = Measured { k_alpha_n_m: 0.0, ..Measured::MACKENZIE };
    /// assert_eq!(no_couple.validate().unwrap_err().parameter(), Parameter::CoupleAlpha);
    /// ```
    pub fn validate(&self) -> Result<()> {
        self.target().map(|_| ())
    }

    /// How well an impact state matches this measurement: the three fractional errors of §6
    /// and their root-mean-square `E`, as [`fit`] reports them for its cells.
    ///
    /// # Errors
    /// Those of [`Measured::validate`].
    ///
    /// # Example
    /// ```
    /// use nearimpact_solver::{impact, Measured, Model, Swing, SwingParams};
    /// let state = impact(&Model::paper(), &Swing::new(SwingParams::default())?)?;
    /// let itself = Measured {
    ///     force_n: state.force_n,
    ///     moment_of_force_n_m: state.moment_of_force_n_m,
    ///     k_alpha_n_m: state.k_alpha_n_m,
    ///     club_speed_m_s: state.club_speed_m_s,
    /// };
    /// assert_eq!(itself.compare(state)?.error, 0.0);
    /// # Ok::<(), nearimpact_solver::SolverError>(())
    /// ```
    pub fn compare(&self, state: ImpactState) -> Result<Fit> {
        Ok(self.target()?.fit_of(state))
    }

    /// The measurement in the form the error of §6 needs, with the reciprocals precomputed.
    fn target(&self) -> Result<Target> {
        positive(Parameter::Force, self.force_n)?;
        finite(Parameter::MomentOfForce, self.moment_of_force_n_m)?;
        finite(Parameter::CoupleAlpha, self.k_alpha_n_m)?;
        positive(Parameter::ClubSpeed, self.club_speed_m_s)?;
        let nonzero = |parameter: Parameter, value: f64, divisor: f64| {
            if value == 0.0 {
                Err(SolverError::InvalidParameter {
                    parameter,
                    value,
                    reason: "must not be 0: the fit divides by it".into(),
                })
            } else if !divisor.is_finite() || !(1.0 / divisor).is_finite() {
                Err(SolverError::InvalidParameter {
                    parameter,
                    value,
                    reason: "too far from the other values for the fractional error to be \
                             formed (a ratio or reciprocal overflows)"
                        .into(),
                })
            } else {
                Ok(1.0 / divisor)
            }
        };
        let inv_force_n = nonzero(Parameter::Force, self.force_n, self.force_n)?;
        let ratio_m = self.moment_of_force_n_m / self.force_n;
        let inv_ratio_m = nonzero(Parameter::MomentOfForce, self.moment_of_force_n_m, ratio_m)?;
        let inv_k_alpha_n_m = nonzero(Parameter::CoupleAlpha, self.k_alpha_n_m, self.k_alpha_n_m)?;
        Ok(Target {
            force_n: self.force_n,
            inv_force_n,
            ratio_m,
            inv_ratio_m,
            k_alpha_n_m: self.k_alpha_n_m,
            inv_k_alpha_n_m,
        })
    }
}

/// An evenly spaced range of `steps` values from `min` to `max` inclusive.
///
/// # Example
/// ```
/// use nearimpact_solver::Range;
/// let xi = Range { min: 0.6, max: 1.4, steps: 33 };
/// let values = xi.values();
/// assert_eq!((values[0], values[32]), (0.6, 1.4));
/// assert!((values[1] - 0.625).abs() < 1e-15);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// First value.
    pub min: f64,
    /// Last value (`≥ min`).
    pub max: f64,
    /// Number of values (`≥ 1`; 1 means `min` alone, which requires `min == max`).
    pub steps: usize,
}

impl Range {
    /// The `steps` values `min + (max − min) k / (steps − 1)`, `k = 0 … steps − 1`, the first
    /// exactly `min` and the last exactly `max`. It allocates `steps` numbers: check the range
    /// (as [`fit`] does, against its cell limit) before calling it with a caller's `steps`.
    ///
    /// # Example
    /// ```
    /// use nearimpact_solver::Range;
    /// assert_eq!(Range { min: 0.0, max: 1.0, steps: 5 }.values(), [0.0, 0.25, 0.5, 0.75, 1.0]);
    /// assert_eq!(Range { min: 2.0, max: 2.0, steps: 1 }.values(), [2.0]);
    /// ```
    pub fn values(&self) -> Vec<f64> {
        match self.steps {
            0 => Vec::new(),
            1 => vec![self.min],
            n => {
                let last = (n - 1) as f64;
                (0..n)
                    .map(|k| {
                        let t = k as f64 / last;
                        // The two-term form hits both ends exactly; a nested grid (161 steps
                        // against 81) then reproduces the coarse values bit for bit.
                        (self.min * (1.0 - t) + self.max * t)
                            .max(self.min)
                            .min(self.max)
                    })
                    .collect()
            }
        }
    }

    /// The spacing of the values, 0 for a single value.
    fn step(&self) -> f64 {
        if self.steps > 1 {
            (self.max - self.min) / (self.steps - 1) as f64
        } else {
            0.0
        }
    }

    /// Checks finiteness, order and step count, naming the fields with `names`.
    fn check(&self, names: &RangeNames) -> Result<()> {
        finite(names.min, self.min)?;
        finite(names.max, self.max)?;
        if self.max < self.min {
            return Err(SolverError::RangeReversed {
                max: names.max,
                value: self.max,
                min: names.min,
                min_value: self.min,
            });
        }
        if self.steps == 0 {
            return Err(SolverError::InvalidParameter {
                parameter: names.steps,
                value: 0.0,
                reason: "must be at least 1".into(),
            });
        }
        if self.steps == 1 && self.max != self.min {
            return Err(SolverError::SingleStep {
                steps: names.steps,
                max: names.max,
                min_value: self.min,
            });
        }
        Ok(())
    }
}

/// The API's names for the three fields of one [`Range`].
struct RangeNames {
    min: Parameter,
    max: Parameter,
    steps: Parameter,
}

const XI_NAMES: RangeNames = RangeNames {
    min: Parameter::XiMin,
    max: Parameter::XiMax,
    steps: Parameter::XiSteps,
};

const Y_FRAC_NAMES: RangeNames = RangeNames {
    min: Parameter::LineFractionMin,
    max: Parameter::LineFractionMax,
    steps: Parameter::LineFractionSteps,
};

/// Default cap on fit cells (δ values × ξ steps × y steps) per request.
pub const DEFAULT_MAX_FIT_CELLS: usize = 4_000_000;

/// The search box and options of a fit.
///
/// # Example
/// ```
/// use nearimpact_solver::{FitSearch, Range};
/// // The paper's Fig. 15 panels on a grid of ξ step 0.025.
/// let search = FitSearch {
///     xi: Range { min: 0.6, max: 1.4, steps: 33 },
///     y_frac: Range { min: 0.0, max: 1.0, steps: 26 },
///     refine: false,
///     ..FitSearch::default()
/// };
/// assert_eq!(search.cell_count(), Some(4 * 33 * 26));
/// ```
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

impl FitSearch {
    /// The number of grid cells, `δ` values × `ξ` steps × `y` steps, or `None` if it
    /// overflows `usize`.
    ///
    /// # Example
    /// ```
    /// use nearimpact_solver::FitSearch;
    /// assert_eq!(FitSearch::default().cell_count(), Some(4 * 81 * 101));
    /// ```
    pub fn cell_count(&self) -> Option<usize> {
        self.delta_m
            .len()
            .checked_mul(self.xi.steps)?
            .checked_mul(self.y_frac.steps)
    }

    /// Checks the box and the cell limit without touching the model; returns the cell count.
    fn check_box(&self) -> Result<usize> {
        self.xi.check(&XI_NAMES)?;
        positive(XI_NAMES.min, self.xi.min)?;
        self.y_frac.check(&Y_FRAC_NAMES)?;
        if self.y_frac.min < 0.0 {
            return Err(SolverError::InvalidParameter {
                parameter: Y_FRAC_NAMES.min,
                value: self.y_frac.min,
                reason: "must be 0 or greater: the accessible line starts at y = 0".into(),
            });
        }
        if self.y_frac.max > 1.0 {
            return Err(SolverError::InvalidParameter {
                parameter: Y_FRAC_NAMES.max,
                value: self.y_frac.max,
                reason: "must be at most 1: the accessible line ends at y = y_max".into(),
            });
        }
        if self.delta_m.is_empty() {
            return Err(empty_delta_list());
        }
        let cells = self.cell_count().unwrap_or(usize::MAX);
        if cells > self.max_cells {
            return Err(SolverError::LimitExceeded {
                parameter: Parameter::Search,
                what: "fit grid cells",
                limit: self.max_cells,
                requested: cells,
            });
        }
        Ok(cells)
    }
}

/// The error for a search without any `δ` panel.
fn empty_delta_list() -> SolverError {
    SolverError::InvalidParameter {
        parameter: Parameter::Delta,
        value: 0.0,
        reason: "at least one δ value is needed (the list is empty)".into(),
    }
}

/// One fitted state and how far it is from the measurement.
///
/// # Example
/// ```
/// use nearimpact_solver::{fit, FitSearch, Measured, Model};
/// let best = fit(&Model::paper(), &Measured::MACKENZIE, &FitSearch::default())?.best;
/// // E is the root mean square of the three fractional errors.
/// let (f, m, k) = (best.force_error, best.moment_ratio_error, best.couple_error);
/// assert!((best.error - ((f * f + m * m + k * k) / 3.0).sqrt()).abs() < 1e-12);
/// # Ok::<(), nearimpact_solver::SolverError>(())
/// ```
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
///
/// # Example
/// ```
/// use nearimpact_solver::{fit, FitSearch, Measured, Model};
/// let search = FitSearch { include_grid: true, refine: false, ..FitSearch::default() };
/// let result = fit(&Model::paper(), &Measured::MACKENZIE, &search)?;
/// let panel = &result.grid.unwrap()[0];
/// // The cell at ξ = xi[i], y_frac = y_frac[j]:
/// let (i, j) = (40, 20);
/// let cell = panel.log10_error[i * panel.y_frac.len() + j];
/// assert!(cell.unwrap() >= result.per_delta[0].error.log10() - 1e-12);
/// # Ok::<(), nearimpact_solver::SolverError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ErrorGrid {
    /// The panel's `δ`, m.
    pub delta_m: f64,
    /// The `ξ` values (rows).
    pub xi: Vec<f64>,
    /// The `y / y_max` values (columns).
    pub y_frac: Vec<f64>,
    /// `log10(E)` per cell, row-major (`xi.len()` rows of `y_frac.len()`); `None` where the
    /// cell is excluded (unrealizable under `realizable_only`, or singular). An `E` below
    /// [`MIN_LOGGED_ERROR`] (an exact match, to rounding) is logged as that floor, so every
    /// value is finite.
    pub log10_error: Vec<Option<f64>>,
}

/// The smallest `E` the error surface distinguishes: below it `log10(E)` is reported as
/// `log10(1e-16) = −16`, a level set by double-precision rounding, not by the fit.
pub const MIN_LOGGED_ERROR: f64 = 1e-16;

/// The result of [`fit`].
///
/// # Example
/// ```
/// use nearimpact_solver::{fit, FitSearch, Measured, Model};
/// let r = fit(&Model::paper(), &Measured::MACKENZIE, &FitSearch::default())?;
/// assert!(r.per_delta.iter().all(|panel| r.best.error <= panel.error));
/// assert_eq!(r.cells_evaluated, 4 * 81 * 101);
/// # Ok::<(), nearimpact_solver::SolverError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct FitResult {
    /// The best fit over all panels.
    pub best: Fit,
    /// The best fit of each `δ` panel, in the order given.
    pub per_delta: Vec<Fit>,
    /// The error surfaces, when asked for.
    pub grid: Option<Vec<ErrorGrid>>,
    /// Number of grid cells evaluated: `δ` values × `ξ` steps × `y` steps, refinement excluded.
    pub cells_evaluated: usize,
    /// Number of model evaluations the refinement made, over all panels (0 without `refine`).
    pub refine_evaluations: usize,
}

/// Most Nelder–Mead iterations per panel; each costs one to three model evaluations (a shrink
/// in two dimensions, two more).
const REFINE_MAX_ITERS: u64 = 200;

/// The Nelder–Mead search stops when the spread of the simplex's costs falls below this
/// fraction of the grid's best `E`: far below the fit's meaning, and reached in well under
/// [`REFINE_MAX_ITERS`] on the paper's panels.
const REFINE_RELATIVE_TOLERANCE: f64 = 1e-12;

/// Searches the box for the impact state that best matches `measured`.
///
/// Every `(δ, ξ, y_frac)` cell of the grid is evaluated (cells whose pose is singular, or that
/// are unrealizable under `realizable_only`, are skipped); each panel's best cell is
/// recomputed exactly as [`crate::impact()`] would, then optionally refined. Work is bounded by
/// `search.max_cells` and, for the refinement, a fixed iteration budget per panel.
///
/// # Errors
/// * [`SolverError::InvalidParameter`] for a bad measurement (see [`Measured::validate`]) or
///   box: a non-finite bound, `max < min`, `steps` of 0 (or 1 with `min ≠ max`), `xi.min ≤ 0`,
///   `y_frac` outside `[0, 1]`, an empty `delta_m` list, or a `δ` that
///   [`Geometry::new`] rejects (field `delta_m`);
/// * [`SolverError::LimitExceeded`] (`what = "fit grid cells"`) when the cell count exceeds
///   `max_cells`, checked before any allocation;
/// * [`SolverError::NoFeasibleCell`] when a panel has no admissible cell: all its poses are
///   singular, or none is realizable under `realizable_only`;
/// * [`SolverError::Overflow`] when the inputs are so extreme (a club speed of `1e200` m/s)
///   that a panel's errors or its best state are not finite.
///
/// # Example
/// ```
/// use nearimpact_solver::{fit, FitSearch, Measured, Model, Range};
/// let search = FitSearch {
///     delta_m: vec![0.0508],
///     xi: Range { min: 0.6, max: 1.4, steps: 33 },
///     y_frac: Range { min: 0.0, max: 1.0, steps: 26 },
///     refine: false,
///     include_grid: true,
///     ..FitSearch::default()
/// };
/// let r = fit(&Model::paper(), &Measured::MACKENZIE, &search)?;
/// assert!((r.best.error - 0.039).abs() < 0.0005); // Fig. 15, δ = 2 in: E = 3.9 %
/// assert_eq!(r.grid.unwrap()[0].log10_error.len(), 33 * 26);
/// # Ok::<(), nearimpact_solver::SolverError>(())
/// ```
pub fn fit(model: &Model, measured: &Measured, search: &FitSearch) -> Result<FitResult> {
    let target = measured.target()?;
    let cells = search.check_box()?;
    let geometries = search
        .delta_m
        .iter()
        .map(|&delta_m| Geometry::new(model, delta_m))
        .collect::<Result<Vec<_>>>()?;
    let xi = search.xi.values();
    let y_frac = search.y_frac.values();
    let inv_xi: Vec<f64> = xi.iter().map(|x| 1.0 / x).collect();
    let (nx, ny) = (xi.len(), y_frac.len());
    let v = measured.club_speed_m_s;

    let scan = Scan::new(model, measured, &inv_xi, search.realizable_only);
    // Column `c` (panel-major: δ index c / ny, y index c % ny) into `out`: `None` where the
    // pose is singular, else the column's best cell, if any is admitted.
    let scan_column = |c: usize, out: &mut [f64]| -> Result<ColumnOutcome> {
        let g = &geometries[c / ny];
        match g.pose(y_frac[c % ny] * g.y_max_m()) {
            Ok(pose) => {
                let column = Column::at_unit_speed(model, g, &pose);
                Ok(Some(scan.fill(&column, out)))
            }
            Err(SolverError::Singular { .. }) => {
                out.fill(f64::NAN);
                Ok(None)
            }
            Err(e) => Err(e),
        }
    };
    let n_columns = geometries.len() * ny;
    let (columns, grid) = if search.include_grid {
        // Column-major scratch (NaN = excluded): each task writes one whole column, finds its
        // best on E², then turns it into log10 E while it is in cache.
        let mut logged = vec![f64::NAN; cells];
        let columns: Vec<_> = logged
            .par_chunks_mut(nx)
            .enumerate()
            .map(|(c, out)| {
                let outcome = scan_column(c, out);
                out.iter_mut().for_each(|x| *x = log10_of_square(*x));
                outcome
            })
            .collect();
        let grid = geometries
            .par_iter()
            .enumerate()
            .map(|(d, g)| {
                let block = &logged[d * ny * nx..][..ny * nx];
                error_grid(g.delta_m(), (&xi, &y_frac), block)
            })
            .collect();
        (columns, Some(grid))
    } else {
        // One column-length buffer per worker, reused across its columns.
        let columns = (0..n_columns)
            .into_par_iter()
            .map_init(|| vec![f64::NAN; nx], |buffer, c| scan_column(c, buffer))
            .collect();
        (columns, None)
    };
    // Sequentially, so that the error reported is the first in order, not the first found.
    let columns = columns.into_iter().collect::<Result<Vec<_>>>()?;

    let panel = |g| Panel {
        model,
        geometry: g,
        target,
        club_speed_m_s: v,
        search,
    };
    // In δ order, so that an infeasible panel is reported as the first one, whatever the
    // threads did; this is cheap next to the scan.
    let grid_bests = geometries
        .iter()
        .enumerate()
        .map(|(d, g)| {
            let panel = panel(g);
            let panel_columns = &columns[d * ny..][..ny];
            panel
                .best_cell(panel_columns, (&xi, &y_frac))?
                .ok_or_else(|| panel.infeasible(panel_columns))
        })
        .collect::<Result<Vec<_>>>()?;
    let panel_results: Vec<(Fit, usize)> = if search.refine {
        grid_bests
            .into_par_iter()
            .zip(geometries.par_iter())
            .map(|(grid_best, g)| panel(g).refine(grid_best))
            .collect()
    } else {
        grid_bests.into_iter().map(|f| (f, 0)).collect()
    };

    let refine_evaluations = panel_results.iter().map(|r| r.1).sum();
    let per_delta: Vec<Fit> = panel_results.into_iter().map(|r| r.0).collect();
    // The first panel wins a tie.
    let best = per_delta
        .iter()
        .copied()
        .reduce(|a, b| if b.error < a.error { b } else { a });
    let Some(best) = best else {
        // Unreachable: `check_box` rejected an empty δ list. Answer as it would.
        return Err(empty_delta_list());
    };
    Ok(FitResult {
        best,
        per_delta,
        grid,
        cells_evaluated: cells,
        refine_evaluations,
    })
}

/// The measurement, ready for the error of §6.
#[derive(Debug, Clone, Copy)]
struct Target {
    force_n: f64,
    inv_force_n: f64,
    /// `m0 = M0 / F0`, m.
    ratio_m: f64,
    inv_ratio_m: f64,
    k_alpha_n_m: f64,
    inv_k_alpha_n_m: f64,
}

impl Target {
    /// The three signed fractional errors of §6, `[(F−F0)/F0, (m−m0)/m0, (K−K0)/K0]`, of a
    /// full impact state: the reported fits and the refinement use this. The grid's
    /// [`Scan::cell`] is the same formula at unit speed; a unit test holds the two to 1e-12.
    #[inline(always)]
    fn fractional_errors(&self, force_n: f64, moment_n_m: f64, k_alpha_n_m: f64) -> [f64; 3] {
        [
            (force_n - self.force_n) * self.inv_force_n,
            (moment_n_m / force_n - self.ratio_m) * self.inv_ratio_m,
            (k_alpha_n_m - self.k_alpha_n_m) * self.inv_k_alpha_n_m,
        ]
    }

    /// The fit of one full impact state.
    fn fit_of(&self, state: ImpactState) -> Fit {
        let [f, m, k] =
            self.fractional_errors(state.force_n, state.moment_of_force_n_m, state.k_alpha_n_m);
        Fit {
            state,
            error: mean_square([f, m, k]).sqrt(),
            force_error: f,
            moment_ratio_error: m,
            couple_error: k,
        }
    }
}

/// `E²`, the mean of the squared fractional errors (§6).
#[inline(always)]
fn mean_square([f, m, k]: [f64; 3]) -> f64 {
    (f * f + m * m + k * k) * (1.0 / 3.0)
}

/// `at_zero + slope · u`, with `u = 1/ξ`.
#[derive(Debug, Clone, Copy)]
struct Affine {
    at_zero: f64,
    slope: f64,
}

impl Affine {
    #[inline(always)]
    fn at(self, inv_xi: f64) -> f64 {
        self.at_zero + self.slope * inv_xi
    }
}

/// Everything a `(δ, y)` column needs, as affine functions of `u = 1/ξ`, at unit club speed.
///
/// At a fixed pose the speeds scale as `v` and the accelerations, force, moment and couple as
/// `v²` (§2–4), so one column serves any speed: [`Scan`] applies `v²`. Working at unit speed
/// also keeps `F²` clear of underflow for tiny speeds, where `m = M/F` is still well defined.
#[derive(Debug, Clone, Copy)]
struct Column {
    theta_ddot: Affine,
    phi_ddot: Affine,
    force_x: Affine,
    force_y: Affine,
    moment: Affine,
    k_alpha: Affine,
}

impl Column {
    fn at_unit_speed(model: &Model, geometry: &Geometry, pose: &Pose) -> Column {
        let p = model.params();
        let (r1, r2) = (p.arm_length_m, p.club_length_m);
        // The speeds (eq. 15) do not depend on ξ; take them from the full path.
        let speeds = impact_kinematics(model, geometry, pose, (1.0, 1.0));
        let (td, pd) = (speeds.theta_dot_rad_s, speeds.phi_dot_rad_s);
        let inv_sin = 1.0 / pose.sin_alpha;
        let c1 = r1 * td * td; // R1 θ̇²
        let c2 = r2 * pd * pd; // R2 φ̇²
        let x_ddot_per_u = -1.0 / geometry.hub_to_line_m(); // ẍ = −v²/(ξ x_L), §2, v = 1
                                                            // §2 accelerations with ÿ = 0, split into the ξ-free part and the part times 1/ξ.
        let theta_ddot = Affine {
            at_zero: (-pose.cos_alpha * c1 - c2) * inv_sin / r1,
            slope: -pose.cos_phi * x_ddot_per_u * inv_sin / r1,
        };
        let phi_ddot = Affine {
            at_zero: (c1 + pose.cos_alpha * c2) * inv_sin / r2,
            slope: pose.cos_theta * x_ddot_per_u * inv_sin / r2,
        };
        // Force (eqs. 52–55), Mα (§4) and Kα (§3) are linear in (θ̈, φ̈) at fixed speeds, so
        // the ξ-free part is the full formula at u = 0 and the slope is the same formula with
        // the speeds set to zero and the accelerations' slopes in their place.
        let base = AngularMotion {
            theta_dot_rad_s: td,
            phi_dot_rad_s: pd,
            theta_ddot_rad_s2: theta_ddot.at_zero,
            phi_ddot_rad_s2: phi_ddot.at_zero,
        };
        let per_u = AngularMotion {
            theta_dot_rad_s: 0.0,
            phi_dot_rad_s: 0.0,
            theta_ddot_rad_s2: theta_ddot.slope,
            phi_ddot_rad_s2: phi_ddot.slope,
        };
        let (f0, f1) = (
            club_force(model, pose, &base),
            club_force(model, pose, &per_u),
        );
        let phi = (pose.sin_phi, pose.cos_phi);
        Column {
            theta_ddot,
            phi_ddot,
            force_x: Affine {
                at_zero: f0.x_n,
                slope: f1.x_n,
            },
            force_y: Affine {
                at_zero: f0.y_n,
                slope: f1.y_n,
            },
            moment: Affine {
                at_zero: moment_of_force_n_m(model, phi, &f0),
                slope: moment_of_force_n_m(model, phi, &f1),
            },
            k_alpha: Affine {
                at_zero: couples_for(model, pose, &base).k_alpha_n_m,
                slope: couples_for(model, pose, &per_u).k_alpha_n_m,
            },
        }
    }
}

/// What the scan of one `(δ, y)` column found: `None` when its pose is singular, else its
/// smallest `E²` and that cell's `ξ` index (`None` when no cell is admitted).
type ColumnOutcome = Option<Option<(f64, usize)>>;

/// The per-cell evaluation, shared by all columns.
#[derive(Debug, Clone, Copy)]
struct Scan<'a> {
    inv_xi: &'a [f64],
    /// `v² / F0`: a unit-speed force times this is `F / F0`.
    force_scale: f64,
    /// `1 / m0 = F0 / M0`.
    inv_ratio_m: f64,
    /// `v² / K0`: a unit-speed couple times this is `K / K0`.
    couple_scale: f64,
    realizable_only: bool,
    /// The realizable bounds of [`ImpactState::realizable`] at unit speed, `ε / R1`, `−ε / R2`.
    theta_ddot_max: f64,
    phi_ddot_min: f64,
}

impl<'a> Scan<'a> {
    fn new(model: &Model, measured: &Measured, inv_xi: &'a [f64], realizable_only: bool) -> Self {
        let v2 = measured.club_speed_m_s * measured.club_speed_m_s;
        let p = model.params();
        Scan {
            inv_xi,
            force_scale: v2 / measured.force_n,
            inv_ratio_m: measured.force_n / measured.moment_of_force_n_m,
            couple_scale: v2 / measured.k_alpha_n_m,
            realizable_only,
            theta_ddot_max: REALIZABLE_TOL / p.arm_length_m,
            phi_ddot_min: -REALIZABLE_TOL / p.club_length_m,
        }
    }

    /// `E²` of one cell, or NaN when the cell is excluded or its error is not finite.
    ///
    /// Branch-free, so that the loop over a column vectorises (square roots and divisions
    /// two or four at a time).
    #[inline(always)]
    fn cell(&self, column: &Column, inv_xi: f64) -> f64 {
        let tdd = column.theta_ddot.at(inv_xi);
        let pdd = column.phi_ddot.at(inv_xi);
        let admitted =
            !self.realizable_only | ((tdd <= self.theta_ddot_max) & (pdd >= self.phi_ddot_min));
        let fx = column.force_x.at(inv_xi);
        let fy = column.force_y.at(inv_xi);
        let force = (fx * fx + fy * fy).sqrt();
        // §6, with m / m0 = (M / F) / m0: the speed cancels in the ratio.
        let e2 = mean_square([
            force * self.force_scale - 1.0,
            column.moment.at(inv_xi) / force * self.inv_ratio_m - 1.0,
            column.k_alpha.at(inv_xi) * self.couple_scale - 1.0,
        ]);
        if admitted & e2.is_finite() {
            e2
        } else {
            f64::NAN
        }
    }

    /// Writes every cell's `E²` (NaN when excluded) into `out` and returns the column's
    /// smallest with its `ξ` index, `None` if no cell is admitted.
    fn fill(&self, column: &Column, out: &mut [f64]) -> Option<(f64, usize)> {
        for (slot, &u) in out.iter_mut().zip(self.inv_xi) {
            *slot = self.cell(column, u);
        }
        smallest(out)
    }
}

/// The smallest non-NaN value and its index, the first on a tie.
fn smallest(values: &[f64]) -> Option<(f64, usize)> {
    let mut best = (f64::INFINITY, usize::MAX);
    for (i, &v) in values.iter().enumerate() {
        // NaN compares false and is skipped; the cells' values are finite otherwise.
        if v < best.0 {
            best = (v, i);
        }
    }
    (best.1 != usize::MAX).then_some(best)
}

/// `log10 E` from `E²`, floored at [`MIN_LOGGED_ERROR`]; NaN (an excluded cell) stays NaN.
#[inline]
fn log10_of_square(e2: f64) -> f64 {
    // ½ log10(e) ln E²: `ln` is several times cheaper than `log10` in the C library, and the
    // extra rounding is far below anything a surface shows.
    if e2.is_nan() {
        // `max` would turn NaN into the floor.
        return e2;
    }
    0.5 * std::f64::consts::LOG10_E * e2.max(MIN_LOGGED_ERROR * MIN_LOGGED_ERROR).ln()
}

/// One panel's error surface from its column-major block of `log10 E` (NaN = excluded),
/// transposed to the row-major (ξ × y) layout of [`ErrorGrid`], a row per task.
fn error_grid(delta_m: f64, (xi, y_frac): (&[f64], &[f64]), logged: &[f64]) -> ErrorGrid {
    let (nx, ny) = (xi.len(), y_frac.len());
    let mut log10_error = vec![None; nx * ny];
    log10_error
        .par_chunks_mut(ny)
        .enumerate()
        .for_each(|(i, row)| {
            for (j, cell) in row.iter_mut().enumerate() {
                let x = logged[j * nx + i];
                *cell = (!x.is_nan()).then_some(x);
            }
        });
    ErrorGrid {
        delta_m,
        xi: xi.to_vec(),
        y_frac: y_frac.to_vec(),
        log10_error,
    }
}

/// Every number of an impact state is finite.
fn state_is_finite(s: &ImpactState) -> bool {
    [
        s.club_speed_m_s,
        s.delta_m,
        s.xi,
        s.y_m,
        s.y_frac,
        s.y_max_m,
        s.hub_to_line_m,
        s.radius_of_curvature_m,
        s.theta_rad,
        s.phi_rad,
        s.alpha_rad,
        s.theta_dot_rad_s,
        s.phi_dot_rad_s,
        s.theta_ddot_rad_s2,
        s.phi_ddot_rad_s2,
        s.k_theta_n_m,
        s.k_alpha_n_m,
        s.force_x_n,
        s.force_y_n,
        s.force_n,
        s.moment_of_force_n_m,
        s.club_torque_n_m,
        s.euler_torque_n_m,
        s.centrifugal_torque_n_m,
        s.squaring_torque_n_m,
        s.hands_x_m,
        s.hands_y_m,
        s.head_x_m,
        s.head_y_m,
        s.cm_x_m,
        s.cm_y_m,
    ]
    .iter()
    .all(|x| x.is_finite())
}

/// One `δ` panel of a fit.
struct Panel<'a> {
    model: &'a Model,
    geometry: &'a Geometry,
    target: Target,
    club_speed_m_s: f64,
    search: &'a FitSearch,
}

impl Panel<'_> {
    /// The full impact state at `(ξ, y_frac)`, as [`crate::impact()`] computes it.
    fn state(&self, (xi, y_frac): (f64, f64)) -> Result<ImpactState> {
        let pose = self.geometry.pose(y_frac * self.geometry.y_max_m())?;
        Ok(impact_at(
            self.model,
            self.geometry,
            &pose,
            self.club_speed_m_s,
            xi,
        ))
    }

    /// The fit at a point, if the point is admissible and every number is finite.
    fn admissible_fit(&self, point: (f64, f64)) -> Option<Fit> {
        let state = self.state(point).ok()?;
        if self.search.realizable_only && !state.realizable {
            return None;
        }
        let fit = self.target.fit_of(state);
        (fit.error.is_finite() && state_is_finite(&state)).then_some(fit)
    }

    /// The panel's best grid cell, recomputed along the full path.
    fn best_cell(
        &self,
        columns: &[ColumnOutcome],
        (xi, y_frac): (&[f64], &[f64]),
    ) -> Result<Option<Fit>> {
        let best = columns
            .iter()
            .enumerate()
            .filter_map(|(j, b)| b.flatten().map(|(e2, i)| (e2, i, j)))
            // Ties go to the first cell in row-major (ξ, y) order, whatever the threads did.
            .min_by(|a, b| a.0.total_cmp(&b.0).then((a.1, a.2).cmp(&(b.1, b.2))));
        let Some((_, i, j)) = best else {
            return Ok(None);
        };
        match self.admissible_fit((xi[i], y_frac[j])) {
            Some(fit) => Ok(Some(fit)),
            None => Err(SolverError::Overflow {
                reason: format!(
                    "the best fit cell (delta_m = {}, xi = {}, y_frac = {}) overflows for \
                     club_speed_m_s = {}: use physical values",
                    self.geometry.delta_m(),
                    xi[i],
                    y_frac[j],
                    self.club_speed_m_s
                ),
            }),
        }
    }

    /// Why no cell of the panel was admissible.
    fn infeasible(&self, columns: &[ColumnOutcome]) -> SolverError {
        let delta_m = self.geometry.delta_m();
        if columns.iter().all(Option::is_none) {
            SolverError::NoFeasibleCell {
                delta_m,
                reason: "every pose in the box is singular (sin α ≈ 0)".into(),
            }
        } else if self.search.realizable_only {
            SolverError::NoFeasibleCell {
                delta_m,
                reason: "no cell in the box is realizable (θ̈ ≤ 0 and φ̈ ≥ 0) with a finite error"
                    .into(),
            }
        } else {
            SolverError::Overflow {
                reason: format!(
                    "no fit cell for delta_m = {delta_m} gives a finite error at \
                     club_speed_m_s = {}: use physical values",
                    self.club_speed_m_s
                ),
            }
        }
    }

    /// Polishes the grid's best cell; returns the better fit and the evaluations spent.
    fn refine(&self, grid_best: Fit) -> (Fit, usize) {
        let (xr, yr) = (self.search.xi, self.search.y_frac);
        let start = (grid_best.state.xi, grid_best.state.y_frac);
        let free = [xr.max > xr.min, yr.max > yr.min];
        if !free[0] && !free[1] {
            return (grid_best, 0);
        }
        let problem = Polish {
            panel: self,
            start,
            free,
            // Costlier than any admissible point the search could accept.
            penalty: 2.0 * grid_best.error + 1.0,
        };
        let origin = problem.to_params(start);
        let mut simplex = vec![origin.clone()];
        let mut k = 0;
        for (dim, range) in [xr, yr].iter().enumerate() {
            if !free[dim] {
                continue;
            }
            // One grid step, pointing into the box.
            let h = range.step();
            let mut vertex = origin.clone();
            vertex[k] += if vertex[k] + h <= range.max { h } else { -h };
            simplex.push(vertex);
            k += 1;
        }
        let tolerance = (REFINE_RELATIVE_TOLERANCE * grid_best.error).max(f64::MIN_POSITIVE);
        let Ok(solver) = NelderMead::new(simplex).with_sd_tolerance(tolerance) else {
            return (grid_best, 0);
        };
        let run = Executor::new(problem.clone(), solver)
            .configure(|s| s.max_iters(REFINE_MAX_ITERS))
            .ctrlc(false)
            .run();
        let Ok(run) = run else {
            return (grid_best, 0);
        };
        let evaluations = run
            .problem
            .counts
            .get("cost_count")
            .map_or(0, |&n| usize::try_from(n).unwrap_or(usize::MAX));
        let refined = run
            .state()
            .get_best_param()
            .and_then(|p| self.admissible_fit(problem.point(p).0));
        match refined {
            Some(fit) if fit.error < grid_best.error => (fit, evaluations),
            _ => (grid_best, evaluations),
        }
    }
}

/// The refinement's cost function over the free coordinates of `(ξ, y_frac)`.
#[derive(Clone)]
struct Polish<'a> {
    panel: &'a Panel<'a>,
    start: (f64, f64),
    free: [bool; 2],
    penalty: f64,
}

impl Polish<'_> {
    fn to_params(&self, (xi, y_frac): (f64, f64)) -> Vec<f64> {
        let mut p = Vec::with_capacity(2);
        if self.free[0] {
            p.push(xi);
        }
        if self.free[1] {
            p.push(y_frac);
        }
        p
    }

    /// The nearest point of the box to `params`, and how far outside the box `params` is in
    /// units of the box's widths.
    fn point(&self, params: &[f64]) -> ((f64, f64), f64) {
        let s = self.panel.search;
        let mut coords = [self.start.0, self.start.1];
        let mut outside = 0.0;
        let mut k = 0;
        for (dim, range) in [s.xi, s.y_frac].iter().enumerate() {
            if !self.free[dim] {
                continue;
            }
            let wanted = params.get(k).copied().unwrap_or(f64::NAN);
            k += 1;
            // The start is inside the box; a non-finite coordinate falls back to it.
            let inside = if wanted.is_finite() {
                wanted.max(range.min).min(range.max)
            } else {
                coords[dim]
            };
            outside += if wanted.is_finite() {
                (wanted - inside).abs() / (range.max - range.min)
            } else {
                1.0
            };
            coords[dim] = inside;
        }
        ((coords[0], coords[1]), outside)
    }
}

impl CostFunction for Polish<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, params: &Vec<f64>) -> std::result::Result<f64, argmin::core::Error> {
        let (point, outside) = self.point(params);
        let panel = self.panel;
        let inside = match panel.state(point) {
            Ok(state) if state_is_finite(&state) => {
                let fit = panel.target.fit_of(state);
                if !fit.error.is_finite() {
                    self.penalty
                } else if panel.search.realizable_only && !state.realizable {
                    // Push back towards the realizable region: how far each acceleration is
                    // on the wrong side, in units of v²/R.
                    let p = panel.model.params();
                    let v2 = panel.club_speed_m_s * panel.club_speed_m_s;
                    let violation = (state.theta_ddot_rad_s2 * p.arm_length_m / v2).max(0.0)
                        + (-state.phi_ddot_rad_s2 * p.club_length_m / v2).max(0.0);
                    self.penalty + violation.min(1.0)
                } else {
                    fit.error
                }
            }
            _ => self.penalty,
        };
        Ok(inside + self.penalty * outside)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::impact::{impact, LinePosition, Swing, SwingParams};

    /// Tolerance of the fast per-cell error against the full path: a dozen roundings apart.
    const FAST_PATH_RELATIVE: f64 = 1e-12;

    /// The fit of one swing through the public [`impact`] path.
    fn full_path_fit(
        model: &Model,
        measured: &Measured,
        (delta_m, xi, y_frac): (f64, f64, f64),
    ) -> Fit {
        let swing = Swing::new(SwingParams {
            club_speed_m_s: measured.club_speed_m_s,
            delta_m,
            xi,
            position: LinePosition::Fraction(y_frac),
        })
        .unwrap();
        let state = impact(model, &swing).unwrap();
        measured.target().unwrap().fit_of(state)
    }

    #[test]
    fn the_fast_cell_error_equals_the_full_path_error() {
        // The paper's model with MacKenzie's golfer, and a longer, heavier club with the
        // face-squaring inertia at a slower speed, so no coefficient hides behind a default.
        let other_model = Model::new(crate::ModelParams {
            club_length_m: 1.15,
            club_mass_kg: 0.45,
            squaring_inertia_kg_m2: 0.1,
            ..crate::ModelParams::default()
        })
        .unwrap();
        let other_golfer = Measured {
            force_n: 250.0,
            moment_of_force_n_m: -20.0,
            k_alpha_n_m: -30.0,
            club_speed_m_s: 30.0,
        };
        let xi = Range {
            min: 0.3,
            max: 3.0,
            steps: 28,
        }
        .values();
        let inv_xi: Vec<f64> = xi.iter().map(|x| 1.0 / x).collect();
        let y_fracs = Range {
            min: 0.0,
            max: 1.0,
            steps: 21,
        }
        .values();
        let mut checked = 0;
        let mut realizable = 0;
        for (model, measured) in [
            (Model::paper(), Measured::MACKENZIE),
            (other_model, other_golfer),
        ] {
            let scan = Scan::new(&model, &measured, &inv_xi, false);
            let realizable_scan = Scan {
                realizable_only: true,
                ..scan
            };
            for delta_in in [1.0, 2.0, 3.09, 4.0, 5.0, 8.0] {
                let delta_m = delta_in * 0.0254;
                let g = Geometry::new(&model, delta_m).unwrap();
                for &y_frac in &y_fracs {
                    let pose = g.pose(y_frac * g.y_max_m()).unwrap();
                    let column = Column::at_unit_speed(&model, &g, &pose);
                    for (&xi, &u) in xi.iter().zip(&inv_xi) {
                        let fast = scan.cell(&column, u).sqrt();
                        let full = full_path_fit(&model, &measured, (delta_m, xi, y_frac));
                        approx::assert_relative_eq!(
                            fast,
                            full.error,
                            max_relative = FAST_PATH_RELATIVE
                        );
                        // The realizable test, too, must agree with the impact state's flag.
                        let admitted = !realizable_scan.cell(&column, u).is_nan();
                        assert_eq!(
                            admitted, full.state.realizable,
                            "δ {delta_in} in, ξ {xi}, y {y_frac}"
                        );
                        checked += 1;
                        realizable += usize::from(admitted);
                    }
                }
            }
        }
        assert_eq!(checked, 2 * 6 * 21 * 28);
        // Both kinds of cell occur, so the flag comparison was not vacuous.
        assert!(realizable > 0 && realizable < checked);
    }

    #[test]
    fn the_logged_surface_keeps_exclusions_and_floors_exact_matches() {
        assert!(log10_of_square(f64::NAN).is_nan());
        approx::assert_relative_eq!(log10_of_square(1e-4), -2.0, max_relative = 1e-15);
        // E = 0 (a measurement the model reproduces exactly) is logged at the floor, finite.
        approx::assert_relative_eq!(log10_of_square(0.0), -16.0, max_relative = 1e-15);
    }

    #[test]
    fn the_affine_coefficients_reproduce_the_accelerations_and_couple() {
        // Three ξ values against the full path: the coefficients, scaled by v², must give the
        // same accelerations, couple and moment at every curvature.
        let model = Model::paper();
        let v = Measured::MACKENZIE.club_speed_m_s;
        let g = Geometry::new(&model, 0.0762).unwrap();
        let pose = g.pose(0.3 * g.y_max_m()).unwrap();
        let column = Column::at_unit_speed(&model, &g, &pose);
        let v2 = v * v;
        for xi in [0.5, 1.0, 2.5] {
            let full = full_path_fit(&model, &Measured::MACKENZIE, (0.0762, xi, 0.3)).state;
            let u = 1.0 / xi;
            for (coefficients, full_path) in [
                (column.theta_ddot, full.theta_ddot_rad_s2),
                (column.phi_ddot, full.phi_ddot_rad_s2),
                (column.k_alpha, full.k_alpha_n_m),
                (column.moment, full.moment_of_force_n_m),
            ] {
                approx::assert_relative_eq!(
                    v2 * coefficients.at(u),
                    full_path,
                    max_relative = FAST_PATH_RELATIVE
                );
            }
        }
    }
}
