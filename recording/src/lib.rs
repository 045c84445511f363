//! Motion-capture recordings read from files, as peer readers read them: **C3D** files (the
//! motion-capture standard, <https://www.c3d.org>) and **CSV** tables. No HTTP here: a reader
//! delivers what the file holds (its [`c3d::C3dInfo`], every point or `None` where it is
//! invalid, the [`Warning`]s of every departure from the specification it tolerated) or one
//! typed [`RecordingError`] naming the part of the file at fault (the header, the parameter
//! section and the byte, a frame).
//!
//! What is tolerated is what the two peer readers on PyPI (ezc3d 1.7, c3d 0.6) tolerate on the
//! real files of the field: a header and `POINT:FRAMES` that disagree (the file holds what one
//! of them says: that many frames are read), a missing `POINT:FRAMES`, `POINT:RATE`,
//! `POINT:SCALE` or `POINT:DATA_START` (the header's), a parameter section longer than the
//! blocks it declares (read to the data's start), more than 65,535 frames
//! (`POINT:LONG_FRAMES`, `TRIAL:ACTUAL_START_FIELD`/`ACTUAL_END_FIELD`), labels beyond 255
//! (`LABELS2`, …), duplicate labels, DEC and MIPS files, and a floating-point
//! `ANALOG:OFFSET`. The points are read where the header and the parameter section say they
//! are; every read is bounds-checked and every allocation bounded by the file's length, so no
//! file can make a reader panic, loop or run out of memory (`fuzz/` runs them on mutated
//! files).
//!
//! ## Why not the `c3dio` crate
//!
//! `c3dio` 0.8, alone on the 50 files of the test corpus (the 46 real files and 4 samples),
//! reads 41 in the shape a peer reads them; it refuses 6 that a peer reads (three for an
//! analog block of another length than it computes, three BTS files without `POINT:UNITS` or
//! `ANALOG:RATE`), reads the PhaseSpace file (no parameters at all) as 0 points × 0 frames
//! where c3d reads 40 × 701, takes a float's residual byte as an `i8` (a valid point of
//! residual above 127 × scale reads as invalid), ignores `EVENT:TIMES`, and stops (panics) on
//! malformed parameter sections. Working around those needed a rebuilt copy of each file and
//! a `catch_unwind`; the header and the parameter section were already walked here, and the
//! points are then a few lines more. So the points are decoded here too.
//!
//! ## Layout
//!
//! * this file — [`Recording`], the project's one type of recorded swing: what the readers
//!   give, what the service's JSON form builds, and what the solver's analysis
//!   (`nearimpact_solver::recorded::analyze`) takes as it is, with its [`Point`], [`Hub`],
//!   [`Dimensions`] and [`Event`]; the length units, [`Warning`], [`Part`], the limits and
//!   the reading errors ([`RecordingError`]).
//! * [`c3d`] — C3D files: the header, the parameter section, the points.
//! * [`csv`] — CSV tables whose columns carry the JSON form's names.
//!
//! ```
//! use nearimpact_recording::csv::{read_csv, CsvOptions};
//! let table = "t_s,hands_x_m,hands_y_m,head_x_m,head_y_m\n\
//!              0.000,0.60,-0.10,1.50,-0.40\n\
//!              0.001,0.61,-0.08,,\n";
//! let rec = read_csv(table.as_bytes(), &CsvOptions::default())?;
//! assert_eq!(rec.t_s, [0.0, 0.001]);
//! assert_eq!(rec.hands_m[1], Some([0.61, -0.08, 0.0]));
//! assert_eq!(rec.head_m[1], None); // an empty cell is a missing point
//! # Ok::<(), nearimpact_recording::RecordingError>(())
//! ```

#![forbid(unsafe_code)]

pub mod c3d;
pub mod csv;

use std::fmt;

/// Default cap on the frames of one recording: `200_000` (200 s at 1000 Hz).
pub const DEFAULT_MAX_FRAMES: usize = 200_000;

/// One point of a frame, m: `[x, y, z]`; `z` is `0` in a 2-D recording.
pub type Point = [f64; 3];

/// A recorded motion: the grip, the club head and (optionally) the hub, frame by frame.
///
/// Every array of points has one entry per frame, `None` where the point is missing from that
/// frame. Coordinates are in metres in the recording's own frame (a motion-capture lab's axes,
/// or the swing plane's when the recording is 2-D, every `z` then `0`). The readers give it,
/// the service's JSON form builds it, and the solver's analysis takes it as it is.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// The time of each frame, s: frame `i` at `i / frame_rate_hz` from the first frame when
    /// the recording declares a rate (C3D's `POINT:RATE`; a CSV without a `t_s` column), or
    /// the times as written (a CSV's `t_s` column).
    pub t_s: Vec<f64>,
    /// The frame rate, Hz, when the frames are declared evenly spaced (`t_s` then holds
    /// `i / rate`, and the analysis takes the rate as the clock); `None` when the times were
    /// given frame by frame.
    pub frame_rate_hz: Option<f64>,
    /// 2-D (points already in the swing plane; every `z` is `0`) or 3-D (points in the lab).
    pub dimensions: Dimensions,
    /// The grip point (between the hands), m.
    pub hands_m: Vec<Option<Point>>,
    /// The middle of the club face, m.
    pub head_m: Vec<Option<Point>>,
    /// The hub (mid-sternum), m, when the recording has one.
    pub hub_m: Option<Hub>,
    /// C3D: the labels of the file's points (`POINT:LABELS`, then `LABELS2`, …), trailing
    /// padding removed; empty for a CSV table.
    pub labels: Vec<String>,
    /// C3D: the file's events, on the recording's clock; empty for a CSV table.
    pub events: Vec<Event>,
    /// Where the coordinates' unit came from.
    pub units_source: UnitsSource,
    /// Every departure from the specification the reader tolerated.
    pub warnings: Vec<Warning>,
}

/// The hub of a recording: one point per frame, or one fixed point.
#[derive(Debug, Clone, PartialEq)]
pub enum Hub {
    /// One point per frame (`None` where missing), m.
    PerFrame(Vec<Option<Point>>),
    /// One point for the whole recording, m.
    Fixed(Point),
}

/// Whether a recording's points have two coordinates or three.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dimensions {
    /// `x`, `y` in the swing plane.
    Two,
    /// `x`, `y`, `z` in the lab.
    Three,
}

impl Dimensions {
    /// 2 or 3.
    pub fn count(self) -> usize {
        match self {
            Dimensions::Two => 2,
            Dimensions::Three => 3,
        }
    }
}

/// A labelled moment of a recording (C3D's `EVENT` group, or the header's events).
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// The event's label (`EVENT:LABELS`, e.g. `Foot Strike`; a header event's 4-character
    /// name), trailing padding removed.
    pub label: String,
    /// Its context (`EVENT:CONTEXTS`, e.g. `Left`); empty when the file gives none.
    pub context: String,
    /// Its time on the recording's clock, s: `0` at the file's first frame.
    pub time_s: f64,
}

/// Where a recording's unit of length came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UnitsSource {
    /// C3D: the file's `POINT:UNITS`.
    PointUnits(LengthUnit),
    /// C3D: the caller's `units`, the file having no usable `POINT:UNITS`.
    Given(LengthUnit),
    /// Metres, as the names (`…_m`) say: a CSV table's columns, the JSON form's fields.
    Metres,
}

/// A unit of length that marker coordinates come in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LengthUnit {
    /// Millimetres, `mm`: what motion-capture systems write.
    Millimetre,
    /// Centimetres, `cm`.
    Centimetre,
    /// Metres, `m`.
    Metre,
    /// Inches, `in`.
    Inch,
    /// Feet, `ft`.
    Foot,
}

impl LengthUnit {
    /// The names accepted, as a list for messages.
    pub const NAMES: &'static str = "mm, cm, m, in, ft";

    /// The unit a name denotes: `mm`, `cm`, `m`, `in`, `ft`, or their words (`millimetres`,
    /// `meter`, `inches`, `feet`, …), in any case, padding ignored. `None` for anything else.
    ///
    /// # Example
    /// ```
    /// use nearimpact_recording::LengthUnit;
    /// assert_eq!(LengthUnit::parse("MM  "), Some(LengthUnit::Millimetre));
    /// assert_eq!(LengthUnit::parse("inches"), Some(LengthUnit::Inch));
    /// assert_eq!(LengthUnit::parse("furlong"), None);
    /// ```
    pub fn parse(name: &str) -> Option<LengthUnit> {
        let name = name.trim_matches(|c: char| c.is_whitespace() || c == '\0');
        let name = name.to_ascii_lowercase();
        Some(match name.as_str() {
            "mm" | "millimetre" | "millimetres" | "millimeter" | "millimeters" => {
                LengthUnit::Millimetre
            }
            "cm" | "centimetre" | "centimetres" | "centimeter" | "centimeters" => {
                LengthUnit::Centimetre
            }
            "m" | "metre" | "metres" | "meter" | "meters" => LengthUnit::Metre,
            "in" | "inch" | "inches" => LengthUnit::Inch,
            "ft" | "foot" | "feet" => LengthUnit::Foot,
            _ => return None,
        })
    }

    /// Metres in one of this unit (exact: the inch is 0.0254 m by definition).
    pub fn metres(self) -> f64 {
        match self {
            LengthUnit::Millimetre => 1e-3,
            LengthUnit::Centimetre => 1e-2,
            LengthUnit::Metre => 1.0,
            LengthUnit::Inch => 0.0254,
            LengthUnit::Foot => 0.3048,
        }
    }

    /// The unit's short name: `mm`, `cm`, `m`, `in`, `ft`.
    pub fn symbol(self) -> &'static str {
        match self {
            LengthUnit::Millimetre => "mm",
            LengthUnit::Centimetre => "cm",
            LengthUnit::Metre => "m",
            LengthUnit::Inch => "in",
            LengthUnit::Foot => "ft",
        }
    }
}

/// Everything that can be wrong with a recording file.
///
/// Each error names the part of the request to fix ([`RecordingError::field`]: `file`,
/// `units`, `frame_rate_hz`, `markers.hands[1]`, …) and says what is wrong in words a user can
/// act on (its `Display`).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RecordingError {
    /// The file ends before a part its own header announces.
    #[error("the file is truncated: {part} needs {needed} bytes but the file ends after {found}")]
    Truncated {
        /// The part cut short, in words (`the header`, `the parameter section`, `frame 12`).
        part: String,
        /// The bytes that part needs from the file's start.
        needed: usize,
        /// The file's length, bytes.
        found: usize,
    },
    /// The file is not a C3D file at all.
    #[error("not a C3D file: {0}")]
    NotC3d(String),
    /// The file is a C3D file whose structure is broken beyond what peer readers tolerate.
    #[error("malformed C3D file, {part}: {reason}")]
    Malformed {
        /// Where in the file.
        part: Part,
        /// What is wrong there.
        reason: String,
    },
    /// The file holds no points (`POINT:USED` is 0).
    #[error("the file holds no 3-D points (its header counts 0 points per frame)")]
    NoPoints,
    /// The recording has no frames.
    #[error("the recording holds no frames")]
    NoFrames,
    /// The frame rate is zero, negative or not a number.
    #[error(
        "{source_name} is {rate}: the frame rate must be a positive number of frames per second"
    )]
    BadRate {
        /// The field the rate comes from (`file` for C3D's `POINT:RATE`, `frame_rate_hz`).
        field: &'static str,
        /// Where it was read, in words (`POINT:RATE`, `frame_rate_hz`).
        source_name: &'static str,
        /// The rate as read.
        rate: f64,
    },
    /// The file does not say its unit of length, and the request did not either.
    #[error(
        "the file has no POINT:UNITS, so the unit of its coordinates is unknown: give `units` \
         (one of {names}), e.g. \"units\": \"mm\"",
        names = LengthUnit::NAMES
    )]
    MissingUnits,
    /// A unit of length that is not known, in the file or in the request.
    #[error("{source_name} is \"{written}\", not a unit of length this service reads ({names}){hint}", names = LengthUnit::NAMES)]
    UnknownUnits {
        /// Where it was read (`POINT:UNITS`, `units`).
        source_name: &'static str,
        /// The unit as written.
        written: String,
        /// What to do about it.
        hint: &'static str,
    },
    /// The request's `units` disagrees with the file's `POINT:UNITS`.
    #[error(
        "`units` is \"{given}\" but the file's POINT:UNITS says \"{file}\": leave `units` out \
         (it is for files without POINT:UNITS) or make it agree"
    )]
    ConflictingUnits {
        /// The request's unit.
        given: &'static str,
        /// The file's unit.
        file: &'static str,
    },
    /// A role (`hands`, `head`, `hub`) was given no label.
    #[error("names no label: give at least one of the file's point labels")]
    NoLabels {
        /// The role, e.g. `markers.hands`.
        field: String,
    },
    /// A label the request names is not in the file.
    #[error("label \"{label}\" is not in the file; its labels are: {available}")]
    UnknownLabel {
        /// Where the label was named, e.g. `markers.hands[1]`.
        field: String,
        /// The label as given.
        label: String,
        /// The file's labels, comma-separated (at most [`MAX_LISTED_LABELS`], then a count).
        available: String,
    },
    /// A label the file declares but for which it stores no point.
    #[error(
        "label \"{label}\" is number {number} of the file's labels, but the file stores only \
         {points} points per frame: it names no recorded point"
    )]
    LabelWithoutPoint {
        /// Where the label was named.
        field: String,
        /// The label.
        label: String,
        /// Its position among the file's labels, 1-based.
        number: usize,
        /// The points per frame the file stores.
        points: usize,
    },
    /// More frames than the limit.
    #[error("the recording has {frames} frames, more than the limit of {max} (max_frames)")]
    TooManyFrames {
        /// Frames in the recording (at least; a CSV table is not read past the limit).
        frames: usize,
        /// The limit.
        max: usize,
    },
    /// CSV: a column name that is not one of the recording's.
    #[error("column {number} is \"{name}\", which is not a recording column: the columns are t_s, hands_x_m, hands_y_m, hands_z_m, head_x_m, head_y_m, head_z_m, hub_x_m, hub_y_m, hub_z_m")]
    UnknownColumn {
        /// Its position, 1-based.
        number: usize,
        /// The name as written.
        name: String,
    },
    /// CSV: a column that appears twice.
    #[error("column \"{name}\" appears twice (columns {first} and {second})")]
    DuplicateColumn {
        /// The name.
        name: String,
        /// Its first position, 1-based.
        first: usize,
        /// Its second position, 1-based.
        second: usize,
    },
    /// CSV: a column the others require is missing.
    #[error("there is no \"{name}\" column: {reason}")]
    MissingColumn {
        /// The missing column.
        name: &'static str,
        /// Why it is needed.
        reason: &'static str,
    },
    /// CSV: a cell that is not a finite number.
    #[error("data row {row}, column \"{column}\": \"{value}\" is not a finite number")]
    NotANumber {
        /// The data row, 1-based (the header is not counted).
        row: usize,
        /// The column.
        column: String,
        /// The cell as written (at most 40 characters).
        value: String,
    },
    /// CSV: a point with some coordinates given and others empty.
    #[error("data row {row}: \"{empty}\" is empty but \"{given}\" is not: a point is either all there or all missing")]
    PartialPoint {
        /// The data row, 1-based.
        row: usize,
        /// An empty coordinate's column.
        empty: String,
        /// A given coordinate's column.
        given: String,
    },
    /// CSV: a row with an empty time.
    #[error("data row {row}: t_s is empty; every frame needs its time")]
    MissingTime {
        /// The data row, 1-based.
        row: usize,
    },
    /// CSV: a row with a different number of cells from the header.
    #[error("data row {row} has {found} cells but the header has {expected} columns")]
    RaggedRow {
        /// The data row, 1-based.
        row: usize,
        /// The header's columns.
        expected: usize,
        /// The row's cells.
        found: usize,
    },
    /// CSV: text that is not UTF-8, or a table the CSV reader cannot read.
    #[error("{0}")]
    Table(String),
    /// CSV: neither a `t_s` column nor a frame rate.
    #[error("the table has no t_s column: add one, or give frame_rate_hz (frames at i / rate)")]
    NoTime,
    /// CSV: both a `t_s` column and a frame rate.
    #[error("the table has a t_s column and frame_rate_hz is given too: give one of them")]
    TimeAndRate,
}

/// How many of a file's labels an [`RecordingError::UnknownLabel`] lists before it counts the
/// rest: `200`.
pub const MAX_LISTED_LABELS: usize = 200;

impl RecordingError {
    /// The part of the request to fix: `file` for the file's content, `units`,
    /// `frame_rate_hz`, or the label's place in `markers` (`markers.hands[1]`).
    ///
    /// # Example
    /// ```
    /// use nearimpact_recording::RecordingError;
    /// assert_eq!(RecordingError::MissingUnits.field(), "units");
    /// assert_eq!(RecordingError::NoFrames.field(), "file");
    /// ```
    pub fn field(&self) -> String {
        match self {
            RecordingError::MissingUnits
            | RecordingError::ConflictingUnits { .. }
            | RecordingError::UnknownUnits { .. } => "units".to_string(),
            RecordingError::BadRate { field, .. } => (*field).to_string(),
            RecordingError::TimeAndRate => "frame_rate_hz".to_string(),
            RecordingError::NoLabels { field }
            | RecordingError::UnknownLabel { field, .. }
            | RecordingError::LabelWithoutPoint { field, .. } => field.clone(),
            _ => "file".to_string(),
        }
    }

    /// Whether the error is the file's own structure (truncated, not C3D, malformed, a CSV
    /// table that is not a recording's), rather than a request that does not fit the file.
    ///
    /// # Example
    /// ```
    /// use nearimpact_recording::RecordingError;
    /// assert!(RecordingError::NotC3d("its second byte is 0".into()).is_unreadable());
    /// assert!(!RecordingError::MissingUnits.is_unreadable());
    /// ```
    pub fn is_unreadable(&self) -> bool {
        matches!(
            self,
            RecordingError::Truncated { .. }
                | RecordingError::NotC3d(_)
                | RecordingError::Malformed { .. }
                | RecordingError::NoPoints
                | RecordingError::NoFrames
                | RecordingError::BadRate { field: "file", .. }
                | RecordingError::UnknownColumn { .. }
                | RecordingError::DuplicateColumn { .. }
                | RecordingError::MissingColumn { .. }
                | RecordingError::NotANumber { .. }
                | RecordingError::PartialPoint { .. }
                | RecordingError::MissingTime { .. }
                | RecordingError::RaggedRow { .. }
                | RecordingError::Table(_)
        )
    }
}

/// A departure from the specification that a reader met and tolerated, and what it did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Warning {
    /// A stable name for the kind of departure, e.g. `frame_count_disagrees`.
    pub code: &'static str,
    /// What the file says and what was read, in words.
    pub message: String,
}

impl Warning {
    pub(crate) fn new(code: &'static str, message: impl Into<String>) -> Warning {
        Warning {
            code,
            message: message.into(),
        }
    }
}

/// The part of a file an error is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    /// The header (the file's first 512 bytes).
    Header,
    /// The parameter section, at this byte from the file's start.
    Parameter {
        /// The byte of the record at fault, from the file's start.
        at: usize,
    },
    /// The data, from this frame (0-based).
    Frame(usize),
}

impl fmt::Display for Part {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Part::Header => write!(f, "the header"),
            Part::Parameter { at } => write!(f, "the parameter section at byte {at}"),
            Part::Frame(frame) => write!(f, "frame {frame} (0-based)"),
        }
    }
}

/// How a point's fourth word (its residual) decides whether it is valid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Residuals {
    /// A point whose residual word is negative is invalid, as the specification says
    /// (default).
    #[default]
    Spec,
    /// Every stored point with finite coordinates is taken, for files whose writer flags
    /// every point invalid while storing real coordinates.
    Ignore,
}

/// The file's labels for a message: comma-separated, the first [`MAX_LISTED_LABELS`] and then
/// how many more.
///
/// # Example
/// ```
/// use nearimpact_recording::list_labels;
/// assert_eq!(list_labels(&["LGRIP".into(), "HEAD".into()]), r#""LGRIP", "HEAD""#);
/// ```
pub fn list_labels(labels: &[String]) -> String {
    if labels.is_empty() {
        return "none (the file has no POINT:LABELS)".to_string();
    }
    let mut list = labels
        .iter()
        .take(MAX_LISTED_LABELS)
        .map(|l| format!("\"{l}\""))
        .collect::<Vec<_>>()
        .join(", ");
    if labels.len() > MAX_LISTED_LABELS {
        list.push_str(&format!(" and {} more", labels.len() - MAX_LISTED_LABELS));
    }
    list
}
