//! Figures drawn from a simulation near impact (Figs. 10–14).

use plotters::coord::Shift;
use plotters::prelude::*;

use nearimpact_solver::{Sample, Simulation};

use super::draw::{
    curves_of, line_figure, num, speed_text, Axes, CurveStyle, Glyph, LegendEntry, Series,
    PAPER_BLUE, PAPER_RED, X_FROM_HUB_LABEL,
};
use super::motion::{
    self, Arms, PathSpec, FORCE_LABEL, MOMENT_NAME, TIME_LABEL, TORQUE_LABEL, TOTAL_NAME,
};
use crate::error::RenderError;

/// The longest force arrow, as a fraction of the hub-to-line distance.
pub(crate) const ARROW_FRACTION: f64 = 0.15;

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
/// path, the target line, and the force on the club as arrows at the hands.
pub(crate) fn path<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    sim: &Simulation,
) -> Result<(), RenderError>
where
    DB::ErrorType: 'static,
{
    let samples = samples(sim)?;
    let impact = (0..samples.len())
        .min_by(|&a, &b| samples[a].t_s.abs().total_cmp(&samples[b].t_s.abs()))
        .unwrap_or(0);
    let x_l = sim.impact.hub_to_line_m;
    motion::path(
        root,
        &PathSpec {
            title: "Club path near impact (Figs. 10–12)",
            inputs: inputs(sim),
            instants: samples,
            impact,
            impact_head: (sim.impact.head_y_m, sim.impact.head_x_m),
            origin: "hub",
            hub: true,
            arms: Arms::EveryPose,
            hands_name: "hands",
            up_label: X_FROM_HUB_LABEL,
            line: (x_l, "target line x = x_L"),
            arrow_m: ARROW_FRACTION * x_l,
            overlay: None,
        },
    )
}

/// The abscissa of Figs. 13–14: the time from impact, ms.
fn time_ms(s: &Sample) -> f64 {
    1000.0 * s.t_s
}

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
            y_label: FORCE_LABEL,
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
            LegendEntry::new(Glyph::Line(PAPER_RED), MOMENT_NAME),
            LegendEntry::new(Glyph::Line(PAPER_BLUE), "Kα, couple"),
            LegendEntry::new(Glyph::Line(BLACK), TOTAL_NAME),
            LegendEntry::new(Glyph::Circle(BLACK), "Mα + Kα (inverse dynamics)"),
        ],
        Axes {
            x_label: TIME_LABEL,
            y_label: TORQUE_LABEL,
        },
        &curves_of(samples, time_ms, &series),
    )
}
