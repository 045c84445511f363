//! Figures drawn from a sweep of impact states over `y / y_max` (Figs. 3–9).
//!
//! A sweep holds rows at one speed and one `δ`, for one or more `ξ`, in any order; the rows
//! are grouped into one curve per `ξ` (in order of first appearance) and sorted by `y / y_max`.

use plotters::coord::Shift;
use plotters::prelude::*;

use nearimpact_solver::{ImpactState, Model};

use super::draw::{
    curve_color, curves_of, draw_clubs, draw_hub, finite_span, header_with_legend, line_figure,
    line_panel, num, speed_text, swing_plane_chart, Axes, Curve, CurveStyle, Glyph, LegendEntry,
    Pose, Series, Theme, GREY, M_PER_IN, PAPER_BLUE, PAPER_GREEN, PAPER_RED, X_FROM_HUB_LABEL,
};
use crate::error::RenderError;

/// Two rows belong to one sweep when their speeds and `δ` agree to this relative tolerance.
const SAME_SWEEP_REL: f64 = 1e-9;
/// Most curves named one by one in a legend; beyond it the legend names the first and last.
const MAX_LEGEND_CURVES: usize = 12;
/// Poses drawn in Fig. 3.
const GEOMETRY_POSES: usize = 7;

/// The label of the abscissa of Figs. 4–9.
pub(crate) const Y_FRAC_LABEL: &str = "y / y_max (position along the accessible target line)";

/// The rows of one `ξ`, sorted by `y / y_max`.
struct XiCurve<'a> {
    xi: f64,
    rows: Vec<&'a ImpactState>,
}

/// A validated sweep.
struct Sweep<'a> {
    curves: Vec<XiCurve<'a>>,
    first: &'a ImpactState,
    /// The swing to mark, at the sweep's speed and `δ`.
    mark: Option<&'a ImpactState>,
}

impl<'a> Sweep<'a> {
    fn new(rows: &'a [ImpactState]) -> Result<Sweep<'a>, RenderError> {
        Sweep::marked(rows, None)
    }

    /// A sweep with a swing to mark, which must share its speed and `δ`.
    fn marked(
        rows: &'a [ImpactState],
        mark: Option<&'a ImpactState>,
    ) -> Result<Sweep<'a>, RenderError> {
        let Some(first) = rows.first() else {
            return Err(RenderError::NoData {
                what: "the sweep has no rows".into(),
            });
        };
        for (field, v) in [
            ("club_speed_m_s", first.club_speed_m_s),
            ("delta_m", first.delta_m),
        ] {
            if !v.is_finite() {
                return Err(RenderError::NoData {
                    what: format!("the sweep's {field} is not finite"),
                });
            }
        }
        for r in rows.iter().chain(mark) {
            for (field, a, b) in [
                ("club_speed_m_s", first.club_speed_m_s, r.club_speed_m_s),
                ("delta_m", first.delta_m, r.delta_m),
            ] {
                let same = (a - b).abs() <= SAME_SWEEP_REL * a.abs().max(b.abs());
                // NaN compares false, so a NaN speed or δ is a mixed sweep too.
                if !same {
                    return Err(RenderError::MixedSweep {
                        field,
                        first: a,
                        other: b,
                    });
                }
            }
        }
        let mut curves: Vec<XiCurve<'a>> = Vec::new();
        for r in rows {
            match curves.iter_mut().find(|c| c.xi.to_bits() == r.xi.to_bits()) {
                Some(c) => c.rows.push(r),
                None => curves.push(XiCurve {
                    xi: r.xi,
                    rows: vec![r],
                }),
            }
        }
        for c in &mut curves {
            c.rows.sort_by(|a, b| a.y_frac.total_cmp(&b.y_frac));
        }
        Ok(Sweep {
            curves,
            first,
            mark,
        })
    }

    /// The line of inputs under the title.
    fn inputs(&self) -> String {
        let s = self.first;
        format!(
            "v = {}, δ = {} m ({} in), x_L = {} m, y_max = {} m",
            speed_text(s.club_speed_m_s),
            num(s.delta_m, 4),
            num(s.delta_m / M_PER_IN, 2),
            num(s.hub_to_line_m, 3),
            num(s.y_max_m, 3),
        )
    }

    /// The curve whose `ξ` is closest to 1, the paper's circular path.
    fn nearest_circle(&self) -> &XiCurve<'a> {
        self.curves
            .iter()
            .min_by(|a, b| (a.xi - 1.0).abs().total_cmp(&(b.xi - 1.0).abs()))
            .unwrap_or(&self.curves[0])
    }

    /// One curve of `value` per `ξ`, dashed where the state is unrealizable; then the marked
    /// swing, drawn last so that no curve hides it.
    fn per_xi(&self, value: impl Fn(&ImpactState) -> f64) -> Vec<Curve> {
        let n = self.curves.len();
        let curves = self.curves.iter().enumerate().map(|(i, c)| Curve {
            color: curve_color(i, n),
            points: c.rows.iter().map(|r| (r.y_frac, value(r))).collect(),
            style: CurveStyle::SolidWhere(c.rows.iter().map(|r| r.realizable).collect()),
        });
        let mark = self.mark.map(|m| Curve {
            color: BLACK,
            points: vec![(m.y_frac, value(m))],
            style: CurveStyle::Marker,
        });
        curves.chain(mark).collect()
    }

    /// The legend of [`Sweep::per_xi`] curves.
    fn xi_legend(&self) -> Vec<LegendEntry> {
        let n = self.curves.len();
        let mut entries: Vec<LegendEntry> = self
            .curves
            .iter()
            .enumerate()
            .filter(|(i, _)| n <= MAX_LEGEND_CURVES || *i == 0 || *i == n - 1)
            .map(|(i, c)| {
                LegendEntry::new(
                    Glyph::Line(curve_color(i, n)),
                    format!("ξ = {}", xi_label(c.xi)),
                )
            })
            .collect();
        if n > MAX_LEGEND_CURVES {
            entries.insert(
                1,
                LegendEntry::new(Glyph::Dot(GREY), format!("… {} curves in all", n)),
            );
        }
        if let Some(m) = self.mark {
            entries.push(LegendEntry::new(
                Glyph::Dot(BLACK),
                format!(
                    "this swing: ξ = {}, y/y_max = {}",
                    xi_label(m.xi),
                    num(m.y_frac, 2)
                ),
            ));
        }
        entries.push(LegendEntry::new(
            Glyph::Dashed(BLACK),
            "dashed: unrealizable",
        ));
        entries.push(LegendEntry::new(Glyph::Dashed(WHITE), "(θ̈ > 0 or φ̈ < 0)"));
        entries
    }
}

/// `ξ` with at least one decimal, as the paper prints it (`1.0`, `1.05`).
fn xi_label(xi: f64) -> String {
    let s = num(xi, 3);
    if s.contains('.') {
        s
    } else {
        format!("{s}.0")
    }
}

/// Fig. 3: the poses of the double pendulum with the head on the target line, hands ahead of
/// the head. Drawn as the paper does, looking down on the swing plane with the target line
/// running left to right: `y` across, `x` up, one metre as long on both axes.
pub(crate) fn geometry<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    _model: &Model,
    rows: &[ImpactState],
) -> Result<(), RenderError>
where
    DB::ErrorType: 'static,
{
    let sweep = Sweep::new(rows)?;
    let theme = Theme::new(root);
    // The pose does not depend on ξ or the speed: any one curve has every position.
    let curve = &sweep.curves[0].rows;
    let k = GEOMETRY_POSES.min(curve.len());
    let mut picks: Vec<&ImpactState> = (0..k)
        .map(|i| {
            curve[if k > 1 {
                i * (curve.len() - 1) / (k - 1)
            } else {
                0
            }]
        })
        .collect();
    picks.dedup_by(|a, b| std::ptr::eq(*a, *b));
    let s = sweep.first;
    let entries = [
        LegendEntry::new(Glyph::Dot(PAPER_GREEN), "hub (fixed pivot)"),
        LegendEntry::new(Glyph::Line(GREY), "arms: hub → hands"),
        LegendEntry::new(Glyph::Line(BLACK), "club: hands → head"),
        LegendEntry::new(Glyph::Dot(PAPER_RED), "hands"),
        LegendEntry::new(Glyph::Dot(PAPER_BLUE), "club head"),
        LegendEntry::new(Glyph::Dashed(PAPER_RED), "path of the hands"),
        LegendEntry::new(Glyph::Line(GREY), "target line x = x_L"),
        LegendEntry::new(Glyph::Thick(PAPER_BLUE), "accessible: 0 ≤ y ≤ y_max"),
    ];
    let plot = header_with_legend(
        root,
        &theme,
        (
            "Where the club head can meet the target line (Fig. 3)",
            &format!(
                "{} — hands (red) always ahead of the head (blue)",
                sweep.inputs()
            ),
        ),
        &entries,
    )?;
    let across = finite_span(
        curve
            .iter()
            .flat_map(|r| [r.hands_y_m, r.head_y_m])
            .chain([0.0, s.y_max_m]),
    );
    let up = finite_span(
        curve
            .iter()
            .map(|r| r.hands_x_m)
            .chain([0.0, s.hub_to_line_m]),
    );
    let (mut chart, (x0, x1)) = swing_plane_chart(
        &plot,
        &theme,
        (across, up),
        (0.08, X_FROM_HUB_LABEL),
        "no finite positions in the sweep",
    )?;
    let line = theme.line();
    chart.draw_series(std::iter::once(PathElement::new(
        vec![(x0, s.hub_to_line_m), (x1, s.hub_to_line_m)],
        GREY.stroke_width(line),
    )))?;
    chart.draw_series(std::iter::once(PathElement::new(
        vec![(0.0, s.hub_to_line_m), (s.y_max_m, s.hub_to_line_m)],
        PAPER_BLUE.mix(0.5).stroke_width(3 * line),
    )))?;
    draw_clubs(&mut chart, &theme, &picks, true)?;
    chart.draw_series(DashedLineSeries::new(
        curve.iter().map(|r| r.hands()),
        theme.px(6.0),
        theme.px(4.0),
        PAPER_RED.stroke_width(line),
    ))?;
    let dot = theme.px(5.0);
    chart.draw_series(
        picks
            .iter()
            .map(|r| Circle::new(r.hands(), dot, PAPER_RED.filled())),
    )?;
    chart.draw_series(
        picks
            .iter()
            .map(|r| Circle::new(r.head(), dot, PAPER_BLUE.filled())),
    )?;
    draw_hub(&mut chart, &theme)
}

/// Fig. 4: `θ̇` and `φ̇` against `y / y_max`. At impact they depend on the speed and the pose
/// only (eq. 15), not on `ξ`, so one curve of the sweep draws them.
pub(crate) fn angular_speeds<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    _model: &Model,
    rows: &[ImpactState],
) -> Result<(), RenderError>
where
    DB::ErrorType: 'static,
{
    let sweep = Sweep::new(rows)?;
    line_figure(
        root,
        (
            "Angular speeds at impact (Fig. 4)",
            &format!("{} — independent of ξ", sweep.inputs()),
        ),
        &[
            LegendEntry::new(Glyph::Line(PAPER_BLUE), "φ̇, the club"),
            LegendEntry::new(Glyph::Line(PAPER_RED), "θ̇, the arms"),
        ],
        Axes {
            x_label: Y_FRAC_LABEL,
            y_label: "angular speed (rad/s)",
        },
        &curves_of(
            &sweep.curves[0].rows,
            |r| r.y_frac,
            &[
                (PAPER_BLUE, CurveStyle::Solid, &|r| r.phi_dot_rad_s),
                (PAPER_RED, CurveStyle::Solid, &|r| r.theta_dot_rad_s),
            ],
        ),
    )
}

/// Two stacked panels of per-`ξ` curves with a shared legend, and the marked swing if any.
fn two_panels<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    (title, sweep): (&str, Sweep<'_>),
    top: (&str, fn(&ImpactState) -> f64),
    bottom: (&str, fn(&ImpactState) -> f64),
) -> Result<(), RenderError>
where
    DB::ErrorType: 'static,
{
    let theme = Theme::new(root);
    let plot = header_with_legend(root, &theme, (title, &sweep.inputs()), &sweep.xi_legend())?;
    let (_, h) = plot.dim_in_pixel();
    let (upper, lower) = plot.split_vertically(h / 2);
    for (panel, (y_label, value)) in [(&upper, top), (&lower, bottom)] {
        line_panel(
            panel,
            &theme,
            Axes {
                x_label: Y_FRAC_LABEL,
                y_label,
            },
            &sweep.per_xi(value),
        )?;
    }
    Ok(())
}

/// Figs. 5–6: `φ̈` (top) and `θ̈` (bottom) per `ξ`, dashed where unrealizable, `mark` dotted.
pub(crate) fn angular_accelerations<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    rows: &[ImpactState],
    mark: Option<&ImpactState>,
) -> Result<(), RenderError>
where
    DB::ErrorType: 'static,
{
    two_panels(
        root,
        (
            "Angular accelerations at impact (Figs. 5–6)",
            Sweep::marked(rows, mark)?,
        ),
        ("φ̈, the club (rad/s²)", |r| r.phi_ddot_rad_s2),
        ("θ̈, the arms (rad/s²)", |r| r.theta_ddot_rad_s2),
    )
}

/// Figs. 7–8: `Kα` (top) and `Kθ` (bottom) per `ξ`, dashed where unrealizable, `mark` dotted.
pub(crate) fn couples<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    rows: &[ImpactState],
    mark: Option<&ImpactState>,
) -> Result<(), RenderError>
where
    DB::ErrorType: 'static,
{
    two_panels(
        root,
        (
            "Couples required at impact (Figs. 7–8)",
            Sweep::marked(rows, mark)?,
        ),
        ("Kα, at the hands (N m)", |r| r.k_alpha_n_m),
        ("Kθ, at the hub (N m)", |r| r.k_theta_n_m),
    )
}

/// Fig. 9: the terms of eq. 51 at the sweep's `ξ` closest to 1 — `B φ̈` (line, from the model's
/// `B`) against the sum of the Euler and centrifugal torques and `Kα` (open circles).
pub(crate) fn handle_torques<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    model: &Model,
    rows: &[ImpactState],
) -> Result<(), RenderError>
where
    DB::ErrorType: 'static,
{
    let sweep = Sweep::new(rows)?;
    let curve = sweep.nearest_circle();
    let rows = &curve.rows;
    let squaring = rows.iter().any(|r| r.squaring_torque_n_m != 0.0);
    let mut entries = vec![
        LegendEntry::new(Glyph::Line(BLACK), "B φ̈, total"),
        LegendEntry::new(Glyph::Line(PAPER_RED), "Euler: −C θ̈ cos α"),
        LegendEntry::new(Glyph::Line(PAPER_GREEN), "centrifugal: C θ̇² sin α"),
        LegendEntry::new(Glyph::Line(PAPER_BLUE), "couple Kα"),
    ];
    if squaring {
        entries.push(LegendEntry::new(
            Glyph::Line(PALETTE_PURPLE),
            "squaring: −Is (φ̈ − θ̈)",
        ));
    }
    entries.push(LegendEntry::new(Glyph::Circle(BLACK), "sum of the terms"));
    let b = model.b_kg_m2();
    let total = |r: &&ImpactState| b * r.phi_ddot_rad_s2;
    let euler = |r: &&ImpactState| r.euler_torque_n_m;
    let centrifugal = |r: &&ImpactState| r.centrifugal_torque_n_m;
    let couple = |r: &&ImpactState| r.k_alpha_n_m;
    let face = |r: &&ImpactState| r.squaring_torque_n_m;
    // eq. 51 (with the section IX.C term): B φ̈ = −C cos α θ̈ + C sin α θ̇² + Kα − Is (φ̈ − θ̈)
    let sum = |r: &&ImpactState| {
        r.euler_torque_n_m + r.centrifugal_torque_n_m + r.k_alpha_n_m + r.squaring_torque_n_m
    };
    let mut series: Vec<Series<&ImpactState>> = vec![
        (BLACK, CurveStyle::Solid, &total),
        (PAPER_RED, CurveStyle::Solid, &euler),
        (PAPER_GREEN, CurveStyle::Solid, &centrifugal),
        (PAPER_BLUE, CurveStyle::Solid, &couple),
    ];
    if squaring {
        series.push((PALETTE_PURPLE, CurveStyle::Solid, &face));
    }
    series.push((BLACK, CurveStyle::Circles, &sum));
    line_figure(
        root,
        (
            "Torques on the club in the frame of the hands, eq. 51 (Fig. 9)",
            &format!("{}, ξ = {}", sweep.inputs(), xi_label(curve.xi)),
        ),
        &entries,
        Axes {
            x_label: Y_FRAC_LABEL,
            y_label: "torque about the hands (N m)",
        },
        &curves_of(rows, |r| r.y_frac, &series),
    )
}

/// The colour of the face-squaring term, apart from the paper's four.
const PALETTE_PURPLE: RGBColor = RGBColor(148, 103, 189);
