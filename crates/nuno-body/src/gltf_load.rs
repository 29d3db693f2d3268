//! glTF 2.0 skinned meshes (`gltf` crate): mesh, skin, inverse bind matrices,
//! `JOINTS_0`/`WEIGHTS_0`.

use std::path::Path;

use nalgebra::{Isometry3, Matrix4, Quaternion, Translation3, UnitQuaternion};
use nuno_mesh::{Face, PolyMesh};

use crate::skin::top_influences;
use crate::{Body, BodyError, Skeleton, SkinnedMesh, Vec3};

/// Loads the first skinned mesh of a glTF/GLB file as a [`Body`] (metres, Y-up, as
/// glTF defines). All primitives of the mesh are merged.
pub fn load_gltf(path: &Path) -> Result<Body, BodyError> {
    let err = |message: String| BodyError::Gltf { path: path.to_owned(), message };
    let (doc, buffers, _images) = gltf::import(path).map_err(|e| err(e.to_string()))?;
    let skin = doc.skins().next().ok_or_else(|| err("no skin in the file".into()))?;
    let mesh_node = doc
        .nodes()
        .find(|n| n.mesh().is_some() && n.skin().is_some_and(|s| s.index() == skin.index()))
        .ok_or_else(|| err(format!("no mesh node uses skin {}", skin.index())))?;
    let mesh = mesh_node.mesh().ok_or_else(|| err("mesh node lost its mesh".into()))?;

    // Node parents, world transforms of non-joint ancestors.
    let mut parent = vec![None; doc.nodes().len()];
    for n in doc.nodes() {
        for c in n.children() {
            parent[c.index()] = Some(n.index());
        }
    }
    let local_of = |n: &gltf::Node<'_>| -> Result<Isometry3<f32>, BodyError> {
        let (t, r, s) = n.transform().decomposed();
        if s.iter().any(|&x| (x - 1.0).abs() > 1e-4) {
            return Err(err(format!(
                "node {} ({:?}) has scale {s:?}; only unit scale is supported",
                n.index(),
                n.name()
            )));
        }
        Ok(Isometry3::from_parts(
            Translation3::new(t[0], t[1], t[2]),
            UnitQuaternion::from_quaternion(Quaternion::new(r[3], r[0], r[1], r[2])),
        ))
    };
    let nodes: Vec<gltf::Node<'_>> = doc.nodes().collect();
    let joint_nodes: Vec<usize> = skin.joints().map(|n| n.index()).collect();
    if joint_nodes.is_empty() {
        return Err(err("the skin has no joints".into()));
    }
    // Order joints parents-first (depth in the node tree), remembering the skin order.
    let depth = |mut n: usize| {
        let mut d = 0;
        while let Some(p) = parent[n] {
            d += 1;
            n = p;
        }
        d
    };
    let mut order: Vec<usize> = (0..joint_nodes.len()).collect();
    order.sort_by_key(|&k| (depth(joint_nodes[k]), k));
    let mut new_of_skin = vec![0usize; joint_nodes.len()];
    for (new, &k) in order.iter().enumerate() {
        new_of_skin[k] = new;
    }
    let mut names = Vec::new();
    let mut parents = Vec::new();
    let mut rest = Vec::new();
    for &k in &order {
        let node = &nodes[joint_nodes[k]];
        names.push(node.name().map_or_else(|| format!("joint{k}"), str::to_owned));
        // Nearest ancestor that is a joint; fold the transforms of non-joint ancestors in.
        let mut local = local_of(node)?;
        let mut p = parent[node.index()];
        let mut joint_parent = None;
        while let Some(pi) = p {
            if let Some(pk) = joint_nodes.iter().position(|&j| j == pi) {
                joint_parent = Some(new_of_skin[pk]);
                break;
            }
            local = local_of(&nodes[pi])? * local;
            p = parent[pi];
        }
        parents.push(joint_parent);
        rest.push(local);
    }
    let skeleton = Skeleton::new(names, parents, rest)?;

    let ibm_skin: Vec<Matrix4<f32>> =
        match skin.reader(|b| buffers.get(b.index()).map(|d| &d.0[..])).read_inverse_bind_matrices() {
            Some(it) => it.map(|m| Matrix4::from_fn(|r, c| m[c][r])).collect(),
            None => vec![Matrix4::identity(); joint_nodes.len()],
        };
    if ibm_skin.len() != joint_nodes.len() {
        return Err(err(format!("{} inverse bind matrices for {} joints", ibm_skin.len(), joint_nodes.len())));
    }
    let mut inverse_bind = vec![Matrix4::identity(); joint_nodes.len()];
    for (k, m) in ibm_skin.into_iter().enumerate() {
        inverse_bind[new_of_skin[k]] = m;
    }

    let mut positions: Vec<Vec3> = Vec::new();
    let mut faces = Vec::new();
    let mut joints = Vec::new();
    let mut weights = Vec::new();
    for (pi, prim) in mesh.primitives().enumerate() {
        if prim.mode() != gltf::mesh::Mode::Triangles {
            return Err(err(format!(
                "mesh {} primitive {pi}: mode {:?}; only triangles are supported",
                mesh.index(),
                prim.mode()
            )));
        }
        let reader = prim.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
        let base = positions.len() as u32;
        let pos: Vec<Vec3> = reader
            .read_positions()
            .ok_or_else(|| err(format!("mesh {} primitive {pi} has no POSITION", mesh.index())))?
            .map(|p| Vec3::new(p[0], p[1], p[2]))
            .collect();
        let n = pos.len();
        positions.extend(pos);
        let js: Vec<[u16; 4]> = reader
            .read_joints(0)
            .ok_or_else(|| err(format!("mesh {} primitive {pi} has no JOINTS_0", mesh.index())))?
            .into_u16()
            .collect();
        let ws: Vec<[f32; 4]> = reader
            .read_weights(0)
            .ok_or_else(|| err(format!("mesh {} primitive {pi} has no WEIGHTS_0", mesh.index())))?
            .into_f32()
            .collect();
        if js.len() != n || ws.len() != n {
            return Err(err(format!(
                "mesh {} primitive {pi}: {n} positions, {} joints, {} weights",
                mesh.index(),
                js.len(),
                ws.len()
            )));
        }
        for (v, (j, w)) in js.iter().zip(&ws).enumerate() {
            let mut inf: Vec<(u16, f32)> = Vec::with_capacity(4);
            for k in 0..4 {
                let skin_joint = j[k] as usize;
                if w[k] > 0.0 {
                    let Some(&new) = new_of_skin.get(skin_joint) else {
                        return Err(err(format!(
                            "vertex {} uses joint {skin_joint} of {}",
                            base as usize + v,
                            joint_nodes.len()
                        )));
                    };
                    inf.push((new as u16, w[k]));
                }
            }
            let (jj, ww) = top_influences(&mut inf)
                .ok_or_else(|| err(format!("vertex {} has no positive weight", base as usize + v)))?;
            joints.push(jj);
            weights.push(ww);
        }
        let idx: Vec<u32> = match reader.read_indices() {
            Some(i) => i.into_u32().collect(),
            None => (0..n as u32).collect(),
        };
        if !idx.len().is_multiple_of(3) {
            return Err(err(format!(
                "mesh {} primitive {pi}: {} indices is not a multiple of 3",
                mesh.index(),
                idx.len()
            )));
        }
        for t in idx.chunks_exact(3) {
            if let Some(&bad) = t.iter().find(|&&i| i as usize >= n) {
                return Err(err(format!(
                    "mesh {} primitive {pi}: index {bad} out of range ({n} vertices)",
                    mesh.index()
                )));
            }
            faces.push(Face::Tri([base + t[0], base + t[1], base + t[2]]));
        }
    }
    let rest_tails = vec![None; skeleton.len()];
    let body = Body {
        name: path.display().to_string(),
        skeleton,
        skin: SkinnedMesh { rest: PolyMesh::new(positions, faces), joints, weights, inverse_bind },
        rest_tails,
    };
    body.validate()?;
    Ok(body)
}
