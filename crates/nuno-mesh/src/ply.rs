//! Stanford PLY reading and writing: the compact binary alternative to OBJ for frames
//! written every 1/60 s.
//!
//! The writer emits `binary_little_endian 1.0`: per vertex `float x y z` (and
//! `float nx ny nz` with normals), per face `list uchar int vertex_indices`, which
//! Blender, MeshLab, Open3D and trimesh read. It writes from slices (positions, faces
//! or a triangle index buffer), so a frame needs no mesh copy. Floats are stored as
//! they are: a file read back gives the same `f32` bits, in the unit written.
//!
//! The reader takes `ascii`, `binary_little_endian` and `binary_big_endian` files of
//! any scalar types, reads `x y z` (and `nx ny nz` where all three are there) from the
//! `vertex` element and `vertex_indices` (or `vertex_index`) from `face`, and skips
//! every other property and element. Quads stay quads; polygons of five or more
//! corners are split into triangle fans, counted in [`PlyReport`]. Every error names
//! the file and the header line or the element (`vertex 12`, `face 7`) at fault; a
//! count larger than the data can hold is an error before anything is allocated.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::{Face, LengthUnit, MeshError, PolyMesh, Vec3};

/// How to read a PLY file.
#[derive(Clone, Copy, Debug, Default)]
pub struct PlyReadOptions {
    /// The unit the file's coordinates are in; positions are converted to metres.
    pub unit: LengthUnit,
}

/// What the reader met besides the mesh.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PlyReport {
    /// Polygons of five or more corners that were split into triangle fans.
    pub ngons_split: usize,
    /// Instances of elements other than `vertex` and `face` (edges, materials, …),
    /// skipped.
    pub elements_skipped: usize,
    /// Per position, its unit normal (zero where the file's is zero), where the
    /// `vertex` element has `nx`, `ny` and `nz`; empty otherwise.
    pub vertex_normals: Vec<Vec3>,
}

/// Reads a PLY file into a mesh (metres).
pub fn read_ply(path: &Path, opts: PlyReadOptions) -> Result<(PolyMesh, PlyReport), MeshError> {
    let bytes = std::fs::read(path).map_err(|source| MeshError::Io { path: path.to_owned(), source })?;
    parse_ply(&bytes, path, opts)
}

/// Parses the bytes of a PLY file; `source` names it in errors.
pub fn parse_ply(bytes: &[u8], source: &Path, opts: PlyReadOptions) -> Result<(PolyMesh, PlyReport), MeshError> {
    let err = |element: String, message: String| MeshError::Ply { path: PathBuf::from(source), element, message };
    let (header, body) = parse_header(bytes).map_err(|(line, m)| err(format!("header line {line}"), m))?;
    let mut values = match header.encoding {
        Encoding::Ascii => {
            let text = std::str::from_utf8(body)
                .map_err(|e| err("data".into(), format!("ascii data is not UTF-8 text ({e})")))?;
            Values::Ascii(text)
        }
        Encoding::BinaryLittleEndian => Values::Binary { bytes: body, big_endian: false },
        Encoding::BinaryBigEndian => Values::Binary { bytes: body, big_endian: true },
    };
    let scale = opts.unit.metres_per_unit();
    let mut mesh = PolyMesh::default();
    let mut report = PlyReport::default();
    let mut seen_vertex = false;
    let mut corners: Vec<u32> = Vec::with_capacity(8);
    for el in &header.elements {
        let at = |k: usize| format!("{} {k}", el.name);
        // Each instance takes at least this many bytes (binary) or tokens (ascii).
        let least = el.props.iter().map(|p| p.least_size(values.is_binary())).sum::<usize>().max(1);
        if el.count > values.remaining_upper_bound() / least {
            return Err(err(
                format!("element {}", el.name),
                format!("declares {} instances, more than the {} bytes of data can hold", el.count, values.len()),
            ));
        }
        match el.name.as_str() {
            "vertex" => {
                seen_vertex = true;
                let find = |n: &str| el.props.iter().position(|p| p.name() == n && !p.is_list());
                let (Some(x), Some(y), Some(z)) = (find("x"), find("y"), find("z")) else {
                    return Err(err("element vertex".into(), "needs scalar properties x, y and z".into()));
                };
                let normal = match (find("nx"), find("ny"), find("nz")) {
                    (Some(a), Some(b), Some(c)) => Some([a, b, c]),
                    _ => None,
                };
                mesh.positions.reserve(el.count);
                if normal.is_some() {
                    report.vertex_normals.reserve(el.count);
                }
                let mut row = vec![0.0f64; el.props.len()];
                for k in 0..el.count {
                    for (slot, prop) in row.iter_mut().zip(&el.props) {
                        *slot = values.property(prop).map_err(|m| err(at(k), m))?;
                    }
                    let c = [row[x], row[y], row[z]].map(|v| v as f32);
                    crate::check_file_vertex(c, scale).map_err(|m| err(at(k), m))?;
                    mesh.positions.push(Vec3::new(c[0], c[1], c[2]) * scale);
                    if let Some([a, b, c]) = normal {
                        let n = Vec3::new(row[a] as f32, row[b] as f32, row[c] as f32);
                        if !n.iter().all(|v| v.is_finite()) {
                            return Err(err(at(k), format!("non-finite normal {:?}", [n.x, n.y, n.z])));
                        }
                        report.vertex_normals.push(n.try_normalize(0.0).unwrap_or_else(Vec3::zeros));
                    }
                }
            }
            "face" => {
                let Some(list) = el.props.iter().position(|p| p.is_list() && p.name().starts_with("vertex_ind")) else {
                    return Err(err("element face".into(), "needs a list property vertex_indices".into()));
                };
                if !seen_vertex {
                    return Err(err("element face".into(), "comes before the vertex element".into()));
                }
                let n = mesh.positions.len();
                mesh.faces.reserve(el.count);
                for k in 0..el.count {
                    for (j, prop) in el.props.iter().enumerate() {
                        if j != list {
                            values.property(prop).map_err(|m| err(at(k), m))?;
                            continue;
                        }
                        let Property::List { count, item, .. } = prop else { continue };
                        let m = values.count(*count).map_err(|m| err(at(k), m))?;
                        if m < 3 {
                            return Err(err(at(k), format!("face needs at least 3 corners, found {m}")));
                        }
                        corners.clear();
                        for _ in 0..m {
                            let v = values.scalar(*item).map_err(|m| err(at(k), m))?;
                            if !(v.fract() == 0.0 && v >= 0.0 && v < n as f64) {
                                return Err(err(at(k), format!("vertex index {v} out of range ({n} vertices)")));
                            }
                            corners.push(v as u32);
                        }
                    }
                    if corners.len() <= 4 {
                        mesh.faces.extend(Face::from_slice(&corners));
                    } else {
                        report.ngons_split += 1;
                        for j in 1..corners.len() - 1 {
                            mesh.faces.push(Face::Tri([corners[0], corners[j], corners[j + 1]]));
                        }
                    }
                }
            }
            _ => {
                for k in 0..el.count {
                    for prop in &el.props {
                        values.property(prop).map_err(|m| err(at(k), m))?;
                    }
                }
                report.elements_skipped += el.count;
            }
        }
    }
    if !seen_vertex {
        return Err(err("header".into(), "has no vertex element".into()));
    }
    Ok((mesh, report))
}

/// How to write a PLY file.
#[derive(Clone, Copy, Debug, Default)]
pub struct PlyWriteOptions<'a> {
    /// The unit to write coordinates in.
    pub unit: LengthUnit,
    /// Per-vertex normals to write as `nx ny nz` (one per vertex), if any.
    pub normals: Option<&'a [Vec3]>,
}

/// The faces a PLY file is written with: a mesh's (quads stay quads) or a triangle
/// index buffer (a detail surface's).
#[derive(Clone, Copy, Debug)]
pub enum PlyFaces<'a> {
    /// Triangles and quads.
    Mesh(&'a [Face]),
    /// Triangles.
    Triangles(&'a [[u32; 3]]),
}

/// Writes `positions` and `faces` as binary little-endian PLY.
///
/// An `InvalidInput` error, and nothing written, where the normals are not one per
/// position, or a face names a vertex that is not there (or past `i32::MAX`, which
/// the `int` index type cannot hold).
pub fn write_ply(
    out: &mut impl Write,
    positions: &[Vec3],
    faces: PlyFaces<'_>,
    opts: PlyWriteOptions<'_>,
) -> std::io::Result<()> {
    let invalid = |m: String| std::io::Error::new(std::io::ErrorKind::InvalidInput, m);
    if let Some(ns) = opts.normals
        && ns.len() != positions.len()
    {
        return Err(invalid(format!("{} normals for {} vertices", ns.len(), positions.len())));
    }
    let n_faces = match faces {
        PlyFaces::Mesh(f) => f.len(),
        PlyFaces::Triangles(t) => t.len(),
    };
    let unit = match opts.unit {
        LengthUnit::Metre => "metres",
        LengthUnit::Decimetre => "decimetres",
        LengthUnit::Centimetre => "centimetres",
        LengthUnit::Millimetre => "millimetres",
    };
    let mut header = format!(
        "ply\nformat binary_little_endian 1.0\ncomment written by nuno-mesh, lengths in {unit}\n\
         element vertex {}\nproperty float x\nproperty float y\nproperty float z\n",
        positions.len()
    );
    if opts.normals.is_some() {
        header.push_str("property float nx\nproperty float ny\nproperty float nz\n");
    }
    header.push_str(&format!("element face {n_faces}\nproperty list uchar int vertex_indices\nend_header\n"));
    let per_vertex = if opts.normals.is_some() { 24 } else { 12 };
    let mut data = Vec::with_capacity(header.len() + per_vertex * positions.len() + 17 * n_faces);
    data.extend_from_slice(header.as_bytes());
    let s = 1.0 / opts.unit.metres_per_unit();
    for (k, p) in positions.iter().enumerate() {
        let q = if s == 1.0 { *p } else { p * s };
        for c in [q.x, q.y, q.z] {
            data.extend_from_slice(&c.to_le_bytes());
        }
        if let Some(ns) = opts.normals {
            for c in [ns[k].x, ns[k].y, ns[k].z] {
                data.extend_from_slice(&c.to_le_bytes());
            }
        }
    }
    let n = positions.len();
    let mut face = |k: usize, vs: &[u32]| {
        data.push(vs.len() as u8);
        for &v in vs {
            if v as usize >= n || v > i32::MAX as u32 {
                return Err(invalid(format!("face {k} names vertex {v}, but there are {n}")));
            }
            data.extend_from_slice(&(v as i32).to_le_bytes());
        }
        Ok(())
    };
    match faces {
        PlyFaces::Mesh(f) => f.iter().enumerate().try_for_each(|(k, f)| face(k, f.vertices()))?,
        PlyFaces::Triangles(t) => t.iter().enumerate().try_for_each(|(k, t)| face(k, t))?,
    }
    out.write_all(&data)?;
    out.flush()
}

/// [`write_ply`] to a file, creating parent folders.
pub fn write_ply_file(
    path: &Path,
    positions: &[Vec3],
    faces: PlyFaces<'_>,
    opts: PlyWriteOptions<'_>,
) -> Result<(), MeshError> {
    let io = |source| MeshError::Io { path: path.to_owned(), source };
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(io)?;
    }
    let mut f = std::fs::File::create(path).map_err(io)?;
    write_ply(&mut f, positions, faces, opts).map_err(io)
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Encoding {
    Ascii,
    BinaryLittleEndian,
    BinaryBigEndian,
}

/// A PLY scalar type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(s: &str) -> Option<Scalar> {
        Some(match s {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    fn is_integer(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }
}

#[derive(Clone, Debug)]
enum Property {
    Scalar { ty: Scalar, name: String },
    List { count: Scalar, item: Scalar, name: String },
}

impl Property {
    fn name(&self) -> &str {
        match self {
            Property::Scalar { name, .. } | Property::List { name, .. } => name,
        }
    }

    fn is_list(&self) -> bool {
        matches!(self, Property::List { .. })
    }

    /// The fewest bytes (binary) or tokens (ascii) one value takes: an empty list
    /// takes its count.
    fn least_size(&self, binary: bool) -> usize {
        match (self, binary) {
            (_, false) => 1,
            (Property::Scalar { ty, .. }, true) => ty.size(),
            (Property::List { count, .. }, true) => count.size(),
        }
    }
}

#[derive(Clone, Debug)]
struct Element {
    name: String,
    count: usize,
    props: Vec<Property>,
}

#[derive(Clone, Debug)]
struct Header {
    encoding: Encoding,
    elements: Vec<Element>,
}

/// The header and the data after it; an error is (1-based header line, message).
fn parse_header(bytes: &[u8]) -> Result<(Header, &[u8]), (usize, String)> {
    let mut pos = 0;
    let mut line_no = 0;
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    loop {
        line_no += 1;
        let Some(len) = bytes[pos..].iter().position(|&b| b == b'\n') else {
            return Err((line_no, "the header ends without end_header".into()));
        };
        let raw = &bytes[pos..pos + len];
        pos += len + 1;
        let line = std::str::from_utf8(raw).map_err(|_| (line_no, "header line is not text".to_owned()))?;
        let line = line.trim_end_matches('\r').trim();
        let mut words = line.split_ascii_whitespace();
        let first = words.next().unwrap_or("");
        if line_no == 1 {
            if line != "ply" {
                return Err((1, format!("not a PLY file: the first line is {line:?}, not \"ply\"")));
            }
            continue;
        }
        match first {
            "" | "comment" | "obj_info" => {}
            "format" => {
                let (kind, version) = (words.next().unwrap_or(""), words.next().unwrap_or(""));
                encoding = Some(match kind {
                    "ascii" => Encoding::Ascii,
                    "binary_little_endian" => Encoding::BinaryLittleEndian,
                    "binary_big_endian" => Encoding::BinaryBigEndian,
                    _ => return Err((line_no, format!("unknown format {kind:?}"))),
                });
                if version != "1.0" {
                    return Err((line_no, format!("format version {version:?}: only 1.0 is defined")));
                }
            }
            "element" => {
                let name = words.next().ok_or((line_no, "element needs a name and a count".to_owned()))?;
                let count = words.next().unwrap_or("");
                let count =
                    count.parse::<usize>().map_err(|_| (line_no, format!("element {name}: bad count {count:?}")))?;
                elements.push(Element { name: name.to_owned(), count, props: Vec::new() });
            }
            "property" => {
                let el = elements.last_mut().ok_or((line_no, "property before any element".to_owned()))?;
                let words: Vec<&str> = words.collect();
                let bad_type = |t: &str| (line_no, format!("unknown property type {t:?}"));
                let prop = match words.as_slice() {
                    ["list", count, item, name] => {
                        let count = Scalar::parse(count).ok_or_else(|| bad_type(count))?;
                        let item = Scalar::parse(item).ok_or_else(|| bad_type(item))?;
                        if !count.is_integer() {
                            return Err((line_no, format!("list {name}: its count type must be an integer")));
                        }
                        Property::List { count, item, name: (*name).to_owned() }
                    }
                    [ty, name] => Property::Scalar {
                        ty: Scalar::parse(ty).ok_or_else(|| bad_type(ty))?,
                        name: (*name).to_owned(),
                    },
                    _ => return Err((line_no, format!("malformed property line {line:?}"))),
                };
                el.props.push(prop);
            }
            "end_header" => break,
            other => return Err((line_no, format!("unknown header keyword {other:?}"))),
        }
    }
    let encoding = encoding.ok_or((line_no, "the header has no format line".to_owned()))?;
    Ok((Header { encoding, elements }, &bytes[pos..]))
}

/// The data after the header, read value by value.
enum Values<'a> {
    /// The text not read yet.
    Ascii(&'a str),
    Binary {
        bytes: &'a [u8],
        big_endian: bool,
    },
}

impl Values<'_> {
    fn is_binary(&self) -> bool {
        matches!(self, Values::Binary { .. })
    }

    /// Bytes of data left (ascii: of text, at least one per token).
    fn len(&self) -> usize {
        match self {
            Values::Ascii(text) => text.len(),
            Values::Binary { bytes, .. } => bytes.len(),
        }
    }

    /// At least as many values as are left (bytes binary, tokens ascii, counted
    /// loosely as half the text: a token and its separator).
    fn remaining_upper_bound(&self) -> usize {
        match self {
            Values::Ascii(_) => self.len().div_ceil(2),
            Values::Binary { .. } => self.len(),
        }
    }

    fn scalar(&mut self, ty: Scalar) -> Result<f64, String> {
        match self {
            Values::Ascii(text) => {
                let rest = text.trim_start_matches(|c: char| c.is_ascii_whitespace());
                let end = rest.find(|c: char| c.is_ascii_whitespace()).unwrap_or(rest.len());
                let (tok, after) = rest.split_at(end);
                *text = after;
                if tok.is_empty() {
                    return Err("the data ends early".into());
                }
                let v: f64 = tok.parse().map_err(|_| format!("bad number {tok:?}"))?;
                if ty.is_integer() && v.fract() != 0.0 {
                    return Err(format!("{tok:?} is not an integer"));
                }
                Ok(v)
            }
            Values::Binary { bytes, big_endian } => {
                let n = ty.size();
                if bytes.len() < n {
                    return Err("the data ends early".into());
                }
                let (head, rest) = bytes.split_at(n);
                *bytes = rest;
                let mut b = [0u8; 8];
                b[..n].copy_from_slice(head);
                if *big_endian {
                    b[..n].reverse();
                }
                Ok(match ty {
                    Scalar::I8 => f64::from(b[0] as i8),
                    Scalar::U8 => f64::from(b[0]),
                    Scalar::I16 => f64::from(i16::from_le_bytes([b[0], b[1]])),
                    Scalar::U16 => f64::from(u16::from_le_bytes([b[0], b[1]])),
                    Scalar::I32 => f64::from(i32::from_le_bytes([b[0], b[1], b[2], b[3]])),
                    Scalar::U32 => f64::from(u32::from_le_bytes([b[0], b[1], b[2], b[3]])),
                    Scalar::F32 => f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]])),
                    Scalar::F64 => f64::from_le_bytes(b),
                })
            }
        }
    }

    /// A list's length, which the data left must be able to hold.
    fn count(&mut self, ty: Scalar) -> Result<usize, String> {
        let m = self.scalar(ty)?;
        if m < 0.0 {
            return Err(format!("negative list length {m}"));
        }
        let m = m as usize;
        if m > self.remaining_upper_bound() {
            return Err(format!("a list of {m} values, more than the data left holds"));
        }
        Ok(m)
    }

    /// One property's value (a list's: its length, the items read past); the value of
    /// a scalar.
    fn property(&mut self, prop: &Property) -> Result<f64, String> {
        match prop {
            Property::Scalar { ty, .. } => self.scalar(*ty),
            Property::List { count, item, .. } => {
                let m = self.count(*count)?;
                for _ in 0..m {
                    self.scalar(*item)?;
                }
                Ok(m as f64)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad_and_tri() -> (Vec<Vec3>, Vec<Face>) {
        let p = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(0.1, 0.0, 0.0),
            Vec3::new(0.1, 0.0, 0.1),
            Vec3::new(0.0, 0.0, 0.1),
            Vec3::new(0.05, 0.3, 1.0 / 3.0),
        ];
        (p, vec![Face::Quad([0, 1, 2, 3]), Face::Tri([1, 4, 2])])
    }

    fn parse(bytes: &[u8]) -> Result<(PolyMesh, PlyReport), MeshError> {
        parse_ply(bytes, Path::new("t.ply"), PlyReadOptions::default())
    }

    #[test]
    fn binary_round_trip_is_exact_with_normals_and_units() {
        let (p, f) = quad_and_tri();
        let n: Vec<Vec3> = (0..p.len()).map(|k| Vec3::new(0.0, 1.0, k as f32).normalize()).collect();
        let mut buf = Vec::new();
        let opts = PlyWriteOptions { unit: LengthUnit::Metre, normals: Some(&n) };
        write_ply(&mut buf, &p, PlyFaces::Mesh(&f), opts).expect("works");
        let (mesh, report) = parse(&buf).expect("works");
        assert_eq!(mesh.positions, p);
        assert_eq!(mesh.faces, f);
        assert_eq!(report.vertex_normals.len(), n.len());
        for (a, b) in report.vertex_normals.iter().zip(&n) {
            assert!((a - b).norm() < 1e-6);
        }
        // Written in centimetres and read as centimetres: back in metres.
        let mut cm = Vec::new();
        let tris = [[0u32, 1, 2], [0, 2, 3]];
        write_ply(
            &mut cm,
            &p,
            PlyFaces::Triangles(&tris),
            PlyWriteOptions { unit: LengthUnit::Centimetre, normals: None },
        )
        .expect("works");
        let (back, _) =
            parse_ply(&cm, Path::new("cm.ply"), PlyReadOptions { unit: LengthUnit::Centimetre }).expect("works");
        for (a, b) in back.positions.iter().zip(&p) {
            assert!((a - b).norm() < 1e-7, "{a:?} vs {b:?}");
        }
        assert_eq!(back.faces, vec![Face::Tri([0, 1, 2]), Face::Tri([0, 2, 3])]);
    }

    #[test]
    fn ascii_and_big_endian_files_read_with_extra_properties_and_elements() {
        let ascii = "ply\r\nformat ascii 1.0\r\ncomment made by hand\r\nelement vertex 5\r\n\
            property double x\r\nproperty double y\r\nproperty double z\r\nproperty uchar red\r\n\
            element face 1\r\nproperty uchar flags\r\nproperty list uchar uint vertex_indices\r\n\
            element edge 1\r\nproperty int vertex1\r\nproperty int vertex2\r\nend_header\r\n\
            0 0 0 1\r\n1 0 0 2\r\n1 1 0 3\r\n0 1 0 4\r\n0.5 1.5 0 5\r\n7 5 0 1 4 2 3\r\n0 1\r\n";
        let (mesh, report) = parse(ascii.as_bytes()).expect("works");
        assert_eq!(mesh.positions.len(), 5);
        assert_eq!(report.ngons_split, 1);
        assert_eq!(report.elements_skipped, 1);
        assert_eq!(mesh.faces, vec![Face::Tri([0, 1, 4]), Face::Tri([0, 4, 2]), Face::Tri([0, 2, 3])]);
        let mut be = b"ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
            property float z\nelement face 1\nproperty list uchar ushort vertex_indices\nend_header\n"
            .to_vec();
        for c in [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.25] {
            be.extend_from_slice(&c.to_be_bytes());
        }
        be.push(3);
        for v in [0u16, 1, 2] {
            be.extend_from_slice(&v.to_be_bytes());
        }
        let (mesh, _) = parse(&be).expect("works");
        assert_eq!(mesh.positions[2], Vec3::new(0.0, 1.0, 0.25));
        assert_eq!(mesh.faces, vec![Face::Tri([0, 1, 2])]);
    }

    #[test]
    fn bad_files_name_the_header_line_or_element() {
        let head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n\
            element face 1\nproperty list uchar int vertex_indices\nend_header\n";
        let cases: [(String, &str); 11] = [
            (format!("{head}0 0 0\n1 0 0\n"), "element vertex: declares 3 instances"),
            ("plyx\n".into(), "header line 1"),
            ("ply\nformat binary 1.0\nend_header\n".into(), "header line 2: unknown format"),
            (
                "ply\nformat ascii 1.0\nelement vertex many\nend_header\n".into(),
                "header line 3: element vertex: bad count",
            ),
            ("ply\nformat ascii 1.0\nproperty float x\nend_header\n".into(), "header line 3: property before"),
            ("ply\nformat ascii 1.0\nelement vertex 0\n".into(), "without end_header"),
            (format!("{head}0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n"), "face 0: vertex index 3 out of range"),
            (format!("{head}0 0 0\n1 0 0\n0 nan 0\n3 0 1 2\n"), "vertex 2: non-finite vertex coordinate"),
            (format!("{head}0 0 0\n1 0 0\n0 1 0\n2 0 1\n"), "face 0: face needs at least 3 corners"),
            (format!("{head}0 0 0\n1 0 0\n0 1 0\n3 0 1"), "face 0: a list of 3 values, more than the data left"),
            (format!("{head}0 0 0\n1 0 0\n0 1 0\n3 0 1.5 2\n"), "face 0: \"1.5\" is not an integer"),
        ];
        for (text, expected) in cases {
            let e = parse(text.as_bytes()).expect_err("fails").to_string();
            assert!(e.starts_with("t.ply: ") && e.contains(expected), "{e:?} should contain {expected:?}");
        }
        // A count beyond what the data holds fails before anything is allocated.
        let huge = b"ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\n\
            property float y\nproperty float z\nend_header\n\0\0\0\0";
        let e = parse(huge).expect_err("fails").to_string();
        assert!(e.contains("element vertex: declares 4000000000 instances"), "{e}");
        let cut = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty uchar x\nproperty uchar y\n\
            property uchar z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n\
            \0\0\0\x01\0\0\0\x01\0\x04\0\0\0\0\x01\0\0\0\x02\0\0\0";
        let e = parse(cut).expect_err("fails").to_string();
        assert!(e.contains("face 0: the data ends early"), "{e}");
        let long_list = b"ply\nformat binary_little_endian 1.0\nelement vertex 0\nproperty float x\nproperty float y\n\
            property float z\nelement face 1\nproperty list uint int vertex_indices\nend_header\n\xff\xff\xff\x7f";
        let e = parse(long_list).expect_err("fails").to_string();
        assert!(e.contains("face 0: a list of 2147483647 values"), "{e}");
    }

    /// Every truncation of a file, and every byte of it overwritten, reads as a mesh or
    /// as an error: never a panic, never an allocation the data cannot back.
    #[test]
    fn damaged_files_never_panic() {
        let (p, f) = quad_and_tri();
        let n = vec![Vec3::z(); p.len()];
        let mut good = Vec::new();
        write_ply(&mut good, &p, PlyFaces::Mesh(&f), PlyWriteOptions { normals: Some(&n), ..Default::default() })
            .expect("works");
        for cut in 0..good.len() {
            let _ = parse(&good[..cut]);
        }
        for k in 0..good.len() {
            for b in [0u8, 0x7f, 0xff, b'\n', b'9'] {
                let mut bad = good.clone();
                bad[k] = b;
                let _ = parse(&bad);
            }
        }
    }

    #[test]
    fn the_writer_refuses_what_it_cannot_write_faithfully() {
        let (p, f) = quad_and_tri();
        let short = [Vec3::y(); 2];
        let mut buf = Vec::new();
        let e = write_ply(
            &mut buf,
            &p,
            PlyFaces::Mesh(&f),
            PlyWriteOptions { normals: Some(&short), ..Default::default() },
        )
        .expect_err("fails");
        assert!(e.to_string().contains("2 normals for 5 vertices"), "{e}");
        let e =
            write_ply(&mut buf, &p, PlyFaces::Triangles(&[[0, 1, 9]]), PlyWriteOptions::default()).expect_err("fails");
        assert!(e.to_string().contains("face 0 names vertex 9"), "{e}");
        assert!(buf.is_empty(), "nothing is written on an error");
    }
}
