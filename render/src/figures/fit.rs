//! The fit's error map (Fig. 15): one panel per `δ`, `log10 E` as colour over (`y / y_max`, `ξ`).

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use nearimpact_solver::{ErrorGrid, Fit, FitResult, Measured};

use super::draw::{
    chart, finite_span, header, num, padded, speed_text, tick_label, Axes, Theme, M_PER_IN,
};
use crate::csv::check_grid;
use crate::error::RenderError;
/// At most this many colour blocks per axis of a panel: a finer grid is shown at this
/// resolution, each block coloured by the smallest error among its cells (so the minimum
/// never disappears), which keeps an SVG of a 4-million-cell fit small.
const MAX_BLOCKS_PER_AXIS: usize = 300;
/// Decades of `E` the colour scale spans at most.
const MAX_DECADES: f64 = 4.0;
/// Colour of cells excluded from the search (unrealizable under `realizable_only`, singular).
const EXCLUDED: RGBColor = RGBColor(225, 225, 225);

/// Colours of the scale. A stepped scale lets neighbouring cells of one colour merge into one
/// rectangle, which keeps the SVG of a default fit (32,724 cells) near a tenth of its size.
const LEVELS: usize = 64;

/// The step of `log10 E` on the shared scale `lo..hi`.
fn level(v: f64, (lo, hi): (f64, f64)) -> usize {
    let t = if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
    ((t.clamp(0.0, 1.0) * LEVELS as f64) as usize).min(LEVELS - 1)
}

/// The colour of a step (low error dark, high error bright).
fn level_colour(level: usize) -> RGBColor {
    ViridisRGB::get_color((level as f64 + 0.5) / LEVELS as f64)
}

/// The cell edges of an axis of centres: midway between neighbours, half a step beyond the ends.
fn edges(centres: &[f64]) -> Vec<f64> {
    match centres {
        [] => Vec::new(),
        [c] => {
            let half = 0.01 * c.abs().max(1.0);
            vec![c - half, c + half]
        }
        _ => {
            let n = centres.len();
            let mut e = Vec::with_capacity(n + 1);
            e.push(centres[0] - (centres[1] - centres[0]) / 2.0);
            e.extend(centres.windows(2).map(|w| (w[0] + w[1]) / 2.0));
            e.push(centres[n - 1] + (centres[n - 1] - centres[n - 2]) / 2.0);
            e
        }
    }
}

/// Groups `n` cells into at most `max` blocks of neighbours: block `j` is `bounds[j]..bounds[j + 1]`.
fn blocks(n: usize, max: usize) -> Vec<usize> {
    let b = n.min(max.max(1));
    (0..=b).map(|j| j * n / b).collect()
}

/// The fit of the panel for `delta_m` (the per-`δ` fit with that `δ`).
fn panel_fit(result: &FitResult, delta_m: f64) -> Option<&Fit> {
    result
        .per_delta
        .iter()
        .min_by(|a, b| {
            (a.state.delta_m - delta_m)
                .abs()
                .total_cmp(&(b.state.delta_m - delta_m).abs())
        })
        .filter(|f| (f.state.delta_m - delta_m).abs() <= 1e-9 * delta_m.abs().max(1e-3))
}

/// Fig. 15: one panel per `δ` with a colour scale of `log10 E` shared by all panels and a
/// colour bar; each panel's best fit is marked and its `E`, `F`, `M`, `K` written above it.
pub(crate) fn error_map<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    measured: &Measured,
    result: &FitResult,
) -> Result<(), RenderError>
where
    DB::ErrorType: 'static,
{
    let grids = result.grid.as_deref().ok_or(RenderError::MissingGrid)?;
    if grids.is_empty() {
        return Err(RenderError::NoData {
            what: "the fit has no error surface panels".into(),
        });
    }
    for g in grids {
        check_grid(g)?;
        if !g.xi.iter().chain(&g.y_frac).all(|v| v.is_finite()) {
            return Err(RenderError::NoData {
                what: format!(
                    "the axes of the panel delta = {} m are not finite",
                    g.delta_m
                ),
            });
        }
    }
    let (lo, hi) = finite_span(
        grids
            .iter()
            .flat_map(|g| g.log10_error.iter().flatten().copied()),
    )
    .ok_or_else(|| RenderError::NoData {
        what: "no admissible cell in the error surface".into(),
    })?;
    // An exact match logs as −16 and would squeeze every other cell into the top of the
    // scale; cells more than MAX_DECADES below the worst one all take the darkest colour.
    let scale = (lo.max(hi - MAX_DECADES), hi);
    let theme = Theme::new(root);
    let best = &result.best;
    let area = header(
        root,
        &theme,
        "Fit to the measured force and torques (Fig. 15)",
        &format!(
            "measured at {}: F0 = {} N, M0 = {} N m, K0 = {} N m; best E = {} % at δ = {} in, ξ = {}, y/y_max = {}",
            speed_text(measured.club_speed_m_s),
            num(measured.force_n, 1),
            num(measured.moment_of_force_n_m, 1),
            num(measured.k_alpha_n_m, 1),
            num(100.0 * best.error, 2),
            num(best.state.delta_m / M_PER_IN, 2),
            num(best.state.xi, 3),
            num(best.state.y_frac, 3),
        ),
    )?;
    let (w, _) = area.dim_in_pixel();
    let (panels, bar) = area.split_horizontally(w as i32 - theme.px(120.0));
    let n = grids.len();
    let cols = match n {
        1 => 1,
        2..=4 => 2,
        _ => (n as f64).sqrt().ceil() as usize,
    };
    let rows = n.div_ceil(cols);
    for (g, panel) in grids.iter().zip(panels.split_evenly((rows, cols))) {
        draw_panel(&panel, &theme, g, panel_fit(result, g.delta_m), scale)?;
    }
    colour_bar(&bar, &theme, scale)
}

/// One `δ` panel: two lines of caption, then the coloured cells and the best cell's marker.
fn draw_panel<DB: DrawingBackend>(
    panel: &DrawingArea<DB, Shift>,
    theme: &Theme,
    grid: &ErrorGrid,
    fit: Option<&Fit>,
    scale: (f64, f64),
) -> Result<(), RenderError>
where
    DB::ErrorType: 'static,
{
    let style = theme.legend();
    let line_h = panel.estimate_text_size("Ag", &style)?.1 as i32 + theme.px(4.0);
    let (pw, ph) = panel.dim_in_pixel();
    let (caption, plot) = panel.split_vertically(2 * line_h + theme.px(10.0));
    let left = theme.px(14.0);
    caption.draw_text(
        &format!(
            "δ = {} in ({} m)",
            num(grid.delta_m / M_PER_IN, 2),
            num(grid.delta_m, 4)
        ),
        &style.pos(Pos::new(HPos::Left, VPos::Top)),
        (left, theme.px(6.0)),
    )?;
    if let Some(f) = fit {
        caption.draw_text(
            &format!("E min = {:.2} %", 100.0 * f.error),
            &style.pos(Pos::new(HPos::Right, VPos::Top)),
            (pw as i32 - theme.px(26.0), theme.px(6.0)),
        )?;
        caption.draw_text(
            &format!(
                "at min: F = {:.1} N, M = {:.1} N m, K = {:.1} N m",
                f.state.force_n, f.state.moment_of_force_n_m, f.state.k_alpha_n_m
            ),
            &style.pos(Pos::new(HPos::Left, VPos::Top)),
            (left, theme.px(6.0) + line_h),
        )?;
    }
    let (x_edges, y_edges) = (edges(&grid.y_frac), edges(&grid.xi));
    let x_span = finite_span(x_edges.iter().copied());
    let y_span = finite_span(y_edges.iter().copied());
    let (Some(x_span), Some(y_span)) = (x_span, y_span) else {
        return Err(RenderError::NoData {
            what: format!("the panel delta = {} m has no cells", grid.delta_m),
        });
    };
    let mut chart = chart(
        &plot,
        theme,
        Axes {
            x_label: "y / y_max",
            y_label: "ξ = R_c / x_L",
        },
        (padded(x_span, 0.0), padded(y_span, 0.0)),
        false,
    )?;
    let columns = grid.y_frac.len();
    let bx = blocks(columns, MAX_BLOCKS_PER_AXIS.min(pw as usize));
    let by = blocks(grid.xi.len(), MAX_BLOCKS_PER_AXIS.min(ph as usize));
    let mut cells = Vec::new();
    for yb in by.windows(2) {
        // One rectangle per run of equal colour along the row.
        let mut run: Option<(usize, Option<usize>)> = None;
        let levels = bx.windows(2).map(|xb| {
            (yb[0]..yb[1])
                .flat_map(|r| (xb[0]..xb[1]).map(move |c| r * columns + c))
                .filter_map(|i| grid.log10_error[i])
                .filter(|v| v.is_finite())
                .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.min(v))))
                .map(|v| level(v, scale))
        });
        for (j, l) in levels.chain(std::iter::once(Some(usize::MAX))).enumerate() {
            match run {
                Some((_, current)) if current == l => {}
                _ => {
                    if let Some((start, current)) = run {
                        let fill = current.map_or(EXCLUDED, level_colour);
                        cells.push(Rectangle::new(
                            [
                                (x_edges[bx[start]], y_edges[yb[0]]),
                                (x_edges[bx[j]], y_edges[yb[1]]),
                            ],
                            fill.filled(),
                        ));
                    }
                    run = Some((j, l));
                }
            }
        }
    }
    chart.draw_series(cells)?;
    if let Some(f) = fit {
        let at = (f.state.y_frac, f.state.xi);
        if at.0.is_finite() && at.1.is_finite() {
            let r = theme.px(7.0);
            chart.draw_series(std::iter::once(Circle::new(
                at,
                r + 2,
                WHITE.stroke_width(theme.px(3.0) as u32),
            )))?;
            chart.draw_series(std::iter::once(Circle::new(
                at,
                r,
                RED.stroke_width(theme.px(2.0) as u32),
            )))?;
        }
    }
    Ok(())
}

/// The colour bar: the shared `log10 E` scale, low error at the bottom.
fn colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    theme: &Theme,
    scale: (f64, f64),
) -> Result<(), RenderError>
where
    DB::ErrorType: 'static,
{
    let range = padded(scale, 0.0);
    let (lo, hi) = (range.start, range.end);
    let span = hi - lo;
    let tick = theme.tick();
    let widest = [lo, hi]
        .iter()
        .map(|v| {
            area.estimate_text_size(&tick_label(*v, span), &tick)
                .map(|d| d.0 as i32)
        })
        .try_fold(0, |acc, d| d.map(|d| acc.max(d)))?;
    let mut chart = ChartBuilder::on(area)
        .margin_top(theme.px(60.0))
        .margin_bottom(theme.px(60.0))
        .margin_right(theme.px(8.0))
        .margin_left(theme.px(4.0))
        .right_y_label_area_size(widest + theme.px(40.0))
        .build_cartesian_2d(0.0..1.0, lo..hi)?;
    let y_fmt = move |v: &f64| tick_label(*v, span);
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc("log₁₀ E")
        .axis_desc_style(theme.label())
        .label_style(tick)
        .y_label_formatter(&y_fmt)
        .y_labels(8)
        .draw()?;
    chart.draw_series((0..LEVELS).map(|i| {
        let (a, b) = (
            lo + span * i as f64 / LEVELS as f64,
            lo + span * (i + 1) as f64 / LEVELS as f64,
        );
        Rectangle::new([(0.0, a), (1.0, b)], level_colour(i).filled())
    }))?;
    chart.draw_series(std::iter::once(Rectangle::new(
        [(0.0, lo), (1.0, hi)],
        BLACK.stroke_width(1),
    )))?;
    Ok(())
}
