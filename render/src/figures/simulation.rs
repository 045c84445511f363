//! Figures drawn from a simulation near impact (Figs. 10–14).

use plotters::coord::Shift;
use plotters::prelude::*;

use nearimpact_solver::{Sample, Simulation};

use super::draw::{
    arrow, curves_of, draw_clubs, draw_hub, finite_span, header_with_legend, line_figure, num,
    speed_text, swing_plane_chart, Axes, CurveStyle, Glyph, LegendEntry, Pose, Series, Theme, GREY,
    PAPER_BLUE, PAPER_GREEN, PAPER_RED,
};
use crate::error::RenderError;

/// About this many club positions are drawn in Fig. 10.
const PATH_POSITIONS: usize = 11;
/// The longest force arrow, as a fraction of the hub-to-line distance.
const ARROW_FRACTION: f64 = 0.15;
const FORCE_ORANGE: RGBColor = RGBColor(255, 127, 14);

/// The samples, or the error that there are none.
fn samples(sim: &Simulation) -> Result<&[Sample], RenderError> {
    if sim.samples.is_empty() {
        return Err(RenderError::NoData {
            what: "the simulation has no samples".into(),
        });
    }
    Ok(&sim.samples)
}

/// The line of inputs under the title.
fn inputs(sim: &Simulation) -> String {
    let s = &sim.impact;
    format!(
        "v = {}, δ = {} m, ξ = {}, y/y_max = {}; constant Kθ = {} N m, Kα = {} N m",
        speed_text(s.club_speed_m_s),
        num(s.delta_m, 4),
        num(s.xi, 3),
        num(s.y_frac, 3),
        num(sim.couples.k_theta_n_m, 1),
        num(sim.couples.k_alpha_n_m, 1),
    )
}

/// Figs. 10–12: the club at intervals (arms hub → hands, shaft hands → head), the head's
/// path, the target line, and the force on the club as arrows at the hands. Looking down on
/// the swing plane as the paper does: `y` across, `x` up, equal scales.
pub(crate) fn path<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    sim: &Simulation,
) -> Result<(), RenderError>
where
    DB::ErrorType: 'static,
{
    let samples = samples(sim)?;
    let theme = Theme::new(root);
    let n = samples.len();
    // Positions at a fixed stride through the impact sample, so that impact is always drawn.
    let impact_i = (0..n)
        .min_by(|&a, &b| samples[a].t_s.abs().total_cmp(&samples[b].t_s.abs()))
        .unwrap_or(0);
    let stride = n.div_ceil(PATH_POSITIONS).max(1);
    let picks: Vec<&Sample> = (0..n)
        .filter(|i| i.abs_diff(impact_i) % stride == 0)
        .map(|i| &samples[i])
        .collect();
    let dt_ms = if n > 1 {
        1000.0 * (samples[n - 1].t_s - samples[0].t_s) / (n - 1) as f64
    } else {
        0.0
    };
    let x_l = sim.impact.hub_to_line_m;
    let f_max = picks
        .iter()
        .map(|s| s.force_n)
        .filter(|f| f.is_finite())
        .fold(0.0_f64, f64::max);
    let arrow_m = ARROW_FRACTION * x_l;
    let m_per_n = if f_max > 0.0 { arrow_m / f_max } else { 0.0 };
    let tip = |s: &Sample| {
        (
            s.hands_y_m + m_per_n * s.force_y_n,
            s.hands_x_m + m_per_n * s.force_x_n,
        )
    };
    let entries = [
        LegendEntry::new(Glyph::Dot(PAPER_GREEN), "hub"),
        LegendEntry::new(Glyph::Line(GREY), "arms: hub → hands"),
        LegendEntry::new(Glyph::Line(BLACK), "club: hands → head"),
        LegendEntry::new(Glyph::Circle(BLACK), "hands"),
        LegendEntry::new(Glyph::Line(PAPER_BLUE), "path of the club head"),
        LegendEntry::new(Glyph::Dot(BLACK), "impact"),
        LegendEntry::new(Glyph::Dashed(GREY), "target line x = x_L"),
        LegendEntry::new(
            Glyph::Arrow(FORCE_ORANGE),
            format!("force at the hands: {} N", num(f_max, 0)),
        ),
        LegendEntry::new(
            Glyph::Arrow(WHITE),
            format!("(longest arrow, {} m)", num(arrow_m, 2)),
        ),
    ];
    let plot = header_with_legend(
        root,
        &theme,
        (
            "Club path near impact (Figs. 10–12)",
            &format!(
                "{}; club drawn every {} ms",
                inputs(sim),
                num(stride as f64 * dt_ms, 2)
            ),
        ),
        &entries,
    )?;
    let across = finite_span(
        samples
            .iter()
            .flat_map(|s| [s.hands_y_m, s.head_y_m])
            .chain(picks.iter().map(|s| tip(s).0))
            .chain([0.0]),
    );
    let up = finite_span(
        samples
            .iter()
            .flat_map(|s| [s.hands_x_m, s.head_x_m])
            .chain(picks.iter().map(|s| tip(s).1))
            .chain([0.0, x_l]),
    );
    let (mut chart, (x0, x1)) = swing_plane_chart(
        &plot,
        &theme,
        (across, up),
        0.05,
        "no finite positions in the simulation",
    )?;
    let line = theme.line();
    chart.draw_series(DashedLineSeries::new(
        [(x0, x_l), (x1, x_l)],
        theme.px(8.0),
        theme.px(5.0),
        GREY.stroke_width(line),
    ))?;
    draw_clubs(&mut chart, &theme, &picks)?;
    chart.draw_series(LineSeries::new(
        samples
            .iter()
            .map(|s| s.head())
            .filter(|p| p.0.is_finite() && p.1.is_finite()),
        PAPER_BLUE.stroke_width(line),
    ))?;
    let hands_style = ShapeStyle::from(BLACK).stroke_width(line);
    chart.draw_series(
        picks
            .iter()
            .map(|s| Circle::new(s.hands(), theme.px(4.0), hands_style)),
    )?;
    let force = FORCE_ORANGE.stroke_width(line);
    for s in &picks {
        arrow(&mut chart, (s.hands(), tip(s)), force)?;
    }
    chart.draw_series(std::iter::once(Circle::new(
        (sim.impact.head_y_m, sim.impact.head_x_m),
        theme.px(7.0),
        BLACK.filled(),
    )))?;
    draw_hub(&mut chart, &theme)
}

/// The abscissa of Figs. 13–14: the time from impact, ms.
fn time_ms(s: &Sample) -> f64 {
    1000.0 * s.t_s
}

const TIME_LABEL: &str = "t, time from impact (ms)";

/// Fig. 13: the force on the club at the hands, theory (lines, eqs. 52–55) against inverse
/// dynamics from the sampled motion alone (open circles).
pub(crate) fn forces<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    sim: &Simulation,
) -> Result<(), RenderError>
where
    DB::ErrorType: 'static,
{
    let samples = samples(sim)?;
    line_figure(
        root,
        (
            "Force on the club at the hands: theory and inverse dynamics (Fig. 13)",
            &inputs(sim),
        ),
        &[
            LegendEntry::new(Glyph::Line(PAPER_BLUE), "F_x theory"),
            LegendEntry::new(Glyph::Circle(PAPER_BLUE), "F_x inverse dynamics"),
            LegendEntry::new(Glyph::Line(PAPER_RED), "F_y theory"),
            LegendEntry::new(Glyph::Circle(PAPER_RED), "F_y inverse dynamics"),
        ],
        Axes {
            x_label: TIME_LABEL,
            y_label: "force on the club (N)",
        },
        &curves_of(
            samples,
            time_ms,
            &[
                (PAPER_BLUE, CurveStyle::Solid, &|s| s.force_x_n),
                (PAPER_RED, CurveStyle::Solid, &|s| s.force_y_n),
                (PAPER_BLUE, CurveStyle::Circles, &|s| s.inv_force_x_n),
                (PAPER_RED, CurveStyle::Circles, &|s| s.inv_force_y_n),
            ],
        ),
    )
}

/// Fig. 14: the torques about the club's centre of mass — `Mα` (the force's moment), the
/// constant couple `Kα`, the total `Tα = I2,cm φ̈`, and as open circles `Mα + Kα` with `Mα`
/// recovered by inverse dynamics, which must land on `Tα`.
pub(crate) fn torques<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    sim: &Simulation,
) -> Result<(), RenderError>
where
    DB::ErrorType: 'static,
{
    let samples = samples(sim)?;
    let k_alpha = sim.couples.k_alpha_n_m;
    let series: [Series<Sample>; 4] = [
        (PAPER_RED, CurveStyle::Solid, &|s| s.moment_of_force_n_m),
        (PAPER_BLUE, CurveStyle::Solid, &|_| k_alpha),
        (BLACK, CurveStyle::Solid, &|s| s.club_torque_n_m),
        (BLACK, CurveStyle::Circles, &|s| {
            s.inv_moment_of_force_n_m + k_alpha
        }),
    ];
    line_figure(
        root,
        (
            "Torques about the club's centre of mass (Fig. 14)",
            &inputs(sim),
        ),
        &[
            LegendEntry::new(Glyph::Line(PAPER_RED), "Mα, moment of force"),
            LegendEntry::new(Glyph::Line(PAPER_BLUE), "Kα, couple"),
            LegendEntry::new(Glyph::Line(BLACK), "Tα = I2,cm φ̈, total"),
            LegendEntry::new(Glyph::Circle(BLACK), "Mα + Kα (inverse dynamics)"),
        ],
        Axes {
            x_label: TIME_LABEL,
            y_label: "torque about the centre of mass (N m)",
        },
        &curves_of(samples, time_ms, &series),
    )
}
