//! `nuno render`: OBJ or PLY meshes to a PNG with a small CPU rasteriser (orthographic,
//! z-buffered, Lambert-shaded), to look at results without a 3D viewer. Meshes whose
//! file gives one normal per vertex (nuno's detail surfaces carry their shading
//! normals, M13) are shaded smoothly with them, as a renderer would light the garment;
//! the others, or all with `--flat`, one shade per face.

use std::path::PathBuf;

use anyhow::{Context, bail};
use nuno::mesh::Vec3;
use nuno::mesh::obj::{ObjReadOptions, read_obj};
use nuno::mesh::ply::{PlyReadOptions, read_ply};
use nuno::mesh::{MeshError, MeshFormat};

#[derive(clap::Args)]
pub(crate) struct RenderArgs {
    /// OBJ or PLY files (metres), drawn in turn with different colours.
    #[arg(required = true)]
    meshes: Vec<PathBuf>,
    /// Output PNG.
    #[arg(long, default_value = "out/render.png")]
    out: PathBuf,
    /// View: front, back, left, right, top, or an azimuth in degrees.
    #[arg(long, default_value = "front")]
    view: String,
    /// Image height in pixels (16 to 4096).
    #[arg(long, default_value_t = 720)]
    height: u32,
    /// One shade per face, even where the file gives vertex normals: shows the
    /// geometry's facets and creases rather than the shading normals.
    #[arg(long)]
    flat: bool,
}

/// Tallest image `render` draws (pixels).
const MAX_HEIGHT_PX: u32 = 4096;

const COLOURS: [[f32; 3]; 5] =
    [[0.85, 0.72, 0.62], [0.25, 0.45, 0.85], [0.85, 0.3, 0.3], [0.3, 0.7, 0.35], [0.8, 0.7, 0.2]];

pub(crate) fn run(args: &RenderArgs) -> anyhow::Result<()> {
    let azimuth: f32 = match args.view.as_str() {
        "front" => 0.0,
        "back" => 180.0,
        "left" => 90.0,
        "right" => -90.0,
        "top" => f32::NAN,
        d => match d.parse::<f32>() {
            Ok(a) if a.is_finite() => a,
            Ok(_) => bail!("--view {d:?}: an azimuth must be a finite number of degrees"),
            Err(e) => return Err(e).with_context(|| format!("--view {d:?}")),
        },
    };
    // The image and its depth buffer hold w × h ≤ 4h² pixels, 7 bytes each: 4096 keeps
    // them under 0.5 GB (a height of 10⁵ aborted on a 30 GB image).
    if !(16..=MAX_HEIGHT_PX).contains(&args.height) {
        bail!("--height {} must be 16 to {MAX_HEIGHT_PX} pixels", args.height);
    }
    let (c, s) = (azimuth.to_radians().cos(), azimuth.to_radians().sin());
    // Camera looks along −Z (front) rotated about Y; "top" looks down −Y.
    let project = |p: Vec3| -> Vec3 {
        if azimuth.is_nan() { Vec3::new(p.x, -p.z, p.y) } else { Vec3::new(c * p.x - s * p.z, p.y, s * p.x + c * p.z) }
    };
    let mut meshes = Vec::new();
    for m in &args.meshes {
        let read = match MeshFormat::of_path(m) {
            Some(MeshFormat::Obj) => read_obj(m, ObjReadOptions::default()).map(|(m, r)| (m, r.vertex_normals)),
            Some(MeshFormat::Ply) => read_ply(m, PlyReadOptions::default()).map(|(m, r)| (m, r.vertex_normals)),
            None => Err(MeshError::UnknownFormat { path: m.clone() }),
        };
        let (mesh, vertex_normals) = read.with_context(|| format!("reading {}", m.display()))?;
        let normals = if args.flat { Vec::new() } else { vertex_normals };
        meshes.push((mesh, normals));
    }
    let (mut lo, mut hi) = (Vec3::repeat(f32::MAX), Vec3::repeat(f32::MIN));
    for (m, _) in &meshes {
        for p in &m.positions {
            let q = project(*p);
            lo = lo.inf(&q);
            hi = hi.sup(&q);
        }
    }
    let span = (hi - lo).xy().max().max(1e-6) * 1.05;
    let h = args.height;
    let w = ((hi.x - lo.x) / (hi.y - lo.y).max(1e-6) * h as f32).clamp(16.0, 4.0 * h as f32) as u32;
    let scale = h as f32 / span;
    let centre = (lo + hi) * 0.5;
    let to_px =
        |q: Vec3| Vec3::new((q.x - centre.x) * scale + w as f32 / 2.0, (centre.y - q.y) * scale + h as f32 / 2.0, q.z);
    let mut depth = vec![f32::MIN; (w * h) as usize];
    let mut img = image::RgbImage::from_pixel(w, h, image::Rgb([245, 245, 245]));
    let light = Vec3::new(0.3, 0.5, 1.0).normalize();
    // Two-sided: cloth has no inside.
    let lambert = |n: Vec3| 0.25 + 0.75 * n.dot(&light).abs();
    for (mi, (m, normals)) in meshes.iter().enumerate() {
        let (tris, _) = m.triangulated();
        let col = COLOURS[mi % COLOURS.len()];
        for t in tris {
            let q = t.map(|v| project(m.positions[v as usize]));
            let n = (q[1] - q[0]).cross(&(q[2] - q[0]));
            let Some(n) = n.try_normalize(1e-12) else { continue };
            // The file's normals at the corners, turned with the view (`project` is a
            // rotation); a zero one falls back to the face's.
            let corner_normals = (!normals.is_empty())
                .then(|| t.map(|v| project(normals[v as usize]).try_normalize(1e-12).unwrap_or(n)));
            let face_shade = lambert(n);
            let px = q.map(to_px);
            let (x0, x1) = (
                px.iter().map(|p| p.x).fold(f32::MAX, f32::min).floor().max(0.0) as i64,
                px.iter().map(|p| p.x).fold(f32::MIN, f32::max).ceil().min(w as f32 - 1.0) as i64,
            );
            let (y0, y1) = (
                px.iter().map(|p| p.y).fold(f32::MAX, f32::min).floor().max(0.0) as i64,
                px.iter().map(|p| p.y).fold(f32::MIN, f32::max).ceil().min(h as f32 - 1.0) as i64,
            );
            let area = (px[1].x - px[0].x) * (px[2].y - px[0].y) - (px[2].x - px[0].x) * (px[1].y - px[0].y);
            if area.abs() < 1e-9 {
                continue;
            }
            for y in y0..=y1 {
                for x in x0..=x1 {
                    let (fx, fy) = (x as f32 + 0.5, y as f32 + 0.5);
                    let w0 = ((px[1].x - fx) * (px[2].y - fy) - (px[2].x - fx) * (px[1].y - fy)) / area;
                    let w1 = ((px[2].x - fx) * (px[0].y - fy) - (px[0].x - fx) * (px[2].y - fy)) / area;
                    let w2 = 1.0 - w0 - w1;
                    if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
                        continue;
                    }
                    let z = w0 * px[0].z + w1 * px[1].z + w2 * px[2].z;
                    let k = (y as u32 * w + x as u32) as usize;
                    if z > depth[k] {
                        depth[k] = z;
                        let shade = corner_normals.map_or(face_shade, |c| {
                            let n = w0 * c[0] + w1 * c[1] + w2 * c[2];
                            n.try_normalize(1e-12).map_or(face_shade, lambert)
                        });
                        let c = col.map(|v| (255.0 * (v * shade).clamp(0.0, 1.0)) as u8);
                        img.put_pixel(x as u32, y as u32, image::Rgb(c));
                    }
                }
            }
        }
    }
    if let Some(dir) = args.out.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    img.save(&args.out).with_context(|| format!("writing {}", args.out.display()))?;
    println!("wrote {} ({w}×{h})", args.out.display());
    Ok(())
}
