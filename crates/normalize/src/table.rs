//! Tables of the BWON offset b against trunk flexion, and the per-instant
//! offset of a dynamic trial (D-SI.4): b is interpolated linearly inside
//! the tabulated static range that contains the angle.

use crate::error::{NormalizeError, Result};
use serde::Serialize;

/// Coefficient b (N) against total static trunk flexion (degrees).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OffsetTable {
    /// Name shown in reports.
    pub name: String,
    /// Strictly increasing flexion angles in degrees.
    pub angles: Vec<f64>,
    /// Offset b in newtons at each angle.
    pub offsets: Vec<f64>,
}

/// Table D.1 of the thesis: BWON offset b of the L1/L2 resultant force of
/// the enhanced FATLS model, static symmetric trunk flexion 0 to 120 deg.
///
/// Transcribed from `shared/methods/thesis_methods.txt` lines 1752-1767
/// (appendix D-SI.4.1, printed there as "Table 0.1", it is the table the
/// text calls Table D.1).
const TABLE_D1: [(f64, f64); 13] = [
    (0.0, 4.4),
    (10.0, -90.9),
    (20.0, -174.4),
    (30.0, -252.4),
    (40.0, -334.4),
    (50.0, -414.1),
    (60.0, -476.4),
    (70.0, -522.2),
    (80.0, -566.3),
    (90.0, -611.4),
    (100.0, -697.6),
    (110.0, -701.4),
    (120.0, -591.0),
];

/// What to do with an angle outside the table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum OutOfRange {
    /// Report an error (the default: the thesis gives no b there).
    #[default]
    Error,
    /// Use the offset of the nearest end of the table.
    Clamp,
}

impl OffsetTable {
    /// Builds a table, checking that angles increase strictly and values are finite.
    pub fn new(name: impl Into<String>, angles: Vec<f64>, offsets: Vec<f64>) -> Result<Self> {
        let name = name.into();
        if angles.len() != offsets.len() {
            return Err(NormalizeError::LengthMismatch {
                what: format!("offset table {name}: angles and offsets"),
                left: angles.len(),
                right: offsets.len(),
            });
        }
        if angles.len() < 2 {
            return Err(NormalizeError::TooFewPoints {
                what: format!("offset table {name}"),
                needed: 2,
                got: angles.len(),
            });
        }
        if angles.iter().chain(&offsets).any(|v| !v.is_finite()) {
            return Err(NormalizeError::invalid(
                format!("offset table {name}"),
                "all angles and offsets must be finite numbers",
            ));
        }
        if let Some(i) = angles.windows(2).position(|w| w[1] <= w[0]) {
            return Err(NormalizeError::invalid(
                format!("offset table {name}"),
                format!(
                    "angles must increase strictly, but {} follows {} (row {})",
                    angles[i + 1],
                    angles[i],
                    i + 2
                ),
            ));
        }
        Ok(OffsetTable {
            name,
            angles,
            offsets,
        })
    }

    /// Table D.1 of the thesis (L1/L2, enhanced FATLS, 0 to 120 degrees).
    pub fn thesis_d1() -> Self {
        OffsetTable {
            name: "D.1 (L1/L2, FATLS)".to_string(),
            angles: TABLE_D1.iter().map(|r| r.0).collect(),
            offsets: TABLE_D1.iter().map(|r| r.1).collect(),
        }
    }

    /// A built-in table by name (`d1`).
    pub fn builtin(name: &str) -> Option<Self> {
        match name.to_ascii_lowercase().as_str() {
            "d1" | "d.1" | "table-d1" => Some(Self::thesis_d1()),
            _ => None,
        }
    }

    /// Offset b at `angle` degrees, linear within the containing segment.
    pub fn offset_at(&self, angle: f64, policy: OutOfRange) -> Result<f64> {
        let first = self.angles[0];
        let last = self.angles[self.angles.len() - 1];
        if !angle.is_finite() {
            return Err(NormalizeError::invalid(
                format!("offset table {}", self.name),
                format!("flexion angle {angle} is not a number"),
            ));
        }
        if angle < first || angle > last {
            return match policy {
                OutOfRange::Clamp if angle < first => Ok(self.offsets[0]),
                OutOfRange::Clamp => Ok(self.offsets[self.offsets.len() - 1]),
                OutOfRange::Error => Err(NormalizeError::invalid(
                    format!("offset table {}", self.name),
                    format!(
                        "flexion angle {angle} deg is outside the table ({first} to {last} deg); \
                         use clamping to hold the end values"
                    ),
                )),
            };
        }
        // Segment k spans angles[k]..angles[k+1]; a tabulated angle falls on
        // the start of its segment, so 40 gives exactly b(40).
        let k = match self.angles.iter().rposition(|&a| a <= angle) {
            Some(k) if k + 1 < self.angles.len() => k,
            _ => self.angles.len() - 2,
        };
        let (a0, a1) = (self.angles[k], self.angles[k + 1]);
        let (b0, b1) = (self.offsets[k], self.offsets[k + 1]);
        Ok(b0 + (b1 - b0) * (angle - a0) / (a1 - a0))
    }

    /// Offsets for a series of flexion angles.
    pub fn offsets_at(&self, angles: &[f64], policy: OutOfRange) -> Result<Vec<f64>> {
        angles.iter().map(|&a| self.offset_at(a, policy)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tabulated_and_end_angles_give_table_values() {
        let t = OffsetTable::thesis_d1();
        assert_eq!(t.offset_at(0.0, OutOfRange::Error).unwrap(), 4.4);
        assert_eq!(t.offset_at(40.0, OutOfRange::Error).unwrap(), -334.4);
        assert_eq!(t.offset_at(120.0, OutOfRange::Error).unwrap(), -591.0);
        assert!(t.offset_at(121.0, OutOfRange::Error).is_err());
        assert_eq!(t.offset_at(-3.0, OutOfRange::Clamp).unwrap(), 4.4);
    }

    #[test]
    fn decreasing_angles_are_rejected() {
        assert!(OffsetTable::new("u", vec![0.0, 10.0, 5.0], vec![1.0, 2.0, 3.0]).is_err());
    }
}
