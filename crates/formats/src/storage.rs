//! `.sto` / `.mot` files: OpenSim's `Storage` (versions 0 and 1, SIMM
//! headers) and `STOFileAdapter` (versions 2 and 3) formats.
//!
//! The reader follows `Storage::parseHeaders` and the `Storage(fileName)`
//! constructor: header lines until `endheader`, keys before the first of
//! `" \t="`; version ≤ 1 files split labels and values on any whitespace,
//! version 2/3 files on TAB only. Degrees follow OpenSim: `inDegrees=yes`,
//! a version-0 `.mot`, or `Angles are in degrees.` in a version-0 header.
//!
//! Where OpenSim silently reads garbage (a non-numeric token, a ragged row,
//! decreasing time) this reader fails, naming the line. Where OpenSim goes
//! on, so does this reader, with a warning naming the file, the line, what
//! the header says, what was found and what is assumed: more rows than
//! `nRows` (OpenSim stops at `nRows`, so does this reader), fewer rows than
//! `nRows` (a file cut short: OpenSim appends zero rows at end of file;
//! here only the real rows are kept), `nColumns` disagreeing with the
//! labels (the labels decide). A row that repeats the previous row's time
//! with the same values (OpenSim's own writers sometimes repeat the last
//! row) is kept with a warning, as OpenSim keeps it; a repeated time with
//! different values is an error, since no function of time has two values
//! at one time. A version ≤ 1 header with neither `nRows` nor `nColumns`
//! fails, as in OpenSim.

use std::io::Write;
use std::path::Path;

use super::atomic::write_atomic;
pub use super::table::Table;
use super::FormatError;
use crate::xml::parse_f64;

/// SIMM header keys OpenSim keeps as key/value pairs (`Storage::simmReservedKeys`).
const SIMM_KEYS: &[&str] = &[
    "range",
    "Range",
    "wrap",
    "Wrap",
    "WRAP",
    "event",
    "enforce_loops",
    "enforce_constraints",
    "calc_derivatives",
    "otherdata",
    "units",
];

/// Read a `.sto` / `.mot` file; its warnings (a header that disagrees with
/// the rows, a repeated time) go to stderr ([`crate::report_warnings`]).
pub fn read_storage(path: &Path) -> Result<Table, FormatError> {
    let (table, warnings) = read_storage_with_warnings(path)?;
    crate::report_warnings(&warnings);
    Ok(table)
}

/// Read a `.sto` / `.mot` file, also returning the warnings OpenSim would log.
pub fn read_storage_with_warnings(path: &Path) -> Result<(Table, Vec<String>), FormatError> {
    let text = std::fs::read_to_string(path).map_err(|source| FormatError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_storage_with_warnings(&text, path)
}

/// Parse storage text; `path` names the file in errors and its extension
/// (`.mot`) takes part in the degrees rule.
pub fn parse_storage(text: &str, path: &Path) -> Result<Table, FormatError> {
    parse_storage_with_warnings(text, path).map(|(table, _)| table)
}

/// Header facts gathered before the body is parsed.
struct Header {
    name: Option<String>,
    first_line: Option<String>,
    version: i64,
    nrows: Option<usize>,
    ncols: Option<usize>,
    in_degrees: Option<bool>,
    description: Vec<String>,
    metadata: Vec<(String, String)>,
    /// 0-based index of the first line after `endheader`.
    body_start: usize,
}

/// [`parse_storage`] plus warnings.
pub fn parse_storage_with_warnings(
    text: &str,
    path: &Path,
) -> Result<(Table, Vec<String>), FormatError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let lines: Vec<&str> = text.lines().collect();
    let mut warnings = Vec::new();
    let header = parse_header(&lines, path)?;
    let is_mot = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("mot"));
    let legacy = header.version <= 1;
    if legacy && header.nrows.is_none() && header.ncols.is_none() {
        return Err(FormatError::parse(
            path,
            header.body_start,
            "version ≤ 1 header without nRows/nColumns (or datarows/datacolumns)",
        ));
    }
    let in_degrees = header.in_degrees.unwrap_or(header.version < 1 && is_mot);

    // Label line: first non-blank line after endheader.
    let mut k = header.body_start;
    while k < lines.len() && lines[k].trim().is_empty() {
        k += 1;
    }
    let Some(label_line) = lines.get(k) else {
        return Err(FormatError::parse(
            path,
            k + 1,
            "expected a line of column labels after endheader, found end of file",
        ));
    };
    let labels: Vec<String> = if legacy {
        label_line.split_whitespace().map(str::to_string).collect()
    } else {
        label_line
            .trim_end()
            .split('\t')
            .map(|s| s.trim().to_string())
            .collect()
    };
    let label_lineno = k + 1;
    if let Some(nc) = header.ncols {
        if nc != labels.len() {
            warnings.push(format!(
                "{}:{label_lineno}: header says nColumns={nc} but the label line has {} columns; the labels are used",
                path.display(),
                labels.len()
            ));
        }
    }
    // Like OpenSim: a `time` or `range` label anywhere means the first
    // column is time; otherwise time is the row index.
    let has_time = if legacy {
        labels.iter().any(|l| l == "time" || l == "range")
    } else {
        if labels.first().map(String::as_str) != Some("time") {
            return Err(FormatError::parse(
                path,
                label_lineno,
                format!(
                    "expected the first column label to be \"time\" (version {} file), found {:?}",
                    header.version,
                    labels.first().map(String::as_str).unwrap_or("")
                ),
            ));
        }
        true
    };
    let width = labels.len();
    let data_labels = if has_time {
        labels[1..].to_vec()
    } else {
        labels
    };

    let name = header.name.or(header.first_line).unwrap_or_default();
    let mut table = Table::new(name, data_labels);
    table.in_degrees = in_degrees;
    table.description = header.description;
    table.metadata = header.metadata;

    let mut values: Vec<f64> = Vec::with_capacity(width);
    let mut row_index = 0usize;
    let mut last_line = label_lineno;
    for (offset, line) in lines[k + 1..].iter().enumerate() {
        let lineno = label_lineno + 1 + offset;
        if line.trim().is_empty() {
            continue;
        }
        if legacy && header.nrows.is_some_and(|nr| row_index >= nr) {
            let extra = lines[k + 1 + offset..]
                .iter()
                .filter(|l| !l.trim().is_empty())
                .count();
            warnings.push(format!(
                "{}:{lineno}: header says nRows={row_index} but the file has {} data rows; the {extra} row(s) from line {lineno} on are ignored, as OpenSim does",
                path.display(),
                row_index + extra
            ));
            break;
        }
        values.clear();
        let tokens: Box<dyn Iterator<Item = &str>> = if legacy {
            Box::new(line.split_whitespace())
        } else {
            Box::new(line.trim_end().split('\t').map(str::trim))
        };
        for (col, token) in tokens.enumerate() {
            let v = parse_f64(token).ok_or_else(|| {
                FormatError::parse(
                    path,
                    lineno,
                    format!(
                        "expected a number in column {} ({:?}), found {token:?}",
                        col + 1,
                        column_label(&table, has_time, col)
                    ),
                )
            })?;
            values.push(v);
        }
        if values.len() != width {
            return Err(FormatError::parse(
                path,
                lineno,
                format!(
                    "row {} has {} values, the header has {width} columns",
                    row_index + 1,
                    values.len()
                ),
            ));
        }
        if let Some(col) = values.iter().position(|v| !v.is_finite()) {
            return Err(FormatError::parse(
                path,
                lineno,
                format!(
                    "row {}, column {} ({:?}): {} is not a finite number",
                    row_index + 1,
                    col + 1,
                    column_label(&table, has_time, col),
                    values[col]
                ),
            ));
        }
        let (time, row) = if has_time {
            (values[0], &values[1..])
        } else {
            (row_index as f64, &values[..])
        };
        if time.is_nan() {
            return Err(FormatError::parse(
                path,
                lineno,
                format!("row {}: time is NaN, expected a number", row_index + 1),
            ));
        }
        if let Some(&prev) = table.time.last() {
            if time < prev {
                return Err(FormatError::parse(
                    path,
                    lineno,
                    format!(
                        "row {}: time {time} is before the previous row's {prev}; expected non-decreasing time",
                        row_index + 1
                    ),
                ));
            }
            if time == prev {
                let previous = &table.data[table.data.len() - row.len()..];
                if previous != row {
                    return Err(FormatError::parse(
                        path,
                        lineno,
                        format!(
                            "row {}: time {time} repeats the previous row's time with different values; expected increasing time",
                            row_index + 1
                        ),
                    ));
                }
                warnings.push(format!(
                    "{}:{lineno}: row {} repeats the previous row (time {time}, same values); kept, as OpenSim keeps it",
                    path.display(),
                    row_index + 1
                ));
            }
        }
        table.time.push(time);
        table.data.extend_from_slice(row);
        row_index += 1;
        last_line = lineno;
    }
    if legacy {
        if let Some(nr) = header.nrows {
            if row_index < nr {
                // OpenSim does not fail here: its stream extraction hits end
                // of file and appends zero rows. Keep the real rows only.
                warnings.push(format!(
                    "{}:{last_line}: header says nRows={nr} but the file ends after {row_index} data rows (cut short?); the {row_index} rows present are used",
                    path.display()
                ));
            }
        }
    } else if let Some(nr) = header.nrows.filter(|&nr| nr != row_index) {
        // STOFileAdapter (version 2/3) reads every row whatever nRows says.
        warnings.push(format!(
            "{}:{last_line}: header says nRows={nr} but the file has {row_index} data rows{}; the {row_index} rows present are used",
            path.display(),
            if row_index < nr { " (cut short?)" } else { "" }
        ));
    }
    Ok((table, warnings))
}

fn column_label(table: &Table, has_time: bool, col: usize) -> &str {
    match (has_time, col) {
        (true, 0) => "time",
        (true, c) => table.labels.get(c - 1).map_or("?", String::as_str),
        (false, c) => table.labels.get(c).map_or("?", String::as_str),
    }
}

fn parse_header(lines: &[&str], path: &Path) -> Result<Header, FormatError> {
    let mut h = Header {
        name: None,
        first_line: None,
        version: 0,
        nrows: None,
        ncols: None,
        in_degrees: None,
        description: Vec::new(),
        metadata: Vec::new(),
        body_start: 0,
    };
    let mut first = true;
    for (i, raw) in lines.iter().enumerate() {
        let line = raw.trim();
        if line.is_empty() {
            continue;
        }
        let delim = line.find([' ', '\t', '=']).unwrap_or(line.len());
        let key = &line[..delim];
        let rest = line[delim..].trim_start_matches([' ', '\t', '=']);
        let is_assignment = line[delim..].starts_with('=');
        let count = |what: &str| {
            leading_int(rest).ok_or_else(|| {
                FormatError::parse(
                    path,
                    i + 1,
                    format!("expected a count after {key}, found {rest:?} ({what})"),
                )
            })
        };
        match key {
            "endheader" => {
                h.body_start = i + 1;
                return Ok(h);
            }
            "name" => h.name = Some(rest.to_string()),
            "nr" | "nRows" | "datarows" => h.nrows = Some(count("rows")?),
            "nc" | "nColumns" | "datacolumns" => h.ncols = Some(count("columns")?),
            "version" => {
                h.version = leading_int(rest).map_or(0, |v| v as i64);
            }
            "inDegrees" => {
                let lower = rest.to_ascii_lowercase();
                h.in_degrees = Some(lower == "yes" || lower == "y");
            }
            "Angles" if h.version == 0 && line == "Angles are in degrees." => {
                h.in_degrees = Some(true);
                h.description.push(line.to_string());
            }
            "Angles" if h.version == 0 && line == "Angles are in radians." => {
                h.in_degrees = Some(false);
                h.description.push(line.to_string());
            }
            "DataType" | "OpenSimVersion" if is_assignment => {
                h.metadata.push((key.to_string(), rest.to_string()));
            }
            k if SIMM_KEYS.contains(&k) || (is_assignment && !k.is_empty()) => {
                h.metadata.push((key.to_string(), rest.to_string()));
            }
            _ if first => h.first_line = Some(line.to_string()),
            _ => h.description.push(line.to_string()),
        }
        first = false;
    }
    Err(FormatError::parse(
        path,
        lines.len() + 1,
        "expected a line \"endheader\" ending the header, found end of file",
    ))
}

/// `atoi`-like: the leading unsigned integer of `s`.
fn leading_int(s: &str) -> Option<usize> {
    let end = s.find(|c: char| !c.is_ascii_digit()).unwrap_or(s.len());
    s[..end].parse().ok()
}

/// How values are printed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Precision {
    /// OpenSim's `%{8+p}.{p}lf`: `p` decimals in a field of width `8 + p`
    /// (OpenSim's default is 8; AnalyzeTool's `output_precision` sets `p`).
    Fixed(usize),
    /// Shortest text that reads back to the identical `f64`.
    RoundTrip,
}

/// Options for [`write_storage`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WriteOptions {
    /// Number format.
    pub precision: Precision,
}

impl Default for WriteOptions {
    /// OpenSim's default `%16.8lf`.
    fn default() -> Self {
        Self {
            precision: Precision::Fixed(8),
        }
    }
}

/// Write `table` as an OpenSim 4 (`version=1`) storage file, atomically.
pub fn write_storage(
    path: &Path,
    table: &Table,
    options: &WriteOptions,
) -> Result<(), FormatError> {
    write_atomic(path, |w| write_storage_to(w, table, options))
}

/// Write `table` in OpenSim 4 storage format to any writer.
pub fn write_storage_to(
    w: &mut dyn Write,
    table: &Table,
    options: &WriteOptions,
) -> std::io::Result<()> {
    // The name line must not look like a key, or a reader would take it for one.
    let name = table.name.trim();
    writeln!(w, "{}", if name.is_empty() { "UNKNOWN" } else { name })?;
    writeln!(w, "version=1")?;
    writeln!(w, "nRows={}", table.nrows())?;
    writeln!(w, "nColumns={}", table.ncols() + 1)?;
    writeln!(
        w,
        "inDegrees={}",
        if table.in_degrees { "yes" } else { "no" }
    )?;
    for (k, v) in &table.metadata {
        writeln!(w, "{k}={v}")?;
    }
    for line in &table.description {
        writeln!(w, "{line}")?;
    }
    writeln!(w, "endheader")?;
    write!(w, "time")?;
    for l in &table.labels {
        write!(w, "\t{l}")?;
    }
    writeln!(w)?;
    let mut buf = String::with_capacity(32 * (table.ncols() + 1));
    for i in 0..table.nrows() {
        buf.clear();
        push_number(&mut buf, table.time[i], options.precision);
        for &v in table.row(i) {
            buf.push('\t');
            push_number(&mut buf, v, options.precision);
        }
        buf.push('\n');
        w.write_all(buf.as_bytes())?;
    }
    Ok(())
}

/// Append one number as OpenSim prints it (or round-trip exact).
pub fn push_number(buf: &mut String, v: f64, precision: Precision) {
    use std::fmt::Write as _;
    let _ = match precision {
        Precision::Fixed(p) => {
            crate::decimal::push_fixed(buf, v, 8 + p, p);
            Ok(())
        }
        Precision::RoundTrip => {
            let a = v.abs();
            if a != 0.0 && a.is_finite() && !(1e-5..1e16).contains(&a) {
                write!(buf, "{v:e}")
            } else {
                write!(buf, "{v}")
            }
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(name: &str) -> std::path::PathBuf {
        std::path::PathBuf::from(name)
    }

    #[test]
    fn opensim4_header() {
        let text = "Coordinates\nversion=1\nnRows=2\nnColumns=3\ninDegrees=yes\n\nUnits are S.I. units\nendheader\ntime\ta\tb\n0\t1\t2\n0.5\t3\t4\n";
        let t = parse_storage(text, &p("x.sto")).unwrap();
        assert_eq!(t.name, "Coordinates");
        assert!(t.in_degrees);
        assert_eq!(t.labels, ["a", "b"]);
        assert_eq!(t.time, [0.0, 0.5]);
        assert_eq!(t.row(1), &[3.0, 4.0]);
        assert_eq!(t.description, ["Units are S.I. units"]);
    }

    #[test]
    fn version0_mot_is_degrees_sto_is_not() {
        let text = "states\nnRows=1\nnColumns=2\nendheader\ntime q\n0 1\n";
        assert!(parse_storage(text, &p("a.mot")).unwrap().in_degrees);
        assert!(!parse_storage(text, &p("a.sto")).unwrap().in_degrees);
        let radians = text.replace("endheader", "Angles are in radians.\nendheader");
        assert!(!parse_storage(&radians, &p("a.mot")).unwrap().in_degrees);
        let deg = text.replace("endheader", "Angles are in degrees.\nendheader");
        assert!(parse_storage(&deg, &p("a.sto")).unwrap().in_degrees);
        // "Angles are…" counts only before a version line says version ≥ 1.
        let v1 =
            "s\nversion=1\nnRows=1\nnColumns=2\nAngles are in degrees.\nendheader\ntime q\n0 1\n";
        assert!(!parse_storage(v1, &p("a.sto")).unwrap().in_degrees);
    }

    #[test]
    fn no_time_column_uses_row_index() {
        let text = "n\nnRows=2\nnColumns=2\nendheader\na b\n5 6\n7 8\n";
        let t = parse_storage(text, &p("a.sto")).unwrap();
        assert_eq!(t.labels, ["a", "b"]);
        assert_eq!(t.time, [0.0, 1.0]);
    }

    #[test]
    fn extra_rows_beyond_nrows_are_ignored_with_a_warning() {
        let text = "n\nnRows=1\nnColumns=2\nendheader\ntime q\n0 1\n1 2\n";
        let (t, w) = parse_storage_with_warnings(text, &p("a.sto")).unwrap();
        assert_eq!(t.nrows(), 1);
        assert_eq!(w.len(), 1);
        let short = "n\nnRows=3\nnColumns=2\nendheader\ntime q\n0 1\n1 2\n";
        let (t, w) = parse_storage_with_warnings(short, &p("a.sto")).unwrap();
        assert_eq!(t.nrows(), 2);
        assert!(
            w[0].contains("a.sto:7") && w[0].contains("nRows=3"),
            "{w:?}"
        );
        assert!(w[0].contains("ends after 2 data rows"), "{w:?}");
        let v3 = "n\nversion=3\nnRows=5\nnColumns=2\nendheader\ntime\tq\n0\t1\n1\t2\n";
        let (t, w) = parse_storage_with_warnings(v3, &p("b.sto")).unwrap();
        assert_eq!(t.nrows(), 2);
        assert!(
            w.len() == 1 && w[0].starts_with("b.sto:8: header says nRows=5 but the file has 2"),
            "{w:?}"
        );
        let cols = "n\nnRows=1\nnColumns=3\nendheader\ntime q\n0 1\n";
        let (_, w) = parse_storage_with_warnings(cols, &p("c.sto")).unwrap();
        assert!(
            w.len() == 1
                && w[0].starts_with("c.sto:5: header says nColumns=3 but the label line has 2"),
            "{w:?}"
        );
    }

    #[test]
    fn a_repeated_row_warns_a_repeated_time_with_other_values_fails() {
        let same = "n\nnRows=3\nnColumns=2\nendheader\ntime q\n0 1\n1 2\n1 2\n";
        let (t, w) = parse_storage_with_warnings(same, &p("d.sto")).unwrap();
        assert_eq!(t.nrows(), 3);
        assert!(
            w.len() == 1 && w[0].starts_with("d.sto:8: row 3 repeats the previous row"),
            "{w:?}"
        );
        let other = "n\nnRows=3\nnColumns=2\nendheader\ntime q\n0 1\n1 2\n1 3\n";
        let e = parse_storage(other, &p("d.sto")).unwrap_err().to_string();
        assert!(
            e.starts_with(
                "d.sto:8: row 3: time 1 repeats the previous row's time with different values"
            ),
            "{e}"
        );
    }

    #[test]
    fn errors_name_file_and_line() {
        let cases = [
            (
                "n\nnRows=1\nnColumns=2\ntime q\n0 1\n",
                "bad.sto:6",
                "endheader",
            ),
            (
                "n\nnRows=2\nnColumns=2\nendheader\ntime q\n0 1\n1 2 3\n",
                "bad.sto:7",
                "row 2 has 3 values",
            ),
            (
                "n\nnRows=2\nnColumns=2\nendheader\ntime q\n0 1\n1 x\n",
                "bad.sto:7",
                "expected a number",
            ),
            (
                "n\nnRows=2\nnColumns=2\nendheader\ntime q\n1 1\n0 2\n",
                "bad.sto:7",
                "non-decreasing",
            ),
            (
                "n\nversion=1\nendheader\ntime q\n0 1\n",
                "bad.sto:3",
                "without nRows",
            ),
            (
                "DataType=double\nversion=3\nendheader\nq\ttime\n0\t1\n",
                "bad.sto:4",
                "\"time\"",
            ),
        ];
        for (text, at, what) in cases {
            let e = parse_storage(text, &p("bad.sto")).unwrap_err().to_string();
            assert!(e.starts_with(at) && e.contains(what), "{e}");
        }
    }

    #[test]
    fn fixed_format_matches_printf() {
        let mut s = String::new();
        push_number(&mut s, -0.36571172, Precision::Fixed(8));
        assert_eq!(s, "     -0.36571172");
        s.clear();
        // Exact decimal expansion, as glibc prints it (old MSVC runtimes
        // padded with zeros after 17 significant digits).
        push_number(&mut s, 1.41973998067866, Precision::Fixed(20));
        assert_eq!(s, "      1.41973998067865991857");
        s.clear();
        push_number(&mut s, 1e-300, Precision::RoundTrip);
        assert_eq!(s.parse::<f64>().unwrap(), 1e-300);
    }
}
