// M13 (eqs. 13-14) on the GPU: the shading normal of every detail vertex, one vertex per
// invocation. The normal of the displaced mesh (the sum of its incident triangles'
// cross products, area-weighted) is blended with the PN normal by
// alpha = min(h / h_normal, 1).
// CPU twin: nuno_shaders::cpu::shade. Layout twin: nuno_shaders::layout::ShadeParams.
// Three storage buffers (the downlevel limit is four): a gather over a fixed fan list
// rather than a scatter over triangles, which would need float atomics.

struct ShadeParams {
    n_vertices: u32,
    // Height at which the displaced mesh's normal takes over entirely (m).
    h_normal_m: f32,
    // WGSL uniform buffers round a struct up to 16 bytes.
    _pad0: u32,
    _pad1: u32,
}

@group(0) @binding(0) var<uniform> params: ShadeParams;
// Two per detail vertex: displaced position (xyz) with its height in w, then the PN
// normal (xyz; w unused).
@group(0) @binding(1) var<storage, read> surface: array<vec4<f32>>;
// n_vertices + 1 offsets (in triangles), then per vertex its incident triangles' three
// corners, in the index buffer's order: vertex i's triangles are
// corners[3k .. 3k + 3] for offsets[i] <= k < offsets[i + 1], stored after the offsets.
@group(0) @binding(2) var<storage, read> fans: array<u32>;
// Per detail vertex: unit shading normal (w = 0).
@group(0) @binding(3) var<storage, read_write> out_normals: array<vec4<f32>>;

fn position(v: u32) -> vec3<f32> {
    return surface[2u * v].xyz;
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.n_vertices) {
        return;
    }
    let h = surface[2u * i].w;
    let pn = surface[2u * i + 1u].xyz;
    let corners = params.n_vertices + 1u;
    var m = vec3<f32>(0.0, 0.0, 0.0);
    for (var k = fans[i]; k < fans[i + 1u]; k = k + 1u) {
        let a = position(fans[corners + 3u * k]);
        let b = position(fans[corners + 3u * k + 1u]);
        let c = position(fans[corners + 3u * k + 2u]);
        m = m + cross(b - a, c - a);
    }
    var deform = pn;
    let lm = length(m);
    if (lm > 1e-20) {
        deform = m / lm;
    }
    let alpha = min(h / params.h_normal_m, 1.0);
    let blend = alpha * deform + (1.0 - alpha) * pn;
    var n = pn;
    let lb = length(blend);
    if (lb > 1e-20) {
        n = blend / lb;
    }
    out_normals[i] = vec4<f32>(n, 0.0);
}
