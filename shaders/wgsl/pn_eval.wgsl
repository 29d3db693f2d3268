// M7 on the GPU: evaluate the PN-triangle surface at every detail vertex, one vertex per
// invocation, from per-patch control points (computed per frame from the coarse cloth)
// and the fixed Bernstein table of the tessellation.
// CPU twin: nuno_shaders::cpu::pn_eval. The vertex count is the owner array's length.

// 16 per patch: b300 b030 b003 b210 b120 b201 b021 b102 b012 b111, then the normal
// coefficients n200 n020 n002 n110 n011 n101 (xyz; w unused).
@group(0) @binding(0) var<storage, read> control: array<vec4<f32>>;
// Per detail vertex: (owning patch, grid point); patch 0xffffffff marks an isolated
// coarse vertex, left untouched.
@group(0) @binding(1) var<storage, read> owner: array<vec2<u32>>;
// 4 per grid point: cubic weights 0-9 and quadratic weights 10-15, in control order.
@group(0) @binding(2) var<storage, read> basis: array<vec4<f32>>;
// Two per detail vertex: position (w = 1), then unit normal (w = 0). One output buffer,
// so the kernel needs four storage buffers, the WebGPU/downlevel limit.
@group(0) @binding(3) var<storage, read_write> out_surface: array<vec4<f32>>;

fn weight(l: u32, k: u32) -> f32 {
    let v = basis[l * 4u + k / 4u];
    let c = k % 4u;
    if (c == 0u) { return v.x; }
    if (c == 1u) { return v.y; }
    if (c == 2u) { return v.z; }
    return v.w;
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= arrayLength(&owner)) {
        return;
    }
    let o = owner[i];
    if (o.x == 0xffffffffu) {
        return;
    }
    let base = o.x * 16u;
    var p = vec3<f32>(0.0);
    for (var k = 0u; k < 10u; k++) {
        p += weight(o.y, k) * control[base + k].xyz;
    }
    var m = vec3<f32>(0.0);
    for (var k = 0u; k < 6u; k++) {
        m += weight(o.y, 10u + k) * control[base + 10u + k].xyz;
    }
    let len = length(m);
    var nrm = control[base + 10u].xyz;
    if (len > 1e-10) {
        nrm = m / len;
    }
    out_surface[2u * i] = vec4<f32>(p, 1.0);
    out_surface[2u * i + 1u] = vec4<f32>(nrm, 0.0);
}
