//! `.trc` reading on every reference marker file, units, round trip.

use std::path::{Path, PathBuf};

use msk_formats::trc::{read_trc, write_trc, LengthUnit};
use msk_test_support::reference::{reference_dir, reference_file};

fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir).unwrap().flatten().collect();
    entries.sort_by_key(|e| e.path());
    for e in entries {
        let p = e.path();
        if p.is_dir() {
            walk(&p, out);
        } else if p.extension().is_some_and(|x| x == "trc") {
            out.push(p);
        }
    }
}

#[test]
fn every_reference_trc_reads_and_round_trips() {
    let Some(dir) = reference_dir("every_reference_trc_reads_and_round_trips") else {
        return;
    };
    let mut files = Vec::new();
    walk(&dir, &mut files);
    assert!(files.len() >= 9, "{files:?}");
    let tmp = tempfile::tempdir().unwrap();
    let mut units = Vec::new();
    for f in &files {
        let t = read_trc(f).unwrap_or_else(|e| panic!("{e}"));
        assert!(t.nframes() > 0 && t.nmarkers() > 0, "{}", f.display());
        assert_eq!(t.positions.len(), t.nframes() * t.nmarkers());
        assert_eq!(t.frame_numbers.len(), t.nframes());
        assert!(t.data_rate > 0.0);
        units.push(t.units);
        let out = tmp.path().join(f.file_name().unwrap());
        write_trc(&out, &t).unwrap();
        let back = read_trc(&out).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(back.marker_names, t.marker_names);
        assert_eq!(back.time, t.time);
        assert_eq!(back.frame_numbers, t.frame_numbers);
        assert_eq!(back.units, t.units);
        for (a, b) in t.positions.iter().zip(&back.positions) {
            assert!(
                a == b || (a[0].is_nan() && b[0].is_nan()),
                "{}: {a:?} vs {b:?}",
                f.display()
            );
        }
    }
    assert!(units.contains(&LengthUnit::Meters) && units.contains(&LengthUnit::Millimeters));
}

#[test]
fn known_trc_contents() {
    let t = "known_trc_contents";
    let Some(p) = reference_file(
        t,
        "opensim-core/inversekinematics/subject01_synthetic_marker_data.trc",
    ) else {
        return;
    };
    let m = read_trc(&p).unwrap();
    assert_eq!((m.nframes(), m.nmarkers()), (73, 31));
    assert_eq!(m.units, LengthUnit::Meters);
    assert_eq!(m.marker_names[0], "Sternum");
    assert_eq!(m.time[0], 0.4);
    assert_eq!(m.frame(0)[0][0], 0.67076);
    assert_eq!(m.frame(0)[0][2], -0.025106);

    let p = reference_file(t, "opensim-core/scale_gait2354/init100.trc").unwrap();
    let m = read_trc(&p).unwrap();
    // Frames 101..220; a trailing line of bare tabs ends the data.
    assert_eq!(m.nframes(), 120);
    assert_eq!(m.frame_numbers[0], 101);
    assert_eq!(m.units, LengthUnit::Millimeters);
    let metres = m.to_meters();
    assert!((metres.frame(0)[0][0] - 0.27371817).abs() < 1e-15);
    assert_eq!(metres.units, LengthUnit::Meters);

    // Values separated by double tabs and space-padded in the metadata line.
    let p = reference_file(
        t,
        "opensim-models/rajagopal/ExpData/motion_capture_walk.trc",
    )
    .unwrap();
    let m = read_trc(&p).unwrap();
    assert_eq!((m.nframes(), m.nmarkers()), (238, 41));
    assert_eq!(m.data_rate, 100.0);
    assert_eq!(m.nearest_row(0.104), Some(10));
    assert_eq!(m.nearest_row(0.106), Some(11));
}
