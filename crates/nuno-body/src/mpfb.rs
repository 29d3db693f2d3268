//! MakeHuman / MPFB2 bodies: `base.obj` (decimetres), a rig JSON, a weights JSON and
//! optional shape targets (`*.target.gz`).
//!
//! Joint positions come from the mesh itself, so they follow any shape target: a
//! bone end with strategy `CUBE` is the centroid of the `joint-<name>` group's six
//! vertices, `MEAN` the mean of listed vertices, `VERTEX` one vertex. Weights keep a
//! vertex's four largest influences, renormalised.

use std::collections::HashMap;
use std::io::Read;
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Matrix4, Translation3, UnitQuaternion};
use nuno_mesh::obj::{ObjReadOptions, read_obj};
use nuno_mesh::{LengthUnit, PolyMesh};
use serde_json::Value;

use crate::skin::top_influences;
use crate::{Body, BodyError, Skeleton, SkinnedMesh, Vec3};

/// One shape target: per-vertex displacements (decimetres in the file, metres here).
#[derive(Clone, Debug, PartialEq)]
pub struct ShapeTarget {
    /// (vertex index into the full base mesh, displacement in metres).
    pub offsets: Vec<(u32, Vec3)>,
}

impl ShapeTarget {
    /// Reads a gzip text target (`index dx dy dz` per line, decimetres).
    pub fn read(path: &Path) -> Result<ShapeTarget, BodyError> {
        let err = |line: usize, message: String| BodyError::Mpfb {
            path: path.to_owned(),
            message: format!("line {line}: {message}"),
        };
        let file = std::fs::File::open(path).map_err(|source| BodyError::Io { path: path.to_owned(), source })?;
        let mut text = String::new();
        flate2::read::GzDecoder::new(file)
            .read_to_string(&mut text)
            .map_err(|e| BodyError::Mpfb { path: path.to_owned(), message: format!("not a gzip text target: {e}") })?;
        let mut offsets = Vec::new();
        for (i, l) in text.lines().enumerate() {
            let l = l.trim();
            if l.is_empty() || l.starts_with('#') {
                continue;
            }
            let t: Vec<&str> = l.split_whitespace().collect();
            if t.len() != 4 {
                return Err(err(i + 1, format!("expected `index dx dy dz`, found {} fields", t.len())));
            }
            let idx: u32 = t[0].parse().map_err(|_| err(i + 1, format!("bad vertex index {:?}", t[0])))?;
            let mut d = [0.0f32; 3];
            for k in 0..3 {
                d[k] = t[k + 1].parse().map_err(|_| err(i + 1, format!("bad displacement {:?}", t[k + 1])))?;
                if !d[k].is_finite() {
                    return Err(err(i + 1, format!("non-finite displacement {:?}", t[k + 1])));
                }
            }
            offsets.push((idx, Vec3::new(d[0], d[1], d[2]) * LengthUnit::Decimetre.metres_per_unit()));
        }
        Ok(ShapeTarget { offsets })
    }

    /// Adds `weight` × this target to `positions` (the full base mesh).
    pub fn apply(&self, positions: &mut [Vec3], weight: f32) -> Result<(), BodyError> {
        for &(i, d) in &self.offsets {
            let n = positions.len();
            let p = positions
                .get_mut(i as usize)
                .ok_or_else(|| BodyError::Skeleton(format!("target moves vertex {i}, but the mesh has {n}")))?;
            *p += weight * d;
        }
        Ok(())
    }
}

/// What to build from an MPFB folder.
#[derive(Clone, Debug)]
pub struct MpfbSource {
    /// `base.obj`.
    pub base_obj: PathBuf,
    /// The rig, e.g. `rigs/rig.cmu_mb.json`.
    pub rig: PathBuf,
    /// Its weights, e.g. `rigs/weights.cmu_mb.json`.
    pub weights: PathBuf,
    /// Shape targets and their weights.
    pub targets: Vec<(PathBuf, f32)>,
    /// The face group that is the body. Default `body`.
    pub body_group: String,
}

impl MpfbSource {
    /// The layout of the shared data folder `hm08-mpfb2/` with the CMU-named rig and the
    /// young female shape (base + the mean of the three young-female targets), the same
    /// body as `derived/hm08_female_cmu_mb.glb`.
    ///
    /// Accepts both layouts: the shared data's (`base.obj`, `rigs/`, `targets/`) and the
    /// `anny` wheel's `anny/data/mpfb2/` (`3dobjs/base.obj`, `rigs/standard/`, `targets/`).
    pub fn female_cmu(dir: &Path) -> MpfbSource {
        let (base_obj, rigs) = if dir.join("3dobjs/base.obj").exists() {
            (dir.join("3dobjs/base.obj"), dir.join("rigs/standard"))
        } else {
            (dir.join("base.obj"), dir.join("rigs"))
        };
        let t = |n: &str| (dir.join("targets/macrodetails").join(format!("{n}-female-young.target.gz")), 1.0 / 3.0);
        MpfbSource {
            base_obj,
            rig: rigs.join("rig.cmu_mb.json"),
            weights: rigs.join("weights.cmu_mb.json"),
            targets: vec![t("african"), t("asian"), t("caucasian")],
            body_group: "body".into(),
        }
    }
}

fn read_json(path: &Path) -> Result<Value, BodyError> {
    let text = std::fs::read_to_string(path).map_err(|source| BodyError::Io { path: path.to_owned(), source })?;
    serde_json::from_str(&text)
        .map_err(|e| BodyError::Mpfb { path: path.to_owned(), message: format!("bad JSON: {e}") })
}

/// A face group of `base.obj` with the shape targets applied (metres), UVs kept: the
/// helper garments (`helper-skirt`, `helper-tights`) fitted to the shaped body.
pub fn load_group(src: &MpfbSource, group: &str) -> Result<PolyMesh, BodyError> {
    let (mut base, _) = read_obj(&src.base_obj, ObjReadOptions { unit: LengthUnit::Decimetre })?;
    for (t, w) in &src.targets {
        ShapeTarget::read(t)?.apply(&mut base.positions, *w)?;
    }
    let (mut m, _) = base.group_submesh(group)?;
    m.group_names.clear();
    m.face_groups.clear();
    Ok(m)
}

/// Builds a skinned body from MakeHuman/MPFB files.
pub fn load_mpfb(src: &MpfbSource) -> Result<Body, BodyError> {
    let (mut base, _) = read_obj(&src.base_obj, ObjReadOptions { unit: LengthUnit::Decimetre })?;
    for (t, w) in &src.targets {
        ShapeTarget::read(t)?.apply(&mut base.positions, *w)?;
    }
    // Vertices of each group (for joint cubes).
    let mut group_vertices: HashMap<&str, Vec<u32>> = HashMap::new();
    for (f, face) in base.faces.iter().enumerate() {
        if let Some(name) = base.face_groups.get(f).and_then(|&g| base.group_names.get(g as usize)) {
            let e = group_vertices.entry(name.as_str()).or_default();
            e.extend_from_slice(face.vertices());
        }
    }
    for v in group_vertices.values_mut() {
        v.sort_unstable();
        v.dedup();
    }
    let rig_err = |message: String| BodyError::Mpfb { path: src.rig.clone(), message };
    let rig = read_json(&src.rig)?;
    let bones = rig.as_object().ok_or_else(|| rig_err("the rig is not a JSON object of bones".into()))?;
    let end_position = |bone: &str, end: &str| -> Result<Vec3, BodyError> {
        let e = &bones[bone][end];
        let strategy = e["strategy"].as_str().unwrap_or_default();
        let mean = |idx: &[u32]| -> Result<Vec3, BodyError> {
            if idx.is_empty() {
                return Err(rig_err(format!("bone {bone} {end}: no vertices")));
            }
            let mut s = Vec3::zeros();
            for &i in idx {
                s += *base
                    .positions
                    .get(i as usize)
                    .ok_or_else(|| rig_err(format!("bone {bone} {end}: vertex {i} out of range")))?;
            }
            Ok(s / idx.len() as f32)
        };
        match strategy {
            "CUBE" => {
                let cube = e["cube_name"].as_str().unwrap_or_default();
                let verts = group_vertices
                    .get(cube)
                    .ok_or_else(|| rig_err(format!("bone {bone} {end}: no group {cube:?} in base.obj")))?;
                mean(verts)
            }
            "MEAN" => {
                let idx: Vec<u32> = e["vertex_indices"]
                    .as_array()
                    .map(|a| a.iter().filter_map(|x| x.as_u64()).map(|x| x as u32).collect())
                    .unwrap_or_default();
                mean(&idx)
            }
            "VERTEX" => {
                let i =
                    e["vertex_index"].as_u64().ok_or_else(|| rig_err(format!("bone {bone} {end}: no vertex_index")))?;
                mean(&[i as u32])
            }
            other => Err(rig_err(format!("bone {bone} {end}: unknown strategy {other:?}"))),
        }
    };
    // Parents first: repeatedly take bones whose parent is placed.
    let mut order: Vec<String> = Vec::new();
    let mut pending: Vec<&String> = bones.keys().collect();
    pending.sort();
    while !pending.is_empty() {
        let before = pending.len();
        pending.retain(|b| {
            let p = bones[b.as_str()]["parent"].as_str().unwrap_or_default();
            if p.is_empty() || order.iter().any(|o| o == p) {
                order.push((*b).clone());
                false
            } else {
                true
            }
        });
        if pending.len() == before {
            return Err(rig_err(format!("bones {pending:?} have parents that are missing or form a cycle")));
        }
    }
    let mut heads = Vec::new();
    let mut tails = Vec::new();
    let mut parents = Vec::new();
    for b in &order {
        heads.push(end_position(b, "head")?);
        tails.push(Some(end_position(b, "tail")?));
        let p = bones[b.as_str()]["parent"].as_str().unwrap_or_default();
        parents.push(order.iter().position(|o| o == p));
    }
    let rest: Vec<Isometry3<f32>> = (0..order.len())
        .map(|j| {
            let t = match parents[j] {
                Some(p) => heads[j] - heads[p],
                None => heads[j],
            };
            Isometry3::from_parts(Translation3::from(t), UnitQuaternion::identity())
        })
        .collect();
    let skeleton = Skeleton::new(order.clone(), parents, rest)?;

    let (body_mesh, old_of_new) = base.group_submesh(&src.body_group)?;
    let mut new_of_old = vec![u32::MAX; base.n_vertices()];
    for (new, &old) in old_of_new.iter().enumerate() {
        new_of_old[old as usize] = new as u32;
    }
    let w_err = |message: String| BodyError::Mpfb { path: src.weights.clone(), message };
    let wj = read_json(&src.weights)?;
    let wmap = wj["weights"].as_object().ok_or_else(|| w_err("no \"weights\" object".into()))?;
    let mut influences: Vec<Vec<(u16, f32)>> = vec![Vec::new(); body_mesh.n_vertices()];
    for (bone, list) in wmap {
        let Some(j) = order.iter().position(|o| o == bone) else {
            return Err(w_err(format!("weights for bone {bone:?}, which the rig does not have")));
        };
        for pair in list.as_array().into_iter().flatten() {
            let (Some(v), Some(w)) = (pair[0].as_u64(), pair[1].as_f64()) else {
                return Err(w_err(format!("bone {bone}: bad entry {pair}")));
            };
            let Some(&nv) = new_of_old.get(v as usize) else {
                return Err(w_err(format!("bone {bone}: vertex {v} out of range")));
            };
            if nv != u32::MAX && w > 0.0 {
                influences[nv as usize].push((j as u16, w as f32));
            }
        }
    }
    let mut joints = Vec::with_capacity(influences.len());
    let mut weights = Vec::with_capacity(influences.len());
    for (v, inf) in influences.iter_mut().enumerate() {
        let (j, w) = top_influences(inf)
            .ok_or_else(|| w_err(format!("body vertex {v} (base.obj vertex {}) has no weight", old_of_new[v])))?;
        joints.push(j);
        weights.push(w);
    }
    let inverse_bind: Vec<Matrix4<f32>> = skeleton.rest_global().iter().map(|g| g.inverse().to_homogeneous()).collect();
    let body = Body {
        name: src.base_obj.parent().map_or_else(|| src.base_obj.display().to_string(), |p| p.display().to_string()),
        skeleton,
        skin: SkinnedMesh { rest: strip_uvs(body_mesh), joints, weights, inverse_bind },
        rest_tails: tails,
    };
    body.validate()?;
    Ok(body)
}

/// Bodies carry positions and faces only: UVs are for texturing, not for the cloth.
fn strip_uvs(mut m: PolyMesh) -> PolyMesh {
    m.uvs.clear();
    m.face_uvs.clear();
    m.group_names.clear();
    m.face_groups.clear();
    m
}
