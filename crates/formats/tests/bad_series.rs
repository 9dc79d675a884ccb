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

/// Headers that disagree with the rows of the fixtures: a warning that
/// names the file, the line, what the header says and what was found.
#[test]
fn headers_that_disagree_with_the_rows_warn_with_file_and_line() {
    use msk_formats::storage::parse_storage_with_warnings;
    use msk_formats::trc::parse_trc_with_warnings;
    let mot = fixture("trials/stoop_natural_coordinates.mot");
    let lines: Vec<&str> = mot.lines().collect();
    // Cut at a line boundary after 293 rows (line 300).
    let cut = lines[..300].join("\n") + "\n";
    let (t, w) = parse_storage_with_warnings(&cut, Path::new("cut.mot")).unwrap();
    assert_eq!(t.nrows(), 293);
    assert_eq!(
        w,
        ["cut.mot:300: header says nRows=697 but the file ends after 293 data rows (cut short?); the 293 rows present are used"]
    );
    let more = mot.replace("nRows=697", "nRows=600");
    let (t, w) = parse_storage_with_warnings(&more, Path::new("more.mot")).unwrap();
    assert_eq!(t.nrows(), 600);
    assert!(
        w.len() == 1 && w[0].starts_with("more.mot:608: header says nRows=600 but the file has 697 data rows; the 97 row(s) from line 608 on are ignored"),
        "{w:?}"
    );
    let cols = mot.replace("nColumns=42", "nColumns=41");
    let (_, w) = parse_storage_with_warnings(&cols, Path::new("cols.mot")).unwrap();
    assert_eq!(
        w,
        ["cols.mot:7: header says nColumns=41 but the label line has 42 columns; the labels are used"]
    );
    // A repeated row (line 20 twice): kept with a warning; the same time
    // with another value: an error.
    let mut dup: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
    dup.insert(20, lines[19].to_string());
    let dup = dup.join("\n").replace("nRows=697", "nRows=698") + "\n";
    let (t, w) = parse_storage_with_warnings(&dup, Path::new("dup.mot")).unwrap();
    assert_eq!(t.nrows(), 698);
    assert!(
        w.len() == 1 && w[0].starts_with("dup.mot:21: row 14 repeats the previous row"),
        "{w:?}"
    );
    let other = edit_line(&dup, 21, |l| l.replacen("\t0\t", "\t0.5\t", 1));
    let e = parse_storage(&other, Path::new("dup.mot"))
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with(
            "dup.mot:21: row 14: time 0.1 repeats the previous row's time with different values"
        ),
        "{e}"
    );

    let trc = fixture("trials/stoop_natural_markers.trc");
    let head: Vec<&str> = trc.lines().take(60).collect();
    let (t, w) = parse_trc_with_warnings(&(head.join("\n") + "\n"), Path::new("cut.trc")).unwrap();
    assert_eq!(t.time.len(), 54);
    assert_eq!(
        w,
        ["cut.trc:60: header says NumFrames=697 but the file has 54 frames (cut short?); the 54 frames present are used"]
    );
}
