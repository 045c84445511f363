//! CSV tables: one row per record, header = the records' JSON field names.
//!
//! Rows are taken as anything that implements [`serde::Serialize`] and serializes to a flat
//! JSON object — the very types the service serializes to JSON — and written field by field
//! in the order serde produces them. The header is therefore the JSON names by construction
//! and cannot drift from them. The order comes from serde_json's `preserve_order` feature,
//! which this crate enables (cargo unifies it across the workspace: every `serde_json::Map`
//! in the build keeps insertion order).
//!
//! Values: numbers in full precision (Rust's `{}` for `f64`, which round-trips), booleans as
//! `true`/`false`, strings quoted per RFC 4180 when they need it, `null` (an absent `Option`)
//! as an empty field. Lines end in CRLF, as RFC 4180 specifies.

use serde::Serialize;
use serde_json::{Map, Value};

use nearimpact_solver::ErrorGrid;

use crate::error::RenderError;

/// One cell of a fit's error surface, as a CSV row.
///
/// # Example
/// ```
/// use nearimpact_render::csv::{to_csv, GridCell};
/// let cell = GridCell { delta_m: 0.0508, xi: 1.0, y_frac: 0.5, log10_error: Some(-1.2) };
/// let csv = to_csv([cell]).unwrap();
/// assert_eq!(csv, "delta_m,xi,y_frac,log10_error\r\n0.0508,1,0.5,-1.2\r\n");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GridCell {
    /// The panel's `δ`, m.
    pub delta_m: f64,
    /// `ξ` of the cell.
    pub xi: f64,
    /// `y / y_max` of the cell.
    pub y_frac: f64,
    /// `log10(E)`, empty where the cell was excluded.
    pub log10_error: Option<f64>,
}

/// The cells of the error surfaces, panel by panel, each panel row-major (`ξ` rows of `y` cells).
///
/// # Errors
/// [`RenderError::MalformedGrid`] when a panel's cell count is not `xi.len() × y_frac.len()`.
///
/// # Example
/// ```
/// use nearimpact_render::csv::grid_cells;
/// use nearimpact_solver::ErrorGrid;
/// let grid = ErrorGrid { delta_m: 0.0508, xi: vec![0.9, 1.1], y_frac: vec![0.0, 1.0],
///                        log10_error: vec![Some(-1.0), None, Some(-0.5), Some(-2.0)] };
/// let cells: Vec<_> = grid_cells(std::slice::from_ref(&grid)).unwrap().collect();
/// assert_eq!(cells[2].xi, 1.1);
/// assert_eq!(cells[1].log10_error, None);
/// ```
pub fn grid_cells(grids: &[ErrorGrid]) -> Result<impl Iterator<Item = GridCell> + '_, RenderError> {
    for g in grids {
        check_grid(g)?;
    }
    Ok(grids.iter().flat_map(|g| {
        let columns = g.y_frac.len();
        g.log10_error
            .iter()
            .enumerate()
            .map(move |(i, e)| GridCell {
                delta_m: g.delta_m,
                xi: g.xi[i / columns],
                y_frac: g.y_frac[i % columns],
                log10_error: *e,
            })
    }))
}

/// Checks that a panel has one cell per (`ξ`, `y`) pair.
pub(crate) fn check_grid(g: &ErrorGrid) -> Result<(), RenderError> {
    let expected = g.xi.len() * g.y_frac.len();
    if g.log10_error.len() != expected {
        return Err(RenderError::MalformedGrid {
            delta_m: g.delta_m,
            expected,
            found: g.log10_error.len(),
        });
    }
    Ok(())
}

/// The fit's error surfaces as CSV: `delta_m,xi,y_frac,log10_error`, one row per cell.
///
/// # Errors
/// [`RenderError::MalformedGrid`] for a panel whose cell count does not match its axes;
/// [`RenderError::NoData`] when there are no cells at all.
///
/// # Example
/// ```
/// use nearimpact_render::csv::grid_csv;
/// use nearimpact_solver::ErrorGrid;
/// let grid = ErrorGrid { delta_m: 0.0508, xi: vec![1.0], y_frac: vec![0.25],
///                        log10_error: vec![None] };
/// assert_eq!(grid_csv(&[grid]).unwrap(), "delta_m,xi,y_frac,log10_error\r\n0.0508,1,0.25,\r\n");
/// ```
pub fn grid_csv(grids: &[ErrorGrid]) -> Result<String, RenderError> {
    to_csv(grid_cells(grids)?)
}

/// Writes `rows` as CSV, the header being the field names of their JSON form.
///
/// Every row must serialize to a JSON object with the same field names in the same order
/// (a struct deriving `Serialize` does), whose values are numbers, booleans, strings or null.
///
/// # Errors
/// * [`RenderError::NoData`] when `rows` is empty (there is no header to write);
/// * [`RenderError::NotFlat`] when a row is not an object or a value is an array or object;
/// * [`RenderError::RaggedRows`] when a row's fields differ from the first row's;
/// * [`RenderError::Serialize`] when the row's `Serialize` implementation fails.
///
/// # Example
/// ```
/// #[derive(serde::Serialize)]
/// struct Row { t_s: f64, force_n: f64, realizable: bool }
/// let csv = nearimpact_render::csv::to_csv([
///     Row { t_s: -0.0005, force_n: 259.75, realizable: true },
///     Row { t_s: 0.0, force_n: 1.0 / 3.0, realizable: false },
/// ]).unwrap();
/// assert_eq!(csv, "t_s,force_n,realizable\r\n\
///                  -0.0005,259.75,true\r\n\
///                  0,0.3333333333333333,false\r\n");
/// ```
pub fn to_csv<I, T>(rows: I) -> Result<String, RenderError>
where
    I: IntoIterator<Item = T>,
    T: Serialize,
{
    let mut out = String::new();
    let mut header: Option<Vec<String>> = None;
    for (row, record) in rows.into_iter().enumerate() {
        let map = flat_object(row, &record)?;
        match &header {
            None => {
                let names: Vec<String> = map.keys().cloned().collect();
                push_line(&mut out, names.iter().map(|n| quote(n)));
                header = Some(names);
            }
            Some(names) => {
                if map.len() != names.len() || !map.keys().zip(names).all(|(a, b)| a == b) {
                    return Err(RenderError::RaggedRows {
                        row,
                        expected: names.join(","),
                        found: map.keys().cloned().collect::<Vec<_>>().join(","),
                    });
                }
            }
        }
        let fields = map
            .iter()
            .map(|(name, value)| field(row, name, value))
            .collect::<Result<Vec<_>, _>>()?;
        push_line(&mut out, fields.into_iter());
    }
    if header.is_none() {
        return Err(RenderError::NoData {
            what: "there are no rows to tabulate".into(),
        });
    }
    Ok(out)
}

/// Serializes one row to a JSON object, keeping the field order of its `Serialize`
/// implementation (serde_json's `preserve_order` feature).
fn flat_object<T: Serialize>(row: usize, record: &T) -> Result<Map<String, Value>, RenderError> {
    match serde_json::to_value(record) {
        Ok(Value::Object(map)) => Ok(map),
        Ok(other) => Err(RenderError::NotFlat {
            row,
            reason: format!("expected an object, found {}", kind(&other)),
        }),
        Err(e) => Err(RenderError::Serialize {
            row,
            reason: e.to_string(),
        }),
    }
}

/// One CSV field from one JSON value.
fn field(row: usize, name: &str, value: &Value) -> Result<String, RenderError> {
    Ok(match value {
        Value::Null => String::new(),
        Value::Bool(b) => b.to_string(),
        Value::Number(n) => {
            // Integers print as integers; everything else through f64's `{}`, the shortest
            // string that parses back to the same f64.
            if let Some(i) = n.as_i64() {
                i.to_string()
            } else if let Some(u) = n.as_u64() {
                u.to_string()
            } else {
                n.as_f64().map(|f| f.to_string()).unwrap_or_default()
            }
        }
        Value::String(s) => quote(s),
        Value::Array(_) | Value::Object(_) => {
            return Err(RenderError::NotFlat {
                row,
                reason: format!("field `{name}` is {}", kind(value)),
            })
        }
    })
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

/// RFC 4180: a field with a comma, a quote or a line break is quoted, quotes doubled.
fn quote(s: &str) -> String {
    if s.contains([',', '"', '\r', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_owned()
    }
}

fn push_line(out: &mut String, fields: impl Iterator<Item = String>) {
    for (i, f) in fields.enumerate() {
        if i > 0 {
            out.push(',');
        }
        out.push_str(&f);
    }
    out.push_str("\r\n");
}
