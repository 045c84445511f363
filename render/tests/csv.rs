//! CSV tables: the header is the JSON field names, and parsing the table back gives the
//! records' numbers exactly.

mod common;

use common::{paper_fit, parse_csv, state, sweep, StateRow, IMPACT_STATE_FIELDS, PAPER_XI};
use nearimpact_render::csv::{grid_cells, grid_csv, to_csv, GridCell};
use nearimpact_render::RenderError;
use nearimpact_solver::{ErrorGrid, Model};
use serde::Serialize;
use serde_json::json;

#[test]
fn impact_state_csv_header_is_the_json_field_names_and_numbers_round_trip() {
    let model = Model::paper();
    let rows: Vec<StateRow> = sweep(&model, &PAPER_XI, 11)
        .iter()
        .map(|s| StateRow::new(s, None))
        .collect();
    let table = parse_csv(&to_csv(&rows).unwrap());

    assert_eq!(table[0], IMPACT_STATE_FIELDS);
    // The header is also exactly the keys serde_json gives the record, in order.
    let json = serde_json::to_value(&rows[0]).unwrap();
    let keys: Vec<&str> = json
        .as_object()
        .unwrap()
        .keys()
        .map(String::as_str)
        .collect();
    assert_eq!(table[0], keys);

    assert_eq!(table.len(), rows.len() + 1);
    for (record, row) in table[1..].iter().zip(&rows) {
        assert_eq!(record.len(), IMPACT_STATE_FIELDS.len());
        for (text, value) in record.iter().zip(row.numbers()) {
            let parsed: f64 = text.parse().unwrap();
            // Full precision: the very same double, not a rounded one.
            assert_eq!(parsed.to_bits(), value.to_bits(), "{text} != {value:e}");
        }
        // And the same numbers a JSON client reads from the same record.
        let json = serde_json::to_value(row).unwrap();
        for (name, text) in IMPACT_STATE_FIELDS[..31].iter().zip(record) {
            let from_json = json[name].as_f64().unwrap();
            assert_eq!(
                text.parse::<f64>().unwrap().to_bits(),
                from_json.to_bits(),
                "{name}"
            );
        }
        assert_eq!(record[31], if row.realizable { "true" } else { "false" });
        assert_eq!(record[32], "", "an absent note is an empty field");
    }
}

#[test]
fn the_paper_case_row_carries_the_paper_couple() {
    // Section VII: 100 mph, ξ = 1, y = 0.5 y_max gives Kα = −43.4 N m.
    let row = StateRow::new(&state(&Model::paper(), 1.0, 0.5), None);
    let table = parse_csv(&to_csv([&row]).unwrap());
    let k_alpha: f64 = table[1][16].parse().unwrap();
    assert_eq!(table[0][16], "k_alpha_n_m");
    assert!((k_alpha + 43.4).abs() < 0.05, "Kα = {k_alpha}");
}

#[test]
fn text_fields_are_quoted_so_they_parse_back_whole() {
    let model = Model::paper();
    let s = state(&model, 1.0, 0.5);
    let notes = [
        "plain",
        "with, comma",
        "with \"quotes\"",
        "two\r\nlines",
        "",
    ];
    let rows: Vec<StateRow> = notes.iter().map(|n| StateRow::new(&s, Some(n))).collect();
    let table = parse_csv(&to_csv(&rows).unwrap());
    for (record, note) in table[1..].iter().zip(notes) {
        assert_eq!(record.len(), IMPACT_STATE_FIELDS.len());
        assert_eq!(record[32], note);
    }
}

#[test]
fn extreme_doubles_and_integers_keep_their_value() {
    #[derive(Serialize)]
    struct Row {
        count: u64,
        offset: i64,
        value: f64,
    }
    let values = [
        f64::MIN_POSITIVE,
        5e-324,
        f64::MAX,
        -0.0,
        0.1 + 0.2,
        1.0 / 3.0,
        -1234.5678e-9,
    ];
    let rows: Vec<Row> = values
        .iter()
        .enumerate()
        .map(|(i, &value)| Row {
            count: u64::MAX - i as u64,
            offset: -(i as i64),
            value,
        })
        .collect();
    let table = parse_csv(&to_csv(&rows).unwrap());
    assert_eq!(table[0], ["count", "offset", "value"]);
    for (record, row) in table[1..].iter().zip(&rows) {
        assert_eq!(record[0].parse::<u64>().unwrap(), row.count);
        assert_eq!(record[1].parse::<i64>().unwrap(), row.offset);
        assert_eq!(
            record[2].parse::<f64>().unwrap().to_bits(),
            row.value.to_bits()
        );
    }
}

#[test]
fn fit_grid_csv_has_one_row_per_cell_with_its_coordinates() {
    let result = paper_fit(&Model::paper());
    let grids = result.grid.as_ref().unwrap();
    let table = parse_csv(&grid_csv(grids).unwrap());
    assert_eq!(table[0], ["delta_m", "xi", "y_frac", "log10_error"]);

    // The paper's box: 4 δ panels of 81 ξ × 101 y cells.
    assert_eq!(table.len() - 1, 4 * 81 * 101);
    let mut records = table[1..].iter();
    for g in grids {
        for (r, xi) in g.xi.iter().enumerate() {
            for (c, y) in g.y_frac.iter().enumerate() {
                let record = records.next().unwrap();
                let num = |i: usize| record[i].parse::<f64>().unwrap();
                assert_eq!(num(0), g.delta_m);
                assert_eq!(num(1), *xi);
                assert_eq!(num(2), *y);
                match g.log10_error[r * g.y_frac.len() + c] {
                    Some(e) => assert_eq!(num(3).to_bits(), e.to_bits()),
                    None => assert_eq!(record[3], ""),
                }
            }
        }
    }
    assert!(records.next().is_none());
}

#[test]
fn grid_cells_walk_each_panel_row_major() {
    let grid = ErrorGrid {
        delta_m: 0.0762,
        xi: vec![0.9, 1.0, 1.1],
        y_frac: vec![0.0, 0.5],
        log10_error: vec![
            Some(-1.0),
            Some(-1.5),
            None,
            Some(-2.0),
            Some(-0.5),
            Some(0.0),
        ],
    };
    let cells: Vec<GridCell> = grid_cells(std::slice::from_ref(&grid)).unwrap().collect();
    let expected = [
        (0.9, 0.0, Some(-1.0)),
        (0.9, 0.5, Some(-1.5)),
        (1.0, 0.0, None),
        (1.0, 0.5, Some(-2.0)),
        (1.1, 0.0, Some(-0.5)),
        (1.1, 0.5, Some(0.0)),
    ];
    assert_eq!(cells.len(), expected.len());
    for (cell, (xi, y, e)) in cells.iter().zip(expected) {
        assert_eq!(
            (cell.delta_m, cell.xi, cell.y_frac, cell.log10_error),
            (0.0762, xi, y, e)
        );
    }
}

#[test]
fn a_grid_whose_cells_do_not_match_its_axes_is_a_typed_error() {
    let grid = ErrorGrid {
        delta_m: 0.0508,
        xi: vec![1.0, 1.1],
        y_frac: vec![0.5],
        log10_error: vec![Some(-1.0)],
    };
    let err = grid_csv(&[grid]).unwrap_err();
    assert_eq!(
        err,
        RenderError::MalformedGrid {
            delta_m: 0.0508,
            expected: 2,
            found: 1
        }
    );
}

#[test]
fn no_rows_is_a_typed_error_not_an_empty_table() {
    let none: Vec<StateRow> = Vec::new();
    assert!(matches!(to_csv(&none), Err(RenderError::NoData { .. })));
}

#[test]
fn nested_values_are_rejected_naming_the_row() {
    let rows = [
        json!({"t_s": 0.0, "force_n": 1.0}),
        json!({"t_s": 1.0, "force_n": [1.0, 2.0]}),
    ];
    match to_csv(&rows) {
        Err(RenderError::NotFlat { row, reason }) => {
            assert_eq!(row, 1);
            assert!(reason.contains("force_n"), "{reason}");
        }
        other => panic!("expected NotFlat, got {other:?}"),
    }
    assert!(matches!(
        to_csv([json!(3.5)]),
        Err(RenderError::NotFlat { row: 0, .. })
    ));
}

#[test]
fn rows_with_other_fields_than_the_header_are_rejected() {
    let rows = [json!({"a": 1, "b": 2}), json!({"a": 1, "c": 2})];
    assert!(matches!(
        to_csv(&rows),
        Err(RenderError::RaggedRows { row: 1, .. })
    ));
    let rows = [json!({"a": 1, "b": 2}), json!({"a": 1})];
    assert!(matches!(
        to_csv(&rows),
        Err(RenderError::RaggedRows { row: 1, .. })
    ));
}
