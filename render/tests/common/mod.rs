//! Inputs shared by the render tests: real solver results for the paper's cases.

#![allow(dead_code)] // each test binary uses its own part of this module

use nearimpact_solver::recorded::testing::SyntheticSwing;
use nearimpact_solver::recorded::{analyze, Analysis, InverseOptions};
use nearimpact_solver::{
    fit, impact, simulate, FitResult, FitSearch, ImpactState, LinePosition, Measured, Model,
    SimOptions, Simulation, Swing, SwingParams,
};
use serde::Serialize;

/// The paper's ξ values of Figs. 5–8.
pub const PAPER_XI: [f64; 5] = [0.6, 0.8, 1.0, 1.2, 1.4];

/// A sweep at the paper's 100 mph and δ = 7.84 cm: `steps` points of `y / y_max` in `[0, 1]`
/// for each `ξ`, in the order a server would build them (ξ outer, y inner).
pub fn sweep(model: &Model, xis: &[f64], steps: usize) -> Vec<ImpactState> {
    let mut rows = Vec::new();
    for &xi in xis {
        for i in 0..steps {
            let y_frac = i as f64 / (steps - 1) as f64;
            rows.push(state(model, xi, y_frac));
        }
    }
    rows
}

/// The impact state at 100 mph, δ = 7.84 cm, `ξ`, `y / y_max`.
pub fn state(model: &Model, xi: f64, y_frac: f64) -> ImpactState {
    let swing = Swing::new(SwingParams {
        xi,
        position: LinePosition::Fraction(y_frac),
        ..SwingParams::default()
    })
    .expect("a valid swing");
    impact(model, &swing).expect("an impact state on the accessible line")
}

/// The paper's section VII simulation: 100 mph, ξ = 1, y = 0.5 y_max, ±10 ms every 0.5 ms.
pub fn paper_simulation(model: &Model) -> Simulation {
    let swing = Swing::new(SwingParams::default()).expect("the paper's swing");
    simulate(model, &swing, &SimOptions::default()).expect("the paper's simulation")
}

/// The paper's section VIII fit to MacKenzie's golfer, with the error surface.
pub fn paper_fit(model: &Model) -> FitResult {
    let search = FitSearch {
        include_grid: true,
        ..FitSearch::default()
    };
    fit(model, &Measured::MACKENZIE, &search).expect("the paper's fit")
}

/// The paper's section VII swing as a motion-capture lab records it: 1000 Hz, 0.2 mm
/// marker noise, the hub tracked, 50 ms up to the impact frame and 50 ms after it.
pub fn paper_recording() -> SyntheticSwing {
    SyntheticSwing {
        noise_m: 2e-4,
        ..SyntheticSwing::default()
    }
}

/// The analysis of [`paper_recording`] with the default options.
pub fn paper_analysis() -> Analysis {
    analyze_swing(&paper_recording())
}

/// The analysis of a recording of the model's motion with the default options.
pub fn analyze_swing(swing: &SyntheticSwing) -> Analysis {
    let rec = swing.record().expect("a recording of the model's motion");
    analyze(&rec.recording, &InverseOptions::default()).expect("an analysis of it")
}

/// The field names of an `ImpactState` record: api.md's table in its order, with the
/// solver's face-squaring torque and centre of mass, and a free-text `note`.
pub const IMPACT_STATE_FIELDS: [&str; 33] = [
    "club_speed_m_s",
    "delta_m",
    "xi",
    "y_m",
    "y_frac",
    "y_max_m",
    "hub_to_line_m",
    "radius_of_curvature_m",
    "theta_rad",
    "phi_rad",
    "alpha_rad",
    "theta_dot_rad_s",
    "phi_dot_rad_s",
    "theta_ddot_rad_s2",
    "phi_ddot_rad_s2",
    "k_theta_n_m",
    "k_alpha_n_m",
    "force_x_n",
    "force_y_n",
    "force_n",
    "moment_of_force_n_m",
    "club_torque_n_m",
    "euler_torque_n_m",
    "centrifugal_torque_n_m",
    "squaring_torque_n_m",
    "hands_x_m",
    "hands_y_m",
    "head_x_m",
    "head_y_m",
    "cm_x_m",
    "cm_y_m",
    "realizable",
    "note",
];

/// An `ImpactState` as a flat JSON record, the way the service's response type serializes
/// it, plus a free-text `note` to exercise CSV quoting.
#[derive(Debug, Clone, Serialize)]
pub struct StateRow {
    pub club_speed_m_s: f64,
    pub delta_m: f64,
    pub xi: f64,
    pub y_m: f64,
    pub y_frac: f64,
    pub y_max_m: f64,
    pub hub_to_line_m: f64,
    pub radius_of_curvature_m: f64,
    pub theta_rad: f64,
    pub phi_rad: f64,
    pub alpha_rad: f64,
    pub theta_dot_rad_s: f64,
    pub phi_dot_rad_s: f64,
    pub theta_ddot_rad_s2: f64,
    pub phi_ddot_rad_s2: f64,
    pub k_theta_n_m: f64,
    pub k_alpha_n_m: f64,
    pub force_x_n: f64,
    pub force_y_n: f64,
    pub force_n: f64,
    pub moment_of_force_n_m: f64,
    pub club_torque_n_m: f64,
    pub euler_torque_n_m: f64,
    pub centrifugal_torque_n_m: f64,
    pub squaring_torque_n_m: f64,
    pub hands_x_m: f64,
    pub hands_y_m: f64,
    pub head_x_m: f64,
    pub head_y_m: f64,
    pub cm_x_m: f64,
    pub cm_y_m: f64,
    pub realizable: bool,
    pub note: Option<String>,
}

impl StateRow {
    pub fn new(s: &ImpactState, note: Option<&str>) -> StateRow {
        StateRow {
            club_speed_m_s: s.club_speed_m_s,
            delta_m: s.delta_m,
            xi: s.xi,
            y_m: s.y_m,
            y_frac: s.y_frac,
            y_max_m: s.y_max_m,
            hub_to_line_m: s.hub_to_line_m,
            radius_of_curvature_m: s.radius_of_curvature_m,
            theta_rad: s.theta_rad,
            phi_rad: s.phi_rad,
            alpha_rad: s.alpha_rad,
            theta_dot_rad_s: s.theta_dot_rad_s,
            phi_dot_rad_s: s.phi_dot_rad_s,
            theta_ddot_rad_s2: s.theta_ddot_rad_s2,
            phi_ddot_rad_s2: s.phi_ddot_rad_s2,
            k_theta_n_m: s.k_theta_n_m,
            k_alpha_n_m: s.k_alpha_n_m,
            force_x_n: s.force_x_n,
            force_y_n: s.force_y_n,
            force_n: s.force_n,
            moment_of_force_n_m: s.moment_of_force_n_m,
            club_torque_n_m: s.club_torque_n_m,
            euler_torque_n_m: s.euler_torque_n_m,
            centrifugal_torque_n_m: s.centrifugal_torque_n_m,
            squaring_torque_n_m: s.squaring_torque_n_m,
            hands_x_m: s.hands_x_m,
            hands_y_m: s.hands_y_m,
            head_x_m: s.head_x_m,
            head_y_m: s.head_y_m,
            cm_x_m: s.cm_x_m,
            cm_y_m: s.cm_y_m,
            realizable: s.realizable,
            note: note.map(str::to_owned),
        }
    }

    /// The numeric fields, in field order.
    pub fn numbers(&self) -> [f64; 31] {
        [
            self.club_speed_m_s,
            self.delta_m,
            self.xi,
            self.y_m,
            self.y_frac,
            self.y_max_m,
            self.hub_to_line_m,
            self.radius_of_curvature_m,
            self.theta_rad,
            self.phi_rad,
            self.alpha_rad,
            self.theta_dot_rad_s,
            self.phi_dot_rad_s,
            self.theta_ddot_rad_s2,
            self.phi_ddot_rad_s2,
            self.k_theta_n_m,
            self.k_alpha_n_m,
            self.force_x_n,
            self.force_y_n,
            self.force_n,
            self.moment_of_force_n_m,
            self.club_torque_n_m,
            self.euler_torque_n_m,
            self.centrifugal_torque_n_m,
            self.squaring_torque_n_m,
            self.hands_x_m,
            self.hands_y_m,
            self.head_x_m,
            self.head_y_m,
            self.cm_x_m,
            self.cm_y_m,
        ]
    }
}

/// An RFC 4180 reader, written apart from the writer under test: records of fields, quoted
/// fields may hold commas, doubled quotes and line breaks; records end in CRLF.
pub fn parse_csv(text: &str) -> Vec<Vec<String>> {
    let mut records = Vec::new();
    let mut record = Vec::new();
    let mut field = String::new();
    let mut chars = text.chars().peekable();
    let mut quoted = false;
    while let Some(c) = chars.next() {
        if quoted {
            match c {
                '"' if chars.peek() == Some(&'"') => {
                    chars.next();
                    field.push('"');
                }
                '"' => quoted = false,
                _ => field.push(c),
            }
        } else {
            match c {
                '"' => quoted = true,
                ',' => record.push(std::mem::take(&mut field)),
                '\r' => {
                    assert_eq!(chars.next(), Some('\n'), "CR not followed by LF");
                    record.push(std::mem::take(&mut field));
                    records.push(std::mem::take(&mut record));
                }
                '\n' => panic!("bare LF outside quotes: records must end in CRLF"),
                _ => field.push(c),
            }
        }
    }
    assert!(!quoted, "unterminated quoted field");
    assert!(
        field.is_empty() && record.is_empty(),
        "last record not terminated by CRLF"
    );
    records
}
