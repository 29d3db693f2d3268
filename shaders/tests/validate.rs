//! CPU-only checks of every WGSL file: naga parses and validates it, every kernel listed
//! in `ALL` exists on disk (and vice versa), and WGSL struct layouts match the Rust twins.

use std::path::Path;

use naga::valid::{Capabilities, ValidationFlags, Validator};

fn parse(source: &str, name: &str) -> (naga::Module, naga::valid::ModuleInfo) {
    let module =
        naga::front::wgsl::parse_str(source).unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
    let info = Validator::new(ValidationFlags::all(), Capabilities::default())
        .validate(&module)
        .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
    (module, info)
}

#[test]
fn every_wgsl_file_validates() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("wgsl");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).expect("wgsl/ exists") {
        let path = entry.expect("readable dir entry").path();
        if path.extension().is_some_and(|e| e == "wgsl") {
            let source = std::fs::read_to_string(&path).expect("readable wgsl");
            parse(&source, &path.display().to_string());
            let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or_default();
            let listed =
                nuno_shaders::ALL.iter().any(|k| k.name == stem) || nuno_shaders::RENDER.iter().any(|r| r.name == stem);
            assert!(listed, "{stem}.wgsl is not listed in nuno_shaders::ALL or RENDER");
            n += 1;
        }
    }
    assert_eq!(n, nuno_shaders::ALL.len() + nuno_shaders::RENDER.len(), "ALL or RENDER lists a shader with no file");
}

#[test]
fn render_shaders_have_their_vertex_and_fragment_entry_points() {
    for r in nuno_shaders::RENDER {
        let (module, _) = parse(r.source, r.name);
        for (name, stage) in
            [(r.vertex_entry, naga::ShaderStage::Vertex), (r.fragment_entry, naga::ShaderStage::Fragment)]
        {
            let ep = module.entry_points.iter().find(|e| e.name == name);
            assert_eq!(ep.map(|e| e.stage), Some(stage), "{}: entry point {name}", r.name);
        }
    }
}

#[test]
fn entry_points_exist_with_declared_workgroup_size() {
    for k in nuno_shaders::ALL {
        let (module, _) = parse(k.source, k.name);
        let ep = module
            .entry_points
            .iter()
            .find(|e| e.name == k.entry_point)
            .unwrap_or_else(|| panic!("{}: no entry point {}", k.name, k.entry_point));
        assert_eq!(ep.stage, naga::ShaderStage::Compute);
        assert_eq!(ep.workgroup_size, [nuno_shaders::WORKGROUP_SIZE, 1, 1], "{}", k.name);
    }
}

/// (member name, offset) pairs and the span of a WGSL struct.
fn wgsl_struct(module: &naga::Module, name: &str) -> (Vec<(String, u32)>, u32) {
    for (_, ty) in module.types.iter() {
        if ty.name.as_deref() == Some(name)
            && let naga::TypeInner::Struct { members, span } = &ty.inner
        {
            return (members.iter().map(|m| (m.name.clone().unwrap_or_default(), m.offset)).collect(), *span);
        }
    }
    panic!("struct {name} not found in WGSL");
}

macro_rules! check_layout {
    ($module:expr, $ty:ty, [$($field:ident),* $(,)?]) => {{
        let (members, span) = wgsl_struct(&$module, stringify!($ty).rsplit("::").next().unwrap_or_default());
        let rust: Vec<(String, u32)> =
            vec![$((stringify!($field).to_owned(), std::mem::offset_of!($ty, $field) as u32)),*];
        assert_eq!(members, rust, "member offsets of {}", stringify!($ty));
        assert_eq!(span as usize, std::mem::size_of::<$ty>(), "size of {}", stringify!($ty));
    }};
}

#[test]
fn layouts_match_rust_twins() {
    use nuno_shaders::layout::DisplaceParams;
    let (m, _) = parse(nuno_shaders::DISPLACE.source, "displace");
    check_layout!(m, DisplaceParams, [n_vertices, _pad0, _pad1, _pad2]);
    use nuno_shaders::layout::ShadeParams;
    let (m, _) = parse(nuno_shaders::SHADE.source, "shade");
    check_layout!(m, ShadeParams, [n_vertices, h_normal_m, _pad0, _pad1]);
    use nuno_shaders::layout::DrawParams;
    let (m, _) = parse(nuno_shaders::DRAW.source, "draw");
    check_layout!(m, DrawParams, [row_x, row_y, row_z, light, colour, shading]);
}

#[test]
fn cpu_draw_lights_what_it_covers_and_keeps_the_nearer() {
    use nuno_shaders::cpu::{DrawMesh, Image, draw};
    use nuno_shaders::layout::DrawParams;
    // The unit square's view: x and y from −1 to 1, depth z.
    let params = DrawParams {
        row_x: [1.0, 0.0, 0.0, 0.0],
        row_y: [0.0, 1.0, 0.0, 0.0],
        row_z: [0.0, 0.0, 1.0, 0.0],
        light: [0.0, 0.0, 1.0, 0.0],
        colour: [1.0, 0.5, 0.0, 1.0],
        shading: [0.25, 0.75, 0.0, 0.0],
    };
    // A far triangle tilted from the light over the left half's upper part, and a near
    // one facing the light in the lower left corner; the right half empty.
    let positions = [
        [-1.0, -1.0, 0.9, 0.0],
        [0.0, 1.0, 0.9, 0.0],
        [-1.0, 1.0, 0.9, 0.0],
        [-1.0, -1.0, 0.1, 0.0],
        [0.0, -1.0, 0.1, 0.0],
        [-1.0, 0.0, 0.1, 0.0],
    ];
    let tilted = [0.6f32, 0.0, 0.8, 0.0];
    let normals = [tilted, tilted, tilted, [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 1.0, 0.0]];
    let mut image = Image::new(8, 8, [0, 0, 0, 0]);
    draw(
        &[DrawMesh { params, positions: &positions, normals: &normals, triangles: &[[0, 1, 2], [3, 4, 5]] }],
        &mut image,
    );
    let at = |x: usize, y: usize| image.rgba[y * 8 + x];
    // Where both cover a pixel, the near one, lit full on (1, 0.5, 0).
    assert_eq!(at(0, 5), [255, 128, 0, 255]);
    assert!((image.depth[5 * 8] - 0.1).abs() < 1e-6);
    // Upper left: the far one alone, lit at 0.25 + 0.75 · 0.8 = 0.85.
    assert_eq!(at(0, 0), [217, 108, 0, 255]);
    assert!((image.depth[0] - 0.9).abs() < 1e-6);
    assert_eq!(at(7, 4), [0, 0, 0, 0]);
    // A pixel's centre half a pixel from two edges of the near triangle, and one by
    // its long edge (0.25 / √2 of the view's half-width, 4 px, from it).
    let inside = |x: usize, y: usize| image.inside_px[y * 8 + x];
    assert!((inside(0, 7) - 0.5).abs() < 1e-4 && (inside(1, 6) - 0.25 / 2f32.sqrt() * 4.0).abs() < 1e-4);
}

#[test]
fn cpu_shade_blends_the_tilted_fan_normal_with_the_pn_normal() {
    use nuno_shaders::layout::ShadeParams;
    // Vertex 0 at the apex of a fan of two triangles tilted about x; its PN normal is +z.
    // Vertices 1-3 are left flat (no fans).
    let tilt = 0.3f32;
    let p = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, tilt.cos(), tilt.sin()], [-1.0, 0.0, 0.0]];
    let heights = [0.0, 0.0, 0.0, 0.0];
    let mut surface = Vec::new();
    let run = |h0: f32, surface: &mut Vec<[f32; 4]>| {
        surface.clear();
        for (k, q) in p.iter().enumerate() {
            let h = if k == 0 { h0 } else { heights[k] };
            surface.push([q[0], q[1], q[2], h]);
            surface.push([0.0, 0.0, 1.0, 0.0]);
        }
        // Offsets for 4 vertices (vertex 0 has two triangles), then the corners.
        let fans = [0u32, 2, 2, 2, 2, 0, 1, 2, 0, 2, 3];
        let mut out = vec![[9.0f32; 4]; 4];
        let params = ShadeParams { n_vertices: 4, h_normal_m: 0.002, ..Default::default() };
        nuno_shaders::cpu::shade(&params, surface, &fans, &mut out);
        out
    };
    // Both triangles are the plane through x and (0, cos, sin): normal (0, −sin, cos).
    let full = run(0.01, &mut surface);
    assert!((full[0][1] + tilt.sin()).abs() < 1e-6 && (full[0][2] - tilt.cos()).abs() < 1e-6, "{:?}", full[0]);
    let none = run(0.0, &mut surface);
    assert_eq!(none[0], [0.0, 0.0, 1.0, 0.0], "h = 0: the PN normal");
    let half = run(0.001, &mut surface);
    let expect = [0.0, -0.5 * tilt.sin(), 0.5 * tilt.cos() + 0.5];
    let len = (expect[1] * expect[1] + expect[2] * expect[2]).sqrt();
    assert!((half[0][1] - expect[1] / len).abs() < 1e-6 && (half[0][2] - expect[2] / len).abs() < 1e-6);
    // No fan: the displaced normal falls back to the PN normal.
    assert_eq!(full[1], [0.0, 0.0, 1.0, 0.0]);
}

#[test]
fn cpu_displace_moves_along_direction() {
    use nuno_shaders::layout::DisplaceParams;
    let params = DisplaceParams { n_vertices: 2, ..Default::default() };
    // Interleaved: position, direction; a third vertex past n_vertices.
    let smooth =
        [[0.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [1.0, 2.0, 3.0, 0.0], [1.0, 0.0, 0.0, 0.0], [9.0; 4], [1.0; 4]];
    let h = [0.5, -1.0, 7.0];
    let mut out = [[0.0; 4]; 6];
    nuno_shaders::cpu::displace(&params, &smooth, &h, &mut out);
    assert_eq!(out[0], [0.0, 0.5, 0.0, 0.5], "position with its height in w");
    assert_eq!(out[1], [0.0, 1.0, 0.0, 0.0], "then the direction");
    assert_eq!(out[2], [0.0, 2.0, 3.0, -1.0]);
    assert_eq!(out[4], [0.0; 4], "vertices past n_vertices are left alone");
}
