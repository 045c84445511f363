//! What every figure shares: sizes that scale with the image, the header, a legend column
//! beside the plot, line panels, equal-aspect panels, the club in the swing plane, units and
//! tick labels.

use std::ops::Range;

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use nearimpact_solver::recorded::Frame;
use nearimpact_solver::{ImpactState, Sample};

use super::FONT_FAMILY;
use crate::error::RenderError;

/// Metres per inch.
pub(crate) const M_PER_IN: f64 = 0.0254;
/// Metres per second per mile per hour.
pub(crate) const M_S_PER_MPH: f64 = 0.44704;

/// A chart with `f64` axes.
pub(crate) type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Ten colours that stay apart from each other in print and for most colour-blind readers
/// (Tableau 10).
pub(crate) const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// The paper's colours for the named terms of Figs. 9, 13 and 14.
pub(crate) const PAPER_RED: RGBColor = RGBColor(214, 39, 40);
pub(crate) const PAPER_GREEN: RGBColor = RGBColor(44, 160, 44);
pub(crate) const PAPER_BLUE: RGBColor = RGBColor(31, 119, 180);
pub(crate) const GREY: RGBColor = RGBColor(150, 150, 150);

/// Sizes for one image: everything is designed at 1000 × 700 px and scaled with the image, so
/// a larger image is the same picture at a higher resolution.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Theme {
    scale: f64,
}

impl Theme {
    pub(crate) fn new<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>) -> Theme {
        let (w, h) = root.dim_in_pixel();
        let scale = (f64::from(w) / 1000.0).min(f64::from(h) / 700.0);
        Theme {
            scale: scale.clamp(0.25, 4.0),
        }
    }

    /// A length of `base` px at the design size, at least 1 px.
    pub(crate) fn px(&self, base: f64) -> i32 {
        ((base * self.scale).round() as i32).max(1)
    }

    /// Text of `base` px at the design size (never below 7 px, the smallest that stays legible).
    pub(crate) fn text(&self, base: f64) -> TextStyle<'static> {
        (FONT_FAMILY, (base * self.scale).max(7.0))
            .into_font()
            .color(&BLACK)
    }

    pub(crate) fn title(&self) -> TextStyle<'static> {
        self.text(22.0)
    }
    pub(crate) fn subtitle(&self) -> TextStyle<'static> {
        self.text(15.0)
    }
    pub(crate) fn label(&self) -> TextStyle<'static> {
        self.text(16.0)
    }
    pub(crate) fn tick(&self) -> TextStyle<'static> {
        self.text(13.0)
    }
    pub(crate) fn legend(&self) -> TextStyle<'static> {
        self.text(14.0)
    }
    pub(crate) fn line(&self) -> u32 {
        self.px(2.0) as u32
    }
}

/// Clears the image, writes the title and the inputs under it (one line per `\n` of
/// `subtitle`), and returns the rest.
pub(crate) fn header<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    theme: &Theme,
    title: &str,
    subtitle: &str,
) -> Result<DrawingArea<DB, Shift>, RenderError>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let (w, _) = root.dim_in_pixel();
    let centre = Pos::new(HPos::Center, VPos::Top);
    let gap = theme.px(8.0);
    let title_style = theme.title().pos(centre);
    let sub_style = theme.subtitle().pos(centre);
    let title_h = text_height(root, title, &title_style)?;
    root.draw_text(title, &title_style, (w as i32 / 2, gap))?;
    let mut y = 2 * gap + title_h;
    for (i, line) in subtitle.split('\n').enumerate() {
        if i > 0 {
            y += gap / 2;
        }
        root.draw_text(line, &sub_style, (w as i32 / 2, y))?;
        y += text_height(root, line, &sub_style)?;
    }
    let (_, rest) = root.split_vertically(y + 2 * gap);
    Ok(rest)
}

fn text_height<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    style: &TextStyle<'_>,
) -> Result<i32, RenderError>
where
    DB::ErrorType: 'static,
{
    Ok(area.estimate_text_size(text, style)?.1 as i32)
}

/// What a legend entry shows next to its label.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Glyph {
    Line(RGBColor),
    Dashed(RGBColor),
    Thick(RGBColor),
    Circle(RGBColor),
    Dot(RGBColor),
    Arrow(RGBColor),
    /// A dot on a vertical bar with caps: a value with its standard error.
    ErrorBar(RGBColor),
    /// A hollow square: the model's value.
    Square(RGBColor),
}

/// One line of a legend.
#[derive(Debug, Clone)]
pub(crate) struct LegendEntry {
    pub glyph: Glyph,
    pub label: String,
}

impl LegendEntry {
    pub(crate) fn new(glyph: Glyph, label: impl Into<String>) -> LegendEntry {
        LegendEntry {
            glyph,
            label: label.into(),
        }
    }
}

/// Splits `area` into the plot (left) and a legend column (right) wide enough for `entries`,
/// but never more than 40 % of the width, and draws the legend in it. Legends live beside
/// the curves so that they can never hide them.
pub(crate) fn with_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    theme: &Theme,
    entries: &[LegendEntry],
) -> Result<DrawingArea<DB, Shift>, RenderError>
where
    DB::ErrorType: 'static,
{
    let style = theme.legend();
    let glyph_w = theme.px(34.0);
    let pad = theme.px(10.0);
    let mut text_w = 0;
    for e in entries {
        text_w = text_w.max(area.estimate_text_size(&e.label, &style)?.0 as i32);
    }
    let (w, _) = area.dim_in_pixel();
    let legend_w = (glyph_w + 4 * pad + text_w).min((w as f64 * 0.4) as i32);
    let (plot, legend) = area.split_horizontally(w as i32 - legend_w);
    let row_h = theme.px(24.0);
    let top = theme.px(18.0);
    let stroke = theme.line();
    for (i, e) in entries.iter().enumerate() {
        let y = top + row_h * i as i32;
        let (x0, x1) = (pad, pad + glyph_w);
        let xm = (x0 + x1) / 2;
        match e.glyph {
            Glyph::Line(c) => legend.draw(&PathElement::new(
                vec![(x0, y), (x1, y)],
                c.stroke_width(stroke),
            ))?,
            Glyph::Thick(c) => legend.draw(&PathElement::new(
                vec![(x0, y), (x1, y)],
                c.stroke_width(3 * stroke),
            ))?,
            Glyph::Dashed(c) => {
                let dash = theme.px(6.0);
                let mut x = x0;
                while x < x1 {
                    let end = (x + dash).min(x1);
                    legend.draw(&PathElement::new(
                        vec![(x, y), (end, y)],
                        c.stroke_width(stroke),
                    ))?;
                    x += dash + theme.px(4.0);
                }
            }
            Glyph::Circle(c) => legend.draw(&Circle::new(
                (xm, y),
                theme.px(5.0),
                ShapeStyle::from(c).stroke_width(stroke),
            ))?,
            Glyph::Dot(c) => legend.draw(&Circle::new((xm, y), theme.px(5.0), c.filled()))?,
            Glyph::ErrorBar(c) => {
                let (bar, cap) = (theme.px(9.0), theme.px(ERROR_CAP_PX));
                let style = c.stroke_width(stroke);
                legend.draw(&PathElement::new(vec![(xm, y - bar), (xm, y + bar)], style))?;
                for end in [y - bar, y + bar] {
                    legend.draw(&PathElement::new(
                        vec![(xm - cap, end), (xm + cap, end)],
                        style,
                    ))?;
                }
                legend.draw(&Circle::new((xm, y), theme.px(DOT_PX), c.filled()))?;
            }
            Glyph::Square(c) => {
                let half = theme.px(SQUARE_PX);
                legend.draw(&Rectangle::new(
                    [(xm - half, y - half), (xm + half, y + half)],
                    ShapeStyle::from(c).stroke_width(stroke),
                ))?;
            }
            Glyph::Arrow(c) => {
                let head = theme.px(7.0);
                let style = c.stroke_width(stroke);
                legend.draw(&PathElement::new(vec![(x0, y), (x1, y)], style))?;
                legend.draw(&PathElement::new(
                    vec![
                        (x1 - head, y - head / 2),
                        (x1, y),
                        (x1 - head, y + head / 2),
                    ],
                    style,
                ))?;
            }
        }
        legend.draw_text(
            &e.label,
            &style.pos(Pos::new(HPos::Left, VPos::Center)),
            (x1 + pad, y),
        )?;
    }
    Ok(plot)
}

/// [`header`] with `title` and `subtitle`, then [`with_legend`] of `entries` beside what is
/// left: returns the plot area.
pub(crate) fn header_with_legend<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    theme: &Theme,
    (title, subtitle): (&str, &str),
    entries: &[LegendEntry],
) -> Result<DrawingArea<DB, Shift>, RenderError>
where
    DB::ErrorType: 'static,
{
    let area = header(root, theme, title, subtitle)?;
    with_legend(&area, theme, entries)
}

/// Most open circles drawn for one curve; a longer curve shows every n-th point.
const MAX_CIRCLES: usize = 41;
/// Radius of the dot of a value with its error bar, px at the design size.
const DOT_PX: f64 = 5.0;
/// Half-width of an error bar's caps, px at the design size.
const ERROR_CAP_PX: f64 = 6.0;
/// Half-side of the hollow square of a model value, px at the design size: larger than the
/// dot, so that a model value equal to the measured one rings it.
const SQUARE_PX: f64 = 8.0;

/// A curve of a line panel.
#[derive(Debug, Clone)]
pub(crate) struct Curve {
    pub color: RGBColor,
    pub points: Vec<(f64, f64)>,
    pub style: CurveStyle,
}

impl Curve {
    fn is_vertical(&self) -> bool {
        matches!(self.style, CurveStyle::Vertical)
    }

    /// The finite ordinates the panel's range must hold: the points', and the ends of their
    /// error bars; none for vertical lines.
    pub(crate) fn ordinates(&self) -> Vec<f64> {
        let finite = self
            .points
            .iter()
            .filter(|p| p.0.is_finite() && p.1.is_finite());
        match &self.style {
            CurveStyle::Vertical => Vec::new(),
            CurveStyle::SolidWithin(range) => self
                .points
                .get(range.clone())
                .unwrap_or_default()
                .iter()
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .map(|p| p.1)
                .collect(),
            CurveStyle::ErrorBar(se) => finite
                .zip(se.iter().chain(std::iter::repeat(&0.0)))
                .flat_map(|(p, e)| {
                    let e = if e.is_finite() { e.abs() } else { 0.0 };
                    [p.1 - e, p.1 + e]
                })
                .collect(),
            _ => finite.map(|p| p.1).collect(),
        }
    }
}

/// How a curve is drawn.
#[derive(Debug, Clone)]
pub(crate) enum CurveStyle {
    Solid,
    /// Open circles, for values recovered independently of the line they should lie on.
    Circles,
    /// Solid between two points both flagged `true`, dashed elsewhere: the paper's way of
    /// showing the unrealizable part of a curve (one flag per point).
    SolidWhere(Vec<bool>),
    /// A large dot on a white ring at each point, no line: one swing marked among the curves.
    Marker,
    /// A dot at each point on a vertical bar of ± the point's standard error (one per point),
    /// with caps: a measured value and its uncertainty.
    ErrorBar(Vec<f64>),
    /// A hollow square at each point, no line: the model's value beside a measured one.
    Squares,
    /// A dashed vertical line across the whole panel at each point's abscissa (the ordinate
    /// is ignored and takes no part in the panel's range): an instant such as impact.
    Vertical,
    /// Solid, but only the points of this range of indices set the panel's vertical range;
    /// the line is cut where it leaves the panel. For values known to be unreliable at the
    /// ends of a series (a filter's and a difference's end effects), so that they cannot
    /// squash the rest.
    SolidWithin(Range<usize>),
}

/// One curve to draw from a list of items: its colour, its style, and its value (ordinate) at
/// an item.
pub(crate) type Series<'a, T> = (RGBColor, CurveStyle, &'a dyn Fn(&T) -> f64);

/// One curve per series, through the points `(x(item), value(item))` of `items` in order.
pub(crate) fn curves_of<T>(
    items: &[T],
    x: impl Fn(&T) -> f64,
    series: &[Series<'_, T>],
) -> Vec<Curve> {
    series
        .iter()
        .map(|(color, style, value)| Curve {
            color: *color,
            points: items.iter().map(|i| (x(i), value(i))).collect(),
            style: style.clone(),
        })
        .collect()
}

/// The axes of a panel.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Axes<'a> {
    pub x_label: &'a str,
    pub y_label: &'a str,
}

/// The smallest and largest finite value of `values`, or `None`.
pub(crate) fn finite_span(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// `lo..hi` widened by `frac` of its span on each side; a zero span gets a width of its own
/// so that the axis still has ticks.
pub(crate) fn padded((lo, hi): (f64, f64), frac: f64) -> Range<f64> {
    let span = hi - lo;
    if span > 0.0 {
        (lo - frac * span)..(hi + frac * span)
    } else {
        let half = if lo != 0.0 { 0.1 * lo.abs() } else { 1.0 };
        (lo - half)..(hi + half)
    }
}

/// A tick label with as many decimals as the axis span needs, trailing zeros trimmed.
pub(crate) fn tick_label(v: f64, span: f64) -> String {
    let decimals = if span > 0.0 && span.is_finite() {
        (3.0 - span.log10().floor()).clamp(0.0, 10.0) as usize
    } else {
        3
    };
    trim_number(format!("{v:.decimals$}"))
}

/// `v` with `decimals` decimals, trailing zeros trimmed (`1.50` → `1.5`, `-0.00` → `0`).
pub(crate) fn trim_number(mut s: String) -> String {
    if s.contains('.') {
        while s.ends_with('0') {
            s.pop();
        }
        if s.ends_with('.') {
            s.pop();
        }
    }
    if s == "-0" {
        s = "0".into();
    }
    s
}

/// `v` to `decimals` decimals, trimmed.
pub(crate) fn num(v: f64, decimals: usize) -> String {
    trim_number(format!("{v:.decimals$}"))
}

/// The decimals that show `v` to `digits` significant digits (at most 9).
pub(crate) fn significant_decimals(v: f64, digits: i32) -> usize {
    if v == 0.0 || !v.is_finite() {
        return 1;
    }
    (digits - 1 - v.abs().log10().floor() as i32).clamp(0, 9) as usize
}

/// A value and its standard error, both to the decimals that show the error to 2 significant
/// digits (at least 1): `52.938 ± 0.034`, `254.2 ± 33`.
pub(crate) fn with_error(v: f64, se: f64) -> String {
    let d = significant_decimals(se, 2).max(1);
    format!("{} ± {}", num(v, d), num(se, d))
}

/// A small length as a reader takes it in: mm from 0.01 mm up, µm below, 2 significant digits.
pub(crate) fn small_length_text(m: f64) -> String {
    let mm = 1000.0 * m;
    if mm.abs() >= 0.01 {
        format!("{} mm", num(mm, significant_decimals(mm, 2)))
    } else {
        let um = 1000.0 * mm;
        format!("{} µm", num(um, significant_decimals(um, 2)))
    }
}

/// A club speed as the lines of inputs write it: `v` m/s to 2 decimals, then in mph to 1
/// (`44.7 m/s (100 mph)`).
pub(crate) fn speed_text(v_m_s: f64) -> String {
    format!(
        "{} m/s ({} mph)",
        num(v_m_s, 2),
        num(v_m_s / M_S_PER_MPH, 1)
    )
}

/// The lowest and highest of a set of values, as [`finite_span`] finds them.
pub(crate) type Span = (f64, f64);

/// The label of the swing plane's `x` axis when the hub is the origin.
pub(crate) const X_FROM_HUB_LABEL: &str = "x, from the hub towards the ball (m)";

/// The swing plane at equal scale (Figs. 3 and 10–12): `y` along the target line across, `x`
/// up (from the hub towards the ball: `up_label` says from where), over the spans of the positions drawn (`across` padded by
/// `across_pad` of its span, `up` by 5 %). Returns the chart and its horizontal range.
///
/// # Errors
/// [`RenderError::NoData`] with `what` when either span is empty (no finite position), and
/// those of [`chart`].
pub(crate) fn swing_plane_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    theme: &Theme,
    (across, up): (Option<Span>, Option<Span>),
    (across_pad, up_label): (f64, &str),
    what: &str,
) -> Result<(Chart<'a, DB>, (f64, f64)), RenderError>
where
    DB::ErrorType: 'static,
{
    let (Some(across), Some(up)) = (across, up) else {
        return Err(RenderError::NoData { what: what.into() });
    };
    let chart = chart(
        area,
        theme,
        Axes {
            x_label: "y, along the target line (m)",
            y_label: up_label,
        },
        (padded(across, across_pad), padded(up, 0.05)),
        true,
    )?;
    let r = chart.x_range();
    let x_range = (r.start, r.end);
    Ok((chart, x_range))
}

/// A pose of the double pendulum as the swing-plane figures draw it: points `(y, x)`, m, with
/// the hub at the origin.
pub(crate) trait Pose {
    /// The hands, `(y, x)`, m.
    fn hands(&self) -> (f64, f64);
    /// The club head, `(y, x)`, m.
    fn head(&self) -> (f64, f64);
}

impl Pose for ImpactState {
    fn hands(&self) -> (f64, f64) {
        (self.hands_y_m, self.hands_x_m)
    }
    fn head(&self) -> (f64, f64) {
        (self.head_y_m, self.head_x_m)
    }
}

impl Pose for Sample {
    fn hands(&self) -> (f64, f64) {
        (self.hands_y_m, self.hands_x_m)
    }
    fn head(&self) -> (f64, f64) {
        (self.head_y_m, self.head_x_m)
    }
}

impl Pose for Frame {
    fn hands(&self) -> (f64, f64) {
        (self.hands_y_m, self.hands_x_m)
    }
    fn head(&self) -> (f64, f64) {
        (self.head_y_m, self.head_x_m)
    }
}

/// Draws each pose's club (hands → head, black), after its arms (hub → hands, grey) when
/// `arms` is set.
pub(crate) fn draw_clubs<DB: DrawingBackend, P: Pose>(
    chart: &mut Chart<'_, DB>,
    theme: &Theme,
    poses: &[&P],
    arms: bool,
) -> Result<(), RenderError>
where
    DB::ErrorType: 'static,
{
    let line = theme.line();
    for p in poses {
        if arms {
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(0.0, 0.0), p.hands()],
                GREY.stroke_width(line),
            )))?;
        }
        chart.draw_series(std::iter::once(PathElement::new(
            vec![p.hands(), p.head()],
            BLACK.stroke_width(line),
        )))?;
    }
    Ok(())
}

/// Draws the hub, the fixed pivot at the origin, as a green dot.
pub(crate) fn draw_hub<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    theme: &Theme,
) -> Result<(), RenderError>
where
    DB::ErrorType: 'static,
{
    chart.draw_series(std::iter::once(Circle::new(
        (0.0, 0.0),
        theme.px(7.0),
        PAPER_GREEN.filled(),
    )))?;
    Ok(())
}

/// Builds a chart on `area` with labelled, ticked axes. With `equal_aspect` the ranges are
/// widened (about their centres) until one metre is as long on both axes.
pub(crate) fn chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    theme: &Theme,
    axes: Axes<'_>,
    (mut x, mut y): (Range<f64>, Range<f64>),
    equal_aspect: bool,
) -> Result<Chart<'a, DB>, RenderError>
where
    DB::ErrorType: 'static,
{
    let tick = theme.tick();
    let label = theme.label();
    let (w, h) = area.dim_in_pixel();
    let label_h = area.estimate_text_size("Ag", &label)?.1 as i32;
    let tick_h = area.estimate_text_size("0", &tick)?.1 as i32;
    let margin = theme.px(14.0);
    let margin_right = theme.px(26.0);
    let x_area = tick_h + label_h + theme.px(22.0);
    // Tick labels of the widest kind this range can produce, widened for the equal-aspect
    // case, where the range may grow.
    let widest = [y.start, y.end, -(y.end - y.start).abs() * 2.0 - y.end.abs()]
        .iter()
        .map(|v| tick_label(*v, y.end - y.start))
        .map(|s| area.estimate_text_size(&s, &tick).map(|d| d.0 as i32))
        .try_fold(0, |acc, d| d.map(|d| acc.max(d)))?;
    let y_area = widest + label_h + theme.px(22.0);
    if equal_aspect {
        let plot_w = (w as i32 - margin - margin_right - y_area).max(1) as f64;
        let plot_h = (h as i32 - 2 * margin - x_area).max(1) as f64;
        let (xs, ys) = (x.end - x.start, y.end - y.start);
        let metres_per_px = (xs / plot_w).max(ys / plot_h);
        let (xc, yc) = ((x.start + x.end) / 2.0, (y.start + y.end) / 2.0);
        let (hx, hy) = (metres_per_px * plot_w / 2.0, metres_per_px * plot_h / 2.0);
        x = (xc - hx)..(xc + hx);
        y = (yc - hy)..(yc + hy);
    }
    let (x_span, y_span) = (x.end - x.start, y.end - y.start);
    let mut chart = ChartBuilder::on(area)
        .margin_top(margin)
        .margin_bottom(margin)
        .margin_left(margin)
        .margin_right(margin_right)
        .x_label_area_size(x_area)
        .y_label_area_size(y_area)
        .build_cartesian_2d(x, y)?;
    let x_fmt = move |v: &f64| tick_label(*v, x_span);
    let y_fmt = move |v: &f64| tick_label(*v, y_span);
    let n_x = (w as f64 / theme.px(90.0) as f64).clamp(4.0, 12.0) as usize;
    let n_y = (h as f64 / theme.px(45.0) as f64).clamp(4.0, 12.0) as usize;
    chart
        .configure_mesh()
        .x_desc(axes.x_label)
        .y_desc(axes.y_label)
        .axis_desc_style(label)
        .label_style(tick)
        .x_labels(n_x)
        .y_labels(n_y)
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .bold_line_style(RGBColor(225, 225, 225))
        .light_line_style(RGBColor(245, 245, 245))
        .axis_style(BLACK.stroke_width(1))
        .draw()?;
    Ok(chart)
}

/// The fraction of a line panel's vertical span added above and below it.
pub(crate) const Y_PAD: f64 = 0.06;

/// A panel of curves against a common abscissa. Non-finite points are left out (a line
/// breaks there); with no finite point at all there is nothing to draw.
pub(crate) fn line_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    theme: &Theme,
    axes: Axes<'_>,
    curves: &[Curve],
) -> Result<(), RenderError>
where
    DB::ErrorType: 'static,
{
    let finite = |p: &&(f64, f64)| p.0.is_finite() && p.1.is_finite();
    let xs = finite_span(curves.iter().flat_map(|c| {
        c.points
            .iter()
            .filter(move |p| p.0.is_finite() && (p.1.is_finite() || c.is_vertical()))
            .map(|p| p.0)
    }));
    let ys = finite_span(curves.iter().flat_map(|c| c.ordinates()));
    // A panel of vertical lines alone has no ordinates of its own.
    let has_values = curves
        .iter()
        .any(|c| !c.is_vertical() && c.points.iter().any(|p| finite(&p)));
    let (Some(xs), Some(ys), true) = (xs, ys, has_values) else {
        return Err(RenderError::NoData {
            what: format!("no finite values of {}", axes.y_label),
        });
    };
    // Marks at the ends of the abscissa (a value at impact at the end of a recording) are
    // drawn whole inside the panel.
    let marks = curves
        .iter()
        .any(|c| matches!(c.style, CurveStyle::ErrorBar(_) | CurveStyle::Squares));
    let x_pad = if marks { 0.03 } else { 0.0 };
    let mut chart = chart(
        area,
        theme,
        axes,
        (padded(xs, x_pad), padded(ys, Y_PAD)),
        false,
    )?;
    for c in curves {
        draw_curve(&mut chart, theme, c)?;
    }
    Ok(())
}

/// A figure of one line panel (Figs. 4, 9, 13 and 14): [`header_with_legend`], then
/// [`line_panel`] of `curves` in the plot area.
pub(crate) fn line_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    titles: (&str, &str),
    entries: &[LegendEntry],
    axes: Axes<'_>,
    curves: &[Curve],
) -> Result<(), RenderError>
where
    DB::ErrorType: 'static,
{
    let theme = Theme::new(root);
    let plot = header_with_legend(root, &theme, titles, entries)?;
    line_panel(&plot, &theme, axes, curves)
}

/// Draws one curve on a chart.
pub(crate) fn draw_curve<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    theme: &Theme,
    curve: &Curve,
) -> Result<(), RenderError>
where
    DB::ErrorType: 'static,
{
    let stroke = curve.color.stroke_width(theme.line());
    let ok = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
    match &curve.style {
        CurveStyle::Solid => {
            for run in runs(&curve.points, |i| {
                ok(&curve.points[i]) && ok(&curve.points[i + 1])
            }) {
                chart.draw_series(LineSeries::new(run, stroke))?;
            }
        }
        CurveStyle::SolidWithin(_) => {
            let y = chart.y_range();
            for run in runs(&curve.points, |i| {
                ok(&curve.points[i]) && ok(&curve.points[i + 1])
            }) {
                for piece in clip_vertically(&run, (y.start, y.end)) {
                    chart.draw_series(LineSeries::new(piece, stroke))?;
                }
            }
        }
        CurveStyle::Circles => {
            // Circles at every one of hundreds of points would merge into a band.
            let stride = curve.points.len().div_ceil(MAX_CIRCLES).max(1);
            let style = ShapeStyle::from(curve.color).stroke_width(theme.line().max(1));
            chart.draw_series(
                curve
                    .points
                    .iter()
                    .step_by(stride)
                    .filter(|p| ok(p))
                    .map(|p| Circle::new(*p, theme.px(4.5), style)),
            )?;
        }
        CurveStyle::Marker => {
            let points = curve.points.iter().filter(|p| ok(p));
            // The ring keeps the dot apart from the curve it sits on.
            chart.draw_series(
                points
                    .clone()
                    .map(|p| Circle::new(*p, theme.px(9.0), WHITE.filled())),
            )?;
            chart.draw_series(
                points.map(|p| Circle::new(*p, theme.px(6.5), curve.color.filled())),
            )?;
        }
        CurveStyle::ErrorBar(se) => {
            let cap = theme.px(ERROR_CAP_PX);
            for (p, e) in curve.points.iter().zip(se) {
                if !ok(p) {
                    continue;
                }
                if e.is_finite() && *e > 0.0 {
                    let (lo, hi) = ((p.0, p.1 - e), (p.0, p.1 + e));
                    chart.draw_series(std::iter::once(PathElement::new(vec![lo, hi], stroke)))?;
                    for end in [lo, hi] {
                        chart.draw_series(std::iter::once(
                            EmptyElement::at(end)
                                + PathElement::new(vec![(-cap, 0), (cap, 0)], stroke),
                        ))?;
                    }
                }
                chart.draw_series(std::iter::once(Circle::new(
                    *p,
                    theme.px(DOT_PX),
                    curve.color.filled(),
                )))?;
            }
        }
        CurveStyle::Squares => {
            let half = theme.px(SQUARE_PX);
            chart.draw_series(curve.points.iter().filter(|p| ok(p)).map(|p| {
                EmptyElement::at(*p)
                    + Rectangle::new(
                        [(-half, -half), (half, half)],
                        ShapeStyle::from(curve.color).stroke_width(theme.line()),
                    )
            }))?;
        }
        CurveStyle::Vertical => {
            let y = chart.y_range();
            for p in curve.points.iter().filter(|p| p.0.is_finite()) {
                chart.draw_series(DashedLineSeries::new(
                    [(p.0, y.start), (p.0, y.end)],
                    theme.px(8.0),
                    theme.px(5.0),
                    stroke,
                ))?;
            }
        }
        CurveStyle::SolidWhere(flags) => {
            let flag = |i: usize| flags.get(i).copied().unwrap_or(false);
            let both_ok = |i: usize| ok(&curve.points[i]) && ok(&curve.points[i + 1]);
            let solid = runs(&curve.points, |i| both_ok(i) && flag(i) && flag(i + 1));
            let dashed = runs(&curve.points, |i| both_ok(i) && !(flag(i) && flag(i + 1)));
            for run in solid {
                chart.draw_series(LineSeries::new(run, stroke))?;
            }
            for run in dashed {
                chart.draw_series(DashedLineSeries::new(
                    run,
                    theme.px(7.0),
                    theme.px(5.0),
                    stroke,
                ))?;
            }
        }
    }
    Ok(())
}

/// The parts of a polyline between the heights `lo` and `hi`: plotters would draw a point
/// beyond the panel at its edge, bending the line, so each segment that crosses an edge is
/// cut where it crosses.
fn clip_vertically(points: &[(f64, f64)], (lo, hi): (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    for pair in points.windows(2) {
        let ((x0, y0), (x1, y1)) = (pair[0], pair[1]);
        // The parameters t ∈ [0, 1] of the segment inside the band.
        let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
        let dy = y1 - y0;
        if dy == 0.0 {
            if y0 < lo || y0 > hi {
                t1 = -1.0;
            }
        } else {
            let (a, b) = ((lo - y0) / dy, (hi - y0) / dy);
            t0 = t0.max(a.min(b));
            t1 = t1.min(a.max(b));
        }
        if t0 > t1 {
            if !current.is_empty() {
                out.push(std::mem::take(&mut current));
            }
            continue;
        }
        let at = |t: f64| (x0 + t * (x1 - x0), y0 + t * dy);
        let (start, end) = (at(t0), at(t1));
        if current.is_empty() || t0 > 0.0 {
            if !current.is_empty() {
                out.push(std::mem::take(&mut current));
            }
            current.push(start);
        }
        current.push(end);
        if t1 < 1.0 {
            out.push(std::mem::take(&mut current));
        }
    }
    if !current.is_empty() {
        out.push(current);
    }
    out
}

/// The maximal runs of consecutive segments `i → i + 1` for which `keep(i)` holds, as polylines.
fn runs(points: &[(f64, f64)], keep: impl Fn(usize) -> bool) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    for i in 0..points.len().saturating_sub(1) {
        if keep(i) {
            if current.is_empty() {
                current.push(points[i]);
            }
            current.push(points[i + 1]);
        } else if !current.is_empty() {
            out.push(std::mem::take(&mut current));
        }
    }
    if !current.is_empty() {
        out.push(current);
    }
    out
}

/// The colour of curve `i` of `n`: the categorical palette while it lasts, then evenly spaced
/// hues of a perceptual map, so that many curves still read in order.
pub(crate) fn curve_color(i: usize, n: usize) -> RGBColor {
    if n <= PALETTE.len() {
        PALETTE[i]
    } else {
        let t = i as f64 / (n - 1).max(1) as f64;
        ViridisRGB::get_color(0.9 * t)
    }
}

/// Draws an arrow from `from` to `to` (chart coordinates; the chart must have equal aspect for
/// the head to look right).
pub(crate) fn arrow<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    (from, to): ((f64, f64), (f64, f64)),
    style: ShapeStyle,
) -> Result<(), RenderError>
where
    DB::ErrorType: 'static,
{
    let (dx, dy) = (to.0 - from.0, to.1 - from.1);
    let len = dx.hypot(dy);
    if !(len > 0.0 && len.is_finite()) {
        return Ok(());
    }
    let head = 0.2 * len;
    let (ux, uy) = (dx / len, dy / len);
    let (c, s) = (0.42_f64.cos(), 0.42_f64.sin()); // 24° barbs
    let barb = |sign: f64| {
        let (bx, by) = (-ux * c - sign * -uy * s, -uy * c - sign * ux * s);
        (to.0 + head * bx, to.1 + head * by)
    };
    chart.draw_series(std::iter::once(PathElement::new(vec![from, to], style)))?;
    chart.draw_series(std::iter::once(PathElement::new(
        vec![barb(1.0), to, barb(-1.0)],
        style,
    )))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::clip_vertically;

    #[test]
    fn a_polyline_is_cut_where_it_crosses_the_band_and_kept_whole_inside_it() {
        // Inside throughout: unchanged.
        let inside = [(0.0, 0.0), (1.0, 0.5), (2.0, -0.5)];
        assert_eq!(clip_vertically(&inside, (-1.0, 1.0)), vec![inside.to_vec()]);
        // Up through the top at x = 1.5 and back down through it at x = 2.5.
        let out = clip_vertically(
            &[(0.0, 0.0), (1.0, 0.5), (2.0, 1.5), (3.0, 0.5)],
            (-1.0, 1.0),
        );
        assert_eq!(
            out,
            vec![
                vec![(0.0, 0.0), (1.0, 0.5), (1.5, 1.0)],
                vec![(2.5, 1.0), (3.0, 0.5)]
            ]
        );
        // Across the whole band in one segment, from below to above.
        assert_eq!(
            clip_vertically(&[(0.0, -3.0), (4.0, 5.0)], (-1.0, 1.0)),
            vec![vec![(1.0, -1.0), (2.0, 1.0)]]
        );
        // Wholly outside, and flat outside: nothing.
        assert!(clip_vertically(&[(0.0, 2.0), (1.0, 3.0), (2.0, 2.0)], (-1.0, 1.0)).is_empty());
    }

    #[test]
    fn an_error_shows_two_significant_digits_and_its_value_as_many_decimals() {
        use super::{small_length_text, with_error};
        assert_eq!(with_error(52.937584, 0.034333), "52.938 ± 0.034");
        assert_eq!(with_error(59.91, 8.31), "59.9 ± 8.3");
        assert_eq!(with_error(254.21, 33.2), "254.2 ± 33.2");
        assert_eq!(with_error(-43.4, 0.0), "-43.4 ± 0");
        assert_eq!(small_length_text(2.1e-4), "0.21 mm");
        assert_eq!(small_length_text(2.8e-8), "0.028 µm");
    }
}
