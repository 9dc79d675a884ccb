//! JSON of the per-frame messages without re-serializing what does not
//! change: a [`Template`] is a message serialized once by serde with
//! sentinel values where the frame's values go, cut at the sentinels; a
//! frame's message is its pieces with the values written in between, into
//! one reused buffer. Numbers are written by serde_json's own formatter,
//! so a filled template is byte for byte what serde would write for the
//! same values (tested below and against every message type).

use serde::Serialize;
use serde_json::ser::{CompactFormatter, Formatter};

use crate::foxglove::Time;
use crate::ViewError;

/// Numbers no message holds, marking where a template's numbers go
/// (serialized as `1.5e300`, `2.5e300`, ...).
pub const HOLES: [f64; 8] = [
    1.5e300, 2.5e300, 3.5e300, 4.5e300, 5.5e300, 6.5e300, 7.5e300, 8.5e300,
];

/// A timestamp no trial reaches, marking where a template's stamps go.
pub const STAMP_HOLE: Time = Time {
    sec: u32::MAX,
    nsec: 999_999_999,
};

/// Serialize with serde.
pub fn to_vec<T: Serialize + ?Sized>(value: &T) -> Result<Vec<u8>, ViewError> {
    serde_json::to_vec(value).map_err(|e| ViewError::Compute(format!("encoding JSON: {e}")))
}

/// A number as serde_json writes an `f64` (`null` when not finite).
pub fn number(out: &mut Vec<u8>, v: f64) {
    if v.is_finite() {
        // Writing into a Vec cannot fail.
        let _ = CompactFormatter.write_f64(out, v);
    } else {
        out.extend_from_slice(b"null");
    }
}

/// A `foxglove.Time` as serde writes [`Time`].
pub fn time(out: &mut Vec<u8>, t: Time) {
    out.extend_from_slice(b"{\"sec\":");
    let _ = CompactFormatter.write_u32(out, t.sec);
    out.extend_from_slice(b",\"nsec\":");
    let _ = CompactFormatter.write_u32(out, t.nsec);
    out.push(b'}');
}

/// A `foxglove.Vector3` / `Point3` as serde writes
/// [`crate::foxglove::Vector3`].
pub fn vector3(out: &mut Vec<u8>, v: [f64; 3]) {
    out.extend_from_slice(b"{\"x\":");
    number(out, v[0]);
    out.extend_from_slice(b",\"y\":");
    number(out, v[1]);
    out.extend_from_slice(b",\"z\":");
    number(out, v[2]);
    out.push(b'}');
}

/// A serialized message cut at its holes.
#[derive(Debug, Clone)]
pub struct Template {
    pieces: Vec<Vec<u8>>,
    /// For each gap between pieces, which of the sentinels was there.
    holes: Vec<usize>,
}

impl Template {
    /// Cut `json` at every occurrence of the `sentinels`' bytes.
    pub fn new(json: &[u8], sentinels: &[&[u8]]) -> Self {
        let mut pieces = Vec::new();
        let mut holes = Vec::new();
        let mut rest = json;
        loop {
            let next = sentinels
                .iter()
                .enumerate()
                .filter_map(|(k, s)| find(rest, s).map(|at| (at, k)))
                .min();
            let Some((at, k)) = next else {
                break;
            };
            pieces.push(rest[..at].to_vec());
            holes.push(k);
            rest = &rest[at + sentinels[k].len()..];
        }
        pieces.push(rest.to_vec());
        Self { pieces, holes }
    }

    /// Serialize `value` and cut it at the sentinels.
    pub fn of<T: Serialize + ?Sized>(value: &T, sentinels: &[&[u8]]) -> Result<Self, ViewError> {
        Ok(Self::new(&to_vec(value)?, sentinels))
    }

    /// Number of holes (occurrences of the sentinels).
    pub fn holes(&self) -> usize {
        self.holes.len()
    }

    /// Append the pieces to `out`, `fill(k, out)` writing the value of
    /// sentinel `k` at each hole.
    pub fn write(&self, out: &mut Vec<u8>, mut fill: impl FnMut(usize, &mut Vec<u8>)) {
        for (i, piece) in self.pieces.iter().enumerate() {
            if i > 0 {
                fill(self.holes[i - 1], out);
            }
            out.extend_from_slice(piece);
        }
    }
}

/// The serialized sentinel numbers and stamp, for [`Template::new`].
pub struct Sentinels {
    /// `HOLES` serialized.
    pub numbers: Vec<Vec<u8>>,
    /// `STAMP_HOLE` serialized.
    pub stamp: Vec<u8>,
}

impl Sentinels {
    /// Serialize them.
    pub fn new() -> Self {
        let numbers = HOLES
            .iter()
            .map(|&v| {
                let mut b = Vec::new();
                number(&mut b, v);
                b
            })
            .collect();
        let mut stamp = Vec::new();
        time(&mut stamp, STAMP_HOLE);
        Self { numbers, stamp }
    }
}

impl Default for Sentinels {
    fn default() -> Self {
        Self::new()
    }
}

fn find(haystack: &[u8], needle: &[u8]) -> Option<usize> {
    if needle.is_empty() || needle.len() > haystack.len() {
        return None;
    }
    let first = needle[0];
    let last = haystack.len() - needle.len();
    let mut i = 0;
    while i <= last {
        match haystack[i..=last].iter().position(|&b| b == first) {
            Some(p) => {
                i += p;
                if &haystack[i..i + needle.len()] == needle {
                    return Some(i);
                }
                i += 1;
            }
            None => return None,
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::foxglove::{Color, Pose, Sphere, Vector3};

    #[test]
    fn primitives_write_what_serde_writes() {
        for v in [
            0.0,
            -0.0,
            1.0,
            0.1,
            1e-7,
            123456.789,
            -3.3549756909235672e-6,
        ] {
            let mut b = Vec::new();
            number(&mut b, v);
            assert_eq!(b, serde_json::to_vec(&v).unwrap(), "{v}");
            b.clear();
            vector3(&mut b, [v, 2.0 * v, 0.5]);
            assert_eq!(b, to_vec(&Vector3::from([v, 2.0 * v, 0.5])).unwrap());
        }
        let mut b = Vec::new();
        number(&mut b, f64::NAN);
        assert_eq!(b, serde_json::to_vec(&f64::NAN).unwrap());
        b.clear();
        time(&mut b, Time::from_nanos(2_491_451_000));
        assert_eq!(b, to_vec(&Time::from_nanos(2_491_451_000)).unwrap());
    }

    #[test]
    fn a_filled_template_is_the_serialized_message() {
        let s = Sentinels::new();
        let sphere = |p: [f64; 3]| Sphere {
            pose: Pose::at(p),
            size: [0.02; 3].into(),
            color: Color::rgb(1.0, 0.55, 0.0),
        };
        let holes: Vec<&[u8]> = s.numbers.iter().map(Vec::as_slice).collect();
        let t = Template::of(&sphere([HOLES[0], HOLES[1], HOLES[2]]), &holes).unwrap();
        assert_eq!(t.holes(), 3);
        let p = [0.25, -1.5, 1e-6];
        let mut b = Vec::new();
        t.write(&mut b, |k, out| number(out, p[k]));
        assert_eq!(b, to_vec(&sphere(p)).unwrap());
    }

    #[test]
    fn find_finds_the_first_occurrence() {
        assert_eq!(find(b"abcabc", b"ca"), Some(2));
        assert_eq!(find(b"abc", b"abcd"), None);
        assert_eq!(find(b"aab", b"ab"), Some(1));
    }
}
