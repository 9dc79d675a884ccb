//! Mesh files as triangle lists, for the bodies' `/meshes` scene.
//!
//! OpenSim models name display meshes in `<Mesh><mesh_file>`: VTK XML
//! PolyData (`.vtp`), `.stl` or `.obj`. Read here:
//!
//! - `.vtp`: the points and the polygons (`<Polys>`, fan-triangulated) and
//!   triangle strips (`<Strips>`) of every `<Piece>`; data arrays in
//!   `ascii`, `binary` (inline base64) or `appended` (`<AppendedData
//!   encoding="base64">`) format, with a UInt32 or UInt64 header, of any
//!   VTK integer or float type. Compressed files (`compressor=...`) and raw
//!   appended data are refused with a typed error (the export then falls
//!   back to simple shapes and says which file).
//! - `.stl`: binary (80-byte header, triangle count, 50 bytes a triangle:
//!   told from ASCII by its size) and ASCII (`vertex x y z`).
//! - `.obj`: `v x y z` and `f` lines (`i`, `i/t`, `i//n`, `i/t/n`,
//!   negative indices counting back), polygons fan-triangulated.
//!
//! Vertices and normals are not merged or smoothed; only positions are
//! kept (Foxglove shades flat triangles by itself).

use std::path::Path;

use msk_formats::xml::{Document, Element};

/// Why a mesh file could not be read.
#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    /// The file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The extension is not one of `.vtp`, `.stl`, `.obj`.
    #[error("{path}: unsupported mesh format; expected .vtp, .stl or .obj")]
    Format {
        /// The file.
        path: String,
    },
    /// The file's content is not what its format says.
    #[error("{path}: {message}")]
    Content {
        /// The file.
        path: String,
        /// What was found and what was expected.
        message: String,
    },
}

/// A triangle list: points and, per triangle, three indices into them.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TriangleMesh {
    /// Vertex positions (the file's units).
    pub points: Vec<[f64; 3]>,
    /// Three indices into `points` per triangle.
    pub indices: Vec<u32>,
}

impl TriangleMesh {
    /// Number of triangles.
    pub fn triangles(&self) -> usize {
        self.indices.len() / 3
    }

    /// Append a polygon of point indices as a fan (corners `0, k, k+1`).
    fn push_fan(&mut self, polygon: &[u32]) {
        for k in 1..polygon.len().saturating_sub(1) {
            self.indices
                .extend([polygon[0], polygon[k], polygon[k + 1]]);
        }
    }

    /// Append a triangle strip, every other triangle flipped to keep the
    /// winding (as VTK's `vtkTriangleStrip` decomposes it).
    fn push_strip(&mut self, strip: &[u32]) {
        for k in 0..strip.len().saturating_sub(2) {
            let (a, b, c) = (strip[k], strip[k + 1], strip[k + 2]);
            if k % 2 == 0 {
                self.indices.extend([a, b, c]);
            } else {
                self.indices.extend([b, a, c]);
            }
        }
    }
}

/// Read a mesh file by its extension (case-insensitive).
pub fn read_mesh(path: &Path) -> Result<TriangleMesh, MeshError> {
    let name = path.display().to_string();
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let bytes = std::fs::read(path).map_err(|source| MeshError::Io {
        path: name.clone(),
        source,
    })?;
    let content = |message: String| MeshError::Content {
        path: name.clone(),
        message,
    };
    let mesh = match ext.as_deref() {
        Some("vtp") => {
            let text = std::str::from_utf8(&bytes).map_err(|_| {
                content("not UTF-8 text; raw appended VTK data is not supported".into())
            })?;
            let doc = Document::parse(text, path).map_err(|e| content(e.to_string()))?;
            vtp(&doc.root).map_err(content)?
        }
        Some("stl") => stl(&bytes).map_err(content)?,
        Some("obj") => {
            let text = std::str::from_utf8(&bytes).map_err(|_| content("not UTF-8 text".into()))?;
            obj(text).map_err(content)?
        }
        _ => return Err(MeshError::Format { path: name }),
    };
    let n = mesh.points.len();
    if let Some(&i) = mesh.indices.iter().find(|&&i| i as usize >= n) {
        return Err(content(format!(
            "vertex index {i} out of range; the mesh has {n} points"
        )));
    }
    if let Some(p) = mesh
        .points
        .iter()
        .find(|p| !p.iter().all(|v| v.is_finite()))
    {
        return Err(content(format!("non-finite point {p:?}")));
    }
    Ok(mesh)
}

/// Integer header size of binary VTK data.
#[derive(Clone, Copy)]
enum Header {
    U32,
    U64,
}

/// A `.vtp` document's triangles.
fn vtp(root: &Element) -> Result<TriangleMesh, String> {
    if root.tag != "VTKFile" || root.attr("type") != Some("PolyData") {
        return Err("expected <VTKFile type=\"PolyData\">".into());
    }
    if let Some(c) = root.attr("compressor") {
        return Err(format!(
            "compressed VTK data ({c}) is not supported; expected uncompressed ascii or base64 data"
        ));
    }
    let big_endian = match root.attr("byte_order") {
        None | Some("LittleEndian") => false,
        Some("BigEndian") => true,
        Some(o) => {
            return Err(format!(
                "byte_order {o:?}; expected LittleEndian or BigEndian"
            ))
        }
    };
    let header = match root.attr("header_type") {
        None | Some("UInt32") => Header::U32,
        Some("UInt64") => Header::U64,
        Some(h) => return Err(format!("header_type {h:?}; expected UInt32 or UInt64")),
    };
    let appended = match root.child("AppendedData") {
        Some(a) => {
            if a.attr("encoding") != Some("base64") {
                return Err(format!(
                    "AppendedData encoding {:?} is not supported; expected base64",
                    a.attr("encoding").unwrap_or("raw")
                ));
            }
            let text = a.text.trim();
            Some(
                text.strip_prefix('_')
                    .ok_or("AppendedData does not start with '_'")?
                    .to_string(),
            )
        }
        None => None,
    };
    let poly = root.child("PolyData").ok_or("no <PolyData>")?;
    let reader = ArrayReader {
        big_endian,
        header,
        appended: appended.as_deref(),
    };
    let mut mesh = TriangleMesh::default();
    for piece in poly.children_named("Piece") {
        let base = mesh.points.len() as u64;
        let count = |key: &str| -> Result<usize, String> {
            piece.attr(key).map_or(Ok(0), |v| {
                v.trim()
                    .parse()
                    .map_err(|_| format!("{key}={v:?} is not a count"))
            })
        };
        let n_points = count("NumberOfPoints")?;
        let points = piece
            .child("Points")
            .and_then(|p| p.child("DataArray"))
            .ok_or("a <Piece> has no <Points><DataArray>")?;
        let comps = points.attr("NumberOfComponents").unwrap_or("1");
        if comps.trim() != "3" {
            return Err(format!("points have {comps} components; expected 3"));
        }
        let xyz = reader.floats(points)?;
        if xyz.len() != 3 * n_points {
            return Err(format!(
                "{} point values for NumberOfPoints={n_points}; expected {}",
                xyz.len(),
                3 * n_points
            ));
        }
        mesh.points
            .extend(xyz.chunks_exact(3).map(|c| [c[0], c[1], c[2]]));
        for (tag, strip) in [("Polys", false), ("Strips", true)] {
            let Some(cells) = piece.child(tag) else {
                continue;
            };
            let array = |name: &str| {
                cells
                    .children_named("DataArray")
                    .find(|a| a.attr("Name") == Some(name))
                    .ok_or_else(|| format!("<{tag}> has no {name} array"))
            };
            let connectivity = reader.integers(array("connectivity")?)?;
            let offsets = reader.integers(array("offsets")?)?;
            let mut start = 0usize;
            let mut cell: Vec<u32> = Vec::new();
            for &end in &offsets {
                let end = usize::try_from(end).map_err(|_| format!("<{tag}> offset {end}"))?;
                if end < start || end > connectivity.len() {
                    return Err(format!(
                        "<{tag}> offset {end} outside the {} connectivity entries",
                        connectivity.len()
                    ));
                }
                cell.clear();
                for &i in &connectivity[start..end] {
                    let i = u64::try_from(i)
                        .ok()
                        .filter(|&i| (i as usize) < n_points)
                        .ok_or_else(|| {
                            format!("<{tag}> point index {i} outside the piece's {n_points} points")
                        })?;
                    cell.push(
                        u32::try_from(base + i).map_err(|_| "more than 2^32 points".to_string())?,
                    );
                }
                if strip {
                    mesh.push_strip(&cell);
                } else {
                    mesh.push_fan(&cell);
                }
                start = end;
            }
        }
    }
    Ok(mesh)
}

/// Reads `<DataArray>` values in any of the uncompressed formats.
struct ArrayReader<'a> {
    big_endian: bool,
    header: Header,
    appended: Option<&'a str>,
}

impl ArrayReader<'_> {
    fn floats(&self, a: &Element) -> Result<Vec<f64>, String> {
        self.values(a, |t| t.parse::<f64>().ok())
    }

    fn integers(&self, a: &Element) -> Result<Vec<i64>, String> {
        let v = self.values(a, |t| t.parse::<i64>().ok().map(|i| i as f64))?;
        v.iter()
            .map(|&x| {
                if x.fract() == 0.0 && x.abs() < 9.0e15 {
                    Ok(x as i64)
                } else {
                    Err(format!("{x} is not an integer index"))
                }
            })
            .collect()
    }

    /// The array's values as f64 (exact for every 32-bit type and for
    /// 64-bit integers below 2^53).
    fn values(
        &self,
        a: &Element,
        parse_ascii: impl Fn(&str) -> Option<f64>,
    ) -> Result<Vec<f64>, String> {
        let ty = a.attr("type").ok_or("a <DataArray> has no type")?;
        match a.attr("format").unwrap_or("ascii") {
            "ascii" => a
                .text
                .split_ascii_whitespace()
                .map(|t| parse_ascii(t).ok_or_else(|| format!("{t:?} is not a {ty} value")))
                .collect(),
            "binary" => decode(ty, &self.encoded_block(a.text.trim())?, self.big_endian),
            "appended" => {
                let encoded = self
                    .appended
                    .ok_or("format=\"appended\" without <AppendedData>")?;
                let offset: usize = a
                    .attr("offset")
                    .and_then(|o| o.trim().parse().ok())
                    .ok_or("an appended <DataArray> has no offset")?;
                let rest = encoded
                    .get(offset..)
                    .ok_or_else(|| format!("offset {offset} past the appended data"))?;
                decode(ty, &self.encoded_block(rest)?, self.big_endian)
            }
            f => Err(format!(
                "DataArray format {f:?}; expected ascii, binary or appended"
            )),
        }
    }

    fn size(&self, bytes: &[u8]) -> Result<usize, String> {
        let n = match self.header {
            Header::U32 => {
                let b: [u8; 4] = bytes
                    .get(..4)
                    .and_then(|b| b.try_into().ok())
                    .ok_or("no header")?;
                u64::from(if self.big_endian {
                    u32::from_be_bytes(b)
                } else {
                    u32::from_le_bytes(b)
                })
            }
            Header::U64 => {
                let b: [u8; 8] = bytes
                    .get(..8)
                    .and_then(|b| b.try_into().ok())
                    .ok_or("no header")?;
                if self.big_endian {
                    u64::from_be_bytes(b)
                } else {
                    u64::from_le_bytes(b)
                }
            }
        };
        usize::try_from(n).map_err(|_| format!("data size {n}"))
    }

    /// The data of one base64 block: a byte-count header and the data,
    /// encoded together or (as VTK writes some) each on its own, padded.
    /// `text` may run on past the block (appended data).
    fn encoded_block(&self, text: &str) -> Result<Vec<u8>, String> {
        let h = match self.header {
            Header::U32 => 4,
            Header::U64 => 8,
        };
        let head_text = text.get(..base64_len(h)).ok_or("truncated binary data")?;
        let n = self.size(&base64(head_text)?)?;
        let mut bytes = if head_text.contains('=') {
            let data = text
                .get(head_text.len()..head_text.len() + base64_len(n))
                .ok_or("truncated binary data")?;
            base64(data)?
        } else {
            let whole = base64(
                text.get(..base64_len(h + n))
                    .ok_or("truncated binary data")?,
            )?;
            whole.get(h..).map(<[u8]>::to_vec).unwrap_or_default()
        };
        if bytes.len() < n {
            return Err(format!("header says {n} bytes; {} follow", bytes.len()));
        }
        bytes.truncate(n);
        Ok(bytes)
    }
}

/// Characters of base64 for `n` bytes (padded).
fn base64_len(n: usize) -> usize {
    n.div_ceil(3) * 4
}

/// Values of VTK type `ty` from bytes.
fn decode(ty: &str, data: &[u8], big_endian: bool) -> Result<Vec<f64>, String> {
    macro_rules! each {
        ($t:ty) => {{
            const N: usize = std::mem::size_of::<$t>();
            if !data.len().is_multiple_of(N) {
                return Err(format!(
                    "{} bytes is not a whole number of {ty}",
                    data.len()
                ));
            }
            data.chunks_exact(N)
                .map(|c| {
                    let b: [u8; N] = c.try_into().unwrap_or([0; N]);
                    let v = if big_endian {
                        <$t>::from_be_bytes(b)
                    } else {
                        <$t>::from_le_bytes(b)
                    };
                    v as f64
                })
                .collect()
        }};
    }
    Ok(match ty {
        "Float32" => each!(f32),
        "Float64" => each!(f64),
        "Int8" => each!(i8),
        "UInt8" => each!(u8),
        "Int16" => each!(i16),
        "UInt16" => each!(u16),
        "Int32" => each!(i32),
        "UInt32" => each!(u32),
        "Int64" => each!(i64),
        "UInt64" => each!(u64),
        t => return Err(format!("DataArray type {t:?} is not a VTK numeric type")),
    })
}

/// Standard base64 (RFC 4648, `=` padding; whitespace ignored).
fn base64(text: &str) -> Result<Vec<u8>, String> {
    let mut out = Vec::with_capacity(text.len() / 4 * 3);
    let mut acc = 0u32;
    let mut bits = 0;
    for c in text.bytes() {
        let v = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            b'=' => break,
            c if c.is_ascii_whitespace() => continue,
            c => return Err(format!("{:?} is not a base64 character", c as char)),
        };
        acc = (acc << 6) | u32::from(v);
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
        }
    }
    Ok(out)
}

/// An STL file's triangles.
fn stl(bytes: &[u8]) -> Result<TriangleMesh, String> {
    let binary_count = bytes
        .get(80..84)
        .and_then(|b| b.try_into().ok())
        .map(|b: [u8; 4]| u32::from_le_bytes(b) as usize);
    let mut mesh = TriangleMesh::default();
    if let Some(n) = binary_count.filter(|&n| bytes.len() == 84 + 50 * n) {
        for t in bytes[84..].chunks_exact(50) {
            for v in 0..3 {
                let at = 12 + 12 * v;
                let f = |k: usize| {
                    let b: [u8; 4] = t[at + 4 * k..at + 4 * k + 4].try_into().unwrap_or([0; 4]);
                    f64::from(f32::from_le_bytes(b))
                };
                mesh.points.push([f(0), f(1), f(2)]);
            }
        }
        let _ = n;
    } else {
        let text = std::str::from_utf8(bytes)
            .map_err(|_| "neither a binary STL (84 + 50 n bytes) nor ASCII text".to_string())?;
        if !text.trim_start().starts_with("solid") {
            return Err("neither a binary STL (84 + 50 n bytes) nor ASCII `solid`".into());
        }
        for line in text.lines() {
            let mut t = line.split_ascii_whitespace();
            if t.next() != Some("vertex") {
                continue;
            }
            let mut p = [0.0; 3];
            for v in &mut p {
                let tok = t
                    .next()
                    .ok_or_else(|| format!("short vertex line {line:?}"))?;
                *v = tok
                    .parse()
                    .map_err(|_| format!("{tok:?} is not a number in {line:?}"))?;
            }
            mesh.points.push(p);
        }
        if mesh.points.len() % 3 != 0 {
            return Err(format!(
                "{} vertices is not a whole number of triangles",
                mesh.points.len()
            ));
        }
    }
    let n = u32::try_from(mesh.points.len()).map_err(|_| "more than 2^32 vertices".to_string())?;
    mesh.indices = (0..n).collect();
    Ok(mesh)
}

/// An OBJ file's triangles (positions and faces only).
fn obj(text: &str) -> Result<TriangleMesh, String> {
    let mut mesh = TriangleMesh::default();
    let mut face: Vec<u32> = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let mut t = line.split_ascii_whitespace();
        match t.next() {
            Some("v") => {
                let mut p = [0.0; 3];
                for v in &mut p {
                    let tok = t
                        .next()
                        .ok_or_else(|| format!("line {}: short vertex", k + 1))?;
                    *v = tok
                        .parse()
                        .map_err(|_| format!("line {}: {tok:?} is not a number", k + 1))?;
                }
                mesh.points.push(p);
            }
            Some("f") => {
                face.clear();
                for tok in t {
                    let first = tok.split('/').next().unwrap_or(tok);
                    let i: i64 = first
                        .parse()
                        .map_err(|_| format!("line {}: {tok:?} is not a vertex index", k + 1))?;
                    let n = mesh.points.len() as i64;
                    let at = if i > 0 { i - 1 } else { n + i };
                    if i == 0 || !(0..n).contains(&at) {
                        return Err(format!(
                            "line {}: vertex {i} does not exist ({n} vertices so far)",
                            k + 1
                        ));
                    }
                    face.push(at as u32);
                }
                mesh.push_fan(&face);
            }
            _ => {}
        }
    }
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_decodes_rfc_examples() {
        assert_eq!(base64("Zm9vYmFy").unwrap(), b"foobar");
        assert_eq!(base64("Zm9vYg==").unwrap(), b"foob");
        assert_eq!(base64("Zm9v YmE=").unwrap(), b"fooba");
        assert!(base64("Zm9*").is_err());
        assert_eq!(base64_len(4), 8);
    }

    #[test]
    fn strips_keep_their_winding() {
        let mut m = TriangleMesh::default();
        m.push_strip(&[0, 1, 2, 3]);
        assert_eq!(m.indices, [0, 1, 2, 2, 1, 3]);
        m.indices.clear();
        m.push_fan(&[4, 5, 6, 7]);
        assert_eq!(m.indices, [4, 5, 6, 4, 6, 7]);
    }

    #[test]
    fn obj_negative_indices_count_back() {
        let m = obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3/1 -2//4 -1/2/3\n").unwrap();
        assert_eq!(m.indices, [0, 1, 2]);
        assert!(obj("v 0 0 0\nf 1 2 3\n").is_err());
    }
}
