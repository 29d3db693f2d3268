//! `nuno render`: OBJ or PLY meshes to a PNG, orthographic, z-buffered and
//! Lambert-shaded, to look at results without a 3D viewer. Meshes whose file gives one
//! normal per vertex (nuno's detail surfaces carry their shading normals, M13) are
//! shaded smoothly with them, as a renderer would light the garment; the others, or
//! all with `--flat`, one shade per face. The CPU draws with `draw.wgsl`'s twin
//! (`nuno_shaders::cpu::draw`); `--gpu` draws with `draw.wgsl` itself
//! (`nuno_gpu::DrawKernel`), the same image but for edge pixels and rounding.

use std::path::PathBuf;

use anyhow::{Context, bail};
use nuno::mesh::Vec3;
use nuno::mesh::obj::{ObjReadOptions, read_obj};
use nuno::mesh::ply::{PlyReadOptions, read_ply};
use nuno::mesh::{MeshError, MeshFormat};
use nuno_shaders::cpu::{DrawMesh, Image};
use nuno_shaders::view::View;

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
    /// Draw on the GPU (`draw.wgsl`; images up to 2048 pixels high): an error where no
    /// adapter exists.
    #[arg(long)]
    gpu: bool,
}

/// A mesh as drawn: per vertex its position and normal (`w` unused), and its triangles.
type Buffers = (Vec<[f32; 4]>, Vec<[f32; 4]>, Vec<[u32; 3]>);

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
    // The image, its depth and its inside distances, and the PNG's pixels hold
    // w × h ≤ 4h² pixels, 15 bytes each: 4096 keeps them near 1 GB at most (a height of
    // 10⁵ aborted on a 30 GB image).
    if !(16..=MAX_HEIGHT_PX).contains(&args.height) {
        bail!("--height {} must be 16 to {MAX_HEIGHT_PX} pixels", args.height);
    }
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
    let view =
        View::fit(meshes.iter().flat_map(|(m, _)| m.positions.iter().map(|p| [p.x, p.y, p.z])), azimuth, args.height);
    let (w, h) = (view.width, view.height);
    if args.gpu && w.max(h) > nuno_gpu::MAX_DRAW_PX {
        bail!(
            "--height {h} with --gpu gives a {w} × {h} image; the GPU draws at most {} pixels a side",
            nuno_gpu::MAX_DRAW_PX
        );
    }
    // Per mesh: vertices with their file's normals (smooth), or three per triangle with
    // its face normal (flat).
    let buffers: Vec<Buffers> = meshes
        .iter()
        .map(|(m, normals)| {
            let (tris, _) = m.triangulated();
            let v4 = |p: Vec3| [p.x, p.y, p.z, 0.0];
            if normals.len() == m.positions.len() {
                (m.positions.iter().map(|&p| v4(p)).collect(), normals.iter().map(|&n| v4(n)).collect(), tris)
            } else {
                let mut out = (Vec::new(), Vec::new(), Vec::new());
                for t in tris {
                    let [a, b, c] = t.map(|v| m.positions[v as usize]);
                    let n = (b - a).cross(&(c - a)).try_normalize(1e-12).unwrap_or_else(Vec3::zeros);
                    let k = out.0.len() as u32;
                    out.0.extend([v4(a), v4(b), v4(c)]);
                    out.1.extend([v4(n); 3]);
                    out.2.push([k, k + 1, k + 2]);
                }
                out
            }
        })
        .collect();
    let draws: Vec<DrawMesh<'_>> = buffers
        .iter()
        .enumerate()
        .map(|(mi, (positions, normals, triangles))| DrawMesh {
            params: view.params(COLOURS[mi % COLOURS.len()]),
            positions,
            normals,
            triangles,
        })
        .collect();
    let background = [245, 245, 245, 255];
    let rgba = if args.gpu {
        let ctx = nuno_gpu::GpuContext::new().context("--gpu")?;
        let kernel = nuno_gpu::DrawKernel::new(&ctx)?;
        kernel.run(&ctx, &draws, w, h, background)?
    } else {
        let mut image = Image::new(w, h, background);
        nuno_shaders::cpu::draw(&draws, &mut image);
        image.rgba
    };
    let img = image::RgbImage::from_fn(w, h, |x, y| {
        let [r, g, b, _] = rgba[(y * w + x) as usize];
        image::Rgb([r, g, b])
    });
    if let Some(dir) = args.out.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    img.save(&args.out).with_context(|| format!("writing {}", args.out.display()))?;
    println!("wrote {} ({w}×{h}{})", args.out.display(), if args.gpu { ", on the GPU" } else { "" });
    Ok(())
}
