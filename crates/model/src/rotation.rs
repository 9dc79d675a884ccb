//! Body-fixed X-Y-Z Euler angles, the orientation convention of OpenSim's
//! frames, offset frames and joints (Simbody's `BodyRotationSequence`
//! X-Y-Z): `R = Rx(a) Ry(b) Rz(c)`. The one pair of conversions every crate
//! uses, so that a frame written by one stage reads back the same in the
//! next.

use nalgebra::{Matrix3, Rotation3, Vector3};

/// Rotation matrix of body-fixed X-Y-Z Euler angles (`Rx * Ry * Rz`,
/// `Rotation::setRotationToBodyFixedXYZ`).
pub fn rotation_xyz(angles: &Vector3<f64>) -> Matrix3<f64> {
    let rx = Rotation3::from_axis_angle(&Vector3::x_axis(), angles.x);
    let ry = Rotation3::from_axis_angle(&Vector3::y_axis(), angles.y);
    let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), angles.z);
    (rx * ry * rz).into_inner()
}

/// Body-fixed X-Y-Z Euler angles of a rotation matrix (inverse of
/// [`rotation_xyz`]; Simbody's `convertRotationToBodyFixedXYZ`). The middle
/// angle is in `[-pi/2, pi/2]`.
pub fn xyz_angles(r: &Matrix3<f64>) -> Vector3<f64> {
    let b = r[(0, 2)].clamp(-1.0, 1.0).asin();
    let a = (-r[(1, 2)]).atan2(r[(2, 2)]);
    let c = (-r[(0, 1)]).atan2(r[(0, 0)]);
    Vector3::new(a, b, c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angles_invert_the_rotation() {
        let q = Vector3::new(0.3, -0.4, 1.1);
        assert!((xyz_angles(&rotation_xyz(&q)) - q).norm() < 1e-14);
    }
}
