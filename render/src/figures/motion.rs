//! Figs. 10–14 from any motion near impact: what a simulation and a recording share.
//!
//! A motion is a list of instants in time order, each a pose of the club in the swing plane
//! (hub at the origin, `y` along the target line, `x` towards the ball) with the force of the
//! hands on the club ([`Instant`]). [`path`] draws Figs. 10–12 from it; the line figures
//! (Figs. 13–14) are [`super::draw::line_figure`]s of the series each source picks, against
//! [`TIME_LABEL`].

use plotters::coord::Shift;
use plotters::prelude::*;

use nearimpact_solver::recorded::Frame;
use nearimpact_solver::Sample;

use super::draw::{
    arrow, draw_clubs, draw_hub, finite_span, header_with_legend, num, swing_plane_chart, Glyph,
    LegendEntry, Pose, Theme, GREY, PAPER_BLUE, PAPER_GREEN, PAPER_RED,
};
use crate::error::RenderError;

/// About this many club positions are drawn in Figs. 10–12.
const PATH_POSITIONS: usize = 11;
/// The colour of the force arrows.
pub(crate) const FORCE_ORANGE: RGBColor = RGBColor(255, 127, 14);

/// The abscissa of Figs. 13–14.
pub(crate) const TIME_LABEL: &str = "t, time from impact (ms)";
/// The ordinate of Fig. 13.
pub(crate) const FORCE_LABEL: &str = "force on the club (N)";
/// The ordinate of Fig. 14.
pub(crate) const TORQUE_LABEL: &str = "torque about the centre of mass (N m)";
/// The legend's names of the torques of Fig. 14.
pub(crate) const MOMENT_NAME: &str = "Mα, moment of force";
pub(crate) const TOTAL_NAME: &str = "Tα = I2,cm φ̈, total";

/// One instant of a motion: a pose and the force of the hands on the club.
pub(crate) trait Instant: Pose {
    /// Time, s.
    fn t_s(&self) -> f64;
    /// The force of the hands on the club, `(x, y)`, N.
    fn force_n(&self) -> (f64, f64);
    /// Its magnitude, N.
    fn force_magnitude_n(&self) -> f64;
}

impl Instant for Sample {
    fn t_s(&self) -> f64 {
        self.t_s
    }
    /// The theory's force (eqs. 52–55).
    fn force_n(&self) -> (f64, f64) {
        (self.force_x_n, self.force_y_n)
    }
    fn force_magnitude_n(&self) -> f64 {
        self.force_n
    }
}

impl Instant for Frame {
    fn t_s(&self) -> f64 {
        self.t_s
    }
    fn force_n(&self) -> (f64, f64) {
        (self.force_x_n, self.force_y_n)
    }
    fn force_magnitude_n(&self) -> f64 {
        self.force_n
    }
}

/// How the arms (hub → hands) are drawn.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Arms {
    /// At every pose drawn: the hub is fixed at the origin (a simulation).
    EveryPose,
    /// Once, to the hands at impact `(y, x)`: a recorded hub moves, and only its place at
    /// impact is the origin.
    AtImpact((f64, f64)),
    /// Not at all: there is no hub.
    None,
}

/// A pose of the club drawn over the motion, dashed, with its force arrow: the model's state
/// at impact beside a recording's.
#[derive(Debug, Clone)]
pub(crate) struct Overlay {
    /// The hands, `(y, x)`, m.
    pub hands: (f64, f64),
    /// The head, `(y, x)`, m.
    pub head: (f64, f64),
    /// The force of the hands on the club, `(x, y)`, N.
    pub force_n: (f64, f64),
    /// Its magnitude, N.
    pub force_magnitude_n: f64,
    /// The legend's words for it.
    pub label: String,
}

/// Figs. 10–12 of one motion.
pub(crate) struct PathSpec<'a, P> {
    /// The title.
    pub title: &'a str,
    /// The inputs under it (lines separated by `\n`); the clubs' interval is added.
    pub inputs: String,
    /// The instants, in time order.
    pub instants: &'a [P],
    /// Which instant is impact: the clubs are drawn at a fixed stride through it.
    pub impact: usize,
    /// Where the head is at impact, `(y, x)`, m (a black dot).
    pub impact_head: (f64, f64),
    /// What the legend calls the origin's dot: `hub`, or what the origin is without one.
    pub origin: &'a str,
    /// Whether the origin is the hub (a green dot) or only a reference point (none drawn).
    pub hub: bool,
    /// The arms.
    pub arms: Arms,
    /// What the legend calls the hands' point (`hands`, `grip`).
    pub hands_name: &'a str,
    /// The label of the `x` axis (up the image), which says where `x` is counted from.
    pub up_label: &'a str,
    /// The head's line of motion at impact, `x`, m, and its legend label.
    pub line: (f64, &'a str),
    /// The longest force arrow, m.
    pub arrow_m: f64,
    /// The model's state at impact, if any.
    pub overlay: Option<Overlay>,
}

/// Figs. 10–12: the club at intervals (hands → head, with the arms as [`Arms`] says), the
/// head's path, its line of motion at impact, and the force on the club as arrows at the
/// hands. Looking down on the swing plane as the paper does: `y` across, `x` up, equal scales.
pub(crate) fn path<DB: DrawingBackend, P: Instant>(
    root: &DrawingArea<DB, Shift>,
    spec: &PathSpec<'_, P>,
) -> Result<(), RenderError>
where
    DB::ErrorType: 'static,
{
    let instants = spec.instants;
    let n = instants.len();
    if n == 0 {
        return Err(RenderError::NoData {
            what: "the motion has no instants".into(),
        });
    }
    let theme = Theme::new(root);
    // Positions at a fixed stride through impact, so that impact is always drawn.
    let stride = n.div_ceil(PATH_POSITIONS).max(1);
    let picks: Vec<&P> = (0..n)
        .filter(|i| i.abs_diff(spec.impact) % stride == 0)
        .map(|i| &instants[i])
        .collect();
    let dt_ms = if n > 1 {
        1000.0 * (instants[n - 1].t_s() - instants[0].t_s()) / (n - 1) as f64
    } else {
        0.0
    };
    let f_max = picks
        .iter()
        .map(|p| p.force_magnitude_n())
        .chain(spec.overlay.as_ref().map(|o| o.force_magnitude_n))
        .filter(|f| f.is_finite())
        .fold(0.0_f64, f64::max);
    let m_per_n = if f_max > 0.0 {
        spec.arrow_m / f_max
    } else {
        0.0
    };
    let tip =
        |hands: (f64, f64), (fx, fy): (f64, f64)| (hands.0 + m_per_n * fy, hands.1 + m_per_n * fx);
    let hands = spec.hands_name;
    let mut entries = Vec::new();
    if spec.hub {
        entries.push(LegendEntry::new(Glyph::Dot(PAPER_GREEN), spec.origin));
    }
    match spec.arms {
        Arms::EveryPose => entries.push(LegendEntry::new(
            Glyph::Line(GREY),
            format!("arms: hub → {hands}"),
        )),
        Arms::AtImpact(_) => entries.push(LegendEntry::new(
            Glyph::Line(GREY),
            format!("arms at impact: hub → {hands}"),
        )),
        Arms::None => {}
    }
    entries.extend([
        LegendEntry::new(Glyph::Line(BLACK), format!("club: {hands} → head")),
        LegendEntry::new(Glyph::Circle(BLACK), hands),
        LegendEntry::new(Glyph::Line(PAPER_BLUE), "path of the club head"),
        LegendEntry::new(Glyph::Dot(BLACK), "impact"),
        LegendEntry::new(Glyph::Dashed(GREY), spec.line.1),
        LegendEntry::new(
            Glyph::Arrow(FORCE_ORANGE),
            format!("force at the {hands}: {} N", num(f_max, 0)),
        ),
        LegendEntry::new(
            Glyph::Arrow(WHITE),
            format!("(longest arrow, {} m)", num(spec.arrow_m, 2)),
        ),
    ]);
    if let Some(o) = &spec.overlay {
        entries.push(LegendEntry::new(Glyph::Dashed(PAPER_RED), o.label.clone()));
    }
    let plot = header_with_legend(
        root,
        &theme,
        (
            spec.title,
            &format!(
                "{}; club drawn every {} ms",
                spec.inputs,
                num(stride as f64 * dt_ms, 2)
            ),
        ),
        &entries,
    )?;
    let overlay_points: Vec<(f64, f64)> = spec
        .overlay
        .iter()
        .flat_map(|o| [o.hands, o.head, tip(o.hands, o.force_n)])
        .collect();
    let tips: Vec<(f64, f64)> = picks.iter().map(|p| tip(p.hands(), p.force_n())).collect();
    let drawn = || {
        instants
            .iter()
            .flat_map(|p| [p.hands(), p.head()])
            .chain(tips.iter().copied())
            .chain(overlay_points.iter().copied())
            .chain([(0.0, 0.0)])
    };
    let across = finite_span(drawn().map(|p| p.0));
    let up = finite_span(drawn().map(|p| p.1).chain([spec.line.0]));
    let (mut chart, (x0, x1)) = swing_plane_chart(
        &plot,
        &theme,
        (across, up),
        (0.05, spec.up_label),
        "no finite positions in the motion",
    )?;
    let line = theme.line();
    chart.draw_series(DashedLineSeries::new(
        [(x0, spec.line.0), (x1, spec.line.0)],
        theme.px(8.0),
        theme.px(5.0),
        GREY.stroke_width(line),
    ))?;
    match spec.arms {
        Arms::EveryPose => draw_clubs(&mut chart, &theme, &picks, true)?,
        Arms::AtImpact(at) => {
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(0.0, 0.0), at],
                GREY.stroke_width(line),
            )))?;
            draw_clubs(&mut chart, &theme, &picks, false)?;
        }
        Arms::None => draw_clubs(&mut chart, &theme, &picks, false)?,
    }
    chart.draw_series(LineSeries::new(
        instants
            .iter()
            .map(|p| p.head())
            .filter(|p| p.0.is_finite() && p.1.is_finite()),
        PAPER_BLUE.stroke_width(line),
    ))?;
    let hands_style = ShapeStyle::from(BLACK).stroke_width(line);
    chart.draw_series(
        picks
            .iter()
            .map(|p| Circle::new(p.hands(), theme.px(4.0), hands_style)),
    )?;
    let force = FORCE_ORANGE.stroke_width(line);
    for (p, t) in picks.iter().zip(&tips) {
        arrow(&mut chart, (p.hands(), *t), force)?;
    }
    if let Some(o) = &spec.overlay {
        let style = PAPER_RED.stroke_width(line);
        for segment in [[(0.0, 0.0), o.hands], [o.hands, o.head]] {
            chart.draw_series(DashedLineSeries::new(
                segment,
                theme.px(6.0),
                theme.px(4.0),
                style,
            ))?;
        }
        arrow(&mut chart, (o.hands, tip(o.hands, o.force_n)), style)?;
    }
    chart.draw_series(std::iter::once(Circle::new(
        spec.impact_head,
        theme.px(7.0),
        BLACK.filled(),
    )))?;
    if spec.hub {
        draw_hub(&mut chart, &theme)?;
    }
    Ok(())
}
