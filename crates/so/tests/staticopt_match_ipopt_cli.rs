//! `msk-so --match-ipopt` and `--barrier-mu` from the command line: the
//! barrier point is written through the binary, differs from the exact
//! optimum the way a barrier point must (activations at their lower bound
//! lifted off it, by about mu / z), and bad combinations are refused with
//! exit code 2 and nothing written.

use assert_cmd::Command;
use msk_formats::read_storage;
use msk_test_support::reference::reference_file;
use predicates::str::contains;

fn arm26(test: &str) -> Option<std::path::PathBuf> {
    reference_file(test, "opensim-core/staticopt_arm26")
}

fn so(dir: &std::path::Path, out: &std::path::Path, extra: &[&str]) -> assert_cmd::assert::Assert {
    Command::cargo_bin("msk-so")
        .unwrap()
        .arg("--setup")
        .arg(dir.join("arm26_Setup_StaticOptimization.xml"))
        .args(extra)
        .arg("--out-dir")
        .arg(out)
        .assert()
}

/// Lower-bound activations (min_control 1e-5) move off the bound with
/// `--match-ipopt` and never below it; the exact optimum keeps them on it.
#[test]
fn match_ipopt_lifts_lower_bound_activations() {
    let Some(dir) = arm26("match_ipopt_lifts_lower_bound_activations") else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let (exact, matched) = (tmp.path().join("exact"), tmp.path().join("match"));
    so(&dir, &exact, &[]).code(0);
    so(&dir, &matched, &["--match-ipopt"]).code(0);
    let file = "arm26_StaticOptimization_activation.sto";
    let e = read_storage(&exact.join(file)).unwrap();
    let m = read_storage(&matched.join(file)).unwrap();
    assert_eq!(e.labels, m.labels);
    assert_eq!(e.nrows(), m.nrows());
    let lower = 1e-5;
    let (mut at_bound, mut lifted) = (0, 0);
    for (x, y) in e.data.iter().zip(&m.data) {
        assert!(*y > lower, "barrier activation {y} not inside the bound");
        if (x - lower).abs() < 1e-7 {
            at_bound += 1;
            if *y > lower + 1e-6 {
                lifted += 1;
            }
        }
        // Interior activations move by far less than the tolerance.
        assert!((x - y).abs() < 0.01, "exact {x} vs barrier {y}");
    }
    assert!(
        at_bound > 0,
        "the exact optimum has activations at the bound"
    );
    assert_eq!(lifted, at_bound, "every bound activation is lifted");
}

#[test]
fn barrier_needs_exponent_two_or_more() {
    let Some(dir) = arm26("barrier_needs_exponent_two_or_more") else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    so(&dir, &out, &["--match-ipopt", "--exponent", "1.5"])
        .code(2)
        .stderr(contains("exponent"));
    assert!(!out.exists());
    so(&dir, &out, &["--barrier-mu", "0"])
        .code(2)
        .stderr(contains("barrier-mu"));
    assert!(!out.exists());
    so(&dir, &out, &["--barrier-mu", "1e-5", "--match-ipopt"]).code(2);
    assert!(!out.exists());
}
