//! The in-process chain's sources that change the chain itself, on the
//! fixture trial (SO and JRA on every fifth frame, to keep debug builds
//! quick): SCSO's nominal is SO, and approaches 3 and 4 run on the welded
//! model.

use std::path::{Path, PathBuf};

use msk_uncertainty::chain::{Chain, TrialFiles, CURVES, POINTS, SCALARS};
use msk_uncertainty::sources::{Source, Spreads};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn chain(sources: Vec<Source>) -> Chain {
    let r = root();
    let files = TrialFiles {
        model: r.join("fixtures/models/lifting_75kg.osim"),
        markers: r.join("fixtures/trials/stoop_natural_markers.trc"),
        grf: r.join("fixtures/trials/stoop_natural_grf.xml"),
        actuators: r.join("tools/pipeline/residual_actuators.xml"),
        box_mass: 10.0,
        time: [0.0, 5.8],
        lowpass: 6.0,
        approach: 1,
        step: 5,
    };
    Chain::new(files, Spreads::default(), sources).unwrap()
}

fn peak(c: &Chain, x: msk_uncertainty::chain::Inputs) -> (Vec<f64>, Vec<f64>) {
    let mut curves = vec![0.0; POINTS * CURVES.len()];
    let mut scalars = vec![0.0; SCALARS.len()];
    c.run_with(x, &mut curves, &mut scalars).unwrap();
    (curves, scalars)
}

/// SCSO at a q so large that no stability row binds returns SO's optimum
/// exactly: the nominal run (SO) is the limit of the source, so the anchor
/// still holds with `scso` sampled. At q = 3 with a 20 N m level the trunk
/// muscles co-contract and the L5/S1 peak rises.
#[test]
fn scso_at_large_q_is_so_and_small_q_raises_the_peak() {
    let c = chain(vec![Source::Scso]);
    let (so_curves, so) = peak(&c, c.nominal_inputs());
    let mut x = c.nominal_inputs();
    x.scso = Some((1e6, 0.0));
    let (big_q_curves, _) = peak(&c, x);
    assert_eq!(so_curves, big_q_curves);
    let mut x = c.nominal_inputs();
    x.scso = Some((3.0, 20.0));
    let (_, stiff) = peak(&c, x);
    assert!(
        stiff[0] > so[0] * 1.03,
        "SCSO q = 3, level 20 N m: L5/S1 peak {} N, SO {} N",
        stiff[0],
        so[0]
    );
}

/// Approaches 3 and 4 (the box welded to the hands, IK with its markers)
/// carry the box's dynamics: their L5/S1 peaks agree with each other
/// within 1 % and exceed approach 1's (static half weights) by 5 to 20 %,
/// as the EHF&M comparison finds on the fixtures (docs/figures.md: 12 %).
#[test]
fn approaches_3_and_4_run_in_process() {
    let c = chain(vec![Source::Approach]);
    let (_, a1) = peak(&c, c.nominal_inputs());
    let mut x = c.nominal_inputs();
    x.approach = 3;
    let (_, a3) = peak(&c, x);
    let mut x = c.nominal_inputs();
    x.approach = 4;
    let (_, a4) = peak(&c, x);
    let (p1, p3, p4) = (a1[0], a3[0], a4[0]);
    assert!((p3 - p4).abs() < 0.01 * p3, "approach 3 {p3} N, 4 {p4} N");
    assert!(
        p3 > 1.05 * p1 && p3 < 1.20 * p1,
        "approach 3 {p3} N against approach 1 {p1} N"
    );
}
