//! Acceptance 3 on simulation 2 (52 kg trunk, 4.5 and 9 kg held 0.30 m in
//! front at H = 0..0.8 m): SO constant across heights, SCSO back and
//! abdominal averages normalized to H = 0 rising with height, and the
//! abdominal/back ratio per height.

mod common;
use common::{col, sim2};

const BACK: [&str; 6] = ["ES1_R", "ES2_R", "ES3_R", "ES1_L", "ES2_L", "ES3_L"];
const ABS: [&str; 6] = ["RA_R", "EO_R", "IO_R", "RA_L", "EO_L", "IO_L"];

fn mean(t: &msk_formats::Table, names: &[&str], f: usize) -> f64 {
    names.iter().map(|m| col(t, m)[f]).sum::<f64>() / names.len() as f64
}

#[test]
fn so_is_constant_and_scso_rises_with_height() {
    for load in ["sim2_load_4p5kg", "sim2_load_9kg"] {
        let r = sim2(load, &["--q", "5", "--allow-infeasible"]);
        let so = &r.so_activation;
        let n = so.nrows();
        for m in so.labels.iter() {
            let a = col(so, m);
            for f in 1..n {
                assert!(
                    (a[f] - a[0]).abs() < 1e-9,
                    "{load} SO {m} varies: {} vs {}",
                    a[f],
                    a[0]
                );
            }
        }
        let sc = &r.scso.activation;
        let (b0, a0) = (mean(sc, &BACK, 0), mean(sc, &ABS, 0));
        let status = col(&r.stability, "status");
        let mut prev = (0.0, 0.0);
        for f in 0..n {
            let (b, a) = (mean(sc, &BACK, f), mean(sc, &ABS, f));
            println!(
                "{load} H = {:.1} m: status {} BCK/BCK0 {:.4} ABS/ABS0 {:.4} ABS/BCK SCSO {:.4} SO {:.4}",
                0.2 * f as f64,
                status[f],
                b / b0,
                a / a0,
                a / b,
                mean(so, &ABS, f) / mean(so, &BACK, f)
            );
            if f > 0 {
                assert!(
                    b / b0 > prev.0,
                    "{load}: back average does not rise at frame {f}"
                );
                assert!(
                    a / a0 > prev.1,
                    "{load}: abdominal average does not rise at frame {f}"
                );
            }
            prev = (b / b0, a / a0);
        }
    }
}
