//! Model markers at OpenSim's IK solution against the marker data it was
//! solved from (opensim-core/inversekinematics, gait2354 subject01). The
//! synthetic markers were placed on this model, so a convention error in
//! the joint transforms (axis order, frame offsets, spline translations)
//! shows up as centimetres of residual.

use msk_formats::storage::read_storage;
use msk_formats::trc::read_trc;
use msk_mechanics::kinematics::{self, Data};
use msk_model::model::MotionType;
use msk_model::osim;
use msk_test_support::reference::reference_file;
use nalgebra::Vector3;

#[test]
fn markers_at_opensim_ik_solution_match_the_data() {
    let test = "markers_at_opensim_ik_solution_match_the_data";
    let dir = "opensim-core/inversekinematics";
    let (Some(model_path), Some(ik_path), Some(trc_path)) = (
        reference_file(test, &format!("{dir}/subject01_simbody.osim")),
        reference_file(test, &format!("{dir}/std_subject01_walk1_ik.mot")),
        reference_file(test, &format!("{dir}/subject01_synthetic_marker_data.trc")),
    ) else {
        return;
    };
    let model = osim::read(&model_path).expect("model reads").model;
    let ik = read_storage(&ik_path).expect("IK motion reads");
    let markers = read_trc(&trc_path).expect("markers read").to_meters();

    // Columns of the motion for each coordinate; absent ones stay at default.
    let columns: Vec<Option<usize>> = model
        .coordinates
        .iter()
        .map(|c| ik.column_index(&c.name))
        .collect();
    assert!(columns.iter().filter(|c| c.is_some()).count() >= 20);
    let pairs: Vec<(usize, usize)> = model
        .markers
        .iter()
        .enumerate()
        .filter_map(|(m, marker)| markers.marker_index(&marker.name).map(|i| (m, i)))
        .collect();
    assert!(pairs.len() >= 20, "only {} markers in common", pairs.len());

    let mut data = Data::new(&model);
    let mut q: Vec<f64> = model.coordinates.iter().map(|c| c.default_value).collect();
    let (mut worst_rms, mut worst_marker, mut sum_sq, mut count) = (0.0f64, 0.0f64, 0.0, 0usize);
    for row in 0..ik.nrows() {
        let values = ik.row(row);
        for (k, col) in columns.iter().enumerate() {
            if let Some(j) = *col {
                let degrees =
                    ik.in_degrees && model.coordinates[k].motion_type == MotionType::Rotational;
                q[k] = if degrees {
                    values[j].to_radians()
                } else {
                    values[j]
                };
            }
        }
        kinematics::update_positions(&model, &mut data, &q);
        let frame = markers.nearest_row(ik.time[row]).expect("marker frame");
        let observed = markers.frame(frame);
        let mut frame_sq = 0.0;
        let mut frame_n = 0;
        for &(m, i) in &pairs {
            if !observed[i][0].is_finite() {
                continue;
            }
            let marker = &model.markers[m];
            let p = kinematics::station_position(&model, &data, marker.body, &marker.location);
            let e = (p - Vector3::from(observed[i])).norm_squared();
            worst_marker = worst_marker.max(e.sqrt());
            frame_sq += e;
            frame_n += 1;
        }
        sum_sq += frame_sq;
        count += frame_n;
        worst_rms = worst_rms.max((frame_sq / frame_n as f64).sqrt());
    }
    let rms = (sum_sq / count as f64).sqrt();
    eprintln!(
        "{} frames, {} markers: RMS {:.2} mm, worst frame RMS {:.2} mm, worst marker {:.2} mm",
        ik.nrows(),
        pairs.len(),
        rms * 1e3,
        worst_rms * 1e3,
        worst_marker * 1e3
    );
    assert!(rms < 5e-4, "marker RMS {rms} m");
    assert!(worst_marker < 1e-3, "worst marker error {worst_marker} m");
}
