//! A compute dispatch on whatever adapter exists (lavapipe in CI), compared with the
//! kernel's CPU twin. Without an adapter it prints `skipped: no adapter (reason)`;
//! with `NUNO_REQUIRE_GPU=1` a missing adapter fails.

use nuno_gpu::{DisplaceKernel, require_gpu};
use nuno_shaders::layout::DisplaceParams;

#[test]
fn displace_matches_cpu_twin() {
    let Some(ctx) = require_gpu("displace_matches_cpu_twin") else { return };
    // Not a multiple of the workgroup size, so the bounds check is exercised.
    let n = 1000usize;
    let smooth: Vec<[f32; 4]> = (0..n)
        .flat_map(|i| {
            let a = i as f32 * 0.1;
            [[i as f32 * 0.01, (i as f32).sin(), 0.5, 1.0], [a.cos(), a.sin(), 0.0, 0.0]]
        })
        .collect();
    let heights: Vec<f32> = (0..n).map(|i| (i % 7) as f32 * 1e-3).collect();
    let kernel = DisplaceKernel::new(&ctx).expect("pipeline builds");
    let gpu = kernel.run(&ctx, &smooth, &heights).expect("dispatch");
    let mut cpu = vec![[0.0f32; 4]; 2 * n];
    nuno_shaders::cpu::displace(
        &DisplaceParams { n_vertices: n as u32, ..Default::default() },
        &smooth,
        &heights,
        &mut cpu,
    );
    let max_diff =
        gpu.iter().zip(&cpu).flat_map(|(g, c)| g.iter().zip(c).map(|(a, b)| (a - b).abs())).fold(0.0f32, f32::max);
    assert!(max_diff <= 1e-6, "GPU and CPU differ by {max_diff}");
    assert!(kernel.run(&ctx, &smooth[..10], &heights).is_err(), "mismatched inputs are an error");
}

/// The embedded long skirt on the paper's dress-sized cage (322 vertices) and its
/// tessellation.
fn skirt_cage() -> (nuno_mesh::PolyMesh, nuno_refine::Tessellation) {
    use nuno_mesh::cage::{CageParams, build_cage};
    use nuno_mesh::obj::{ObjReadOptions, read_obj};
    let (mut g, _) = read_obj(&nuno_testkit::testdata("garments/long_skirt.obj"), ObjReadOptions::default())
        .expect("embedded skirt");
    g.orient_consistently().expect("orientable");
    let cage = build_cage(&g, &CageParams { target_vertices: 322, ..CageParams::for_area(1.0) }).expect("cage").mesh;
    let tess = nuno_refine::Tessellation::new(&cage, Default::default()).expect("tess");
    (cage, tess)
}

/// `nuno-refine`'s PN surface of `tess` over coarse positions `x`.
fn pn_of(tess: &nuno_refine::Tessellation, x: &[nuno_mesh::Vec3]) -> nuno_refine::PnSurface {
    let mut normals = Vec::new();
    tess.coarse_normals(x, &mut normals);
    let mut pn = nuno_refine::PnSurface::default();
    tess.evaluate(x, &normals, &mut pn).expect("pn");
    pn
}

/// The skirt cage's PN surface by `nuno-refine`, the kernel inputs, and the CPU twin's
/// interleaved output.
fn skirt_pn() -> (nuno_refine::PnSurface, nuno_gpu::PnEvalInputs, Vec<[f32; 4]>) {
    let (cage, tess) = skirt_cage();
    let pn = pn_of(&tess, &cage.positions);
    let inputs = nuno_gpu::PnEvalInputs::new(&tess, &pn);
    let n = tess.n_detail();
    let mut cpu = vec![[0.0f32; 4]; 2 * n];
    nuno_shaders::cpu::pn_eval(&inputs.control, &inputs.owner, &inputs.basis, &mut cpu);
    (pn, inputs, cpu)
}

/// Largest coordinate difference between interleaved surfaces, (positions, normals).
fn surface_diff(a: &[[f32; 4]], b: &[[f32; 4]]) -> (f32, f32) {
    let mut d = (0.0f32, 0.0f32);
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        let m = (0..3).map(|c| (x[c] - y[c]).abs()).fold(0.0f32, f32::max);
        if k % 2 == 0 { d.0 = d.0.max(m) } else { d.1 = d.1.max(m) }
    }
    d
}

#[test]
fn pn_eval_twin_matches_refine() {
    // CPU only: the twin the GPU is checked against is itself the refine surface.
    let (pn, _, cpu) = skirt_pn();
    let refine: Vec<[f32; 4]> =
        pn.positions.iter().zip(&pn.normals).flat_map(|(p, n)| [[p.x, p.y, p.z, 1.0], [n.x, n.y, n.z, 0.0]]).collect();
    let (dp, dn) = surface_diff(&cpu, &refine);
    assert!(dp < 1e-5 && dn < 1e-4, "twin vs nuno-refine: {dp} m, {dn}");
}

#[test]
fn pn_eval_matches_cpu_twin_on_a_real_cage() {
    let Some(ctx) = require_gpu("pn_eval_matches_cpu_twin_on_a_real_cage") else { return };
    let (_, inputs, cpu) = skirt_pn();
    let kernel = nuno_gpu::PnEvalKernel::new(&ctx).expect("pipeline builds");
    let gpu = kernel.run(&ctx, &inputs).expect("dispatch");
    let (dp, dn) = surface_diff(&gpu, &cpu);
    println!("{} detail vertices: GPU vs twin {dp:.2e} m, normals {dn:.2e}", inputs.owner.len());
    assert!(dp < 1e-5 && dn < 1e-4, "GPU vs CPU twin: {dp} m, {dn}");
    let mut bad = inputs.clone();
    bad.owner[0] = [u32::MAX - 1, 0];
    assert!(kernel.run(&ctx, &bad).is_err(), "an owner outside the patches is an error");
}

/// The skirt's cage squeezed to 85% of its girth, wrinkled for a few frames under a
/// uniform squeeze and shaded by `nuno-wrinkle`.
struct Wrinkled {
    tess: nuno_refine::Tessellation,
    pn: nuno_refine::PnSurface,
    wrinkles: nuno_wrinkle::Wrinkles,
    /// The shading kernel's inputs for the same state.
    inputs: nuno_gpu::ShadeInputs,
    h_normal: f32,
}

fn skirt_wrinkled() -> Wrinkled {
    use nuno_wrinkle::{WrinkleParams, Wrinkles};
    let (cage, tess) = skirt_cage();
    let rest = pn_of(&tess, &cage.positions);
    let c = cage.positions.iter().sum::<nuno_mesh::Vec3>() / cage.positions.len() as f32;
    let squeezed: Vec<_> = cage
        .positions
        .iter()
        .map(|p| nuno_mesh::Vec3::new(c.x + 0.85 * (p.x - c.x), p.y, c.z + 0.85 * (p.z - c.z)))
        .collect();
    let pn = pn_of(&tess, &squeezed);
    let mut wrinkles = Wrinkles::new(&tess, &rest).expect("wrinkles");
    // Squeezed the same way in every direction (N/m).
    let stress = vec![[0.5, 0.5, 0.5, 0.0, 0.0, 0.0]; tess.n_coarse()];
    let wp = WrinkleParams::default();
    for _ in 0..20 {
        wrinkles.step(&tess, &pn, &stress, &[], 1.0 / 60.0, &wp).expect("step");
    }
    wrinkles.shade(&tess, &pn, &wp);
    let mut inputs = nuno_gpu::ShadeInputs::new(&tess);
    inputs.update(wrinkles.positions(), wrinkles.heights(), &pn.normals).expect("sizes agree");
    let (raised, full) = wrinkles
        .heights()
        .iter()
        .fold((0, 0), |(r, f), &h| (r + usize::from(h > 0.0), f + usize::from(h >= wp.h_normal_m)));
    eprintln!("shade scene: {} detail vertices, {raised} raised, {full} at or over h_normal", tess.n_detail());
    assert!(raised * 4 > tess.n_detail() && full > 0, "the squeeze raises the surface: {raised} raised, {full} full");
    Wrinkled { tess, pn, wrinkles, inputs, h_normal: wp.h_normal_m }
}

fn twin_shade(inputs: &nuno_gpu::ShadeInputs, h_normal_m: f32) -> Vec<[f32; 4]> {
    let n = inputs.n_vertices();
    let params = nuno_shaders::layout::ShadeParams { n_vertices: n as u32, h_normal_m, ..Default::default() };
    let mut out = vec![[0.0f32; 4]; n];
    nuno_shaders::cpu::shade(&params, &inputs.surface, &inputs.fans, &mut out);
    out
}

#[test]
fn shade_twin_matches_wrinkle() {
    // CPU only: the twin sums each vertex's triangles in the order nuno-wrinkle
    // scatters them, so the two agree to rounding.
    let Wrinkled { wrinkles, inputs, h_normal, .. } = skirt_wrinkled();
    let normals = wrinkles.normals();
    let cpu = twin_shade(&inputs, h_normal);
    let diff = cpu
        .iter()
        .zip(normals)
        .map(|(c, n)| (c[0] - n.x).abs().max((c[1] - n.y).abs()).max((c[2] - n.z).abs()))
        .fold(0.0f32, f32::max);
    eprintln!("shade twin vs nuno-wrinkle: largest difference {diff:e}");
    assert!(diff < 1e-6, "twin vs nuno-wrinkle: {diff}");
    let mut short = inputs.clone();
    assert!(short.update(&[], &[], &[]).is_err(), "mismatched inputs are an error");
}

#[test]
fn shade_matches_cpu_twin_on_a_real_cage() {
    let Some(ctx) = require_gpu("shade_matches_cpu_twin_on_a_real_cage") else { return };
    let Wrinkled { inputs, h_normal, .. } = skirt_wrinkled();
    let cpu = twin_shade(&inputs, h_normal);
    let kernel = nuno_gpu::ShadeKernel::new(&ctx).expect("pipeline builds");
    let gpu = kernel.run(&ctx, &inputs, h_normal).expect("dispatch");
    assert_eq!(gpu.len(), cpu.len());
    let diff =
        gpu.iter().zip(&cpu).flat_map(|(g, c)| g.iter().zip(c).map(|(a, b)| (a - b).abs())).fold(0.0f32, f32::max);
    eprintln!("shade GPU vs CPU twin: largest difference {diff:e}");
    assert!(diff <= 1e-5, "GPU and CPU differ by {diff}");
    assert!(kernel.run(&ctx, &inputs, 0.0).is_err(), "a zero blend height is refused");
}

#[test]
fn the_chained_surface_matches_the_cpu_surface_stage() {
    let Some(ctx) = require_gpu("the_chained_surface_matches_the_cpu_surface_stage") else { return };
    let Wrinkled { tess, pn, wrinkles, h_normal, .. } = skirt_wrinkled();
    let mut gpu = nuno_gpu::GpuSurface::new(&ctx, &tess, h_normal).expect("kernels and buffers");
    let (mut surface, mut normals) = (Vec::new(), Vec::new());
    // Two frames through the same buffers: the second with other heights.
    for (frame, scale) in [(0, 1.0f32), (1, 0.5)] {
        let heights: Vec<f32> = wrinkles.heights().iter().map(|h| scale * h).collect();
        gpu.run(&ctx, &pn, &heights, &mut surface, &mut normals).expect("frame");
        assert_eq!((surface.len(), normals.len()), (2 * tess.n_detail(), tess.n_detail()));
        // Against the CPU stages on the same heights: eq. 2 from nuno-refine's PN
        // surface, and the shading twin on that displaced surface (which at frame 0,
        // nuno-wrinkle's own heights, is nuno-wrinkle's normals to the bit,
        // `shade_twin_matches_wrinkle`).
        let mut dp = 0.0f32;
        for d in 0..tess.n_detail() {
            let p = pn.positions[d] + heights[d] * pn.normals[d];
            let g = surface[2 * d];
            dp = dp.max((g[0] - p.x).abs().max((g[1] - p.y).abs()).max((g[2] - p.z).abs()));
            assert_eq!(g[3], heights[d], "frame {frame}: the height rides in w");
        }
        let mut inputs = nuno_gpu::ShadeInputs::new(&tess);
        let displaced: Vec<_> = (0..tess.n_detail()).map(|d| pn.positions[d] + heights[d] * pn.normals[d]).collect();
        inputs.update(&displaced, &heights, &pn.normals).expect("sizes");
        let cpu = twin_shade(&inputs, h_normal);
        let dn = normals
            .iter()
            .zip(&cpu)
            .flat_map(|(g, c)| g.iter().zip(c).map(|(a, b)| (a - b).abs()))
            .fold(0.0f32, f32::max);
        eprintln!("chained surface, frame {frame}: positions within {dp:.1e} m, normals within {dn:.1e}");
        assert!(dp < 1e-5 && dn < 1e-4, "frame {frame}: GPU vs CPU {dp} m, normals {dn}");
    }
    assert!(gpu.run(&ctx, &pn, &[0.0; 3], &mut surface, &mut normals).is_err(), "too few heights");
}

/// How far inside its triangle a pixel's centre must lie (px) for the GPU and its twin
/// to be compared there.
const INSIDE_PX: f32 = 0.05;

#[test]
fn the_drawn_surface_matches_the_cpu_twin() {
    let Some(ctx) = require_gpu("the_drawn_surface_matches_the_cpu_twin") else { return };
    use nuno_shaders::cpu::{DrawMesh, Image, draw};
    // The wrinkled skirt (displaced positions and M13 normals from nuno-wrinkle).
    let Wrinkled { tess, wrinkles, .. } = skirt_wrinkled();
    let positions: Vec<[f32; 4]> = wrinkles.positions().iter().map(|p| [p.x, p.y, p.z, 0.0]).collect();
    let normals: Vec<[f32; 4]> = wrinkles.normals().iter().map(|n| [n.x, n.y, n.z, 0.0]).collect();
    let view = nuno_shaders::view::View::fit(positions.iter().map(|p| [p[0], p[1], p[2]]), 0.0, 640);
    let (w, h) = (view.width, view.height);
    let params = view.params([0.85, 0.72, 0.62]);
    let mesh = DrawMesh { params, positions: &positions, normals: &normals, triangles: tess.indices() };
    let background = [245, 245, 245, 255];
    let kernel = nuno_gpu::DrawKernel::new(&ctx).expect("pipeline builds");
    let gpu = kernel.run(&ctx, &[mesh], w, h, background).expect("drawn");
    let mut cpu = Image::new(w, h, background);
    draw(&[mesh], &mut cpu);
    // Pixels whose centre lies more than 0.05 px inside its triangle: the rasteriser
    // snaps corners to 1/256 px, and its fill rule decides only centres on an edge.
    let (mut compared, mut differ, mut largest) = (0usize, 0usize, 0u8);
    for (k, g) in gpu.iter().enumerate() {
        if cpu.inside_px[k] <= INSIDE_PX {
            continue;
        }
        compared += 1;
        let d = g.iter().zip(&cpu.rgba[k]).map(|(a, b)| a.abs_diff(*b)).max().unwrap_or(0);
        largest = largest.max(d);
        differ += usize::from(d > 2);
    }
    let covered = cpu.inside_px.iter().filter(|&&d| d >= 0.0).count();
    eprintln!(
        "draw: {covered} of {} pixels covered, {compared} compared, {differ} differ by more than 2/255 (largest {largest})",
        w * h
    );
    assert!(compared * 2 > covered, "most covered pixels lie inside their triangles: {compared} of {covered}");
    // Depth ties where the surface folds over itself may go either way.
    assert!(differ * 1000 <= compared, "{differ} of {compared} pixels differ");
    // For a look: target/test-output/gpu_draw/skirt.ppm.
    let mut ppm = format!("P6\n{w} {h}\n255\n").into_bytes();
    ppm.extend(gpu.iter().flat_map(|p| [p[0], p[1], p[2]]));
    std::fs::write(nuno_testkit::scratch_dir("gpu_draw").join("skirt.ppm"), ppm).expect("writable");
    let bad = DrawMesh { triangles: &[[0, 1, u32::MAX]], ..mesh };
    assert!(kernel.run(&ctx, &[bad], w, h, background).is_err(), "a corner out of range is an error");
    assert!(kernel.run(&ctx, &[mesh], 0, h, background).is_err(), "an empty image is an error");
}
