//! Wavefront OBJ reading and writing that keeps quads, groups and UVs.
//!
//! Only what garments and bodies need is read: `v`, `vt`, `f`, `g`/`o`. Normals (`vn`)
//! are skipped (nuno recomputes them every frame); materials, smoothing groups and
//! lines are ignored. Polygons with more than four corners are split into a triangle
//! fan, and the count is reported in [`ObjReport`]. Every error names the file and the
//! 1-based line.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::{Face, LengthUnit, MeshError, PolyMesh, Vec2, Vec3};

/// How to read an OBJ file.
#[derive(Clone, Copy, Debug, Default)]
pub struct ObjReadOptions {
    /// The unit the file's coordinates are in; positions are converted to metres.
    pub unit: LengthUnit,
}

/// What the reader met besides the mesh.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ObjReport {
    /// Polygons of five or more corners that were split into triangle fans.
    pub ngons_split: usize,
    /// Lines of kinds the reader skips (`l`, `usemtl`, `s`, `mtllib`, …).
    pub lines_skipped: usize,
    /// Per position, the unit normal (zero where the file's is zero) its face corners name (`f v//n`, `f v/t/n`), where
    /// the file gives normals and every corner of a vertex names the same one, as
    /// nuno's own detail surfaces do (their shading normals). Empty otherwise: a file
    /// without normals, or with several per vertex (a hard edge), or with a corner
    /// that names none. A position no face uses gets a zero vector.
    pub vertex_normals: Vec<Vec3>,
}

/// Reads an OBJ file into a mesh (metres).
pub fn read_obj(path: &Path, opts: ObjReadOptions) -> Result<(PolyMesh, ObjReport), MeshError> {
    let text = std::fs::read_to_string(path).map_err(|source| MeshError::Io { path: path.to_owned(), source })?;
    parse_obj(&text, path, opts)
}

/// Parses OBJ text; `source` names it in errors.
pub fn parse_obj(text: &str, source: &Path, opts: ObjReadOptions) -> Result<(PolyMesh, ObjReport), MeshError> {
    let err = |line: usize, message: String| MeshError::Obj { path: PathBuf::from(source), line, message };
    let scale = opts.unit.metres_per_unit();
    let mut mesh = PolyMesh::default();
    let mut report = ObjReport::default();
    let mut current_group: Option<u32> = None;
    let mut any_uv_face = false;
    let mut corners: Vec<Corner> = Vec::with_capacity(8);
    let mut normals: Vec<Vec3> = Vec::new();
    // Per position, the normal its corners name: None before any, Some(Some(n)) while
    // they agree, Some(None) once two disagree or one names none.
    let mut normal_of: Vec<Option<Option<u32>>> = Vec::new();
    for (ln0, raw) in text.lines().enumerate() {
        let ln = ln0 + 1;
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let mut it = line.split_ascii_whitespace();
        let Some(tag) = it.next() else { continue };
        match tag {
            "v" => {
                let c: [f32; 3] = numbers(&mut it, ["vertex", "coordinates", "coordinate"]).map_err(|m| err(ln, m))?;
                crate::check_file_vertex(c, scale).map_err(|m| err(ln, m))?;
                mesh.positions.push(Vec3::new(c[0], c[1], c[2]) * scale);
            }
            "vt" => {
                let c: [f32; 2] =
                    numbers(&mut it, ["texture coordinate", "values", "texture coordinate"]).map_err(|m| err(ln, m))?;
                mesh.uvs.push(Vec2::new(c[0], c[1]));
            }
            "vn" => {
                let c: [f32; 3] =
                    numbers(&mut it, ["normal", "coordinates", "normal coordinate"]).map_err(|m| err(ln, m))?;
                if !c.iter().all(|x| x.is_finite()) {
                    return Err(err(ln, format!("non-finite normal {c:?}")));
                }
                // Exporters write zero normals for degenerate faces: kept as zero (no
                // direction), not an error.
                normals.push(Vec3::new(c[0], c[1], c[2]).try_normalize(0.0).unwrap_or_else(Vec3::zeros));
            }
            "f" => {
                corners.clear();
                for tok in it {
                    let corner = parse_corner(tok, mesh.positions.len(), mesh.uvs.len(), normals.len());
                    corners.push(corner.map_err(|m| err(ln, m))?);
                }
                normal_of.resize(mesh.positions.len(), None);
                for c in &corners {
                    let slot = &mut normal_of[c.0 as usize];
                    *slot = match *slot {
                        None => Some(c.2),
                        Some(n) if n == c.2 => Some(n),
                        Some(_) => Some(None),
                    };
                }
                if corners.len() < 3 {
                    return Err(err(ln, format!("face needs at least 3 corners, found {}", corners.len())));
                }
                let has_uv = corners[0].1.is_some();
                if corners.iter().any(|c| c.1.is_some() != has_uv) {
                    return Err(err(ln, "face mixes corners with and without texture coordinates".into()));
                }
                if has_uv != any_uv_face && !mesh.faces.is_empty() {
                    return Err(err(ln, "some faces have texture coordinates and others do not".into()));
                }
                any_uv_face = has_uv;
                let v: Vec<u32> = corners.iter().map(|c| c.0).collect();
                let t: Vec<u32> = corners.iter().filter_map(|c| c.1).collect();
                let group = *current_group.get_or_insert_with(|| {
                    mesh.group_names.push("default".into());
                    0
                });
                let mut push = |vi: &[u32], ti: &[u32]| {
                    // Validity of the slice length is guaranteed by the callers below.
                    if let Some(f) = Face::from_slice(vi) {
                        mesh.faces.push(f);
                        if let Some(ft) = Face::from_slice(ti) {
                            mesh.face_uvs.push(ft);
                        }
                        mesh.face_groups.push(group);
                    }
                };
                if v.len() <= 4 {
                    push(&v, &t);
                } else {
                    report.ngons_split += 1;
                    for k in 1..v.len() - 1 {
                        let tri_t: Vec<u32> = if has_uv { vec![t[0], t[k], t[k + 1]] } else { vec![] };
                        push(&[v[0], v[k], v[k + 1]], &tri_t);
                    }
                }
            }
            "g" | "o" => {
                let name = it.collect::<Vec<_>>().join(" ");
                let name = if name.is_empty() { "default".to_owned() } else { name };
                let idx = match mesh.group_names.iter().position(|n| *n == name) {
                    Some(i) => i,
                    None => {
                        mesh.group_names.push(name);
                        mesh.group_names.len() - 1
                    }
                };
                current_group = Some(idx as u32);
            }
            "vp" | "l" | "p" | "usemtl" | "mtllib" | "s" | "cstype" | "deg" | "curv" | "surf" => {
                report.lines_skipped += 1;
            }
            other => return Err(err(ln, format!("unknown statement {other:?}"))),
        }
    }
    if !any_uv_face {
        mesh.face_uvs.clear();
    }
    normal_of.resize(mesh.positions.len(), None);
    // One normal per vertex of a face, or none at all; a vertex of no face gets zero.
    if !normals.is_empty() && normal_of.iter().all(|n| !matches!(n, Some(None))) {
        report.vertex_normals =
            normal_of.iter().map(|n| n.flatten().map_or(Vec3::zeros(), |i| normals[i as usize])).collect();
    }
    if mesh.group_names.len() == 1 && mesh.group_names[0] == "default" {
        mesh.group_names.clear();
        mesh.face_groups.clear();
    }
    Ok((mesh, report))
}

fn parse_f32(tok: &str) -> Option<f32> {
    tok.parse::<f32>().ok()
}

/// The `N` numbers of a `v`, `vt` or `vn` line; `[what, plural, singular]` name them in
/// errors ("vertex needs 3 coordinates, found 2", "bad coordinate \"x\"").
fn numbers<'a, const N: usize>(
    it: &mut impl Iterator<Item = &'a str>,
    [what, plural, singular]: [&str; 3],
) -> Result<[f32; N], String> {
    let mut c = [0.0f32; N];
    for (k, slot) in c.iter_mut().enumerate() {
        let tok = it.next().ok_or_else(|| format!("{what} needs {N} {plural}, found {k}"))?;
        *slot = parse_f32(tok).ok_or_else(|| format!("bad {singular} {tok:?}"))?;
    }
    Ok(c)
}

/// A face corner: position, texture coordinate and normal indices.
type Corner = (u32, Option<u32>, Option<u32>);

/// Parses `v`, `v/t`, `v//n` or `v/t/n` with 1-based or negative (relative) indices.
fn parse_corner(tok: &str, n_v: usize, n_t: usize, n_n: usize) -> Result<Corner, String> {
    let mut parts = tok.split('/');
    let v = resolve(parts.next().unwrap_or(""), n_v, "vertex")?;
    let t = match parts.next() {
        Some("") | None => None,
        Some(s) => Some(resolve(s, n_t, "texture coordinate")?),
    };
    let n = match parts.next() {
        Some("") | None => None,
        Some(s) => Some(resolve(s, n_n, "normal")?),
    };
    Ok((v, t, n))
}

fn resolve(s: &str, n: usize, what: &str) -> Result<u32, String> {
    let i: i64 = s.parse().map_err(|_| format!("bad {what} index {s:?}"))?;
    let idx = if i > 0 { i - 1 } else { n as i64 + i };
    if i == 0 || idx < 0 || idx >= n as i64 {
        return Err(format!("{what} index {i} out of range (defined so far: {n})"));
    }
    Ok(idx as u32)
}

/// How to write an OBJ file.
#[derive(Clone, Copy, Debug, Default)]
pub struct ObjWriteOptions<'a> {
    /// The unit to write coordinates in.
    pub unit: LengthUnit,
    /// Per-vertex normals to write as `vn` (one per vertex), if any.
    pub normals: Option<&'a [Vec3]>,
    /// Positions to write instead of the mesh's (one per vertex; metres), if any: a
    /// frame of a moving mesh, written with the mesh's faces, UVs and groups and no copy.
    pub positions: Option<&'a [Vec3]>,
}

/// Writes a mesh as OBJ (quads stay quads; UVs and groups are kept).
///
/// Numbers are written as the shortest text that reads back to the same `f32` (as
/// `{}` would, faster: the detail surfaces of a try-on are written every frame), so a
/// mesh read back is the mesh written, in the unit written.
///
/// An `InvalidInput` error, and nothing written, where
/// [`ObjWriteOptions::positions`] are not one per vertex.
pub fn write_obj(out: &mut impl Write, mesh: &PolyMesh, opts: ObjWriteOptions<'_>) -> std::io::Result<()> {
    let s = 1.0 / opts.unit.metres_per_unit();
    let positions = opts.positions.unwrap_or(&mesh.positions);
    if positions.len() != mesh.positions.len() {
        let message = format!("{} positions for a mesh of {} vertices", positions.len(), mesh.positions.len());
        return Err(std::io::Error::new(std::io::ErrorKind::InvalidInput, message));
    }
    // About 30 bytes a vertex line, 30 a face line: the text is built, then written once.
    let mut w =
        ObjText { text: Vec::with_capacity(40 * (mesh.positions.len() + mesh.faces.len())), ..Default::default() };
    w.text.extend_from_slice(b"# written by nuno-mesh\n");
    for p in positions {
        w.line(b"v", &[p.x * s, p.y * s, p.z * s]);
    }
    for t in &mesh.uvs {
        w.line(b"vt", &[t.x, t.y]);
    }
    let normals = opts.normals.filter(|n| n.len() == mesh.positions.len());
    if let Some(ns) = normals {
        for n in ns {
            w.line(b"vn", &[n.x, n.y, n.z]);
        }
    }
    let with_uv = mesh.face_uvs.len() == mesh.faces.len() && !mesh.face_uvs.is_empty();
    let mut group = u32::MAX;
    for (fi, f) in mesh.faces.iter().enumerate() {
        if let Some(&g) = mesh.face_groups.get(fi)
            && g != group
        {
            group = g;
            w.text.extend_from_slice(b"g ");
            w.text.extend_from_slice(mesh.group_names.get(g as usize).map_or("default", String::as_str).as_bytes());
            w.text.push(b'\n');
        }
        w.text.push(b'f');
        for (k, &v) in f.vertices().iter().enumerate() {
            let v = v + 1;
            w.text.push(b' ');
            w.index(v);
            if with_uv || normals.is_some() {
                w.text.push(b'/');
                if with_uv {
                    w.index(mesh.face_uvs[fi].vertices()[k] + 1);
                }
                if normals.is_some() {
                    w.text.push(b'/');
                    w.index(v);
                }
            }
        }
        w.text.push(b'\n');
    }
    out.write_all(&w.text)?;
    out.flush()
}

/// OBJ text being built, with the number formatters' scratch.
#[derive(Default)]
struct ObjText {
    text: Vec<u8>,
    float: ryu::Buffer,
    int: itoa::Buffer,
}

impl ObjText {
    /// `tag x y z` and a newline.
    fn line(&mut self, tag: &[u8], xs: &[f32]) {
        self.text.extend_from_slice(tag);
        for &x in xs {
            self.text.push(b' ');
            // ryu writes non-finite values as "NaN" / "inf"; an integral value as
            // "1.0" where `{}` writes "1": both read back.
            self.text.extend_from_slice(self.float.format(x).as_bytes());
        }
        self.text.push(b'\n');
    }

    fn index(&mut self, i: u32) {
        self.text.extend_from_slice(self.int.format(i).as_bytes());
    }
}

/// Writes a mesh as OBJ to a file, creating parent folders.
pub fn write_obj_file(path: &Path, mesh: &PolyMesh, opts: ObjWriteOptions<'_>) -> Result<(), MeshError> {
    let io = |source| MeshError::Io { path: path.to_owned(), source };
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(io)?;
    }
    let mut f = std::fs::File::create(path).map_err(io)?;
    write_obj(&mut f, mesh, opts).map_err(io)
}
