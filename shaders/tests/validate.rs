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
            assert!(nuno_shaders::ALL.iter().any(|k| k.name == stem), "{stem}.wgsl is not listed in nuno_shaders::ALL");
            n += 1;
        }
    }
    assert_eq!(n, nuno_shaders::ALL.len(), "ALL lists a kernel with no file");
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
}

#[test]
fn cpu_displace_moves_along_direction() {
    use nuno_shaders::layout::DisplaceParams;
    let params = DisplaceParams { n_vertices: 2, ..Default::default() };
    let smooth = [[0.0, 0.0, 0.0, 0.0], [1.0, 2.0, 3.0, 0.0], [9.0; 4]];
    let dirs = [[0.0, 1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], [1.0; 4]];
    let h = [0.5, -1.0, 7.0];
    let mut out = [[0.0; 4]; 3];
    nuno_shaders::cpu::displace(&params, &smooth, &dirs, &h, &mut out);
    assert_eq!(out[0], [0.0, 0.5, 0.0, 1.0]);
    assert_eq!(out[1], [0.0, 2.0, 3.0, 1.0]);
    assert_eq!(out[2], [0.0; 4], "vertices past n_vertices are left alone");
}
