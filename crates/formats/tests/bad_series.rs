//! Time series that lie about themselves fail with the file, the line and
//! what was found: non-finite values, times going back, rows cut short.
//! The files are the project's fixtures with one value changed, at test
//! time.

use std::path::Path;

use msk_formats::{parse_storage, parse_trc};

fn fixture(rel: &str) -> String {
    std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../fixtures")
            .join(rel),
    )
    .unwrap()
}

/// Line `n` (1-based) of `text` replaced by `f(line)`.
fn edit_line(text: &str, n: usize, f: impl Fn(&str) -> String) -> String {
    text.lines()
        .enumerate()
        .map(|(i, l)| if i + 1 == n { f(l) } else { l.to_string() })
        .collect::<Vec<_>>()
        .join("\n")
        + "\n"
}

/// The line number of the first data row of a `.mot` (after `endheader`
/// and the labels).
fn first_data_line(text: &str) -> usize {
    text.lines().position(|l| l.trim() == "endheader").unwrap() + 3
}

fn storage_error(text: &str) -> String {
    match parse_storage(text, Path::new("changed.mot")) {
        Ok(_) => panic!("accepted"),
        Err(e) => e.to_string(),
    }
}

/// Replace field `col` (0-based, tab-separated) of a line.
fn set_field(line: &str, col: usize, value: &str) -> String {
    let mut f: Vec<String> = line.split('\t').map(str::to_string).collect();
    f[col] = value.to_string();
    f.join("\t")
}

#[test]
fn a_nan_value_names_row_and_column() {
    let text = fixture("trials/stoop_natural_coordinates.mot");
    let n = first_data_line(&text) + 4;
    let err = storage_error(&edit_line(&text, n, |l| set_field(l, 3, "NaN")));
    assert!(err.contains(&format!("changed.mot:{n}:")), "{err}");
    assert!(err.contains("row 5, column 4"), "{err}");
    assert!(err.contains("NaN is not a finite number"), "{err}");
}

#[test]
fn an_infinite_value_is_refused() {
    let text = fixture("trials/stoop_natural_grf.mot");
    let n = first_data_line(&text) + 10;
    let err = storage_error(&edit_line(&text, n, |l| set_field(l, 2, "-inf")));
    assert!(err.contains(&format!("changed.mot:{n}:")), "{err}");
    assert!(err.contains("row 11, column 3"), "{err}");
    assert!(err.contains("is not a finite number"), "{err}");
}

#[test]
fn a_time_going_back_is_refused() {
    let text = fixture("trials/stoop_natural_coordinates.mot");
    let n = first_data_line(&text) + 2;
    let err = storage_error(&edit_line(&text, n, |l| set_field(l, 0, "-1")));
    assert!(err.contains(&format!("changed.mot:{n}:")), "{err}");
    assert!(err.contains("expected non-decreasing time"), "{err}");
}

#[test]
fn a_file_cut_mid_row_is_refused() {
    let text = fixture("trials/stoop_natural_coordinates.mot");
    let lines: Vec<&str> = text.lines().collect();
    let last = lines.len();
    let cut = lines[last - 1]
        .split('\t')
        .take(5)
        .collect::<Vec<_>>()
        .join("\t");
    let text = lines[..last - 1].join("\n") + "\n" + &cut;
    let err = storage_error(&text);
    assert!(err.contains(&format!("changed.mot:{last}:")), "{err}");
    assert!(err.contains("has 5 values, the header has"), "{err}");
}

fn trc_error(text: &str) -> String {
    match parse_trc(text, Path::new("changed.trc")) {
        Ok(_) => panic!("accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn an_infinite_marker_coordinate_is_refused() {
    let text = fixture("trials/stoop_natural_markers.trc");
    // Header lines 1-5, a blank line may follow; row 3 of the data.
    let first = text
        .lines()
        .enumerate()
        .skip(5)
        .find(|(_, l)| !l.trim().is_empty())
        .unwrap()
        .0
        + 1;
    let n = first + 2;
    let err = trc_error(&edit_line(&text, n, |l| set_field(l, 4, "inf")));
    assert!(err.contains(&format!("changed.trc:{n}:")), "{err}");
    assert!(err.contains("is not finite"), "{err}");
}

#[test]
fn an_infinite_marker_time_is_refused() {
    let text = fixture("trials/stoop_natural_markers.trc");
    let first = text
        .lines()
        .enumerate()
        .skip(5)
        .find(|(_, l)| !l.trim().is_empty())
        .unwrap()
        .0
        + 1;
    let n = first + 1;
    let err = trc_error(&edit_line(&text, n, |l| set_field(l, 1, "inf")));
    assert!(err.contains(&format!("changed.trc:{n}:")), "{err}");
    assert!(err.contains("expected a time"), "{err}");
}

#[test]
fn a_trc_time_going_back_is_refused() {
    let text = fixture("trials/stoop_natural_markers.trc");
    let first = text
        .lines()
        .enumerate()
        .skip(5)
        .find(|(_, l)| !l.trim().is_empty())
        .unwrap()
        .0
        + 1;
    let n = first + 3;
    let err = trc_error(&edit_line(&text, n, |l| set_field(l, 1, "-5")));
    assert!(err.contains(&format!("changed.trc:{n}:")), "{err}");
    assert!(err.contains("expected non-decreasing time"), "{err}");
}
