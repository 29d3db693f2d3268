//! Bad input gets an error naming the file, line or element, never a panic.

use nuno_mesh::obj::{ObjReadOptions, parse_obj};
use nuno_mesh::{Face, MeshError, PolyMesh, Topology, Vec3};

fn parse_err(text: &str) -> String {
    match parse_obj(text, "bad.obj".as_ref(), ObjReadOptions::default()) {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn obj_errors_name_file_and_line() {
    let cases: &[(&str, &str)] = &[
        ("v 0 0 0\nv 1 0\n", "bad.obj:2: vertex needs 3 coordinates"),
        ("v 0 0 0\nv 1 x 0\n", "bad.obj:2: bad coordinate \"x\""),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "bad.obj:4: vertex index 4 out of range"),
        ("v 0 0 0\nv 1 0 0\nf 1 2\n", "bad.obj:3: face needs at least 3 corners"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", "bad.obj:4: vertex index 0 out of range"),
        ("v nan 0 0\n", "bad.obj:1: non-finite vertex coordinate"),
        ("v 0 0 0\nv 1e30 0 0\n", "bad.obj:2: vertex coordinate [1e30, 0.0, 0.0] lies over 10 km"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3\n", "bad.obj:5: face mixes corners"),
        ("v 0 0 0\nbogus 1 2\n", "bad.obj:2: unknown statement \"bogus\""),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/9 2/1 3/1\n", "bad.obj:4: texture coordinate index 9 out of range"),
        ("v 0 0 0\nvn 0 1\n", "bad.obj:2: normal needs 3 coordinates"),
        ("v 0 0 0\nvn 0 inf 0\n", "bad.obj:2: non-finite normal"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//2\n", "bad.obj:5: normal index 2 out of range"),
    ];
    for (text, want) in cases {
        let got = parse_err(text);
        assert!(got.starts_with(want), "got {got:?}, want prefix {want:?}");
    }
}

#[test]
fn truncated_real_file_is_an_error_or_a_valid_prefix() {
    // Cut a real garment at many points: each cut must parse to a mesh or fail cleanly.
    let path = nuno_testkit::shared_data("garments/makehuman-on-female/skirt_pencil_on_female.obj");
    let text = std::fs::read_to_string(path).expect("readable");
    let mut errors = 0;
    for cut in (0..text.len()).step_by(997) {
        let prefix = &text[..cut];
        match parse_obj(prefix, "cut.obj".as_ref(), ObjReadOptions::default()) {
            Ok((mesh, _)) => {
                let _ = mesh.validate();
            }
            Err(e) => {
                assert!(e.to_string().starts_with("cut.obj:"), "{e}");
                errors += 1;
            }
        }
    }
    assert!(errors > 0, "cutting mid-line must produce some errors");
}

#[test]
fn negative_indices_and_ngons() {
    let text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0.5 1.5 0\nv 0 1 0\nf -5 -4 -3 -2 -1\n";
    let (mesh, report) = parse_obj(text, "p.obj".as_ref(), ObjReadOptions::default()).expect("valid");
    assert_eq!(report.ngons_split, 1);
    assert_eq!(mesh.faces, vec![Face::Tri([0, 1, 2]), Face::Tri([0, 2, 3]), Face::Tri([0, 3, 4])]);
}

#[test]
fn vertex_normals_are_read_where_each_vertex_has_one() {
    let opts = ObjReadOptions::default();
    let tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 5 5 5\n";
    // One normal per vertex (as nuno writes its detail surfaces), scaled: unit vectors;
    // a position no face uses gets zero.
    let (_, r) =
        parse_obj(&format!("{tri}vn 0 0 2\nvn 0 1 0\nf 1//1 2//1 3//2\n"), "n.obj".as_ref(), opts).expect("valid");
    let z = Vec3::zeros();
    assert_eq!(r.vertex_normals, vec![Vec3::z(), Vec3::z(), Vec3::y(), z]);
    // A vertex with two normals (a hard edge), or a corner naming none: no per-vertex normals.
    let two = format!("{tri}v 1 1 0\nvn 0 0 1\nvn 1 0 0\nf 1//1 2//1 3//1\nf 2//2 5//2 3//2\n");
    assert!(parse_obj(&two, "n.obj".as_ref(), opts).expect("valid").1.vertex_normals.is_empty());
    let none = format!("{tri}vn 0 0 1\nf 1//1 2 3//1\n");
    assert!(parse_obj(&none, "n.obj".as_ref(), opts).expect("valid").1.vertex_normals.is_empty());
    // Written and read back.
    let mesh = quad_pair();
    let normals: Vec<Vec3> =
        (0..mesh.positions.len()).map(|i| Vec3::new(0.0, 0.1 * i as f32, 1.0).normalize()).collect();
    let mut text = Vec::new();
    let w = nuno_mesh::obj::ObjWriteOptions { normals: Some(&normals), ..Default::default() };
    nuno_mesh::obj::write_obj(&mut text, &mesh, w).expect("writes");
    let text = String::from_utf8(text).expect("UTF-8");
    let (_, r) = parse_obj(&text, "w.obj".as_ref(), opts).expect("reads back");
    assert!(r.vertex_normals.iter().zip(&normals).all(|(a, b)| (a - b).norm() < 1e-6), "{:?}", r.vertex_normals);
}

fn quad_pair() -> PolyMesh {
    let p = |x: f32, y: f32| Vec3::new(x, y, 0.0);
    PolyMesh::new(
        vec![p(0., 0.), p(1., 0.), p(2., 0.), p(0., 1.), p(1., 1.), p(2., 1.)],
        vec![Face::Quad([0, 1, 4, 3]), Face::Quad([1, 2, 5, 4])],
    )
}

#[test]
fn validation_names_the_element() {
    let mut m = quad_pair();
    m.positions[4].y = f32::NAN;
    assert!(matches!(m.validate(), Err(MeshError::NonFiniteVertex { vertex: 4, .. })));

    let mut m = quad_pair();
    m.positions[2].x = -2.0e4;
    let e = m.validate().expect_err("20 km out");
    assert!(matches!(e, MeshError::FarVertex { vertex: 2, .. }), "{e}");
    assert!(e.to_string().starts_with("vertex 2 at [-20000.0, 0.0, 0.0] m lies over 10 km from the origin"), "{e}");

    let mut m = quad_pair();
    m.faces[1] = Face::Quad([1, 2, 9, 4]);
    assert!(matches!(m.validate(), Err(MeshError::IndexOutOfRange { face: 1, vertex: 9, .. })));

    let mut m = quad_pair();
    m.faces[0] = Face::Tri([0, 1, 1]);
    assert!(matches!(m.validate(), Err(MeshError::DegenerateFace { face: 0, .. })));

    let mut m = quad_pair();
    m.positions[3] = m.positions[0];
    m.positions[4] = m.positions[1];
    let e = m.validate().expect_err("zero-area quad");
    assert!(e.to_string().contains("face 0 is degenerate"), "{e}");
}

#[test]
fn topology_rejects_non_manifold_and_flipped_faces() {
    let mut m = quad_pair();
    m.positions.push(Vec3::new(1.0, 0.5, 1.0));
    m.faces.push(Face::Tri([1, 4, 6]));
    // Edge (1,4) now has three faces; the third also runs 1->4 like face 0's... check name.
    let e = Topology::new(&m).expect_err("three faces on an edge");
    assert!(e.to_string().contains("(1, 4)"), "{e}");

    let mut m = quad_pair();
    m.faces[1] = Face::Quad([4, 5, 2, 1]);
    let e = Topology::new(&m).expect_err("flipped");
    assert!(matches!(e, MeshError::InconsistentOrientation { a: 1, b: 4, .. }), "{e}");
}

#[test]
fn topology_of_a_quad_pair() {
    let m = quad_pair();
    let t = Topology::new(&m).expect("fine");
    assert_eq!(t.edges.len(), 7);
    assert_eq!(t.boundary_loops.len(), 1);
    assert_eq!(t.boundary_loops[0].len(), 6);
    assert_eq!(t.vertex_neighbors.of(1), &[0, 2, 4]);
    let e = t.edge_between(1, 4).expect("edge");
    assert!(!t.is_boundary_edge(e as usize));
    assert_eq!(t.euler_characteristic(m.n_faces()), 1);
}
