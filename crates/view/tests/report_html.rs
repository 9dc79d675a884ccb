//! The HTML reports' structure, without a browser: each section present
//! exactly when its inputs exist, every figure an inline SVG with a title,
//! axis labels, a legend and drawn data, and nothing fetched from outside.

use std::path::Path;

use msk_view::report::{ComparisonReport, TrialReport};

fn sto(path: &Path, labels: &[&str], rows: usize, value: impl Fn(usize, usize) -> f64) {
    let mut s = format!(
        "t\nversion=1\nnRows={rows}\nnColumns={}\ninDegrees=yes\nendheader\ntime\t{}\n",
        labels.len() + 1,
        labels.join("\t")
    );
    for i in 0..rows {
        s.push_str(&format!("{}", i as f64 * 0.01));
        for j in 0..labels.len() {
            s.push_str(&format!("\t{}", value(i, j)));
        }
        s.push('\n');
    }
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, s).unwrap();
}

/// Every `<svg>` of the page: title, axis labels, legend, drawn data.
fn check_figures(html: &str) -> usize {
    let svgs: Vec<&str> = html
        .split("<svg")
        .skip(1)
        .map(|s| s.split("</svg>").next().unwrap())
        .collect();
    for s in &svgs {
        let title = s
            .split("<title>")
            .nth(1)
            .and_then(|t| t.split("</title>").next())
            .unwrap_or("");
        assert!(!title.trim().is_empty(), "figure without a title");
        assert!(s.contains("class=\"x-label\""), "{title}: no x label");
        assert!(s.contains("class=\"y-label\""), "{title}: no y label");
        assert!(s.contains("class=\"legend\""), "{title}: no legend");
        let drawn =
            s.contains("class=\"series\" d=\"M") || s.contains("<g class=\"cells\">\n<rect");
        assert!(drawn, "{title}: nothing drawn");
        // Axis labels carry units.
        let x_label = s.split("class=\"x-label\"").nth(1).unwrap();
        let x_label = x_label
            .split('>')
            .nth(1)
            .unwrap()
            .split('<')
            .next()
            .unwrap();
        assert!(
            x_label.contains('(') && x_label.contains(')'),
            "{title}: x label {x_label:?} without unit"
        );
    }
    svgs.len()
}

fn sections(html: &str) -> Vec<String> {
    html.split("<section id=\"")
        .skip(1)
        .map(|s| s.split('"').next().unwrap().to_string())
        .collect()
}

#[test]
fn sections_follow_the_inputs() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let t = "trial";
    // IK only: trial, IK, coordinates.
    sto(
        &d.join(format!("{t}_ik.mot")),
        &["pelvis_tilt", "pelvis_tx", "knee_angle_r"],
        50,
        |i, j| (i * (j + 1)) as f64 * 0.1,
    );
    sto(
        &d.join(format!("{t}_ik_marker_errors.sto")),
        &[
            "total_squared_error",
            "marker_error_RMS",
            "marker_error_max",
        ],
        50,
        |i, _| 0.001 + 1e-5 * i as f64,
    );
    let r = TrialReport::gather(d, t, None).unwrap();
    let html = r.to_html().unwrap();
    assert_eq!(sections(&html), ["trial", "ik", "coordinates"]);
    assert_eq!(check_figures(&html), 2);

    // Everything.
    sto(
        &d.join(format!("{t}_residuals.sto")),
        &["pelvis_tilt_moment", "pelvis_tx_force", "pelvis_ty_force"],
        50,
        |i, j| (i as f64 * 0.2).sin() * (j + 1) as f64,
    );
    let acts = ["m1", "m2", "m3", "reserve_knee"];
    sto(
        &d.join(format!("{t}_so/so_StaticOptimization_activation.sto")),
        &acts,
        50,
        |i, j| (i + j) as f64 / 60.0,
    );
    sto(
        &d.join(format!("{t}_so/so_StaticOptimization_force.sto")),
        &acts,
        50,
        |i, j| (i * j) as f64,
    );
    sto(
        &d.join(format!("{t}_so/so_StaticOptimization_diagnostics.sto")),
        &["status", "iterations"],
        50,
        |i, j| {
            if j == 0 && i == 7 {
                1.0
            } else {
                3.0 * j as f64
            }
        },
    );
    let jra = [
        "L5_S1_compression",
        "L5_S1_shear_x",
        "L5_S1_shear_z",
        "L4_L5_compression",
        "L1_L2_compression",
    ];
    sto(&d.join(format!("{t}_jra_so.sto")), &jra, 50, |i, j| {
        100.0 * (i + j) as f64
    });
    std::fs::write(
        d.join(format!("{t}_ik.log")),
        "fine\nwarning: marker X ignored\n",
    )
    .unwrap();
    let e = d.join("ehfm");
    std::fs::create_dir_all(&e).unwrap();
    std::fs::write(
        e.join(format!("{t}_compare_curves.csv")),
        "percent_handling,approach1_L5_S1_compression,approach2_L5_S1_compression\n0,1000,1100\n50,2000,2100\n100,900,950\n",
    )
    .unwrap();
    // The pipeline's uncertainty study of the trial (UNCERTAINTY=1).
    let mut labels = Vec::new();
    for l in ["L5_S1", "L4_L5", "L1_L2"] {
        for q in ["p2.5", "p25", "p50", "p75", "p97.5"] {
            labels.push(format!("{l}_compression_{q}"));
        }
    }
    let label_refs: Vec<&str> = labels.iter().map(String::as_str).collect();
    sto(
        &d.join(format!("{t}_uncertainty_bands.sto")),
        &label_refs,
        101,
        |i, j| 2000.0 + 10.0 * i as f64 + 100.0 * (j % 5) as f64,
    );
    std::fs::write(
        d.join(format!("{t}_uncertainty_peaks.csv")),
        "scalar,runs,mean,sd,p2.5,p25,p50,p75,p97.5,p_above_3400N
         L5_S1_compression_peak,100,3500.0,150.0,3210.4,3400.0,3501.0,3600.0,3790.4,0.5100
         L5_S1_shear_x_peak,100,500.0,50.0,400.0,460.0,500.0,540.0,600.0,
",
    )
    .unwrap();
    std::fs::write(
        d.join(format!("{t}_uncertainty_sobol.csv")),
        "scalar,source,rank,first_order,first_order_se,total,total_se
         L5_S1_compression_peak,approach,1,0.6000,0.1000,0.7000,0.0500
         L5_S1_compression_peak,markers,2,0.0100,0.0200,0.0500,0.0100
         L5_S1_shear_x_peak,markers,1,0.5000,0.1000,0.6000,0.0500
",
    )
    .unwrap();
    let mut r = TrialReport::gather(d, t, Some(&e)).unwrap();
    r.model = Some(("m".into(), 75.0));
    r.muscles = vec!["m1".into(), "m2".into(), "m3".into()];
    r.translational = vec!["pelvis_tx".into()];
    let html = r.to_html().unwrap();
    assert_eq!(
        sections(&html),
        [
            "trial",
            "ik",
            "coordinates",
            "residuals",
            "so",
            "jra",
            "approaches",
            "uncertainty",
            "warnings"
        ]
    );
    // IK 1, coordinates 2, residuals 2, SO reserves 1 + heat map 1, JRA 2,
    // approaches 1, uncertainty 3 (a level each).
    assert_eq!(check_figures(&html), 13);
    let u = html.split("<section id=\"uncertainty\">").nth(1).unwrap();
    let u = u.split("</section>").next().unwrap();
    assert!(u.contains("median 3501 N, 95 % interval 3210 to 3790 N over 100 runs; P(peak &gt; 3400 N) = 0.510")
        || u.contains("median 3501 N, 95 % interval 3210 to 3790 N over 100 runs; P(peak > 3400 N) = 0.510"),
        "headline");
    assert!(
        u.contains("L5/S1 2.5-97.5 %") && u.contains("L1/L2 median") && u.contains("NIOSH 3400 N")
    );
    // The indices of the L5/S1 peak, ranked: approach before markers, the shear's left out.
    let (a, m) = (
        u.find("<td>approach</td>").unwrap(),
        u.find("<td>markers</td>").unwrap(),
    );
    assert!(a < m);
    assert_eq!(u.matches("<td>markers</td>").count(), 1);
    assert!(u.contains("0.700 ± 0.050"));
    assert!(html.contains("1 of 50 frames unsolved"));
    assert!(html.contains("±5 % body weight"));
    assert!(html.contains("NIOSH 3400 N"));
    assert!(html.contains("warning: marker X ignored"));
    // Self-contained: no scripts, links or remote references.
    for bad in ["<script", "<link", "http://", "https://", "src="] {
        let hits = html.matches(bad).count();
        let allowed = html.matches("xmlns=\"http://www.w3.org/2000/svg\"").count();
        if bad == "http://" {
            assert_eq!(hits, allowed, "{bad}");
        } else {
            assert_eq!(hits, 0, "{bad}");
        }
    }
}

#[test]
fn comparison_has_tables_figure_and_agreement() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let header = "trial,approach,L5_S1_peak_compression_N,peak_time_s,L5_S1_lifting_max_compression_N,L5_S1_lowering_max_compression_N,L5_S1_lifting_max_resultant_N,L5_S1_lowering_max_resultant_N,rd_lifting_vs_1_pct,rd_lowering_vs_1_pct,rms_FX_ground_at_com,rms_FY_ground_at_com,rms_FZ_ground_at_com,rms_MX_ground_at_com,rms_MY_ground_at_com,rms_MZ_ground_at_com";
    std::fs::write(
        d.join("lift_compare.csv"),
        format!("{header}\nlift,1,3000.5,1.2,3000.5,2900,3100,3000,,,1.5,2.5,0.5,3.2,1.1,0.2\nlift,2,3300,1.2,3300,3100,3400,3200,10.0,6.9,1.0,1.0,1.0,1.0,1.0,1.0\n"),
    )
    .unwrap();
    std::fs::write(d.join("lift_phases.txt"), "handling 0.1 0.4\n").unwrap();
    for a in [1, 2] {
        sto(
            &d.join(format!("lift/a{a}/jra.sto")),
            &["L5_S1_on_lumbar5_in_lumbar5_resultant"],
            50,
            |i, _| 1000.0 + (a * i) as f64,
        );
    }
    std::fs::write(d.join("agreement.csv"), "approach,a,r2\n1,1.02,0.99\n").unwrap();
    let html = ComparisonReport::gather(d).unwrap().to_html().unwrap();
    assert_eq!(
        sections(&html),
        ["table41", "table42", "figure45", "agreement"]
    );
    assert_eq!(check_figures(&html), 1);
    assert!(
        html.contains("<td>3001</td>") || html.contains("<td>3000</td>"),
        "rounded peak"
    );
    assert!(html.contains("approach 2"));

    // A folder without comparisons is an input error.
    let empty = tempfile::tempdir().unwrap();
    assert!(matches!(
        ComparisonReport::gather(empty.path()),
        Err(msk_view::ViewError::Input(_))
    ));
}
