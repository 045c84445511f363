//! Figures drawn from a recorded swing (Figs. 10–14 from its inverse dynamics).
//!
//! The same figures as a simulation's ([`super::simulation`]), from the frames of
//! `POST /inverse` within [`WINDOW_S`] of impact, with the values at impact marked: the
//! estimator's as dots with a bar of ± one standard error, and, where a hub identified the
//! model's inputs, the model's own values for that swing as hollow squares (a dashed club in
//! the path). Time is counted from the impact frame.

use std::ops::Range;

use plotters::coord::Shift;
use plotters::prelude::*;

use nearimpact_solver::recorded::{Analysis, CutoffSource, DetectedBy, Frame, ModelComparison};

use super::draw::{
    curves_of, finite_span, line_figure, num, padded, significant_decimals, small_length_text,
    speed_text, with_error, Axes, Curve, CurveStyle, Glyph, LegendEntry, Series, GREY, PAPER_BLUE,
    PAPER_RED, X_FROM_HUB_LABEL, Y_PAD,
};
use super::motion::{
    self, Arms, Overlay, PathSpec, FORCE_LABEL, MOMENT_NAME, TIME_LABEL, TORQUE_LABEL, TOTAL_NAME,
};
use super::simulation::ARROW_FRACTION;
use crate::error::RenderError;

/// The figures show the frames within this time of impact, s: `0.05`.
pub const WINDOW_S: f64 = 0.05;
/// Most points drawn for one curve of a line figure; a longer window shows every n-th frame.
pub const MAX_CURVE_POINTS: usize = 2000;

/// Frames this many periods of the filter's cutoff (`1 / f_c`) from the ends of the
/// recording, and at least the differences' 2 frames, feel the ends: the line figures' range
/// is set without them, and their lines are cut where they leave it.
const EDGE_PERIODS: f64 = 1.0;

/// The frames drawn and what marks impact among them.
struct Window<'a> {
    frames: &'a [Frame],
    /// The impact frame, an index into `frames`.
    impact: usize,
    /// The impact's time on the recording's clock, s.
    t_impact_s: f64,
    /// The times, s, between which the frames are clear of the recording's ends.
    clear_s: (f64, f64),
    /// That margin, s.
    edge_s: f64,
}

impl<'a> Window<'a> {
    fn new(a: &'a Analysis) -> Result<Window<'a>, RenderError> {
        let t_impact_s = a.impact.t_s;
        if a.frames.is_empty() || !t_impact_s.is_finite() {
            return Err(RenderError::NoData {
                what: "the recording's analysis has no frames".into(),
            });
        }
        // Half a frame of slack, so that rounding of the times keeps a frame at the edge.
        let n = a.frames.len();
        let dt = if n > 1 {
            (a.frames[n - 1].t_s - a.frames[0].t_s) / (n - 1) as f64
        } else {
            0.0
        };
        let reach = WINDOW_S + 0.5 * dt.abs();
        let first = a
            .frames
            .partition_point(|f| f.t_s < t_impact_s - reach)
            .min(n - 1);
        let last = a.frames.partition_point(|f| f.t_s <= t_impact_s + reach);
        let frames = &a.frames[first..last.max(first + 1)];
        let impact = frames
            .iter()
            .position(|f| f.frame == a.impact.frame)
            .unwrap_or_else(|| {
                (0..frames.len())
                    .min_by(|&i, &j| {
                        let d = |k: usize| (frames[k].t_s - t_impact_s).abs();
                        d(i).total_cmp(&d(j))
                    })
                    .unwrap_or(0)
            });
        let edge_s = a
            .filter
            .cutoff_hz
            .map_or(0.0, |f| EDGE_PERIODS / f)
            .max(2.0 * dt.abs());
        let clear_s = (
            a.frames[0].t_s + edge_s * (1.0 - 1e-9),
            a.frames[n - 1].t_s - edge_s * (1.0 - 1e-9),
        );
        Ok(Window {
            frames,
            impact,
            t_impact_s,
            clear_s,
            edge_s,
        })
    }

    /// The frames a line figure draws: every frame, or every n-th through impact when there
    /// are more than [`MAX_CURVE_POINTS`]; and the range of them clear of the recording's
    /// ends.
    fn curve_frames(&self) -> (Vec<Frame>, Range<usize>) {
        let stride = self.frames.len().div_ceil(MAX_CURVE_POINTS).max(1);
        let frames: Vec<Frame> = self
            .frames
            .iter()
            .enumerate()
            .filter(|(i, _)| i.abs_diff(self.impact) % stride == 0)
            .map(|(_, f)| *f)
            .collect();
        let first = frames.partition_point(|f| f.t_s < self.clear_s.0);
        let last = frames.partition_point(|f| f.t_s <= self.clear_s.1);
        (frames, first..last.max(first))
    }

    /// The line curves of `series` and, when some of their values near the recording's ends
    /// lie beyond the range the rest and the `marks` set, a line saying so.
    fn curves(&self, series: &[Series<'_, Frame>], marks: &[Curve]) -> (Vec<Curve>, String) {
        let (frames, clear) = self.curve_frames();
        let within: Vec<Series<'_, Frame>> = series
            .iter()
            .map(|(c, _, v)| (*c, CurveStyle::SolidWithin(clear.clone()), *v))
            .collect();
        let curves = curves_of(&frames, self.time_ms(), &within);
        // The panel's range, as `line_panel` sets it.
        let range = finite_span(curves.iter().chain(marks).flat_map(Curve::ordinates))
            .map(|span| padded(span, Y_PAD));
        let beyond = range.is_some_and(|r| {
            curves
                .iter()
                .flat_map(|c| &c.points)
                .any(|p| p.1.is_finite() && !r.contains(&p.1) && p.1 != r.end)
        });
        let note = if beyond {
            format!(
                "\nlines leave the panel within {} ms of the recording's ends, where the \
                 filter and the differences run out of frames",
                num(1000.0 * self.edge_s, 1)
            )
        } else {
            String::new()
        };
        (curves, note)
    }

    /// A frame's time from impact, ms.
    fn time_ms(&self) -> impl Fn(&Frame) -> f64 {
        let t0 = self.t_impact_s;
        move |f| 1000.0 * (f.t_s - t0)
    }
}

/// The frame rate, Hz, from the frames' times.
fn rate_hz(a: &Analysis) -> Option<f64> {
    let n = a.frames.len();
    let span = a.frames.last()?.t_s - a.frames.first()?.t_s;
    (n > 1 && span > 0.0).then(|| (n - 1) as f64 / span)
}

/// The model's comparison, where a hub identified a swing the model can make.
fn model_of(a: &Analysis) -> Option<&ModelComparison> {
    a.identification.as_ref()?.model.as_ref().ok()
}

/// The lines of inputs under the title: the recording and its filter; the impact and the
/// estimator; with a hub, the identified swing and the model's agreement.
fn inputs(a: &Analysis) -> String {
    let rate = rate_hz(a).map_or_else(|| "one frame".to_owned(), |r| format!("{} Hz", num(r, 1)));
    let space = match &a.plane {
        Some(p) => format!(
            "3-D, swing plane fitted (RMS {} out of it)",
            small_length_text(p.rms_out_of_plane_m)
        ),
        None => "2-D, in the swing plane".to_owned(),
    };
    let filter = match (a.filter.cutoff_hz, a.filter.chosen_by) {
        (None, _) | (_, CutoffSource::Unfiltered) => "no filter".to_owned(),
        (Some(f), source) => {
            let how = match source {
                CutoffSource::Given => "given",
                CutoffSource::ResidualAnalysis => "by residual analysis",
                CutoffSource::HighestCutoff => "the highest: no noise measured",
                CutoffSource::LowestCutoff => "the lowest: mostly noise",
                CutoffSource::Unfiltered => "none",
            };
            format!("low-pass {} Hz ({how})", num(f, 1))
        }
    };
    let i = &a.impact;
    let detected = match i.detected_by {
        DetectedBy::Contact => "ball contact",
        DetectedBy::PeakSpeed => "peak head speed",
        DetectedBy::Given => "given",
    };
    let mut lines = vec![
        format!("{rate}, {} frames, {space}; {filter}", a.frames.len()),
        format!(
            "impact at t = {} s ({detected}), v = {}; values at impact by {} ({})",
            num(i.t_s, 4),
            speed_text(i.club_speed_m_s),
            i.estimator.replace('_', " "),
            i.basis.as_str().replace('_', "-"),
        ),
    ];
    if let Some(id) = &a.identification {
        let s = &id.identified;
        let opt = |v: Option<f64>, d| v.map_or_else(|| "none".to_owned(), |v| num(v, d));
        let model = match &id.model {
            Ok(c) => {
                let e = 100.0 * c.agreement.error;
                format!(
                    "the model's E = {} %",
                    num(e, significant_decimals(e, 2).max(1))
                )
            }
            Err(e) => format!("the model cannot make it ({})", e.parameter()),
        };
        lines.push(format!(
            "identified: δ = {} m, ξ = {}, y/y_max = {}; {model}",
            num(s.delta_m, 4),
            opt(s.xi, 3),
            opt(s.y_frac, 3),
        ));
    }
    lines.join("\n")
}

/// A value at impact with its standard error, as the legend writes it.
fn with_se(name: &str, value: f64, se: f64, unit: &str) -> String {
    format!("{name} at impact: {} {unit}", with_error(value, se))
}

/// One point at impact (`t = 0`) of `color` drawn as `style`.
fn at_impact(color: RGBColor, style: CurveStyle, value: f64) -> Curve {
    Curve {
        color,
        points: vec![(0.0, value)],
        style,
    }
}

/// The dashed line at impact and its legend entry.
fn impact_line(a: &Analysis) -> (Curve, LegendEntry) {
    (
        at_impact(GREY, CurveStyle::Vertical, 0.0),
        LegendEntry::new(
            Glyph::Dashed(GREY),
            format!("impact, t = {} s", num(a.impact.t_s, 4)),
        ),
    )
}

/// Fig. 14 from a recording: `Mα`, `Kα` and `Tα` of every frame (lines), the values at
/// impact with ± 1 SE (dots), and the model's (squares).
pub(crate) fn torques<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    a: &Analysis,
) -> Result<(), RenderError>
where
    DB::ErrorType: 'static,
{
    let window = Window::new(a)?;
    let i = &a.impact;
    let u = &i.uncertainty;
    let series: [Series<Frame>; 3] = [
        (PAPER_RED, CurveStyle::Solid, &|f| f.moment_of_force_n_m),
        (PAPER_BLUE, CurveStyle::Solid, &|f| f.k_alpha_n_m),
        (BLACK, CurveStyle::Solid, &|f| f.club_torque_n_m),
    ];
    let mut marks = Vec::new();
    let mut entries = vec![
        LegendEntry::new(Glyph::Line(PAPER_RED), MOMENT_NAME),
        LegendEntry::new(Glyph::Line(PAPER_BLUE), "Kα = Tα − Mα, couple"),
        LegendEntry::new(Glyph::Line(BLACK), TOTAL_NAME),
    ];
    for (color, name, value, se) in [
        (
            PAPER_RED,
            "Mα",
            i.moment_of_force_n_m,
            u.moment_of_force_n_m,
        ),
        (PAPER_BLUE, "Kα", i.k_alpha_n_m, u.k_alpha_n_m),
        (BLACK, "Tα", i.club_torque_n_m, u.club_torque_n_m),
    ] {
        marks.push(at_impact(color, CurveStyle::ErrorBar(vec![se]), value));
        entries.push(LegendEntry::new(
            Glyph::ErrorBar(color),
            with_se(name, value, se, "N m"),
        ));
    }
    if let Some(c) = model_of(a) {
        let s = &c.state;
        let values = [
            (PAPER_RED, "Mα", s.moment_of_force_n_m),
            (PAPER_BLUE, "Kα", s.k_alpha_n_m),
            (BLACK, "Tα", s.club_torque_n_m),
        ];
        model_squares(values, "N m", &mut marks, &mut entries);
    }
    over_time(
        root,
        a,
        (
            "Torques about the club's centre of mass, recorded (Fig. 14)",
            TORQUE_LABEL,
        ),
        (&window, &series),
        marks,
        entries,
    )
}

/// The model's values at impact as squares, with their legend entries, in `unit`.
fn model_squares(
    values: [(RGBColor, &str, f64); 3],
    unit: &str,
    marks: &mut Vec<Curve>,
    entries: &mut Vec<LegendEntry>,
) {
    for (color, name, value) in values {
        marks.push(at_impact(color, CurveStyle::Squares, value));
        entries.push(LegendEntry::new(
            Glyph::Square(color),
            format!("{name}, model: {} {unit}", num(value, 1)),
        ));
    }
}

/// A figure over time from a recording, titled and its y axis labelled: the frames' `series`
/// (lines) in the `window`, the `marks` at impact, and the impact line; `entries` is the
/// legend so far.
fn over_time<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    a: &Analysis,
    (title, y_label): (&str, &str),
    (window, series): (&Window, &[Series<Frame>]),
    marks: Vec<Curve>,
    mut entries: Vec<LegendEntry>,
) -> Result<(), RenderError>
where
    DB::ErrorType: 'static,
{
    let (line, entry) = impact_line(a);
    let (frames, note) = window.curves(series, &marks);
    // The impact line first, under the marks it runs through.
    let curves: Vec<Curve> = std::iter::once(line).chain(frames).chain(marks).collect();
    entries.push(entry);
    line_figure(
        root,
        (title, &(inputs(a) + &note)),
        &entries,
        Axes {
            x_label: TIME_LABEL,
            y_label,
        },
        &curves,
    )
}

/// Fig. 13 from a recording: the force of the hands on the club, `F_x`, `F_y` and `|F|` of
/// every frame (lines), at impact (dots; `|F|` with ± 1 SE), and the model's (squares).
pub(crate) fn forces<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    a: &Analysis,
) -> Result<(), RenderError>
where
    DB::ErrorType: 'static,
{
    let window = Window::new(a)?;
    let i = &a.impact;
    let series: [Series<Frame>; 3] = [
        (PAPER_BLUE, CurveStyle::Solid, &|f| f.force_x_n),
        (PAPER_RED, CurveStyle::Solid, &|f| f.force_y_n),
        (BLACK, CurveStyle::Solid, &|f| f.force_n),
    ];
    let mut marks = vec![
        at_impact(PAPER_BLUE, CurveStyle::ErrorBar(vec![0.0]), i.force_x_n),
        at_impact(PAPER_RED, CurveStyle::ErrorBar(vec![0.0]), i.force_y_n),
        at_impact(
            BLACK,
            CurveStyle::ErrorBar(vec![i.uncertainty.force_n]),
            i.force_n,
        ),
    ];
    let mut entries = vec![
        LegendEntry::new(Glyph::Line(PAPER_BLUE), "F_x, recorded"),
        LegendEntry::new(Glyph::Line(PAPER_RED), "F_y, recorded"),
        LegendEntry::new(Glyph::Line(BLACK), "|F|, recorded"),
        LegendEntry::new(
            Glyph::Dot(PAPER_BLUE),
            format!("F_x at impact: {} N", num(i.force_x_n, 1)),
        ),
        LegendEntry::new(
            Glyph::Dot(PAPER_RED),
            format!("F_y at impact: {} N", num(i.force_y_n, 1)),
        ),
        LegendEntry::new(
            Glyph::ErrorBar(BLACK),
            with_se("|F|", i.force_n, i.uncertainty.force_n, "N"),
        ),
    ];
    if let Some(c) = model_of(a) {
        let s = &c.state;
        let values = [
            (PAPER_BLUE, "F_x", s.force_x_n),
            (PAPER_RED, "F_y", s.force_y_n),
            (BLACK, "|F|", s.force_n),
        ];
        model_squares(values, "N", &mut marks, &mut entries);
    }
    over_time(
        root,
        a,
        (
            "Force on the club at the grip, recorded (Fig. 13)",
            FORCE_LABEL,
        ),
        (&window, &series),
        marks,
        entries,
    )
}

/// Figs. 10–12 from a recording: the shaft at intervals, the head's path, its line of motion
/// at impact, the force arrows at the grip; with a hub, the arms at impact and the model's
/// club and force at impact, dashed.
pub(crate) fn path<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    a: &Analysis,
) -> Result<(), RenderError>
where
    DB::ErrorType: 'static,
{
    let window = Window::new(a)?;
    let i = &a.impact;
    let hub = a.identification.is_some();
    let line_x = i.head_x_m;
    let line_label = if hub {
        format!("head's line at impact, x = x_L = {} m", num(line_x, 3))
    } else {
        format!("head's line at impact, x = {} m", num(line_x, 3))
    };
    let overlay = model_of(a).map(|c| {
        let s = &c.state;
        Overlay {
            hands: (s.hands_y_m, s.hands_x_m),
            head: (s.head_y_m, s.head_x_m),
            force_n: (s.force_x_n, s.force_y_n),
            force_magnitude_n: s.force_n,
            label: format!("model at impact: {} N", num(s.force_n, 0)),
        }
    });
    motion::path(
        root,
        &PathSpec {
            title: "Club path near impact, recorded (Figs. 10–12)",
            inputs: inputs(a),
            instants: window.frames,
            impact: window.impact,
            impact_head: (i.head_y_m, i.head_x_m),
            origin: if hub {
                "hub at impact"
            } else {
                "grip at impact"
            },
            hub,
            arms: if hub {
                Arms::AtImpact((i.hands_y_m, i.hands_x_m))
            } else {
                Arms::None
            },
            hands_name: "grip",
            up_label: if hub {
                X_FROM_HUB_LABEL
            } else {
                "x, from the grip at impact towards the head's line (m)"
            },
            line: (line_x, &line_label),
            arrow_m: ARROW_FRACTION * line_x.abs(),
            overlay,
        },
    )
}
