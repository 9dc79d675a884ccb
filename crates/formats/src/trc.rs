//! `.trc` marker trajectories, read as OpenSim's `TRCFileAdapter` does.
//!
//! Layout: a `PathFileType` line; the 8 metadata keys and their values;
//! `Frame#`, `Time` and one name per marker (empty tokens dropped); the
//! `X1 Y1 Z1 …` line; optional blank lines; then rows of `3·n + 2`
//! TAB-separated tokens until the first empty line. A marker with any empty
//! component is missing (NaN), and `nan` tokens are accepted.

use std::io::Write;
use std::path::Path;

use super::atomic::write_atomic;
use super::FormatError;
use crate::xml::parse_f64;

/// The 8 metadata keys of line 2, in the order OpenSim requires.
const KEYS: [&str; 8] = [
    "DataRate",
    "CameraRate",
    "NumFrames",
    "NumMarkers",
    "Units",
    "OrigDataRate",
    "OrigDataStartFrame",
    "OrigNumFrames",
];

/// Length unit of marker coordinates (`Units` entry; OpenSim's `Units` class).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LengthUnit {
    /// `m`, `M`, `meters`, `METERS`.
    Meters,
    /// `mm`, `MM`, `millimeters`, `MILLIMETERS`.
    Millimeters,
    /// `cm`, `CM`, `centimeters`, `CENTIMETERS`.
    Centimeters,
}

impl LengthUnit {
    /// Parse a `Units` value as OpenSim does.
    pub fn parse(text: &str) -> Option<Self> {
        match text {
            "m" | "M" | "meters" | "METERS" => Some(Self::Meters),
            "mm" | "MM" | "millimeters" | "MILLIMETERS" => Some(Self::Millimeters),
            "cm" | "CM" | "centimeters" | "CENTIMETERS" => Some(Self::Centimeters),
            _ => None,
        }
    }

    /// Metres per unit.
    pub fn to_meters(self) -> f64 {
        match self {
            Self::Meters => 1.0,
            Self::Millimeters => 1e-3,
            Self::Centimeters => 1e-2,
        }
    }

    /// The abbreviation written to files.
    pub fn abbreviation(self) -> &'static str {
        match self {
            Self::Meters => "m",
            Self::Millimeters => "mm",
            Self::Centimeters => "cm",
        }
    }
}

/// Marker trajectories: `frames × markers` positions, NaN where missing.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerTable {
    /// Marker names in file order.
    pub marker_names: Vec<String>,
    /// Time of each frame.
    pub time: Vec<f64>,
    /// The `Frame#` column (OpenSim discards it; kept for writing back).
    pub frame_numbers: Vec<i64>,
    /// Row-major positions `[x, y, z]`, `time.len() × marker_names.len()`.
    pub positions: Vec<[f64; 3]>,
    /// `DataRate` (Hz).
    pub data_rate: f64,
    /// `CameraRate` (Hz).
    pub camera_rate: f64,
    /// `Units` of the positions.
    pub units: LengthUnit,
    /// `OrigDataRate` (Hz).
    pub orig_data_rate: f64,
    /// `OrigDataStartFrame`.
    pub orig_data_start_frame: i64,
    /// `OrigNumFrames`.
    pub orig_num_frames: i64,
}

impl MarkerTable {
    /// A table recorded at `rate` Hz from its first frame on, as a
    /// generator or an export writes one: frames numbered from 1, the
    /// camera and original rates equal to `rate`, every frame original.
    pub fn uniform(
        marker_names: Vec<String>,
        time: Vec<f64>,
        positions: Vec<[f64; 3]>,
        rate: f64,
        units: LengthUnit,
    ) -> Self {
        let n = time.len() as i64;
        Self {
            marker_names,
            time,
            frame_numbers: (1..=n).collect(),
            positions,
            data_rate: rate,
            camera_rate: rate,
            units,
            orig_data_rate: rate,
            orig_data_start_frame: 1,
            orig_num_frames: n,
        }
    }

    /// Number of frames.
    pub fn nframes(&self) -> usize {
        self.time.len()
    }

    /// Number of markers.
    pub fn nmarkers(&self) -> usize {
        self.marker_names.len()
    }

    /// Positions of frame `i`. Panics if `i >= nframes()`.
    pub fn frame(&self, i: usize) -> &[[f64; 3]] {
        let n = self.nmarkers();
        &self.positions[i * n..(i + 1) * n]
    }

    /// Index of the marker called `name`.
    pub fn marker_index(&self, name: &str) -> Option<usize> {
        self.marker_names.iter().position(|m| m == name)
    }

    /// The same table in metres.
    pub fn to_meters(&self) -> MarkerTable {
        let mut out = self.clone();
        let s = self.units.to_meters();
        if s != 1.0 {
            for c in out.positions.iter_mut().flatten() {
                *c *= s;
            }
        }
        out.units = LengthUnit::Meters;
        out
    }

    /// The row OpenSim samples at time `t` (`getNearestRowIndexForTime`):
    /// the closer neighbour, the later one on a tie, clamped at the ends.
    /// `None` for an empty table.
    pub fn nearest_row(&self, t: f64) -> Option<usize> {
        let n = self.time.len();
        if n == 0 {
            return None;
        }
        let i = self.time.partition_point(|&x| x < t);
        if i == n {
            return Some(n - 1);
        }
        if i == 0 {
            return Some(0);
        }
        Some(if self.time[i] - t <= t - self.time[i - 1] {
            i
        } else {
            i - 1
        })
    }
}

/// Read a `.trc` file; its warnings (`NumFrames` disagreeing with the
/// frames present, a repeated frame) go to stderr
/// ([`crate::report_warnings`]).
pub fn read_trc(path: &Path) -> Result<MarkerTable, FormatError> {
    let text = std::fs::read_to_string(path).map_err(|source| FormatError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let (table, warnings) = parse_trc_with_warnings(&text, path)?;
    crate::report_warnings(&warnings);
    Ok(table)
}

/// OpenSim's `FileAdapter::tokenize`: split on any of `delims`, trim, keep
/// empty tokens except after a trailing delimiter.
fn tokenize<'a>(line: &'a str, delims: &'a [char]) -> impl Iterator<Item = &'a str> + 'a {
    let line = line.strip_suffix('\r').unwrap_or(line);
    let trailing = line.ends_with(delims);
    let mut parts: Vec<&str> = line.split(delims).map(str::trim).collect();
    if trailing || line.is_empty() {
        parts.pop();
    }
    parts.into_iter()
}

fn nonempty(line: &str, delims: &[char]) -> Vec<String> {
    tokenize(line, delims)
        .filter(|t| !t.is_empty())
        .map(str::to_string)
        .collect()
}

/// Parse `.trc` text; `path` names the file in errors.
pub fn parse_trc(text: &str, path: &Path) -> Result<MarkerTable, FormatError> {
    parse_trc_with_warnings(text, path).map(|(table, _)| table)
}

/// [`parse_trc`] plus warnings: `NumFrames` disagreeing with the frames
/// present (a file cut short, or a header not updated; OpenSim ignores
/// `NumFrames` and so does this reader: the frames present are used), and a
/// frame repeating the previous frame's time and coordinates (kept, as
/// OpenSim keeps it; the same time with other coordinates is an error).
pub fn parse_trc_with_warnings(
    text: &str,
    path: &Path,
) -> Result<(MarkerTable, Vec<String>), FormatError> {
    let mut warnings = Vec::new();
    const TAB: &[char] = &['\t', '\r'];
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let lines: Vec<&str> = text.lines().collect();
    let err = |line: usize, message: String| FormatError::parse(path, line, message);
    let line = |i: usize, what: &str| {
        lines
            .get(i)
            .copied()
            .ok_or_else(|| err(i + 1, format!("file ends before the {what} line")))
    };

    let first = line(0, "PathFileType")?;
    if first.split([' ', '\t', '\r']).find(|t| !t.is_empty()) != Some("PathFileType") {
        return Err(err(
            1,
            format!("expected a line starting with PathFileType, found {first:?}"),
        ));
    }
    let keys = nonempty(line(1, "metadata keys")?, TAB);
    if keys != KEYS {
        return Err(err(
            2,
            format!(
                "expected the metadata keys {}, found {keys:?}",
                KEYS.join(" ")
            ),
        ));
    }
    let values = nonempty(line(2, "metadata values")?, TAB);
    if values.len() != KEYS.len() {
        return Err(err(
            3,
            format!(
                "expected {} metadata values, found {}: {values:?}",
                KEYS.len(),
                values.len()
            ),
        ));
    }
    let number = |k: usize| {
        parse_f64(&values[k]).ok_or_else(|| {
            err(
                3,
                format!("{}: expected a number, found {:?}", KEYS[k], values[k]),
            )
        })
    };
    let integer = |k: usize| {
        values[k].parse::<i64>().map_err(|_| {
            err(
                3,
                format!("{}: expected an integer, found {:?}", KEYS[k], values[k]),
            )
        })
    };
    let data_rate = number(0)?;
    let camera_rate = number(1)?;
    let num_frames = integer(2)?;
    let num_markers = usize::try_from(integer(3)?).map_err(|_| {
        err(
            3,
            format!("NumMarkers: expected a count, found {:?}", values[3]),
        )
    })?;
    let units = LengthUnit::parse(&values[4]).ok_or_else(|| {
        err(
            3,
            format!("Units: expected m, mm or cm, found {:?}", values[4]),
        )
    })?;
    let orig_data_rate = number(5)?;
    let orig_data_start_frame = integer(6)?;
    let orig_num_frames = integer(7)?;

    let labels = nonempty(line(3, "Frame#/Time/marker names")?, TAB);
    if labels.len() != num_markers + 2 {
        return Err(err(
            4,
            format!(
                "expected Frame#, Time and NumMarkers={num_markers} marker names, found {} labels",
                labels.len()
            ),
        ));
    }
    if labels[0] != "Frame#" || labels[1] != "Time" {
        return Err(err(
            4,
            format!(
                "expected the labels to start with Frame# and Time, found {:?} {:?}",
                labels[0], labels[1]
            ),
        ));
    }
    let marker_names = labels[2..].to_vec();
    let xyz = nonempty(line(4, "X1 Y1 Z1")?, TAB);
    for i in 0..num_markers {
        for (c, letter) in ["X", "Y", "Z"].iter().enumerate() {
            let expected = format!("{letter}{}", i + 1);
            let found = xyz.get(3 * i + c).map_or("nothing", String::as_str);
            if found != expected {
                return Err(err(
                    5,
                    format!("expected component label {expected}, found {found:?}"),
                ));
            }
        }
    }

    let width = 3 * num_markers + 2;
    let mut table = MarkerTable {
        marker_names,
        time: Vec::new(),
        frame_numbers: Vec::new(),
        positions: Vec::new(),
        data_rate,
        camera_rate,
        units,
        orig_data_rate,
        orig_data_start_frame,
        orig_num_frames,
    };
    let mut k = 5;
    // Blank lines between the header and the data are skipped.
    while k < lines.len() && tokenize(lines[k], TAB).next().is_none_or(str::is_empty) {
        k += 1;
    }
    let mut tokens: Vec<&str> = Vec::with_capacity(width);
    let mut last_line = k;
    for (offset, raw) in lines[k..].iter().enumerate() {
        let lineno = k + offset + 1;
        tokens.clear();
        tokens.extend(tokenize(raw, TAB));
        // The data end at the first empty line (also a line of bare tabs,
        // which OpenSim would reject as a short row).
        if tokens.iter().all(|t| t.is_empty()) {
            break;
        }
        if tokens.len() != width {
            return Err(err(lineno, format!(
                "expected {width} values (Frame#, Time and 3 × {num_markers} coordinates), found {}",
                tokens.len()
            )));
        }
        let time = parse_f64(tokens[1])
            .filter(|t| t.is_finite())
            .ok_or_else(|| err(lineno, format!("expected a time, found {:?}", tokens[1])))?;
        if let Some(&prev) = table.time.last() {
            if time < prev {
                return Err(err(lineno, format!("time {time} is before the previous frame's {prev}; expected non-decreasing time")));
            }
        }
        let frame = tokens[0]
            .parse::<i64>()
            .ok()
            .or_else(|| {
                parse_f64(tokens[0])
                    .filter(|f| f.fract() == 0.0)
                    .map(|f| f as i64)
            })
            .unwrap_or(table.frame_numbers.last().map_or(1, |f| f + 1));
        for m in 0..num_markers {
            let c = &tokens[2 + 3 * m..5 + 3 * m];
            let p = if c.iter().any(|s| s.is_empty()) {
                [f64::NAN; 3]
            } else {
                let mut v = [0.0; 3];
                for (a, s) in v.iter_mut().zip(c) {
                    *a = parse_f64(s).ok_or_else(|| {
                        err(
                            lineno,
                            format!(
                                "marker {:?}: expected a coordinate, found {s:?}",
                                table.marker_names[m]
                            ),
                        )
                    })?;
                    if a.is_infinite() {
                        return Err(err(
                            lineno,
                            format!(
                                "marker {:?}: coordinate {s} is not finite (leave the fields empty for a missing marker)",
                                table.marker_names[m]
                            ),
                        ));
                    }
                }
                v
            };
            table.positions.push(p);
        }
        if table.time.last() == Some(&time) {
            let n = table.positions.len();
            let (before, this) = table.positions[n - 2 * num_markers..].split_at(num_markers);
            let same = before
                .iter()
                .flatten()
                .zip(this.iter().flatten())
                .all(|(a, b)| a == b || (a.is_nan() && b.is_nan()));
            if !same {
                return Err(err(
                    lineno,
                    format!("time {time} repeats the previous frame's time with other coordinates; expected increasing time"),
                ));
            }
            warnings.push(format!(
                "{}:{lineno}: frame {frame} repeats the previous frame (time {time}, same coordinates); kept, as OpenSim keeps it",
                path.display()
            ));
        }
        table.time.push(time);
        table.frame_numbers.push(frame);
        last_line = lineno;
    }
    // OpenSim ignores NumFrames; the data decide, with a warning.
    if usize::try_from(num_frames).ok() != Some(table.time.len()) {
        let n = table.time.len();
        warnings.push(format!(
            "{}:{last_line}: header says NumFrames={num_frames} but the file has {n} frames{}; the {n} frames present are used",
            path.display(),
            if usize::try_from(num_frames).is_ok_and(|f| f > n) { " (cut short?)" } else { "" }
        ));
    }
    Ok((table, warnings))
}

/// Write `table` as a `.trc` file (OpenSim's layout), atomically.
/// Missing markers are written as empty fields.
pub fn write_trc(path: &Path, table: &MarkerTable) -> Result<(), FormatError> {
    let file_name = path
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default();
    write_atomic(path, |w| write_trc_to(w, table, &file_name))
}

/// Write `table` in `.trc` layout to any writer.
pub fn write_trc_to(
    w: &mut dyn Write,
    table: &MarkerTable,
    file_name: &str,
) -> std::io::Result<()> {
    let n = table.nmarkers();
    writeln!(w, "PathFileType\t4\t(X/Y/Z)\t{file_name}")?;
    writeln!(w, "{}", KEYS.join("\t"))?;
    writeln!(
        w,
        "{}\t{}\t{}\t{n}\t{}\t{}\t{}\t{}",
        table.data_rate,
        table.camera_rate,
        table.nframes(),
        table.units.abbreviation(),
        table.orig_data_rate,
        table.orig_data_start_frame,
        table.orig_num_frames
    )?;
    write!(w, "Frame#\tTime")?;
    for name in &table.marker_names {
        write!(w, "\t{name}\t\t")?;
    }
    writeln!(w)?;
    write!(w, "\t")?;
    for i in 1..=n {
        write!(w, "\tX{i}\tY{i}\tZ{i}")?;
    }
    writeln!(w, "\n")?;
    let mut buf = String::new();
    for i in 0..table.nframes() {
        use std::fmt::Write as _;
        buf.clear();
        let frame = table.frame_numbers.get(i).copied().unwrap_or(i as i64 + 1);
        let _ = write!(buf, "{frame}\t");
        super::storage::push_number(
            &mut buf,
            table.time[i],
            super::storage::Precision::RoundTrip,
        );
        for p in table.frame(i) {
            for c in p.iter() {
                buf.push('\t');
                if !p.iter().any(|x| x.is_nan()) {
                    super::storage::push_number(&mut buf, *c, super::storage::Precision::RoundTrip);
                }
            }
        }
        // A trailing TAB keeps an empty last marker a full 3 tokens for OpenSim's tokenizer.
        buf.push_str("\t\n");
        w.write_all(buf.as_bytes())?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const SMALL: &str = "PathFileType\t4\t(X/Y/Z)\tx.trc\n\
DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n\
100\t100\t3\t2\tmm\t100\t1\t3\n\
Frame#\tTime\tA\t\t\tB\t\t\n\
\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n\
\n\
1\t0.00\t1\t2\t3\t4\t5\t6\n\
2\t0.01\t1\t2\t3\t\t\t\t\n\
3\t0.02\tnan\t2\t3\t4\t5\t6\n\
\n";

    #[test]
    fn reads_missing_markers_as_nan() {
        let t = parse_trc(SMALL, Path::new("x.trc")).unwrap();
        assert_eq!(t.marker_names, ["A", "B"]);
        assert_eq!(t.time, [0.0, 0.01, 0.02]);
        assert_eq!(t.frame(0)[1], [4.0, 5.0, 6.0]);
        assert!(t.frame(1)[1][0].is_nan());
        assert!(t.frame(2)[0][0].is_nan() && t.frame(2)[0][1] == 2.0);
        assert_eq!(t.units, LengthUnit::Millimeters);
        assert_eq!(t.to_meters().frame(0)[0], [0.001, 0.002, 0.003]);
    }

    #[test]
    fn nearest_row_prefers_later_on_ties() {
        let t = parse_trc(SMALL, Path::new("x.trc")).unwrap();
        assert_eq!(t.nearest_row(-1.0), Some(0));
        assert_eq!(t.nearest_row(0.004), Some(0));
        assert_eq!(t.nearest_row(0.006), Some(1));
        let mut exact = t.clone();
        exact.time = vec![0.0, 0.5, 1.0];
        assert_eq!(exact.nearest_row(0.25), Some(1));
        assert_eq!(exact.nearest_row(0.75), Some(2));
        assert_eq!(t.nearest_row(0.01), Some(1));
        assert_eq!(t.nearest_row(5.0), Some(2));
    }

    #[test]
    fn tokenizer_drops_only_a_trailing_empty_token() {
        let v: Vec<&str> = tokenize("a\t\t\t", &['\t']).collect();
        assert_eq!(v, ["a", "", ""]);
        let v: Vec<&str> = tokenize("a\t b ", &['\t']).collect();
        assert_eq!(v, ["a", "b"]);
    }

    #[test]
    fn short_row_names_line_and_expectation() {
        let bad = SMALL.replace("3\t0.02\tnan\t2\t3\t4\t5\t6", "3\t0.02\t1\t2");
        let e = parse_trc(&bad, Path::new("x.trc")).unwrap_err().to_string();
        assert!(
            e.starts_with("x.trc:9:") && e.contains("expected 8 values"),
            "{e}"
        );
    }

    #[test]
    fn num_frames_disagreeing_with_the_rows_warns_with_the_line() {
        let (t, w) = parse_trc_with_warnings(SMALL, Path::new("x.trc")).unwrap();
        assert_eq!((t.time.len(), w.len()), (3, 0), "{w:?}");
        let cut = SMALL.replace("3\t0.02\tnan\t2\t3\t4\t5\t6\n", "");
        let (t, w) = parse_trc_with_warnings(&cut, Path::new("x.trc")).unwrap();
        assert_eq!(t.time.len(), 2);
        assert!(
            w.len() == 1
                && w[0].starts_with(
                    "x.trc:8: header says NumFrames=3 but the file has 2 frames (cut short?)"
                ),
            "{w:?}"
        );
    }

    #[test]
    fn a_repeated_frame_warns_a_repeated_time_with_other_values_fails() {
        let header_fixed = |s: String| s.replace("100\t100\t3\t2", "100\t100\t4\t2");
        let same =
            header_fixed(SMALL.replace("3\t0.02\tnan", "3\t0.01\t1\t2\t3\t\t\t\t\n4\t0.02\tnan"));
        let (t, w) = parse_trc_with_warnings(&same, Path::new("x.trc")).unwrap();
        assert_eq!(t.time.len(), 4);
        assert!(
            w.len() == 1 && w[0].starts_with("x.trc:9: frame 3 repeats the previous frame"),
            "{w:?}"
        );
        let other =
            header_fixed(SMALL.replace("3\t0.02\tnan", "3\t0.01\t9\t2\t3\t\t\t\t\n4\t0.02\tnan"));
        let e = parse_trc(&other, Path::new("x.trc"))
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("x.trc:9: time 0.01 repeats the previous frame's time"),
            "{e}"
        );
    }
}
