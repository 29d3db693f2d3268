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
    let smooth: Vec<[f32; 4]> = (0..n).map(|i| [i as f32 * 0.01, (i as f32).sin(), 0.5, 0.0]).collect();
    let dirs: Vec<[f32; 4]> = (0..n)
        .map(|i| {
            let a = i as f32 * 0.1;
            [a.cos(), a.sin(), 0.0, 0.0]
        })
        .collect();
    let heights: Vec<f32> = (0..n).map(|i| (i % 7) as f32 * 1e-3).collect();
    let kernel = DisplaceKernel::new(&ctx).expect("pipeline builds");
    let gpu = kernel.run(&ctx, &smooth, &dirs, &heights).expect("dispatch");
    let mut cpu = vec![[0.0f32; 4]; n];
    nuno_shaders::cpu::displace(
        &DisplaceParams { n_vertices: n as u32, ..Default::default() },
        &smooth,
        &dirs,
        &heights,
        &mut cpu,
    );
    let max_diff =
        gpu.iter().zip(&cpu).flat_map(|(g, c)| g.iter().zip(c).map(|(a, b)| (a - b).abs())).fold(0.0f32, f32::max);
    assert!(max_diff <= 1e-6, "GPU and CPU differ by {max_diff}");
    assert!(kernel.run(&ctx, &smooth, &dirs[..10], &heights).is_err(), "mismatched inputs are an error");
}
