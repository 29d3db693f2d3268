// Eq. 2 of the paper: P_i = P_smoothed,i + h_i * n_i, one detail vertex per invocation.
// CPU twin: nuno_shaders::cpu::displace. Layout twin: nuno_shaders::layout::DisplaceParams.

struct DisplaceParams {
    n_vertices: u32,
    // WGSL uniform buffers round a struct up to 16 bytes.
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

@group(0) @binding(0) var<uniform> params: DisplaceParams;
// xyz = position on the smooth (PN) surface, w unused.
@group(0) @binding(1) var<storage, read> smooth_positions: array<vec4<f32>>;
// xyz = unit control direction n_i, w unused.
@group(0) @binding(2) var<storage, read> directions: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> heights: array<f32>;
@group(0) @binding(4) var<storage, read_write> out_positions: array<vec4<f32>>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.n_vertices) {
        return;
    }
    let p = smooth_positions[i].xyz + heights[i] * directions[i].xyz;
    out_positions[i] = vec4<f32>(p, 1.0);
}
