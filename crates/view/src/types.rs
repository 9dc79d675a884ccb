//! The crate's own plain data: tables, markers, the model's outline and
//! one frame's geometry. Everything past [`crate::inputs`] and
//! [`crate::pose`] works on these, not on msk-model's types.

/// A time series of named columns (what a `.sto`/`.mot` holds).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// The file it came from (for messages).
    pub source: String,
    /// Column labels, time excluded.
    pub labels: Vec<String>,
    /// One time per row.
    pub time: Vec<f64>,
    /// Row-major values, `time.len() * labels.len()`.
    pub data: Vec<f64>,
    /// Rotational columns in degrees.
    pub in_degrees: bool,
}

impl Series {
    /// Number of rows.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// Index of a column.
    pub fn index(&self, label: &str) -> Option<usize> {
        self.labels.iter().position(|l| l == label)
    }

    /// Column `j` as a vector.
    pub fn column(&self, j: usize) -> Vec<f64> {
        let n = self.labels.len();
        (0..self.len()).map(|i| self.data[i * n + j]).collect()
    }

    /// A column by label.
    pub fn column_named(&self, label: &str) -> Option<Vec<f64>> {
        self.index(label).map(|j| self.column(j))
    }

    /// The row to read at time `t`: the rows either side and the weight of
    /// the later one (a row within 1 ns of `t` is read as it is); `None`
    /// outside the table's span (half a step of tolerance at either end).
    pub fn locate(&self, t: f64) -> Option<(usize, usize, f64)> {
        let n = self.len();
        if n == 0 {
            return None;
        }
        let step = if n > 1 {
            (self.time[n - 1] - self.time[0]) / (n - 1) as f64
        } else {
            0.0
        };
        let tol = 0.5 * step.abs() + 1e-9;
        if t < self.time[0] - tol || t > self.time[n - 1] + tol {
            return None;
        }
        let k = self.time.partition_point(|&x| x <= t);
        if k == 0 {
            return Some((0, 0, 0.0));
        }
        if k >= n {
            return Some((n - 1, n - 1, 0.0));
        }
        let (a, b) = (self.time[k - 1], self.time[k]);
        if (t - a).abs() <= 1e-9 {
            return Some((k - 1, k - 1, 0.0));
        }
        if (b - t).abs() <= 1e-9 {
            return Some((k, k, 0.0));
        }
        let w = if b > a { (t - a) / (b - a) } else { 0.0 };
        Some((k - 1, k, w))
    }

    /// Value of column `j` at a location from [`Series::locate`].
    pub fn value(&self, at: (usize, usize, f64), j: usize) -> f64 {
        let n = self.labels.len();
        let (a, b, w) = at;
        let (va, vb) = (self.data[a * n + j], self.data[b * n + j]);
        if w == 0.0 {
            va
        } else {
            va + w * (vb - va)
        }
    }
}

/// Marker trajectories in metres.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Markers {
    /// Marker names.
    pub names: Vec<String>,
    /// Frame times.
    pub time: Vec<f64>,
    /// Row-major positions, `time.len() * names.len()` (NaN: missing).
    pub positions: Vec<[f64; 3]>,
}

/// The lifted box: its edge lengths and its pose at each frame of the
/// experimental markers (`None` where a corner marker is missing).
#[derive(Debug, Clone, PartialEq)]
pub struct CarriedBox {
    /// Depth (x), height (y), width (z) (m).
    pub size: [f64; 3],
    /// Frame times (the markers').
    pub time: Vec<f64>,
    /// The box frame (origin at its centre) in ground, per frame.
    pub poses: Vec<Option<Pose>>,
}

/// A rigid transform: translation and unit quaternion `[x, y, z, w]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Origin of the child in the parent (m).
    pub translation: [f64; 3],
    /// Orientation of the child in the parent.
    pub rotation: [f64; 4],
}

/// What is drawn for one body, in its own frame.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyOutline {
    /// Body name (also its frame id).
    pub name: String,
    /// Mass (kg).
    pub mass: f64,
    /// Mass centre (m).
    pub mass_center: [f64; 3],
    /// Where joints attach to it: the first is its own joint (to its
    /// parent), the others its children's.
    pub joint_centres: Vec<[f64; 3]>,
    /// Its mesh files found next to the model, in its own frame (drawn
    /// instead of the simple shapes when there is one).
    pub meshes: Vec<BodyMesh>,
}

/// A mesh file of a body, read and placed in the body's frame.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyMesh {
    /// The `<Mesh>` component's name.
    pub name: String,
    /// The file it was read from.
    pub file: String,
    /// Colour and opacity (`<Appearance>`).
    pub color: [f64; 4],
    /// Triangles, points in the body frame (m): the file's points scaled
    /// by `scale_factors` and carried by the frame the mesh is attached to.
    pub mesh: crate::mesh::TriangleMesh,
}

/// The model as the exports draw and name it.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelOutline {
    /// Model name.
    pub name: String,
    /// Total mass (kg).
    pub mass: f64,
    /// Gravity magnitude (m/s²).
    pub gravity: f64,
    /// Bodies except ground, in model order.
    pub bodies: Vec<BodyOutline>,
    /// Coordinate names.
    pub coordinates: Vec<String>,
    /// Muscle names (ForceSet order).
    pub muscles: Vec<String>,
    /// Marker names.
    pub markers: Vec<String>,
}

/// A force drawn as an arrow.
#[derive(Debug, Clone, PartialEq)]
pub struct Load {
    /// Name (the ExternalForce's or the joint's).
    pub name: String,
    /// Frame the point and vector are in (`ground` or a body).
    pub frame: String,
    /// Point of application (m).
    pub point: [f64; 3],
    /// Force (N).
    pub force: [f64; 3],
}

/// The geometry of one frame.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FrameGeometry {
    /// Trial time (s).
    pub time: f64,
    /// Pose in ground of every body of [`ModelOutline::bodies`].
    pub poses: Vec<Pose>,
    /// Each muscle's current path in ground (points and wrap tangent points).
    pub muscles: Vec<Vec<[f64; 3]>>,
    /// Model markers in ground.
    pub markers: Vec<[f64; 3]>,
    /// External loads (in ground).
    pub loads: Vec<Load>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locate_reads_a_row_within_a_nanosecond_as_it_is() {
        let s = Series {
            labels: vec!["a".into()],
            time: vec![0.0, 0.1, 0.2],
            data: vec![1.0, 2.0, 4.0],
            ..Series::default()
        };
        assert_eq!(s.locate(0.1 - 1e-12), Some((1, 1, 0.0)));
        assert_eq!(s.locate(0.1 + 1e-12), Some((1, 1, 0.0)));
        let at = s.locate(0.15).unwrap();
        assert!((s.value(at, 0) - 3.0).abs() < 1e-12);
        assert_eq!(s.locate(0.3), None);
    }
}
