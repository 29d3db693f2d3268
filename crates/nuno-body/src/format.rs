//! The compact body file (`.nbody`): a gzip stream of little-endian binary.
//!
//! nuno's default body is committed in this format (built by `cargo xtask assets`
//! from the CC0 MakeHuman data), so the demo runs on a fresh clone. Layout, version 1:
//!
//! ```text
//! "NUNOBODY" u32:version  str:name
//! u32:n_joints  per joint: str:name i32:parent(-1 = none) 3×f32:rest translation
//!               4×f32:rest rotation (x,y,z,w) u8:has_tail [3×f32:tail]
//! u32:n_vertices  per vertex: 3×f32 position  4×u16 joints  4×u16 weights (/65535)
//! u32:n_faces     per face: u8 corners (3|4), corners × u32
//! str = u32 length + UTF-8 bytes
//! ```
//!
//! Inverse bind matrices are not stored: the bind pose is the rest pose.
//! Every read error names the byte offset in the decompressed stream.

use std::io::{Read, Write};
use std::path::Path;

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use nuno_mesh::{Face, PolyMesh};

use crate::{Body, BodyError, MAX_INFLUENCES, Skeleton, SkinnedMesh, Vec3};

const MAGIC: &[u8; 8] = b"NUNOBODY";
const VERSION: u32 = 1;

/// Writes a body as `.nbody` bytes (gzip).
pub fn to_bytes(body: &Body) -> Vec<u8> {
    let mut raw = Vec::new();
    raw.extend_from_slice(MAGIC);
    put_u32(&mut raw, VERSION);
    put_str(&mut raw, &body.name);
    let sk = &body.skeleton;
    put_u32(&mut raw, sk.len() as u32);
    for j in 0..sk.len() {
        put_str(&mut raw, &sk.names()[j]);
        raw.extend_from_slice(&sk.parents()[j].map_or(-1i32, |p| p as i32).to_le_bytes());
        let t = &sk.rest_local()[j];
        for c in t.translation.vector.iter().chain(t.rotation.coords.iter()) {
            put_f32(&mut raw, *c);
        }
        match body.rest_tails.get(j).copied().flatten() {
            Some(tail) => {
                raw.push(1);
                tail.iter().for_each(|c| put_f32(&mut raw, *c));
            }
            None => raw.push(0),
        }
    }
    let mesh = &body.skin.rest;
    put_u32(&mut raw, mesh.n_vertices() as u32);
    for v in 0..mesh.n_vertices() {
        mesh.positions[v].iter().for_each(|c| put_f32(&mut raw, *c));
        body.skin.joints[v].iter().for_each(|j| raw.extend_from_slice(&j.to_le_bytes()));
        // Quantise so the four sum to 65535 exactly.
        let w = body.skin.weights[v];
        let mut q = w.map(|x| (x * 65535.0).round() as i64);
        let err: i64 = 65535 - q.iter().sum::<i64>();
        let big = (0..MAX_INFLUENCES).max_by(|&a, &b| w[a].total_cmp(&w[b])).unwrap_or(0);
        q[big] += err;
        q.iter().for_each(|x| raw.extend_from_slice(&((*x).clamp(0, 65535) as u16).to_le_bytes()));
    }
    put_u32(&mut raw, mesh.n_faces() as u32);
    for f in &mesh.faces {
        raw.push(f.n_corners() as u8);
        f.vertices().iter().for_each(|v| put_u32(&mut raw, *v));
    }
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
    // Writing into a Vec cannot fail.
    let _ = gz.write_all(&raw);
    gz.finish().unwrap_or_default()
}

/// Writes a body to a `.nbody` file.
pub fn write(path: &Path, body: &Body) -> Result<(), BodyError> {
    std::fs::write(path, to_bytes(body)).map_err(|source| BodyError::Io { path: path.to_owned(), source })
}

/// Reads a `.nbody` file.
pub fn read(path: &Path) -> Result<Body, BodyError> {
    let bytes = std::fs::read(path).map_err(|source| BodyError::Io { path: path.to_owned(), source })?;
    from_bytes(&bytes, path)
}

/// Parses `.nbody` bytes; `path` names them in errors.
pub fn from_bytes(bytes: &[u8], path: &Path) -> Result<Body, BodyError> {
    let mut raw = Vec::new();
    flate2::read::GzDecoder::new(bytes)
        .read_to_end(&mut raw)
        .map_err(|e| BodyError::Format { path: path.to_owned(), message: format!("not a gzip stream: {e}") })?;
    let mut r = Reader { b: &raw, pos: 0, path };
    if r.take(8)? != MAGIC {
        return Err(r.err("not a nuno body file (bad magic)"));
    }
    let version = r.u32()?;
    if version != VERSION {
        return Err(r.err(&format!("version {version}; this build reads version {VERSION}")));
    }
    let name = r.str()?;
    let nj = r.count(1 << 12, "joints")?;
    let (mut names, mut parents, mut rest, mut tails) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for _ in 0..nj {
        names.push(r.str()?);
        let p = i32::from_le_bytes(r.array()?);
        parents.push(if p < 0 { None } else { Some(p as usize) });
        let t = Vec3::new(r.f32()?, r.f32()?, r.f32()?);
        let (qx, qy, qz, qw) = (r.f32()?, r.f32()?, r.f32()?, r.f32()?);
        let q = Quaternion::new(qw, qx, qy, qz);
        rest.push(Isometry3::from_parts(Translation3::from(t), UnitQuaternion::from_quaternion(q)));
        tails.push(if r.u8()? == 1 { Some(Vec3::new(r.f32()?, r.f32()?, r.f32()?)) } else { None });
    }
    let skeleton = Skeleton::new(names, parents, rest)?;
    let nv = r.count(1 << 24, "vertices")?;
    let (mut positions, mut joints, mut weights) =
        (Vec::with_capacity(nv), Vec::with_capacity(nv), Vec::with_capacity(nv));
    for _ in 0..nv {
        positions.push(Vec3::new(r.f32()?, r.f32()?, r.f32()?));
        let mut j = [0u16; MAX_INFLUENCES];
        for x in &mut j {
            *x = u16::from_le_bytes(r.array()?);
        }
        let mut w = [0f32; MAX_INFLUENCES];
        for x in &mut w {
            *x = f32::from(u16::from_le_bytes(r.array()?)) / 65535.0;
        }
        joints.push(j);
        weights.push(w);
    }
    let nf = r.count(1 << 25, "faces")?;
    let mut faces = Vec::with_capacity(nf);
    for f in 0..nf {
        let n = r.u8()?;
        let v: Vec<u32> = (0..n).map(|_| r.u32()).collect::<Result<_, _>>()?;
        faces.push(Face::from_slice(&v).ok_or_else(|| r.err(&format!("face {f} has {n} corners")))?);
    }
    if r.pos != raw.len() {
        return Err(r.err("trailing bytes after the last face"));
    }
    let inverse_bind = skeleton.rest_global().iter().map(|g| g.inverse().to_homogeneous()).collect();
    let body = Body {
        name,
        skeleton,
        skin: SkinnedMesh { rest: PolyMesh::new(positions, faces), joints, weights, inverse_bind },
        rest_tails: tails,
    };
    body.validate().map_err(|e| BodyError::Format { path: path.to_owned(), message: e.to_string() })?;
    Ok(body)
}

fn put_u32(v: &mut Vec<u8>, x: u32) {
    v.extend_from_slice(&x.to_le_bytes());
}
fn put_f32(v: &mut Vec<u8>, x: f32) {
    v.extend_from_slice(&x.to_le_bytes());
}
fn put_str(v: &mut Vec<u8>, s: &str) {
    put_u32(v, s.len() as u32);
    v.extend_from_slice(s.as_bytes());
}

struct Reader<'a> {
    b: &'a [u8],
    pos: usize,
    path: &'a Path,
}

impl Reader<'_> {
    fn err(&self, message: &str) -> BodyError {
        BodyError::Format { path: self.path.to_owned(), message: format!("at byte {}: {message}", self.pos) }
    }
    fn take(&mut self, n: usize) -> Result<&[u8], BodyError> {
        let end = self.pos.checked_add(n).filter(|&e| e <= self.b.len()).ok_or_else(|| self.err("file ends early"))?;
        let s = &self.b[self.pos..end];
        self.pos = end;
        Ok(s)
    }
    fn array<const N: usize>(&mut self) -> Result<[u8; N], BodyError> {
        let s = self.take(N)?;
        let mut a = [0u8; N];
        a.copy_from_slice(s);
        Ok(a)
    }
    fn u8(&mut self) -> Result<u8, BodyError> {
        Ok(self.array::<1>()?[0])
    }
    fn u32(&mut self) -> Result<u32, BodyError> {
        Ok(u32::from_le_bytes(self.array()?))
    }
    fn f32(&mut self) -> Result<f32, BodyError> {
        let v = f32::from_le_bytes(self.array()?);
        if v.is_finite() { Ok(v) } else { Err(self.err("non-finite number")) }
    }
    fn count(&mut self, max: usize, what: &str) -> Result<usize, BodyError> {
        let n = self.u32()? as usize;
        if n > max { Err(self.err(&format!("{n} {what} is beyond the limit {max}"))) } else { Ok(n) }
    }
    fn str(&mut self) -> Result<String, BodyError> {
        let n = self.count(1 << 16, "bytes of text")?;
        String::from_utf8(self.take(n)?.to_vec()).map_err(|_| self.err("text is not UTF-8"))
    }
}
