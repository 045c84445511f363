//! Figures: every name renders, SVG is well-formed XML with the labels a reader needs, PNG
//! decodes at the asked size, the same request gives the same bytes, and bad requests are
//! typed errors.

mod common;

use std::sync::OnceLock;

use common::{paper_analysis, paper_fit, paper_simulation, state, sweep, PAPER_XI};
use nearimpact_render::{
    render, Endpoint, Figure, FigureData, ImageFormat, ImageSize, RenderError, MAX_SIDE_PX,
    MIN_SIDE_PX,
};
use nearimpact_solver::recorded::{analyze, Analysis, EstimatorChoice, InverseOptions};
use nearimpact_solver::{ErrorGrid, FitResult, ImpactState, Measured, Model, Simulation};

/// Real results for the paper's cases, computed once for all tests.
struct Inputs {
    model: Model,
    sweep: Vec<ImpactState>,
    simulation: Simulation,
    fit: FitResult,
    analysis: Analysis,
}

fn inputs() -> &'static Inputs {
    static INPUTS: OnceLock<Inputs> = OnceLock::new();
    INPUTS.get_or_init(|| {
        let model = Model::paper();
        Inputs {
            sweep: sweep(&model, &PAPER_XI, 41),
            simulation: paper_simulation(&model),
            fit: paper_fit(&model),
            analysis: paper_analysis(),
            model,
        }
    })
}

fn data(endpoint: Endpoint) -> FigureData<'static> {
    let i = inputs();
    match endpoint {
        Endpoint::Sweep => FigureData::Sweep {
            model: &i.model,
            rows: &i.sweep,
            mark: None,
        },
        Endpoint::Simulate => FigureData::Simulation(&i.simulation),
        Endpoint::Fit => FigureData::Fit {
            measured: &Measured::MACKENZIE,
            result: &i.fit,
        },
        Endpoint::Inverse => FigureData::Recording(&i.analysis),
    }
}

const ENDPOINTS: [Endpoint; 4] = [
    Endpoint::Sweep,
    Endpoint::Simulate,
    Endpoint::Fit,
    Endpoint::Inverse,
];

/// Every figure with every endpoint it is drawn from.
fn all_figures() -> impl Iterator<Item = (Endpoint, Figure)> {
    ENDPOINTS
        .iter()
        .flat_map(|e| e.figures().iter().map(move |f| (*e, *f)))
}

/// The figure drawn from the first endpoint that draws it.
fn svg(figure: Figure, size: ImageSize) -> String {
    svg_from(figure.endpoints()[0], figure, size)
}

fn svg_from(endpoint: Endpoint, figure: Figure, size: ImageSize) -> String {
    let bytes = render(figure, data(endpoint), ImageFormat::Svg, size).unwrap();
    String::from_utf8(bytes).expect("SVG is UTF-8")
}

/// A `<text>` element: its anchor point, its anchor kind, and its content.
struct Text {
    x: f64,
    y: f64,
    anchor: String,
    content: String,
}

/// Parses the SVG as XML (panicking if it is not well-formed) and returns its texts.
fn texts(svg: &str) -> Vec<Text> {
    let doc = roxmltree::Document::parse(svg).expect("well-formed XML");
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| Text {
            x: n.attribute("x").unwrap().parse().unwrap(),
            y: n.attribute("y").unwrap().parse().unwrap(),
            anchor: n.attribute("text-anchor").unwrap_or("start").to_owned(),
            content: n.text().unwrap_or("").trim().to_owned(),
        })
        .collect()
}

/// Decodes a PNG fully, returning its size and 8-bit RGB pixels.
fn decode_png(bytes: &[u8]) -> ((u32, u32), Vec<u8>) {
    let decoder = png::Decoder::new(bytes);
    let mut reader = decoder.read_info().expect("a PNG header");
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).expect("PNG image data");
    assert_eq!(info.color_type, png::ColorType::Rgb);
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    buf.truncate(info.buffer_size());
    ((info.width, info.height), buf)
}

#[test]
fn every_figure_of_every_endpoint_renders_as_svg_and_png() {
    for endpoint in ENDPOINTS {
        for name in endpoint.figure_names() {
            let figure = Figure::parse(name, endpoint).unwrap();
            let svg = svg(figure, ImageSize::default());
            assert!(texts(&svg).len() > 10, "{name}: too little text");

            let png = render(
                figure,
                data(endpoint),
                ImageFormat::Png,
                ImageSize::default(),
            )
            .unwrap();
            let ((w, h), rgb) = decode_png(&png);
            assert_eq!((w, h), (1000, 700), "{name}");
            // Something was drawn, and in colour: more than text and axes in black.
            let ink = rgb.chunks(3).filter(|p| p != &[255, 255, 255]).count();
            let colour = rgb
                .chunks(3)
                .filter(|p| p.iter().max().unwrap() - p.iter().min().unwrap() > 60)
                .count();
            assert!(ink > 5_000, "{name}: {ink} inked pixels");
            assert!(colour > 500, "{name}: {colour} coloured pixels");
        }
    }
}

#[test]
fn the_default_figures_are_those_of_the_api() {
    assert_eq!(Endpoint::Sweep.default_figure(), Figure::Couples);
    assert_eq!(Endpoint::Simulate.default_figure(), Figure::Path);
    assert_eq!(Endpoint::Fit.default_figure(), Figure::ErrorMap);
    assert_eq!(Endpoint::Inverse.default_figure(), Figure::Torques);
    let mut names: Vec<&str> = ENDPOINTS
        .iter()
        .flat_map(|e| e.figure_names().iter().copied())
        .collect();
    names.sort_unstable();
    names.dedup();
    // api.md, "Tables and pictures".
    for name in [
        "geometry",
        "angular_speeds",
        "angular_accelerations",
        "couples",
        "handle_torques",
        "path",
        "forces",
        "torques",
        "error_map",
    ] {
        assert!(names.contains(&name), "{name}");
    }
    assert_eq!(names.len(), 9);
    // api.md, "Recorded swings": the figures of a recording, the default first.
    assert_eq!(
        Endpoint::Inverse.figure_names(),
        &["torques", "forces", "path"]
    );
    for (endpoint, figure) in all_figures() {
        assert_eq!(Figure::parse(figure.name(), endpoint).unwrap(), figure);
        assert!(figure.endpoints().contains(&endpoint), "{figure}");
    }
}

#[test]
fn svg_figures_carry_axis_labels_with_units_legends_and_the_inputs() {
    let y_frac = "y / y_max (position along the accessible target line)";
    let xi_legend: Vec<String> = PAPER_XI.iter().map(|x| format!("ξ = {x:.1}")).collect();
    let xi_legend: Vec<&str> = xi_legend.iter().map(String::as_str).collect();
    let sweep_inputs = ["100 mph", "δ = 0.0784 m (3.09 in)"];
    let sim_inputs = ["100 mph", "ξ = 1", "y/y_max = 0.5", "Kα = -43.4 N m"];
    let cases: Vec<(Figure, Vec<&str>)> = vec![
        (
            Figure::Geometry,
            vec![
                "y, along the target line (m)",
                "x, from the hub towards the ball (m)",
                "hands",
                "club head",
                "target line x = x_L",
            ],
        ),
        (
            Figure::AngularSpeeds,
            vec![
                y_frac,
                "angular speed (rad/s)",
                "φ̇, the club",
                "θ̇, the arms",
            ],
        ),
        (
            Figure::AngularAccelerations,
            [
                vec![y_frac, "φ̈, the club (rad/s²)", "θ̈, the arms (rad/s²)"],
                xi_legend.clone(),
                vec!["dashed: unrealizable"],
            ]
            .concat(),
        ),
        (
            Figure::Couples,
            [
                vec![y_frac, "Kα, at the hands (N m)", "Kθ, at the hub (N m)"],
                xi_legend.clone(),
            ]
            .concat(),
        ),
        (
            Figure::HandleTorques,
            vec![
                y_frac,
                "torque about the hands (N m)",
                "B φ̈, total",
                "Euler: −C θ̈ cos α",
                "centrifugal: C θ̇² sin α",
                "couple Kα",
                "sum of the terms",
            ],
        ),
        (
            Figure::Path,
            vec![
                "y, along the target line (m)",
                "x, from the hub towards the ball (m)",
                "path of the club head",
                "target line x = x_L",
                "club: hands → head",
            ],
        ),
        (
            Figure::Forces,
            vec![
                "t, time from impact (ms)",
                "force on the club (N)",
                "F_x theory",
                "F_x inverse dynamics",
                "F_y theory",
                "F_y inverse dynamics",
            ],
        ),
        (
            Figure::Torques,
            vec![
                "t, time from impact (ms)",
                "torque about the centre of mass (N m)",
                "Mα, moment of force",
                "Kα, couple",
                "Tα = I2,cm φ̈, total",
                "Mα + Kα (inverse dynamics)",
            ],
        ),
        (
            Figure::ErrorMap,
            vec![
                "y / y_max",
                "ξ = R_c / x_L",
                "log₁₀ E",
                "F0 = 456 N",
                "116.5 mph",
            ],
        ),
    ];
    for (figure, expected) in cases {
        let texts = texts(&svg(figure, ImageSize::default()));
        let has = |s: &str| texts.iter().any(|t| t.content == s);
        let contains = |s: &str| texts.iter().any(|t| t.content.contains(s));
        for s in expected {
            assert!(has(s) || contains(s), "{figure}: no text {s:?}");
        }
        let inputs: &[&str] = match figure.endpoints()[0] {
            Endpoint::Sweep => &sweep_inputs,
            Endpoint::Simulate => &sim_inputs,
            Endpoint::Fit | Endpoint::Inverse => &[],
        };
        for s in inputs {
            assert!(contains(s), "{figure}: the title states no {s:?}");
        }
        // The title names the paper's figure.
        assert!(contains("(Fig"), "{figure}: no figure number in the title");
    }
}

#[test]
fn png_has_the_requested_size_within_the_bounds() {
    assert!(ImageSize::default().width_px >= 1000 && ImageSize::default().height_px >= 700);
    for (w, h) in [
        (1234, 567),
        (MIN_SIDE_PX, MIN_SIDE_PX),
        (MAX_SIDE_PX, MIN_SIDE_PX),
        (MIN_SIDE_PX, MAX_SIDE_PX),
    ] {
        for figure in [Figure::Couples, Figure::Path, Figure::ErrorMap] {
            let size = ImageSize::new(w, h).unwrap();
            let png = render(figure, data(figure.endpoints()[0]), ImageFormat::Png, size).unwrap();
            assert_eq!(decode_png(&png).0, (w, h), "{figure} at {w} × {h}");
            let svg = svg(figure, size);
            let doc = roxmltree::Document::parse(&svg).unwrap();
            let root = doc.root_element();
            assert_eq!(root.attribute("width"), Some(w.to_string().as_str()));
            assert_eq!(root.attribute("height"), Some(h.to_string().as_str()));
        }
    }
}

#[test]
fn sizes_out_of_bounds_are_typed_errors() {
    for (w, h, field, value) in [
        (0, 700, "width", 0),
        (MIN_SIDE_PX - 1, 700, "width", MIN_SIDE_PX - 1),
        (MAX_SIDE_PX + 1, 700, "width", MAX_SIDE_PX + 1),
        (1000, u32::MAX, "height", u32::MAX),
        (1000, MIN_SIDE_PX - 1, "height", MIN_SIDE_PX - 1),
    ] {
        let expected = RenderError::SizeOutOfBounds {
            field,
            value,
            min: MIN_SIDE_PX,
            max: MAX_SIDE_PX,
        };
        assert_eq!(ImageSize::new(w, h).unwrap_err(), expected);
        // A size built by hand is checked by `render` too.
        let size = ImageSize {
            width_px: w,
            height_px: h,
        };
        for format in [ImageFormat::Svg, ImageFormat::Png] {
            let err = render(Figure::Couples, data(Endpoint::Sweep), format, size).unwrap_err();
            assert_eq!(err, expected);
        }
    }
}

#[test]
fn unknown_figure_names_are_typed_errors_listing_the_valid_ones() {
    for (name, endpoint) in [
        ("Couples", Endpoint::Sweep),
        ("", Endpoint::Sweep),
        ("couples ", Endpoint::Sweep),
        ("path", Endpoint::Sweep),
        ("couples", Endpoint::Simulate),
        ("error-map", Endpoint::Fit),
    ] {
        match Figure::parse(name, endpoint) {
            Err(err @ RenderError::UnknownFigure { .. }) => {
                let RenderError::UnknownFigure {
                    name: given,
                    endpoint: e,
                    valid,
                } = &err
                else {
                    unreachable!()
                };
                assert_eq!((given.as_str(), *e), (name, endpoint));
                assert_eq!(*valid, endpoint.figure_names());
                let message = err.to_string();
                for v in *valid {
                    assert!(message.contains(v), "{message}");
                }
                assert!(message.contains(endpoint.path()), "{message}");
            }
            other => panic!("{name:?} for {endpoint}: {other:?}"),
        }
    }
}

#[test]
fn a_figure_of_another_endpoint_is_a_typed_error() {
    for (_, figure) in all_figures() {
        for endpoint in ENDPOINTS
            .into_iter()
            .filter(|e| !figure.endpoints().contains(e))
        {
            let err = render(
                figure,
                data(endpoint),
                ImageFormat::Svg,
                ImageSize::default(),
            )
            .unwrap_err();
            assert_eq!(
                err,
                RenderError::WrongData {
                    figure: figure.name(),
                    expected: figure.endpoints(),
                    found: endpoint,
                }
            );
            assert!(err.to_string().contains(endpoint.path()), "{err}");
        }
    }
}

#[test]
fn rendering_twice_gives_the_same_bytes() {
    for (endpoint, figure) in all_figures() {
        for format in [ImageFormat::Svg, ImageFormat::Png] {
            let size = ImageSize::default();
            let first = render(figure, data(endpoint), format, size).unwrap();
            let second = render(figure, data(endpoint), format, size).unwrap();
            assert!(
                first == second,
                "{figure} of {endpoint} as {format:?} differs between two renders"
            );
        }
    }
}

/// The number of `<polyline>`s stroked in `colour`.
fn polylines(svg: &str, colour: &str) -> usize {
    let doc = roxmltree::Document::parse(svg).unwrap();
    doc.descendants()
        .filter(|n| n.has_tag_name("polyline") && n.attribute("stroke") == Some(colour))
        .count()
}

#[test]
fn the_unrealizable_part_of_a_curve_is_dashed() {
    let model = Model::paper();
    // The first curve's colour (the palette's blue).
    let first = "#1F77B4";
    let ys: Vec<f64> = (0..=20).map(|i| 0.3 + 0.7 * f64::from(i) / 20.0).collect();
    // ξ = 1.4 over y/y_max ≥ 0.3: every state realizable (θ̈ < 0 < φ̈, Figs. 5 and 7)...
    let realizable: Vec<ImpactState> = ys.iter().map(|&y| state(&model, 1.4, y)).collect();
    assert!(realizable.iter().all(|s| s.realizable));
    // ...and ξ = 0.6 below y/y_max = 0.7: none (φ̈ < 0, Fig. 6).
    let unrealizable: Vec<ImpactState> = ys
        .iter()
        .filter(|&&y| y < 0.7)
        .map(|&y| state(&model, 0.6, y))
        .collect();
    assert!(unrealizable.iter().all(|s| !s.realizable));

    for figure in [Figure::Couples, Figure::AngularAccelerations] {
        let draw = |rows: &[ImpactState]| {
            let bytes = render(
                figure,
                FigureData::Sweep {
                    model: &model,
                    rows,
                    mark: None,
                },
                ImageFormat::Svg,
                ImageSize::default(),
            )
            .unwrap();
            String::from_utf8(bytes).unwrap()
        };
        // Solid: one polyline per panel, and the legend's sample line.
        assert_eq!(polylines(&draw(&realizable), first), 3, "{figure}");
        // Dashed: many short dashes per panel.
        assert!(polylines(&draw(&unrealizable), first) > 20, "{figure}");
    }
}

/// Pixels per unit along x and along y, from the first and last numeric tick labels.
fn pixels_per_unit(texts: &[Text]) -> (f64, f64) {
    let ticks = |anchor: &str| -> Vec<(f64, f64, f64)> {
        texts
            .iter()
            .filter(|t| t.anchor == anchor)
            .filter_map(|t| t.content.parse::<f64>().ok().map(|v| (v, t.x, t.y)))
            .collect()
    };
    // x ticks are centred under the axis; y ticks end left of it.
    let xs = ticks("middle");
    let ys = ticks("end");
    let (xa, xb) = (xs.first().unwrap(), xs.last().unwrap());
    let (ya, yb) = (ys.first().unwrap(), ys.last().unwrap());
    (
        ((xb.1 - xa.1) / (xb.0 - xa.0)).abs(),
        ((yb.2 - ya.2) / (yb.0 - ya.0)).abs(),
    )
}

#[test]
fn geometric_figures_are_drawn_to_equal_scales() {
    for figure in [Figure::Geometry, Figure::Path] {
        for (w, h) in [(1000, 700), (1600, 500), (600, 1200)] {
            let texts = texts(&svg(figure, ImageSize::new(w, h).unwrap()));
            let (px_x, px_y) = pixels_per_unit(&texts);
            // Tick positions are whole pixels: allow two pixels over the axis length.
            let tolerance = 2.0 / f64::from(w.min(h)) * 4.0;
            assert!(
                (px_x / px_y - 1.0).abs() < tolerance,
                "{figure} at {w} × {h}: {px_x} px/m across, {px_y} px/m up"
            );
        }
    }
}

#[test]
fn the_error_map_writes_each_panels_best_fit_and_marks_it() {
    let fit = &inputs().fit;
    let svg = svg(Figure::ErrorMap, ImageSize::default());
    let texts = texts(&svg);
    let has = |s: &str| texts.iter().any(|t| t.content.contains(s));
    assert_eq!(fit.per_delta.len(), 4);
    for (f, inches) in fit.per_delta.iter().zip(["2", "3", "4", "5"]) {
        assert!(has(&format!("δ = {inches} in")), "panel δ = {inches} in");
        assert!(has(&format!("E min = {:.2} %", 100.0 * f.error)));
        assert!(has(&format!(
            "F = {:.1} N, M = {:.1} N m, K = {:.1} N m",
            f.state.force_n, f.state.moment_of_force_n_m, f.state.k_alpha_n_m
        )));
        // model.md §6: a correct search matches or beats every panel the paper printed
        // (at most 5.4 %).
        assert!(f.error <= 0.054);
    }
    // One marker per panel.
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let markers = doc
        .descendants()
        .filter(|n| n.has_tag_name("circle") && n.attribute("stroke") == Some("#FF0000"))
        .count();
    assert_eq!(markers, 4);
}

fn fit_with_grid(grid: Option<Vec<ErrorGrid>>) -> FitResult {
    FitResult {
        grid,
        ..inputs().fit.clone()
    }
}

fn render_fit(result: &FitResult, format: ImageFormat) -> Result<Vec<u8>, RenderError> {
    render(
        Figure::ErrorMap,
        FigureData::Fit {
            measured: &Measured::MACKENZIE,
            result,
        },
        format,
        ImageSize::default(),
    )
}

#[test]
fn an_error_map_needs_a_usable_error_surface() {
    assert_eq!(
        render_fit(&fit_with_grid(None), ImageFormat::Png).unwrap_err(),
        RenderError::MissingGrid
    );
    let malformed = ErrorGrid {
        delta_m: 0.0508,
        xi: vec![1.0, 1.1],
        y_frac: vec![0.0, 0.5, 1.0],
        log10_error: vec![Some(-1.0); 5],
    };
    assert!(matches!(
        render_fit(&fit_with_grid(Some(vec![malformed])), ImageFormat::Svg),
        Err(RenderError::MalformedGrid {
            expected: 6,
            found: 5,
            ..
        })
    ));
    let excluded = ErrorGrid {
        delta_m: 0.0508,
        xi: vec![1.0, 1.1],
        y_frac: vec![0.0, 1.0],
        log10_error: vec![None; 4],
    };
    assert!(matches!(
        render_fit(&fit_with_grid(Some(vec![excluded])), ImageFormat::Png),
        Err(RenderError::NoData { .. })
    ));
    assert!(matches!(
        render_fit(&fit_with_grid(Some(vec![])), ImageFormat::Png),
        Err(RenderError::NoData { .. })
    ));
}

#[test]
fn a_million_cell_error_surface_still_gives_a_small_svg() {
    // A bowl log10 E = (y − 0.4)² + (ξ − 1)² − 2 on 1000 × 1000 cells, some excluded.
    let n = 1000;
    let axis: Vec<f64> = (0..n).map(|i| i as f64 / (n - 1) as f64).collect();
    let xi: Vec<f64> = axis.iter().map(|a| 0.6 + 0.8 * a).collect();
    let mut log10_error = Vec::with_capacity(n * n);
    for x in &xi {
        for y in &axis {
            let excluded = *y > 0.9 && *x < 0.7;
            log10_error.push((!excluded).then(|| (y - 0.4).powi(2) + (x - 1.0).powi(2) - 2.0));
        }
    }
    let grid = ErrorGrid {
        delta_m: 0.0508,
        xi,
        y_frac: axis,
        log10_error,
    };
    let result = fit_with_grid(Some(vec![grid]));
    let svg = render_fit(&result, ImageFormat::Svg).unwrap();
    assert!(svg.len() < 2_000_000, "{} bytes", svg.len());
    roxmltree::Document::parse(std::str::from_utf8(&svg).unwrap()).unwrap();
    let png = render_fit(&result, ImageFormat::Png).unwrap();
    assert_eq!(decode_png(&png).0, (1000, 700));
}

#[test]
fn sweeps_without_rows_or_mixing_speeds_are_typed_errors() {
    let model = Model::paper();
    let draw = |rows: &[ImpactState], figure| {
        render(
            figure,
            FigureData::Sweep {
                model: &model,
                rows,
                mark: None,
            },
            ImageFormat::Png,
            ImageSize::default(),
        )
    };
    for figure in Endpoint::Sweep.figures() {
        assert!(matches!(
            draw(&[], *figure),
            Err(RenderError::NoData { .. })
        ));
    }
    let mut mixed = sweep(&model, &[1.0], 5);
    mixed[3].club_speed_m_s *= 1.1;
    assert!(matches!(
        draw(&mixed, Figure::Couples),
        Err(RenderError::MixedSweep {
            field: "club_speed_m_s",
            ..
        })
    ));
    let mut mixed = sweep(&model, &[1.0], 5);
    mixed[4].delta_m = 0.0508;
    assert!(matches!(
        draw(&mixed, Figure::Geometry),
        Err(RenderError::MixedSweep {
            field: "delta_m",
            ..
        })
    ));
}

#[test]
fn a_simulation_without_samples_is_a_typed_error() {
    let empty = Simulation {
        samples: Vec::new(),
        ..inputs().simulation.clone()
    };
    for figure in Endpoint::Simulate.figures() {
        let err = render(
            *figure,
            FigureData::Simulation(&empty),
            ImageFormat::Svg,
            ImageSize::default(),
        )
        .unwrap_err();
        assert!(
            matches!(err, RenderError::NoData { .. }),
            "{figure}: {err:?}"
        );
    }
}

#[test]
fn non_finite_values_are_left_out_or_reported_never_a_panic() {
    let model = Model::paper();
    let mut rows = sweep(&model, &PAPER_XI, 11);
    for r in rows.iter_mut().step_by(3) {
        r.k_alpha_n_m = f64::NAN;
        r.phi_ddot_rad_s2 = f64::INFINITY;
        r.hands_x_m = f64::NEG_INFINITY;
    }
    for figure in Endpoint::Sweep.figures() {
        for format in [ImageFormat::Svg, ImageFormat::Png] {
            let out = render(
                *figure,
                FigureData::Sweep {
                    model: &model,
                    rows: &rows,
                    mark: None,
                },
                format,
                ImageSize::default(),
            );
            assert!(out.is_ok(), "{figure}: {out:?}");
        }
    }
    // Nothing finite at all: an error, not an empty picture.
    let mut rows = sweep(&model, &[1.0], 5);
    for r in &mut rows {
        r.k_alpha_n_m = f64::NAN;
        r.k_theta_n_m = f64::NAN;
    }
    let out = render(
        Figure::Couples,
        FigureData::Sweep {
            model: &model,
            rows: &rows,
            mark: None,
        },
        ImageFormat::Png,
        ImageSize::default(),
    );
    assert!(matches!(out, Err(RenderError::NoData { .. })), "{out:?}");

    let mut sim = inputs().simulation.clone();
    for s in sim.samples.iter_mut().step_by(4) {
        s.inv_force_x_n = f64::NAN;
        s.inv_moment_of_force_n_m = f64::INFINITY;
        s.head_x_m = f64::NAN;
    }
    for figure in Endpoint::Simulate.figures() {
        let out = render(
            *figure,
            FigureData::Simulation(&sim),
            ImageFormat::Png,
            ImageSize::default(),
        );
        assert!(out.is_ok(), "{figure}: {out:?}");
    }
}

#[test]
fn many_curves_keep_a_legend_that_fits() {
    let model = Model::paper();
    let xis: Vec<f64> = (0..30).map(|i| 0.6 + 0.8 * f64::from(i) / 29.0).collect();
    let rows = sweep(&model, &xis, 11);
    let bytes = render(
        Figure::Couples,
        FigureData::Sweep {
            model: &model,
            rows: &rows,
            mark: None,
        },
        ImageFormat::Svg,
        ImageSize::default(),
    )
    .unwrap();
    let texts = texts(std::str::from_utf8(&bytes).unwrap());
    let has = |s: &str| texts.iter().any(|t| t.content == s);
    assert!(has("ξ = 0.6") && has("ξ = 1.4"));
    assert!(has("… 30 curves in all"));
    assert!(
        !has("ξ = 1.0"),
        "the legend names only the first and last of 30 curves"
    );
}

/// The vertices of every `<polyline>` stroked in `colour`, px.
fn polyline_vertices(svg: &str, colour: &str) -> Vec<(f64, f64)> {
    let doc = roxmltree::Document::parse(svg).unwrap();
    doc.descendants()
        .filter(|n| n.has_tag_name("polyline") && n.attribute("stroke") == Some(colour))
        .flat_map(|n| {
            n.attribute("points")
                .unwrap()
                .split_whitespace()
                .map(|p| {
                    let (x, y) = p.split_once(',').unwrap();
                    (x.parse().unwrap(), y.parse().unwrap())
                })
                .collect::<Vec<_>>()
        })
        .collect()
}

/// The centres of the filled `<circle>`s of `fill` and radius `r`, px.
fn dots(svg: &str, fill: &str, r: &str) -> Vec<(f64, f64)> {
    let doc = roxmltree::Document::parse(svg).unwrap();
    doc.descendants()
        .filter(|n| {
            n.has_tag_name("circle")
                && n.attribute("fill") == Some(fill)
                && n.attribute("r") == Some(r)
        })
        .map(|n| {
            let at = |a| n.attribute(a).unwrap().parse::<f64>().unwrap();
            (at("cx"), at("cy"))
        })
        .collect()
}

#[test]
fn a_marked_swing_is_a_dot_on_its_own_curve_in_each_panel() {
    let model = Model::paper();
    let rows = sweep(&model, &PAPER_XI, 41);
    // ξ = 1, y/y_max = 0.5 is the 21st of 41 points of the third curve (the palette's green).
    let mark = state(&model, 1.0, 0.5);
    let render_marked = |figure, mark| {
        let data = FigureData::Sweep {
            model: &model,
            rows: &rows,
            mark,
        };
        render(figure, data, ImageFormat::Svg, ImageSize::default())
    };
    let draw = |figure, mark| String::from_utf8(render_marked(figure, mark).unwrap()).unwrap();
    for figure in [Figure::Couples, Figure::AngularAccelerations] {
        let marked = draw(figure, Some(&mark));
        // The dot is 13 px across at the design size, on a white ring 18 px across.
        let centres = dots(&marked, "#000000", "7");
        assert_eq!(centres.len(), 2, "{figure}: one dot per panel");
        assert_eq!(dots(&marked, "#FFFFFF", "9"), centres, "{figure}: ringed");
        let curve = polyline_vertices(&marked, "#2CA02C");
        for (cx, cy) in centres {
            // Both are rounded to whole pixels from the same point of the same state.
            let nearest = curve
                .iter()
                .map(|(x, y)| (x - cx).hypot(y - cy))
                .fold(f64::INFINITY, f64::min);
            assert!(
                nearest <= 1.5,
                "{figure}: the dot is {nearest} px off its curve"
            );
        }
        let legend = texts(&marked);
        assert!(
            legend
                .iter()
                .any(|t| t.content == "this swing: ξ = 1.0, y/y_max = 0.5"),
            "{figure}: the legend names the marked swing"
        );
        let plain = draw(figure, None);
        assert!(dots(&plain, "#000000", "7").is_empty(), "{figure}");
        assert!(!plain.contains("this swing"), "{figure}");
    }
    // A swing of another speed is not a point of this sweep.
    let mut faster = mark;
    faster.club_speed_m_s *= 1.1;
    let err = render_marked(Figure::Couples, Some(&faster)).unwrap_err();
    assert!(
        matches!(
            err,
            RenderError::MixedSweep {
                field: "club_speed_m_s",
                ..
            }
        ),
        "{err:?}"
    );
}

/// The linear maps from value to pixel along x and along y, from the first and last numeric
/// tick labels (each written at its tick's pixel).
fn axis_maps(texts: &[Text]) -> (impl Fn(f64) -> f64, impl Fn(f64) -> f64) {
    let ticks = |anchor: &str, along_x: bool| -> (f64, f64, f64, f64) {
        let t: Vec<(f64, f64)> = texts
            .iter()
            .filter(|t| t.anchor == anchor)
            .filter_map(|t| {
                let px = if along_x { t.x } else { t.y };
                t.content.parse::<f64>().ok().map(|v| (v, px))
            })
            .collect();
        let (a, b) = (t.first().unwrap(), t.last().unwrap());
        (a.0, a.1, b.0, b.1)
    };
    let map = |(v0, p0, v1, p1): (f64, f64, f64, f64)| {
        move |v: f64| p0 + (v - v0) * (p1 - p0) / (v1 - v0)
    };
    (map(ticks("middle", true)), map(ticks("end", false)))
}

/// The `<rect>`s stroked in `colour`: their centres, px.
fn squares(svg: &str, colour: &str) -> Vec<(f64, f64)> {
    let doc = roxmltree::Document::parse(svg).unwrap();
    doc.descendants()
        .filter(|n| n.has_tag_name("rect") && n.attribute("stroke") == Some(colour))
        .map(|n| {
            let at = |a| n.attribute(a).unwrap().parse::<f64>().unwrap();
            (at("x") + at("width") / 2.0, at("y") + at("height") / 2.0)
        })
        .collect()
}

/// The two-vertex vertical `<polyline>`s stroked in `colour`: `(x, top, bottom)`, px.
fn vertical_bars(svg: &str, colour: &str) -> Vec<(f64, f64, f64)> {
    let doc = roxmltree::Document::parse(svg).unwrap();
    doc.descendants()
        .filter(|n| n.has_tag_name("polyline") && n.attribute("stroke") == Some(colour))
        .filter_map(|n| {
            let p: Vec<(f64, f64)> = n
                .attribute("points")
                .unwrap()
                .split_whitespace()
                .map(|p| {
                    let (x, y) = p.split_once(',').unwrap();
                    (x.parse().unwrap(), y.parse().unwrap())
                })
                .collect();
            (p.len() == 2 && p[0].0 == p[1].0 && p[0].1 != p[1].1)
                .then(|| (p[0].0, p[0].1.min(p[1].1), p[0].1.max(p[1].1)))
        })
        .collect()
}

fn recorded_svg(figure: Figure, analysis: &Analysis) -> String {
    let bytes = render(
        figure,
        FigureData::Recording(analysis),
        ImageFormat::Svg,
        ImageSize::default(),
    )
    .unwrap();
    String::from_utf8(bytes).unwrap()
}

#[test]
fn recorded_figures_label_their_axes_and_state_the_recording_and_the_identified_swing() {
    let a = &inputs().analysis;
    let id = a.identification.as_ref().expect("the recording has a hub");
    let model = id
        .model
        .as_ref()
        .expect("the model makes the identified swing");
    let identified = format!(
        "identified: δ = {:.4} m, ξ = {:.3}",
        id.identified.delta_m,
        id.identified.xi.unwrap()
    );
    let common = [
        "1000 Hz",
        "101 frames, 3-D, swing plane fitted",
        "by residual analysis",
        "values at impact by pendulum fit (model-based)",
        &identified,
    ];
    let e = format!("the model's E = {:.1} %", 100.0 * model.agreement.error);
    let cases: [(Figure, &[&str]); 3] = [
        (
            Figure::Torques,
            &[
                "t, time from impact (ms)",
                "torque about the centre of mass (N m)",
                "Mα, moment of force",
                "Kα = Tα − Mα, couple",
                "Tα = I2,cm φ̈, total",
                "Kα at impact: ",
                "Kα, model: ",
                "impact, t = ",
            ],
        ),
        (
            Figure::Forces,
            &[
                "t, time from impact (ms)",
                "force on the club (N)",
                "F_x, recorded",
                "F_y, recorded",
                "|F|, recorded",
                "|F| at impact: ",
                "|F|, model: ",
            ],
        ),
        (
            Figure::Path,
            &[
                "y, along the target line (m)",
                "x, from the hub towards the ball (m)",
                "hub at impact",
                "arms at impact: hub → grip",
                "club: grip → head",
                "path of the club head",
                "head's line at impact, x = x_L = ",
                "model at impact: ",
                "club drawn every 10 ms",
            ],
        ),
    ];
    for (figure, expected) in cases {
        let texts = texts(&recorded_svg(figure, a));
        let contains = |s: &str| texts.iter().any(|t| t.content.contains(s));
        for s in expected.iter().chain(&common).chain([&e.as_str()]) {
            assert!(contains(s), "{figure}: no text {s:?}");
        }
        assert!(
            contains("recorded (Fig"),
            "{figure}: the title names the paper's figure"
        );
    }
}

#[test]
fn the_values_at_impact_are_dots_with_a_bar_of_one_standard_error_beside_the_models_squares() {
    // The model-free estimator: at 0.2 mm of noise its bars span pixels (the pendulum fit's,
    // the default with a hub, are below one).
    let rec = common::paper_recording()
        .record()
        .expect("a recording of the model's motion");
    let options = InverseOptions {
        impact_estimator: EstimatorChoice::LocalPolynomial,
        ..InverseOptions::default()
    };
    let a = &analyze(&rec.recording, &options).expect("an analysis of it");
    let i = &a.impact;
    let u = &i.uncertainty;
    let state = &a
        .identification
        .as_ref()
        .unwrap()
        .model
        .as_ref()
        .unwrap()
        .state;
    let cases = [
        (
            Figure::Torques,
            vec![
                (
                    "#D62728",
                    i.moment_of_force_n_m,
                    u.moment_of_force_n_m,
                    state.moment_of_force_n_m,
                ),
                ("#1F77B4", i.k_alpha_n_m, u.k_alpha_n_m, state.k_alpha_n_m),
                (
                    "#000000",
                    i.club_torque_n_m,
                    u.club_torque_n_m,
                    state.club_torque_n_m,
                ),
            ],
        ),
        (
            Figure::Forces,
            vec![
                ("#000000", i.force_n, u.force_n, state.force_n),
                ("#1F77B4", i.force_x_n, 0.0, state.force_x_n),
                ("#D62728", i.force_y_n, 0.0, state.force_y_n),
            ],
        ),
    ];
    // The model's couple is negative, as MacKenzie's golfer's is (model.md §8).
    assert!(state.k_alpha_n_m < 0.0 && i.k_alpha_n_m < 0.0);
    for (figure, marks) in cases {
        let svg = recorded_svg(figure, a);
        let (px_x, px_y) = axis_maps(&texts(&svg));
        let x0 = px_x(0.0);
        for (colour, value, se, model) in marks {
            let near =
                |p: (f64, f64), v: f64| (p.0 - x0).abs() <= 2.0 && (p.1 - px_y(v)).abs() <= 2.0;
            // The dot of the value at impact (radius 5 px at the design size), at t = 0.
            let dot = dots(&svg, colour, "5");
            assert!(
                dot.iter().any(|p| near(*p, value)),
                "{figure} {colour}: no dot at ({x0}, {}) among {dot:?}",
                px_y(value)
            );
            // Its bar spans ± one standard error.
            if se > 0.0 {
                let bars = vertical_bars(&svg, colour);
                assert!(
                    bars.iter().any(|&(x, top, bottom)| (x - x0).abs() <= 2.0
                        && (top - px_y(value + se)).abs() <= 2.0
                        && (bottom - px_y(value - se)).abs() <= 2.0),
                    "{figure} {colour}: no bar of ± {se} about {value}: {bars:?}"
                );
            }
            // The model's value, a square beside it.
            let sq = squares(&svg, colour);
            assert!(
                sq.iter().any(|p| near(*p, model)),
                "{figure} {colour}: no square at {model} ({}) among {sq:?}",
                px_y(model)
            );
        }
    }
}

#[test]
fn without_a_hub_a_recording_has_no_model_to_mark() {
    let swing = nearimpact_solver::recorded::testing::SyntheticSwing {
        hub: nearimpact_solver::recorded::testing::SyntheticHub::None,
        ..common::paper_recording()
    };
    // The model-free estimate: without a hub marker the default swings the pendulum about
    // the hub estimated from the hands, and so has a model to mark.
    let opts = nearimpact_solver::recorded::InverseOptions {
        impact_estimator: nearimpact_solver::recorded::EstimatorChoice::LocalPolynomial,
        ..nearimpact_solver::recorded::InverseOptions::default()
    };
    let rec = swing.record().expect("the swing records");
    let a = nearimpact_solver::recorded::analyze(&rec.recording, &opts).expect("it analyses");
    assert!(a.identification.is_none());
    for figure in Endpoint::Inverse.figures() {
        let svg = recorded_svg(*figure, &a);
        let texts = texts(&svg);
        let contains = |s: &str| texts.iter().any(|t| t.content.contains(s));
        for word in ["model:", "model at", "the model"] {
            assert!(!contains(word), "{figure}: names a model ({word})");
        }
        assert!(!contains("identified"), "{figure}");
        assert!(!contains("hub"), "{figure}: there is no hub");
        if *figure != Figure::Path {
            // The legend's glyphs are the only squares.
            for colour in ["#D62728", "#1F77B4", "#000000"] {
                assert!(
                    squares(&svg, colour).len() <= 1,
                    "{figure}: a model square without a model"
                );
            }
            assert!(
                contains(" at impact: "),
                "{figure}: the values at impact are marked"
            );
        } else {
            assert!(contains("head's line at impact, x = "), "{figure}");
            assert!(
                contains("x, from the grip at impact towards the head's line (m)"),
                "{figure}: the axis says where x counts from"
            );
        }
    }
}

/// The top and bottom of the plot area: the ends of the y axis, px.
fn y_axis_ends(svg: &str) -> (f64, f64) {
    vertical_bars(svg, "#000000")
        .into_iter()
        .filter(|(x, ..)| *x < 200.0)
        .map(|(_, top, bottom)| (top, bottom))
        .max_by(|a, b| (a.1 - a.0).total_cmp(&(b.1 - b.0)))
        .unwrap()
}

#[test]
fn a_recording_cut_at_impact_keeps_its_end_effects_inside_the_panel_and_says_so() {
    let swing = nearimpact_solver::recorded::testing::SyntheticSwing {
        after_s: 0.0,
        ..common::paper_recording()
    };
    let a = common::analyze_swing(&swing);
    assert_eq!(a.impact.frame + 1, a.frames.len(), "cut at impact");
    for figure in [Figure::Torques, Figure::Forces] {
        let svg = recorded_svg(figure, &a);
        let (top, bottom) = y_axis_ends(&svg);
        let texts = texts(&svg);
        assert!(
            texts
                .iter()
                .any(|t| t.content.starts_with("lines leave the panel within")),
            "{figure}: the end effects are said to leave the panel"
        );
        for colour in ["#D62728", "#1F77B4"] {
            let vertices = polyline_vertices(&svg, colour);
            assert!(
                vertices.len() > 40,
                "{figure} {colour}: the frames are drawn"
            );
            for (x, y) in vertices {
                assert!(
                    (top - 1.0..=bottom + 1.0).contains(&y),
                    "{figure} {colour}: ({x}, {y}) is outside the panel {top}..{bottom}"
                );
            }
        }
    }
}

#[test]
fn a_long_recording_draws_at_most_the_window_and_a_bounded_number_of_points() {
    use nearimpact_render::figures::recorded::{MAX_CURVE_POINTS, WINDOW_S};
    // 30 kHz for 60 ms either side: the 50 ms either side of impact hold 3001 frames.
    let swing = nearimpact_solver::recorded::testing::SyntheticSwing {
        rate_hz: 30_000.0,
        before_s: 0.06,
        after_s: 0.06,
        ..common::paper_recording()
    };
    let a = common::analyze_swing(&swing);
    let svg = recorded_svg(Figure::Torques, &a);
    let (px_x, _) = axis_maps(&texts(&svg));
    let vertices = polyline_vertices(&svg, "#1F77B4");
    let (lo, hi) = (
        px_x(-1000.0 * WINDOW_S) - 2.0,
        px_x(1000.0 * WINDOW_S) + 2.0,
    );
    // The curve and the legend's sample line.
    assert!(
        vertices.len() <= MAX_CURVE_POINTS + 3,
        "{} vertices",
        vertices.len()
    );
    assert!(
        vertices.len() > MAX_CURVE_POINTS / 2,
        "{} vertices",
        vertices.len()
    );
    for (x, _) in vertices.iter().filter(|(x, _)| *x < 700.0) {
        assert!(
            (lo..=hi).contains(x),
            "x = {x} outside the window {lo}..{hi}"
        );
    }
    assert!(svg.len() < 1_000_000, "{} bytes", svg.len());
}
