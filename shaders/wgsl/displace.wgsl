// Eq. 2 of the paper: P_i = P_smoothed,i + h_i * n_i, one detail vertex per invocation.
// CPU twin: nuno_shaders::cpu::displace. Layout twin: nuno_shaders::layout::DisplaceParams.
// Reads the smooth surface as pn_eval.wgsl writes it and writes it as shade.wgsl reads
// it, so the three kernels chain on the device.

struct DisplaceParams {
    n_vertices: u32,
    // WGSL uniform buffers round a struct up to 16 bytes.
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

@group(0) @binding(0) var<uniform> params: DisplaceParams;
// Two per detail vertex: position on the smooth (PN) surface (w unused), then the unit
// control direction n_i (w unused).
@group(0) @binding(1) var<storage, read> smooth_surface: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> heights: array<f32>;
// Two per detail vertex: the displaced position with its height in w, then n_i (w = 0).
@group(0) @binding(3) var<storage, read_write> out_surface: array<vec4<f32>>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.n_vertices) {
        return;
    }
    let n = smooth_surface[2u * i + 1u].xyz;
    let h = heights[i];
    out_surface[2u * i] = vec4<f32>(smooth_surface[2u * i].xyz + h * n, h);
    out_surface[2u * i + 1u] = vec4<f32>(n, 0.0);
}
