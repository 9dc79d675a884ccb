//! Every reference model, written as a 4.0 document and read back, is the
//! same model (XML kept verbatim compares without its line numbers; the
//! source version becomes 40000).

use std::path::{Path, PathBuf};

use msk_formats::xml::Element;
use msk_model::model::{ForceKind, GeometryPath, Model};
use msk_model::osim;
use msk_test_support::reference::reference_dir;

fn osim_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let p = entry.path();
        if p.is_dir() {
            osim_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "osim") {
            out.push(p);
        }
    }
}

fn zero_lines(elements: &mut [Element]) {
    for e in elements {
        e.line = 0;
        zero_lines(&mut e.children);
    }
}

fn zero_path(p: &mut GeometryPath) {
    zero_lines(&mut p.visual);
}

/// The model with every kept element's line set to 0.
fn normalized(mut m: Model) -> Model {
    m.source_version = 0;
    zero_lines(&mut m.extra);
    for b in &mut m.bodies {
        zero_lines(&mut b.visual);
    }
    for w in &mut m.wrap_objects {
        zero_lines(&mut w.visual);
    }
    for f in &mut m.forces {
        zero_lines(&mut f.extra);
        match &mut f.kind {
            ForceKind::Muscle(mu) => zero_path(&mut mu.path),
            ForceKind::Ligament { path, .. } => zero_path(path),
            _ => {}
        }
    }
    m
}

#[test]
fn every_reference_model_round_trips() {
    let Some(dir) = reference_dir("every_reference_model_round_trips") else {
        return;
    };
    let mut files = Vec::new();
    osim_files(&dir, &mut files);
    files.sort();
    let out = tempfile::tempdir().unwrap();
    let mut checked = 0;
    for f in &files {
        let first = osim::read(f).unwrap_or_else(|e| panic!("{e}")).model;
        let target = out.path().join(f.file_name().unwrap());
        osim::write(&first, &target).unwrap();
        let second = osim::read(&target)
            .unwrap_or_else(|e| panic!("reading back {}: {e}", f.display()))
            .model;
        assert_eq!(second.source_version, 40000);
        let (a, b) = (normalized(first), normalized(second));
        if a != b {
            // Name the first differing part to make failures readable.
            let part = if a.bodies != b.bodies {
                "bodies"
            } else if a.joints != b.joints {
                "joints"
            } else if a.coordinates != b.coordinates {
                "coordinates"
            } else if a.markers != b.markers {
                "markers"
            } else if a.constraints != b.constraints {
                "constraints"
            } else if a.forces != b.forces {
                "forces"
            } else if a.wrap_objects != b.wrap_objects {
                "wrap objects"
            } else {
                "model fields"
            };
            panic!("{}: {part} differ after a round trip", f.display());
        }
        checked += 1;
    }
    assert!(checked >= 27, "only {checked} models");
}

#[test]
fn writing_is_atomic_and_replaces_the_target() {
    let Some(dir) = reference_dir("writing_is_atomic_and_replaces_the_target") else {
        return;
    };
    let model = osim::read(&dir.join("opensim-models/arm26/arm26.osim"))
        .unwrap()
        .model;
    let out = tempfile::tempdir().unwrap();
    let target = out.path().join("arm.osim");
    std::fs::write(&target, "old contents").unwrap();
    osim::write(&model, &target).unwrap();
    let text = std::fs::read_to_string(&target).unwrap();
    assert!(text.contains("<OpenSimDocument Version=\"40000\">"));
    assert_eq!(text, osim::to_string(&model));
    // Only the target remains: the temporary file was renamed over it.
    assert_eq!(std::fs::read_dir(out.path()).unwrap().count(), 1);
    let missing = out.path().join("no/such/dir/x.osim");
    let err = osim::write(&model, &missing).unwrap_err().to_string();
    assert!(
        err.contains("x.osim") && err.contains("cannot write"),
        "{err}"
    );
}
