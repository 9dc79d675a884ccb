//! The lifted box: mass, size, handles, markers, and its pose from markers.
//!
//! Box frame: origin at the geometric centre (the centre of mass, thesis
//! 4.3.4.3), x depth (anterior), y height, z width (+z to the right hand),
//! as the project's fixtures define it. Markers sit on the eight corners,
//! named `BOX_` + F/B (front/back) + T/B (top/bottom) + R/L (right/left).
//! Handle centres (the centres of the handles' cylindrical cross-sections)
//! are at `(0, handle_height, +-handle_half_spacing)`; thesis eq. 4.10 uses
//! a half-spacing of 0.17 m.

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// The box.
#[derive(Debug, Clone, PartialEq)]
pub struct BoxSpec {
    /// Mass (kg).
    pub mass: f64,
    /// Depth (x), height (y), width (z) (m).
    pub size: Vector3<f64>,
    /// Right handle centre in the box frame (m).
    pub handle_r: Vector3<f64>,
    /// Left handle centre in the box frame (m).
    pub handle_l: Vector3<f64>,
    /// Marker names and positions in the box frame (m).
    pub markers: Vec<(String, Vector3<f64>)>,
}

impl BoxSpec {
    /// A uniformly filled box with corner markers and two side handles.
    pub fn new(
        mass: f64,
        size: Vector3<f64>,
        handle_height: f64,
        handle_half_spacing: f64,
    ) -> Self {
        let h = size / 2.0;
        let mut markers = Vec::new();
        for (fb, x) in [("F", h.x), ("B", -h.x)] {
            for (tb, y) in [("T", h.y), ("B", -h.y)] {
                for (rl, z) in [("R", h.z), ("L", -h.z)] {
                    markers.push((format!("BOX_{fb}{tb}{rl}"), Vector3::new(x, y, z)));
                }
            }
        }
        Self {
            mass,
            size,
            handle_r: Vector3::new(0.0, handle_height, handle_half_spacing),
            handle_l: Vector3::new(0.0, handle_height, -handle_half_spacing),
            markers,
        }
    }

    /// The project's 10 kg box (0.30 x 0.25 x 0.40 m, handles 0.08 m above
    /// the centre at +-0.17 m).
    pub fn standard() -> Self {
        Self::new(10.0, Vector3::new(0.30, 0.25, 0.40), 0.08, 0.17)
    }

    /// Principal moments of inertia about the centre (solid cuboid).
    pub fn inertia(&self) -> Vector3<f64> {
        let s = self.size.component_mul(&self.size);
        self.mass / 12.0 * Vector3::new(s.y + s.z, s.x + s.z, s.x + s.y)
    }

    /// The inertia tensor about the centre, box axes.
    pub fn inertia_matrix(&self) -> Matrix3<f64> {
        Matrix3::from_diagonal(&self.inertia())
    }

    /// Column of every box marker in a marker file, or the names missing.
    pub fn marker_columns(&self, names: &[String]) -> Result<Vec<usize>, Vec<String>> {
        let mut out = Vec::new();
        let mut missing = Vec::new();
        for (m, _) in &self.markers {
            match names.iter().position(|n| n == m) {
                Some(k) => out.push(k),
                None => missing.push(m.clone()),
            }
        }
        if missing.is_empty() {
            Ok(out)
        } else {
            Err(missing)
        }
    }

    /// Box pose (box frame in ground) that best fits `frame[columns]` in
    /// the least-squares sense (Kabsch's SVD solution). `None` when a
    /// marker is missing (NaN) or the fit is degenerate.
    pub fn pose(&self, frame: &[[f64; 3]], columns: &[usize]) -> Option<Isometry3<f64>> {
        let n = columns.len() as f64;
        let measured: Vec<Vector3<f64>> =
            columns.iter().map(|&k| Vector3::from(frame[k])).collect();
        if measured.iter().any(|p| !p.iter().all(|v| v.is_finite())) {
            return None;
        }
        let mc = measured.iter().sum::<Vector3<f64>>() / n;
        let lc = self.markers.iter().map(|(_, p)| p).sum::<Vector3<f64>>() / n;
        let mut h = Matrix3::zeros();
        for ((_, l), m) in self.markers.iter().zip(&measured) {
            h += (l - lc) * (m - mc).transpose();
        }
        let svd = h.svd(true, true);
        let (u, vt) = (svd.u?, svd.v_t?);
        let mut d = Matrix3::identity();
        if (vt.transpose() * u.transpose()).determinant() < 0.0 {
            d[(2, 2)] = -1.0;
        }
        let r = vt.transpose() * d * u.transpose();
        let rot = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
        let t = mc - rot * lc;
        Some(Isometry3::from_parts(Translation3::from(t), rot))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pose_recovers_a_rigid_motion() {
        let b = BoxSpec::standard();
        let truth = Isometry3::new(Vector3::new(0.3, 1.0, -0.2), Vector3::new(0.2, -0.4, 0.7));
        let frame: Vec<[f64; 3]> = b
            .markers
            .iter()
            .map(|(_, p)| truth * nalgebra::Point3::from(*p))
            .map(|p| p.coords.into())
            .collect();
        let cols: Vec<usize> = (0..8).collect();
        let fit = b.pose(&frame, &cols).unwrap();
        assert!((fit.translation.vector - truth.translation.vector).norm() < 1e-12);
        assert!(fit.rotation.angle_to(&truth.rotation) < 1e-12);
    }

    #[test]
    fn inertia_is_the_solid_cuboid() {
        let i = BoxSpec::standard().inertia();
        assert!((i.x - 10.0 * (0.0625 + 0.16) / 12.0).abs() < 1e-15);
    }
}
