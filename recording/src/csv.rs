//! CSV tables into a [`Recording`]: one row per frame, the JSON form's names as columns.
//!
//! The columns are `t_s` (or none, with a frame rate given separately), `hands_x_m`,
//! `hands_y_m`, `head_x_m`, `head_y_m` (required), `hands_z_m` and `head_z_m` (both, for a
//! 3-D recording), and `hub_x_m`, `hub_y_m`[, `hub_z_m`] (optional), in any order; names are
//! compared without regard to ASCII case or surrounding spaces, and a UTF-8 byte-order mark
//! is ignored. An empty cell is a missing coordinate, and a point is either all there or all
//! missing in a row. Every other cell is a finite number in metres or seconds.
//!
//! ```
//! use nearimpact_recording::csv::{read_csv, CsvOptions};
//! let table = "hands_x_m,hands_y_m,head_x_m,head_y_m,hub_x_m,hub_y_m\n\
//!              0.6,-0.1,1.5,-0.4,0,0\n\
//!              0.6,-0.05,1.55,-0.2,0,0\n";
//! let options = CsvOptions { frame_rate_hz: Some(500.0), ..CsvOptions::default() };
//! let rec = read_csv(table.as_bytes(), &options)?;
//! assert_eq!(rec.t_s, [0.0, 0.002]);
//! assert!(rec.hub_m.is_some());
//! # Ok::<(), nearimpact_recording::RecordingError>(())
//! ```

use super::{Dimensions, Hub, Point, Recording, RecordingError, UnitsSource, DEFAULT_MAX_FRAMES};

/// How to read a CSV table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CsvOptions {
    /// The frame rate, Hz, for a table without a `t_s` column: row `i` (0-based) is at
    /// `i / frame_rate_hz` (default: `None`).
    pub frame_rate_hz: Option<f64>,
    /// Most frames accepted (default: [`DEFAULT_MAX_FRAMES`]).
    pub max_frames: usize,
}

impl Default for CsvOptions {
    fn default() -> Self {
        CsvOptions {
            frame_rate_hz: None,
            max_frames: DEFAULT_MAX_FRAMES,
        }
    }
}

/// The points a table can hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Role {
    Hands,
    Head,
    Hub,
}

const ROLES: [Role; 3] = [Role::Hands, Role::Head, Role::Hub];

impl Role {
    fn index(self) -> usize {
        match self {
            Role::Hands => 0,
            Role::Head => 1,
            Role::Hub => 2,
        }
    }
}

/// Every column's name: `t_s`, then `{role}_{axis}_m` for each role and axis.
const NAMES: [&str; 10] = [
    "t_s",
    "hands_x_m",
    "hands_y_m",
    "hands_z_m",
    "head_x_m",
    "head_y_m",
    "head_z_m",
    "hub_x_m",
    "hub_y_m",
    "hub_z_m",
];

/// The name of a role's axis column (`axis` 0, 1, 2 for x, y, z).
fn coordinate_name(role: Role, axis: usize) -> &'static str {
    NAMES[1 + 3 * role.index() + axis]
}

/// Where each known column sits in the table (0-based), indexed like [`NAMES`].
struct Columns {
    at: [Option<usize>; 10],
}

impl Columns {
    fn time(&self) -> Option<usize> {
        self.at[0]
    }

    fn coordinate(&self, role: Role, axis: usize) -> Option<usize> {
        self.at[1 + 3 * role.index() + axis]
    }

    /// Reads the header row and checks that the columns make a recording.
    fn from_header<'h>(
        header: impl Iterator<Item = &'h [u8]>,
    ) -> Result<(Columns, Dimensions), RecordingError> {
        let mut at = [None; 10];
        for (i, raw) in header.enumerate() {
            let name = String::from_utf8_lossy(raw);
            let name = name.trim();
            let Some(known) = NAMES.iter().position(|n| n.eq_ignore_ascii_case(name)) else {
                return Err(RecordingError::UnknownColumn {
                    number: i + 1,
                    name: name.to_string(),
                });
            };
            if let Some(first) = at[known] {
                return Err(RecordingError::DuplicateColumn {
                    name: NAMES[known].to_string(),
                    first: first + 1,
                    second: i + 1,
                });
            }
            at[known] = Some(i);
        }
        let columns = Columns { at };
        let has = |role, axis| columns.coordinate(role, axis).is_some();
        let three_d = ROLES.iter().any(|&r| has(r, 2));
        let hub = (0..3).any(|axis| has(Role::Hub, axis));
        let axes = if three_d { 3 } else { 2 };
        for role in ROLES {
            if role == Role::Hub && !hub {
                continue;
            }
            for axis in 0..axes {
                if !has(role, axis) {
                    let reason = match (role, axis) {
                        (Role::Hub, 0 | 1) => "the table has hub columns, so it needs all of them",
                        (_, 2) => {
                            "the table has z columns, so it is 3-D and every point needs its z \
                             (drop every z column for a 2-D recording)"
                        }
                        _ => "every recording has the grip's and the club head's x and y",
                    };
                    return Err(RecordingError::MissingColumn {
                        name: coordinate_name(role, axis),
                        reason,
                    });
                }
            }
        }
        let dimensions = if three_d {
            Dimensions::Three
        } else {
            Dimensions::Two
        };
        Ok((columns, dimensions))
    }
}

/// Reads a CSV table of a recording.
///
/// # Errors
/// * [`RecordingError::UnknownColumn`], [`RecordingError::DuplicateColumn`],
///   [`RecordingError::MissingColumn`] for a header that does not make a recording.
/// * [`RecordingError::NoTime`] without a `t_s` column or a rate;
///   [`RecordingError::TimeAndRate`] with both; [`RecordingError::BadRate`] for a rate that
///   is not a positive number.
/// * [`RecordingError::RaggedRow`], [`RecordingError::NotANumber`],
///   [`RecordingError::PartialPoint`], [`RecordingError::MissingTime`] naming the data row
///   (1-based) and the column; [`RecordingError::Table`] for what the CSV reader cannot read.
/// * [`RecordingError::NoFrames`] for a table without data rows;
///   [`RecordingError::TooManyFrames`] for more rows than `max_frames`.
///
/// # Example
/// See the [module documentation](self).
pub fn read_csv(bytes: &[u8], options: &CsvOptions) -> Result<Recording, RecordingError> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(true)
        .from_reader(bytes);
    let header = reader
        .byte_headers()
        .map_err(|e| RecordingError::Table(format!("the header row cannot be read: {e}")))?
        .clone();
    if header.is_empty() {
        return Err(RecordingError::NoFrames);
    }
    let (columns, dimensions) = Columns::from_header(header.iter())?;
    let time = match (columns.time(), options.frame_rate_hz) {
        (Some(_), Some(_)) => return Err(RecordingError::TimeAndRate),
        (None, None) => return Err(RecordingError::NoTime),
        (Some(column), None) => Time::Column(column),
        (None, Some(rate)) if rate.is_finite() && rate > 0.0 => Time::Rate(rate),
        (None, Some(rate)) => {
            return Err(RecordingError::BadRate {
                field: "frame_rate_hz",
                source_name: "frame_rate_hz",
                rate,
            })
        }
    };
    let hub = columns.coordinate(Role::Hub, 0).is_some();
    let mut t_s = Vec::new();
    let mut points: [Vec<Option<Point>>; 3] = Default::default();
    let mut record = csv::ByteRecord::new();
    let mut row = 0;
    loop {
        let more = reader
            .read_byte_record(&mut record)
            .map_err(|e| RecordingError::Table(format!("data row {}: {e}", row + 1)))?;
        if !more {
            break;
        }
        row += 1;
        if row > options.max_frames {
            // The rest is counted, not read: bounded by the input's size.
            let rest = reader.byte_records().count();
            return Err(RecordingError::TooManyFrames {
                frames: row + rest,
                max: options.max_frames,
            });
        }
        if record.len() != header.len() {
            return Err(RecordingError::RaggedRow {
                row,
                expected: header.len(),
                found: record.len(),
            });
        }
        let cell = |column: usize| -> Result<Option<f64>, RecordingError> {
            number(&record[column], row, &header[column])
        };
        t_s.push(match time {
            Time::Column(column) => cell(column)?.ok_or(RecordingError::MissingTime { row })?,
            Time::Rate(rate) => (row - 1) as f64 / rate,
        });
        for role in ROLES {
            if role == Role::Hub && !hub {
                continue;
            }
            let mut p = [0.0; 3];
            let mut given = None;
            let mut empty = None;
            for (axis, c) in p.iter_mut().enumerate().take(dimensions.count()) {
                let name = coordinate_name(role, axis);
                let column = columns.coordinate(role, axis).unwrap_or_default();
                match cell(column)? {
                    Some(value) => {
                        *c = value;
                        given = Some(name);
                    }
                    None => empty = Some(name),
                }
            }
            points[role.index()].push(match (given, empty) {
                (Some(given), Some(empty)) => {
                    return Err(RecordingError::PartialPoint {
                        row,
                        empty: empty.to_string(),
                        given: given.to_string(),
                    })
                }
                (Some(_), None) => Some(p),
                (None, _) => None,
            });
        }
    }
    if row == 0 {
        return Err(RecordingError::NoFrames);
    }
    let [hands_m, head_m, hub_m] = points;
    Ok(Recording {
        t_s,
        frame_rate_hz: match time {
            Time::Column(_) => None,
            Time::Rate(rate) => Some(rate),
        },
        dimensions,
        hands_m,
        head_m,
        hub_m: hub.then_some(Hub::PerFrame(hub_m)),
        labels: Vec::new(),
        events: Vec::new(),
        units_source: UnitsSource::Metres,
        warnings: Vec::new(),
    })
}

/// Where a table's times come from.
#[derive(Debug, Clone, Copy)]
enum Time {
    /// The `t_s` column, at this position.
    Column(usize),
    /// Row `i` at `i / rate`, Hz.
    Rate(f64),
}

/// A cell as a number: `None` when empty (spaces only), the value when it is a finite number.
fn number(cell: &[u8], row: usize, column: &[u8]) -> Result<Option<f64>, RecordingError> {
    let text = String::from_utf8_lossy(cell);
    let text = text.trim();
    if text.is_empty() {
        return Ok(None);
    }
    match text.parse::<f64>() {
        Ok(value) if value.is_finite() => Ok(Some(value)),
        _ => Err(RecordingError::NotANumber {
            row,
            column: String::from_utf8_lossy(column).trim().to_string(),
            value: text.chars().take(40).collect(),
        }),
    }
}
