//! The fit of model.md §6: the paper's Fig. 15 panels, what refinement and finer grids must
//! achieve, the restrictions and limits, and that no input panics or returns a non-finite
//! number without a typed error.

use approx::assert_relative_eq;
use nearimpact_solver::Parameter;
use nearimpact_solver::{
    fit, impact, FitResult, FitSearch, ImpactState, LinePosition, Measured, Model, ModelParams,
    Range, SolverError, Swing, SwingParams,
};
use proptest::prelude::*;

const INCH_M: f64 = 0.0254;

/// The paper's Fig. 15 best cells (model.md §6 table): δ (in), E, F (N), M (N m), K (N m).
const FIG_15: [(f64, f64, f64, f64, f64); 4] = [
    (2.0, 0.039, 435.9, 50.8, -60.2),
    (3.0, 0.054, 424.3, 54.4, -61.5),
    (4.0, 0.050, 440.4, 49.7, -60.3),
    (5.0, 0.034, 432.4, 53.8, -60.4),
];

/// `E` is printed to 0.1 %: half of that is the rounding of the printed value.
const PRINTED_E_ROUNDING: f64 = 0.0005;

/// How close the paper's coarse grid can be reproduced in `F`, `M`, `K`: an independent numpy
/// calculation on the ξ-step-0.025 grid lands within 1 % of every printed value (the paper's
/// exact `y` sampling is not recoverable).
const PRINTED_FMK_RELATIVE: f64 = 0.01;

/// Agreement expected between two computations of the same formula in double precision.
const ROUNDING: f64 = 1e-12;

/// Most model evaluations Nelder–Mead can make per panel: 3 for the starting simplex, then at
/// most 4 per iteration (a reflection, a contraction and a two-point shrink), 200 iterations.
const MAX_REFINE_EVALUATIONS_PER_PANEL: usize = 3 + 4 * 200;

/// The `steps` values from `min` to `max`.
fn range(min: f64, max: f64, steps: usize) -> Range {
    Range { min, max, steps }
}

/// The paper's box (δ = 2, 3, 4, 5 in; ξ 0.6–1.4; y over the whole accessible line) sampled
/// with the given steps.
fn paper_box(xi_steps: usize, y_steps: usize, refine: bool) -> FitSearch {
    FitSearch {
        xi: range(0.6, 1.4, xi_steps),
        y_frac: range(0.0, 1.0, y_steps),
        refine,
        ..FitSearch::default()
    }
}

fn mackenzie(search: &FitSearch) -> FitResult {
    fit(&Model::paper(), &Measured::MACKENZIE, search).unwrap()
}

/// The three fractional errors and `E` of model.md §6, written out here from the state's
/// force, moment and couple, independently of the crate's own arithmetic.
fn errors_of(state: &ImpactState, m: &Measured) -> ([f64; 3], f64) {
    let f = (state.force_n - m.force_n) / m.force_n;
    let ratio = state.moment_of_force_n_m / state.force_n;
    let ratio0 = m.moment_of_force_n_m / m.force_n;
    let r = (ratio - ratio0) / ratio0;
    let k = (state.k_alpha_n_m - m.k_alpha_n_m) / m.k_alpha_n_m;
    ([f, r, k], ((f * f + r * r + k * k) / 3.0).sqrt())
}

/// The impact state the public `impact` gives for the swing a fit reports.
fn impact_of(model: &Model, state: &ImpactState) -> ImpactState {
    let swing = Swing::new(SwingParams {
        club_speed_m_s: state.club_speed_m_s,
        delta_m: state.delta_m,
        xi: state.xi,
        position: LinePosition::Metres(state.y_m),
    })
    .unwrap();
    impact(model, &swing).unwrap()
}

/// The impact state the public `impact` gives for a cell `(δ, ξ, y_frac)` of a surface, at
/// MacKenzie's club speed.
fn mackenzie_cell(model: &Model, (delta_m, xi, y_frac): (f64, f64, f64)) -> ImpactState {
    let swing = Swing::new(SwingParams {
        club_speed_m_s: Measured::MACKENZIE.club_speed_m_s,
        delta_m,
        xi,
        position: LinePosition::Fraction(y_frac),
    })
    .unwrap();
    impact(model, &swing).unwrap()
}

#[test]
fn the_papers_grid_reproduces_every_fig_15_panel() {
    let r = mackenzie(&paper_box(33, 26, false));
    assert_eq!(r.per_delta.len(), FIG_15.len());
    for (fit, &(delta_in, e, f, m, k)) in r.per_delta.iter().zip(&FIG_15) {
        let s = &fit.state;
        assert_relative_eq!(s.delta_m, delta_in * INCH_M);
        assert!(
            (fit.error - e).abs() <= PRINTED_E_ROUNDING,
            "δ = {delta_in} in: E = {} against the printed {e}",
            fit.error
        );
        assert_relative_eq!(s.force_n, f, max_relative = PRINTED_FMK_RELATIVE);
        assert_relative_eq!(
            s.moment_of_force_n_m,
            m,
            max_relative = PRINTED_FMK_RELATIVE
        );
        assert_relative_eq!(s.k_alpha_n_m, k, max_relative = PRINTED_FMK_RELATIVE);
    }
}

#[test]
fn the_refined_fit_beats_every_printed_panel() {
    // The default search refines; it must beat the printed E even allowing for its rounding.
    let r = mackenzie(&FitSearch::default());
    for (fit, &(delta_in, e, ..)) in r.per_delta.iter().zip(&FIG_15) {
        assert!(
            fit.error < e - PRINTED_E_ROUNDING,
            "δ = {delta_in} in: refined E = {} against the printed {e}",
            fit.error
        );
    }
}

#[test]
fn the_default_grid_alone_matches_or_beats_every_printed_panel() {
    let r = mackenzie(&FitSearch {
        refine: false,
        ..FitSearch::default()
    });
    for (fit, &(delta_in, e, ..)) in r.per_delta.iter().zip(&FIG_15) {
        assert!(
            fit.error <= e + PRINTED_E_ROUNDING,
            "δ = {delta_in} in: E = {} against the printed {e}",
            fit.error
        );
    }
}

#[test]
fn a_finer_grid_is_never_worse_than_a_coarser_one_it_contains() {
    // 0.6–1.4 in 161 steps (0.005) contains the 81-step (0.01) and 33-step (0.025) values, and
    // 301 y steps (1/300) contain 101 (1/100) and 26 (1/25): a nested grid can only do better.
    let coarse = mackenzie(&paper_box(33, 26, false));
    let default = mackenzie(&paper_box(81, 101, false));
    let fine = mackenzie(&paper_box(161, 301, false));
    for d in 0..4 {
        assert!(default.per_delta[d].error <= coarse.per_delta[d].error);
        assert!(fine.per_delta[d].error <= default.per_delta[d].error);
    }
    assert_eq!(fine.cells_evaluated, 4 * 161 * 301);
}

#[test]
fn refinement_never_makes_a_panel_worse_and_stays_in_the_box() {
    let boxes = [
        paper_box(33, 26, false),
        paper_box(81, 101, false),
        FitSearch {
            xi: range(1.0, 1.4, 5),
            y_frac: range(0.5, 1.0, 5),
            refine: false,
            ..FitSearch::default()
        },
        FitSearch {
            realizable_only: true,
            ..paper_box(17, 11, false)
        },
    ];
    for grid in boxes {
        let refined_search = FitSearch {
            refine: true,
            ..grid.clone()
        };
        let plain = mackenzie(&grid);
        let refined = mackenzie(&refined_search);
        assert_eq!(plain.refine_evaluations, 0);
        assert!(refined.refine_evaluations > 0);
        assert!(refined.refine_evaluations <= 4 * MAX_REFINE_EVALUATIONS_PER_PANEL);
        for (p, r) in plain.per_delta.iter().zip(&refined.per_delta) {
            assert!(r.error <= p.error, "{grid:?}: {} > {}", r.error, p.error);
            let s = &r.state;
            assert!((grid.xi.min..=grid.xi.max).contains(&s.xi), "ξ = {}", s.xi);
            let y = grid.y_frac;
            assert!(s.y_frac >= y.min - ROUNDING && s.y_frac <= y.max + ROUNDING);
            if grid.realizable_only {
                assert!(s.realizable);
            }
        }
    }
}

#[test]
fn every_fit_is_exactly_the_impact_state_of_its_swing() {
    let model = Model::paper();
    for search in [paper_box(33, 26, false), FitSearch::default()] {
        let r = mackenzie(&search);
        for fit in &r.per_delta {
            assert_eq!(fit.state, impact_of(&model, &fit.state));
            let ([f, m, k], e) = errors_of(&fit.state, &Measured::MACKENZIE);
            assert_relative_eq!(fit.error, e, max_relative = ROUNDING);
            assert_relative_eq!(fit.force_error, f, max_relative = ROUNDING);
            assert_relative_eq!(fit.moment_ratio_error, m, max_relative = ROUNDING);
            assert_relative_eq!(fit.couple_error, k, max_relative = ROUNDING);
            assert_eq!(fit.state.club_speed_m_s, Measured::MACKENZIE.club_speed_m_s);
        }
        // The best fit is the best panel.
        let least = r
            .per_delta
            .iter()
            .map(|f| f.error)
            .fold(f64::INFINITY, f64::min);
        assert_eq!(r.best.error, least);
        assert!(r.per_delta.contains(&r.best));
    }
}

#[test]
fn the_error_surface_is_log10_e_of_every_cell_and_marks_the_best() {
    let model = Model::paper();
    let search = FitSearch {
        delta_m: vec![2.5 * INCH_M, 4.5 * INCH_M],
        xi: range(0.7, 1.3, 9),
        y_frac: range(0.0, 1.0, 7),
        refine: false,
        include_grid: true,
        ..FitSearch::default()
    };
    let r = mackenzie(&search);
    let grid = r.grid.as_ref().unwrap();
    assert_eq!(grid.len(), 2);
    for (panel, (surface, best)) in grid.iter().zip(&r.per_delta).enumerate() {
        assert_eq!(surface.delta_m, search.delta_m[panel]);
        assert_eq!(surface.xi, search.xi.values());
        assert_eq!(surface.y_frac, search.y_frac.values());
        assert_eq!(surface.log10_error.len(), 9 * 7);
        let mut least = f64::INFINITY;
        for (i, &xi) in surface.xi.iter().enumerate() {
            for (j, &y_frac) in surface.y_frac.iter().enumerate() {
                let state = mackenzie_cell(&model, (surface.delta_m, xi, y_frac));
                let (_, e) = errors_of(&state, &Measured::MACKENZIE);
                let logged = surface.log10_error[i * surface.y_frac.len() + j].unwrap();
                assert!((logged - e.log10()).abs() < ROUNDING, "cell ({i}, {j})");
                least = least.min(logged);
            }
        }
        assert!((least - best.error.log10()).abs() < ROUNDING);
    }
    // Without asking, no surface.
    let plain = mackenzie(&FitSearch {
        include_grid: false,
        ..search
    });
    assert!(plain.grid.is_none());
    assert_eq!(plain.per_delta, r.per_delta);
}

#[test]
fn realizable_only_keeps_only_realizable_states() {
    let model = Model::paper();
    let free = mackenzie(&paper_box(41, 26, false));
    for refine in [false, true] {
        let search = FitSearch {
            realizable_only: true,
            include_grid: true,
            ..paper_box(41, 26, refine)
        };
        let r = mackenzie(&search);
        for (fit, unrestricted) in r.per_delta.iter().zip(&free.per_delta) {
            assert!(fit.state.realizable);
            // The paper's best cells are not realizable, so the restriction costs accuracy.
            assert!(!unrestricted.state.realizable);
            assert!(fit.error > unrestricted.error);
        }
        // A cell is on the surface exactly when impact() calls its state realizable.
        let mut shown = 0;
        for surface in r.grid.as_ref().unwrap() {
            for (i, &xi) in surface.xi.iter().enumerate() {
                for (j, &y_frac) in surface.y_frac.iter().enumerate() {
                    let realizable =
                        mackenzie_cell(&model, (surface.delta_m, xi, y_frac)).realizable;
                    let cell = surface.log10_error[i * surface.y_frac.len() + j];
                    assert_eq!(cell.is_some(), realizable, "ξ = {xi}, y_frac = {y_frac}");
                    shown += usize::from(realizable);
                }
            }
        }
        assert!(shown > 0 && shown < r.cells_evaluated);
    }
}

#[test]
fn a_box_without_a_realizable_cell_has_no_feasible_cell() {
    // Tight paths (ξ ≤ 0.4) need the arms to speed up, θ̈ > 0, everywhere on the line.
    let search = FitSearch {
        xi: range(0.3, 0.4, 11),
        realizable_only: true,
        ..FitSearch::default()
    };
    let err = fit(&Model::paper(), &Measured::MACKENZIE, &search).unwrap_err();
    assert!(matches!(err, SolverError::NoFeasibleCell { delta_m, .. } if delta_m == 2.0 * INCH_M));
    // Without the restriction the same box fits.
    let free = FitSearch {
        realizable_only: false,
        ..search
    };
    assert!(fit(&Model::paper(), &Measured::MACKENZIE, &free).is_ok());
}

#[test]
fn a_panel_of_singular_poses_has_no_feasible_cell() {
    // A line 1e-14 m inside full extension: the arms are aligned to sin α ~ 1e-7 everywhere.
    let search = FitSearch {
        delta_m: vec![2.0 * INCH_M, 1e-14],
        ..FitSearch::default()
    };
    let err = fit(&Model::paper(), &Measured::MACKENZIE, &search).unwrap_err();
    assert!(matches!(err, SolverError::NoFeasibleCell { delta_m, .. } if delta_m == 1e-14));
}

#[test]
fn absurd_speeds_are_typed_errors_not_infinities() {
    for club_speed_m_s in [1e200, 1e-300] {
        let measured = Measured {
            club_speed_m_s,
            ..Measured::MACKENZIE
        };
        let r = fit(&Model::paper(), &measured, &FitSearch::default());
        assert!(
            matches!(r, Err(SolverError::Overflow { .. })),
            "{club_speed_m_s}: {r:?}"
        );
    }
}

#[test]
fn a_grid_over_the_limit_is_rejected_before_any_work() {
    let over = FitSearch {
        max_cells: 1000,
        ..FitSearch::default()
    };
    assert_eq!(
        fit(&Model::paper(), &Measured::MACKENZIE, &over).unwrap_err(),
        SolverError::LimitExceeded {
            parameter: Parameter::Search,
            what: "fit grid cells",
            limit: 1000,
            requested: 4 * 81 * 101,
        }
    );
    // At the limit exactly, the fit runs.
    let at = FitSearch {
        max_cells: 4 * 81 * 101,
        ..FitSearch::default()
    };
    assert!(fit(&Model::paper(), &Measured::MACKENZIE, &at).is_ok());
    // Grids far too large to allocate: the answer comes back at once, with no allocation.
    let huge = FitSearch {
        xi: range(0.6, 1.4, usize::MAX / 8),
        ..FitSearch::default()
    };
    assert!(matches!(
        fit(&Model::paper(), &Measured::MACKENZIE, &huge),
        Err(SolverError::LimitExceeded {
            limit: 4_000_000,
            ..
        })
    ));
    let overflowing = FitSearch {
        xi: range(0.6, 1.4, usize::MAX),
        y_frac: range(0.0, 1.0, usize::MAX),
        ..FitSearch::default()
    };
    assert!(matches!(
        fit(&Model::paper(), &Measured::MACKENZIE, &overflowing),
        Err(SolverError::LimitExceeded {
            requested: usize::MAX,
            ..
        })
    ));
}

#[test]
fn invalid_inputs_name_their_field() {
    let m = Measured::MACKENZIE;
    let measurements = [
        (Measured { force_n: 0.0, ..m }, "force_n"),
        (
            Measured {
                force_n: -456.0,
                ..m
            },
            "force_n",
        ),
        (
            Measured {
                force_n: f64::NAN,
                ..m
            },
            "force_n",
        ),
        (
            Measured {
                force_n: 1e-320,
                ..m
            },
            "force_n",
        ),
        (
            Measured {
                moment_of_force_n_m: 0.0,
                ..m
            },
            "moment_of_force_n_m",
        ),
        (
            Measured {
                moment_of_force_n_m: f64::INFINITY,
                ..m
            },
            "moment_of_force_n_m",
        ),
        // m0 = M0 / F0 underflows to 0.
        (
            Measured {
                force_n: 1e300,
                moment_of_force_n_m: 1e-300,
                ..m
            },
            "moment_of_force_n_m",
        ),
        // m0 = M0 / F0 overflows.
        (
            Measured {
                force_n: 1e-300,
                moment_of_force_n_m: 1e300,
                ..m
            },
            "moment_of_force_n_m",
        ),
        (
            Measured {
                k_alpha_n_m: 0.0,
                ..m
            },
            "k_alpha_n_m",
        ),
        (
            Measured {
                k_alpha_n_m: f64::NEG_INFINITY,
                ..m
            },
            "k_alpha_n_m",
        ),
        (
            Measured {
                k_alpha_n_m: -1e-320,
                ..m
            },
            "k_alpha_n_m",
        ),
        (
            Measured {
                club_speed_m_s: 0.0,
                ..m
            },
            "club_speed_m_s",
        ),
        (
            Measured {
                club_speed_m_s: -52.0,
                ..m
            },
            "club_speed_m_s",
        ),
        (
            Measured {
                club_speed_m_s: f64::NAN,
                ..m
            },
            "club_speed_m_s",
        ),
    ];
    for (measured, field) in measurements {
        let err = fit(&Model::paper(), &measured, &FitSearch::default()).unwrap_err();
        assert!(err.parameter().name() == field, "{measured:?}: {err:?}");
        assert_eq!(measured.validate().unwrap_err().parameter().name(), field);
    }

    let d = FitSearch::default;
    let searches = [
        (
            FitSearch {
                xi: range(f64::NAN, 1.4, 81),
                ..d()
            },
            "xi_min",
        ),
        (
            FitSearch {
                xi: range(0.0, 1.4, 81),
                ..d()
            },
            "xi_min",
        ),
        (
            FitSearch {
                xi: range(-0.5, 1.4, 81),
                ..d()
            },
            "xi_min",
        ),
        (
            FitSearch {
                xi: range(0.6, f64::INFINITY, 81),
                ..d()
            },
            "xi_max",
        ),
        (
            FitSearch {
                xi: range(1.4, 0.6, 81),
                ..d()
            },
            "xi_max",
        ),
        (
            FitSearch {
                xi: range(0.6, 1.4, 0),
                ..d()
            },
            "xi_steps",
        ),
        (
            FitSearch {
                xi: range(0.6, 1.4, 1),
                ..d()
            },
            "xi_steps",
        ),
        (
            FitSearch {
                y_frac: range(-0.1, 1.0, 101),
                ..d()
            },
            "y_frac_min",
        ),
        (
            FitSearch {
                y_frac: range(0.0, 1.1, 101),
                ..d()
            },
            "y_frac_max",
        ),
        (
            FitSearch {
                y_frac: range(0.0, f64::NAN, 101),
                ..d()
            },
            "y_frac_max",
        ),
        (
            FitSearch {
                y_frac: range(0.8, 0.2, 101),
                ..d()
            },
            "y_frac_max",
        ),
        (
            FitSearch {
                y_frac: range(0.0, 1.0, 0),
                ..d()
            },
            "y_frac_steps",
        ),
        (
            FitSearch {
                delta_m: vec![],
                ..d()
            },
            "delta_m",
        ),
        (
            FitSearch {
                delta_m: vec![0.05, 0.0],
                ..d()
            },
            "delta_m",
        ),
        (
            FitSearch {
                delta_m: vec![0.05, -0.01],
                ..d()
            },
            "delta_m",
        ),
        (
            FitSearch {
                delta_m: vec![f64::NAN],
                ..d()
            },
            "delta_m",
        ),
        // δ ≥ 2 R1: no accessible line.
        (
            FitSearch {
                delta_m: vec![0.05, 2.0],
                ..d()
            },
            "delta_m",
        ),
    ];
    for (search, field) in searches {
        let err = fit(&Model::paper(), &Measured::MACKENZIE, &search).unwrap_err();
        assert!(err.parameter().name() == field, "{search:?}: {err:?}");
    }
}

#[test]
fn a_fixed_coordinate_stays_fixed_under_refinement() {
    let fixed_xi = FitSearch {
        xi: range(1.0, 1.0, 1),
        ..FitSearch::default()
    };
    let r = mackenzie(&fixed_xi);
    assert!(r.refine_evaluations > 0);
    assert!(r.per_delta.iter().all(|f| f.state.xi == 1.0));

    let fixed_y = FitSearch {
        y_frac: range(0.25, 0.25, 1),
        ..FitSearch::default()
    };
    let r = mackenzie(&fixed_y);
    assert!(r.refine_evaluations > 0);
    for f in &r.per_delta {
        assert_relative_eq!(f.state.y_frac, 0.25, max_relative = ROUNDING);
    }

    // A single cell leaves nothing to refine.
    let single = FitSearch {
        xi: fixed_xi.xi,
        ..fixed_y.clone()
    };
    let refined = mackenzie(&single);
    let plain = mackenzie(&FitSearch {
        refine: false,
        ..single
    });
    assert_eq!(refined.refine_evaluations, 0);
    assert_eq!(refined.per_delta, plain.per_delta);
    assert_eq!(refined.cells_evaluated, 4);
}

#[test]
fn the_fit_does_not_depend_on_thread_scheduling() {
    let search = FitSearch {
        include_grid: true,
        ..FitSearch::default()
    };
    assert_eq!(mackenzie(&search), mackenzie(&search));
}

#[test]
fn range_values_hit_both_ends_and_nest() {
    let coarse = range(0.6, 1.4, 33).values();
    let fine = range(0.6, 1.4, 161).values();
    assert_eq!((coarse[0], coarse[32]), (0.6, 1.4));
    for (k, &c) in coarse.iter().enumerate() {
        assert_eq!(c, fine[5 * k]);
        assert!((c - (0.6 + 0.025 * k as f64)).abs() < ROUNDING);
    }
    assert!(fine.windows(2).all(|w| w[0] < w[1]));
}

/// Any finite or special number, weighted towards the interesting ones.
fn any_number() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -2000.0f64..2000.0,
        1 => Just(0.0),
        1 => Just(-0.0),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(1e-310),
        1 => Just(1e300),
        1 => Just(-1e300),
    ]
}

fn any_range() -> impl Strategy<Value = Range> {
    (
        prop_oneof![3 => -0.5f64..3.0, 1 => any_number()],
        prop_oneof![3 => -0.5f64..3.0, 1 => any_number()],
        0usize..9,
    )
        .prop_map(|(min, max, steps)| Range { min, max, steps })
}

fn valid_range(lo: f64, hi: f64) -> impl Strategy<Value = Range> {
    (lo..=hi, lo..=hi, 1usize..9).prop_map(|(a, b, steps)| {
        let (min, max) = if steps == 1 {
            (a, a)
        } else {
            (a.min(b), a.max(b))
        };
        Range { min, max, steps }
    })
}

/// Every number a fit returns is finite: checked through the `Debug` text, which spells out
/// every field of every state, fit and surface (no field name contains "NaN" or "inf").
fn all_finite(r: &FitResult) -> bool {
    let text = format!("{r:?}");
    !text.contains("NaN") && !text.contains("inf")
}

/// Properties every successful fit has.
fn check_result(
    model: &Model,
    measured: &Measured,
    search: &FitSearch,
    r: &FitResult,
) -> std::result::Result<(), TestCaseError> {
    prop_assert!(all_finite(r), "{r:?}");
    prop_assert_eq!(r.per_delta.len(), search.delta_m.len());
    prop_assert_eq!(Some(r.cells_evaluated), search.cell_count());
    prop_assert!(r.per_delta.contains(&r.best));
    for fit in &r.per_delta {
        prop_assert!(r.best.error <= fit.error);
        prop_assert!(!search.realizable_only || fit.state.realizable);
        let (_, e) = errors_of(&fit.state, measured);
        prop_assert!((fit.error - e).abs() <= 1e-9 * e.max(1.0));
        prop_assert_eq!(fit.state, impact_of(model, &fit.state));
    }
    match (&r.grid, search.include_grid) {
        (Some(grid), true) => {
            prop_assert_eq!(grid.len(), search.delta_m.len());
            for g in grid {
                prop_assert_eq!(g.log10_error.len(), search.xi.steps * search.y_frac.steps);
            }
        }
        (None, false) => {}
        _ => prop_assert!(false, "grid returned = {}", r.grid.is_some()),
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn no_input_panics_or_returns_a_non_finite_number(
        // Each input is usually plausible and sometimes anything at all, so that both valid
        // searches (with extreme values among them) and every kind of rejection occur.
        force_n in prop_oneof![8 => 1.0f64..2000.0, 1 => any_number()],
        moment_of_force_n_m in prop_oneof![8 => -200.0f64..200.0, 1 => any_number()],
        k_alpha_n_m in prop_oneof![8 => -200.0f64..200.0, 1 => any_number()],
        club_speed_m_s in prop_oneof![8 => 0.1f64..100.0, 1 => any_number()],
        delta_m in prop_oneof![
            8 => prop::collection::vec(prop_oneof![8 => 0.001f64..0.5, 1 => any_number()], 1..4),
            1 => Just(Vec::new()),
        ],
        xi in prop_oneof![8 => valid_range(0.05, 5.0), 1 => any_range()],
        y_frac in prop_oneof![8 => valid_range(0.0, 1.0), 1 => any_range()],
        refine: bool,
        realizable_only: bool,
        include_grid: bool,
    ) {
        let model = Model::paper();
        let measured = Measured { force_n, moment_of_force_n_m, k_alpha_n_m, club_speed_m_s };
        let search = FitSearch {
            delta_m, xi, y_frac, refine, realizable_only, include_grid, ..FitSearch::default()
        };
        match fit(&model, &measured, &search) {
            Ok(r) => check_result(&model, &measured, &search, &r)?,
            Err(SolverError::InvalidParameter { parameter, value, .. }) => {
                let known = [
                    "force_n", "moment_of_force_n_m", "k_alpha_n_m", "club_speed_m_s",
                    "delta_m", "xi_min", "xi_max", "xi_steps",
                    "y_frac_min", "y_frac_max", "y_frac_steps",
                ];
                prop_assert!(known.contains(&parameter.name()), "{parameter} = {value}");
            }
            Err(SolverError::NoFeasibleCell { .. }) | Err(SolverError::Overflow { .. }) => {}
            Err(SolverError::RangeReversed { .. }) | Err(SolverError::SingleStep { .. }) => {}
            Err(e) => prop_assert!(false, "unexpected error {e:?}"),
        }
    }

    #[test]
    fn a_valid_search_fits_and_refinement_never_hurts(
        arm_frac in 0.55f64..0.85,
        force_n in 100.0f64..1000.0,
        moment_of_force_n_m in prop_oneof![5.0f64..100.0, -100.0f64..-5.0],
        k_alpha_n_m in prop_oneof![5.0f64..100.0, -100.0f64..-5.0],
        club_speed_m_s in 10.0f64..80.0,
        delta_fracs in prop::collection::vec(0.01f64..0.3, 1..4),
        xi in valid_range(0.3, 3.0),
        y_frac in valid_range(0.0, 1.0),
        realizable_only: bool,
    ) {
        let model = Model::new(ModelParams {
            arm_length_m: arm_frac * ModelParams::PAPER.club_length_m,
            ..ModelParams::PAPER
        }).unwrap();
        let measured = Measured { force_n, moment_of_force_n_m, k_alpha_n_m, club_speed_m_s };
        let delta_m: Vec<f64> = delta_fracs.iter().map(|f| f * model.params().arm_length_m).collect();
        let grid = FitSearch {
            delta_m, xi, y_frac, refine: false, realizable_only, include_grid: true,
            ..FitSearch::default()
        };
        let refined_search = FitSearch { refine: true, ..grid.clone() };
        match (fit(&model, &measured, &grid), fit(&model, &measured, &refined_search)) {
            (Ok(plain), Ok(refined)) => {
                check_result(&model, &measured, &grid, &plain)?;
                check_result(&model, &measured, &refined_search, &refined)?;
                for (p, r) in plain.per_delta.iter().zip(&refined.per_delta) {
                    prop_assert!(r.error <= p.error);
                }
            }
            // Only the restriction can leave a valid box empty.
            (Err(SolverError::NoFeasibleCell { .. }), Err(SolverError::NoFeasibleCell { .. })) => {
                prop_assert!(realizable_only);
            }
            (a, b) => prop_assert!(false, "{a:?} / {b:?}"),
        }
    }
}
