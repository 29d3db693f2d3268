// The detail surface drawn: a vertex stage that places the displaced surface (eq. 2's
// output, `displace.wgsl`) with an orthographic view, and a fragment stage that lights
// it per pixel with the interpolated M13 shading normal (`shade.wgsl`), Lambert and
// two-sided (cloth has no inside), the way `nuno render` lights a frame on the CPU.
// CPU twin: nuno_shaders::cpu::draw. Layout twin: nuno_shaders::layout::DrawParams.

struct DrawParams {
    // World to normalised device coordinates, row by row: x and y in [-1, 1] across the
    // image (y up), z the depth in [0, 1] (0 nearest).
    row_x: vec4<f32>,
    row_y: vec4<f32>,
    row_z: vec4<f32>,
    // Unit direction towards the light (w unused).
    light: vec4<f32>,
    // The surface's colour (rgb; a unused).
    colour: vec4<f32>,
    // x: ambient share, y: diffuse share (z, w unused).
    shading: vec4<f32>,
}

@group(0) @binding(0) var<uniform> params: DrawParams;

struct Varyings {
    @builtin(position) clip: vec4<f32>,
    @location(0) normal: vec3<f32>,
}

@vertex
fn vs_main(@location(0) position: vec4<f32>, @location(1) normal: vec4<f32>) -> Varyings {
    let p = vec4<f32>(position.xyz, 1.0);
    var out: Varyings;
    out.clip = vec4<f32>(dot(params.row_x, p), dot(params.row_y, p), dot(params.row_z, p), 1.0);
    out.normal = normal.xyz;
    return out;
}

@fragment
fn fs_main(in: Varyings) -> @location(0) vec4<f32> {
    var shade = params.shading.x + params.shading.y;
    let len = length(in.normal);
    if (len > 1e-12) {
        shade = params.shading.x + params.shading.y * abs(dot(in.normal / len, params.light.xyz));
    }
    return vec4<f32>(clamp(params.colour.xyz * shade, vec3<f32>(0.0), vec3<f32>(1.0)), 1.0);
}
