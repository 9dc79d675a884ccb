//! The lifted box from its eight corner markers (`BOX_` + F/B + T/B + R/L,
//! the layout of msk-ehfm's [`BoxSpec`]): edge lengths measured on the
//! first frame with every corner, then the pose fitted per frame by
//! msk-ehfm's own least-squares fit, so that the box Foxglove draws is the
//! one the hand-load approaches use.

use msk_ehfm::boxspec::BoxSpec;
use nalgebra::Vector3;

use crate::types::{CarriedBox, Markers, Pose};

/// The box of `markers`, or `None` when they lack any of the eight corners
/// or no frame has all of them.
pub fn carried_box(markers: &Markers) -> Option<CarriedBox> {
    let layout = BoxSpec::standard();
    let columns = layout.marker_columns(&markers.names).ok()?;
    let n = markers.names.len();
    let frames = markers.positions.chunks_exact(n.max(1));
    let corners = |frame: &[[f64; 3]]| -> Option<Vec<Vector3<f64>>> {
        let c: Vec<Vector3<f64>> = columns.iter().map(|&k| Vector3::from(frame[k])).collect();
        c.iter()
            .all(|p| p.iter().all(|v| v.is_finite()))
            .then_some(c)
    };
    let first = frames.clone().find_map(corners)?;
    let size = measured_size(&layout, &first);
    let spec = BoxSpec::new(layout.mass, size, 0.0, 0.0);
    let columns = spec.marker_columns(&markers.names).ok()?;
    let poses = frames
        .map(|frame| {
            spec.pose(frame, &columns).map(|iso| Pose {
                translation: iso.translation.vector.into(),
                rotation: iso.rotation.coords.into(),
            })
        })
        .collect();
    Some(CarriedBox {
        size: size.into(),
        time: markers.time.clone(),
        poses,
    })
}

/// Each edge length as the mean distance between the four corner pairs
/// that differ only along that axis (`corners` in `layout`'s marker order).
fn measured_size(layout: &BoxSpec, corners: &[Vector3<f64>]) -> Vector3<f64> {
    let mut size = Vector3::zeros();
    for axis in 0..3 {
        let mut total = 0.0;
        let mut pairs = 0.0;
        for (i, (_, a)) in layout.markers.iter().enumerate() {
            for (j, (_, b)) in layout.markers.iter().enumerate() {
                let d = b - a;
                let along_axis_only = (0..3).all(|k| (k == axis) == (d[k].abs() > 1e-12));
                if i < j && along_axis_only {
                    total += (corners[j] - corners[i]).norm();
                    pairs += 1.0;
                }
            }
        }
        size[axis] = total / pairs;
    }
    size
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Isometry3, Point3};

    #[test]
    fn a_moved_box_of_another_size_is_measured_and_posed() {
        let truth = BoxSpec::new(10.0, Vector3::new(0.3, 0.2, 0.5), 0.0, 0.0);
        let pose = Isometry3::new(Vector3::new(0.4, 0.9, -0.1), Vector3::new(0.1, 0.5, -0.2));
        let mut names: Vec<String> = vec!["RASI".into()];
        names.extend(truth.markers.iter().map(|(n, _)| n.clone()));
        let mut frame: Vec<[f64; 3]> = vec![[1.0, 2.0, 3.0]];
        frame.extend(
            truth
                .markers
                .iter()
                .map(|(_, p)| -> [f64; 3] { (pose * Point3::from(*p)).coords.into() }),
        );
        let mut missing = frame.clone();
        missing[3] = [f64::NAN; 3];
        let markers = Markers {
            names,
            time: vec![0.0, 0.01],
            positions: [missing, frame].concat(),
        };
        let b = carried_box(&markers).expect("a box");
        for (got, want) in b.size.iter().zip([0.3, 0.2, 0.5]) {
            assert!((got - want).abs() < 1e-12, "{:?}", b.size);
        }
        assert!(b.poses[0].is_none());
        let p = b.poses[1].expect("a pose");
        let centre = Vector3::from(p.translation);
        assert!((centre - pose.translation.vector).norm() < 1e-12);
        let q = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::from(
            nalgebra::Vector4::from(p.rotation),
        ));
        assert!(q.angle_to(&pose.rotation) < 1e-9);
    }

    #[test]
    fn markers_without_the_box_give_none() {
        let markers = Markers {
            names: vec!["RASI".into()],
            time: vec![0.0],
            positions: vec![[0.0; 3]],
        };
        assert!(carried_box(&markers).is_none());
    }
}
