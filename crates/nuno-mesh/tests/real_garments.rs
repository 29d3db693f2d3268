//! Every real garment and body mesh in the shared data loads, validates, and has the
//! topology its SOURCE notes state.

use nuno_mesh::obj::{ObjReadOptions, read_obj};
use nuno_mesh::{LengthUnit, PolyMesh, Topology, Vec3};
use nuno_testkit::shared_data;

fn load_dm(rel: &str) -> PolyMesh {
    let (mut mesh, _) = read_obj(&shared_data(rel), ObjReadOptions { unit: LengthUnit::Decimetre })
        .unwrap_or_else(|e| panic!("{rel}: {e}"));
    mesh.validate().unwrap_or_else(|e| panic!("{rel}: {e}"));
    let flipped = mesh.orient_consistently().unwrap_or_else(|e| panic!("{rel}: {e}"));
    // Only the blouse (alone or in its suit) has a wrongly wound patch.
    let expect_flips = rel.contains("blouse") || rel.contains("elegantsuit");
    assert_eq!(flipped > 0, expect_flips, "{rel}: {flipped} faces flipped");
    assert!(flipped <= 80, "{rel}: a small patch, not {flipped} faces");
    mesh
}

struct Expect {
    file: &'static str,
    verts: usize,
    quads: usize,
    components: usize,
}

/// Figures from `garments/makehuman-cc0/SOURCE.md` and the headers of the refitted files.
const GARMENTS: &[Expect] = &[
    Expect {
        file: "makehuman-cc0/female_elegantsuit01/female_elegantsuit01.obj",
        verts: 2205,
        quads: 2096,
        components: 2,
    },
    Expect {
        file: "makehuman-cc0/female_casualsuit01/female_casualsuit01.obj",
        verts: 2197,
        quads: 2118,
        components: 2,
    },
    Expect {
        file: "makehuman-cc0/female_casualsuit02/female_casualsuit02.obj",
        verts: 2876,
        quads: 2744,
        components: 3,
    },
    Expect { file: "makehuman-cc0/female_sportsuit01/female_sportsuit01.obj", verts: 1797, quads: 1718, components: 2 },
    Expect { file: "makehuman-on-female/blouse_longsleeve_on_female.obj", verts: 1810, quads: 1732, components: 1 },
    Expect { file: "makehuman-on-female/skirt_pencil_on_female.obj", verts: 395, quads: 364, components: 1 },
    Expect { file: "makehuman-on-female/tshirt_on_female.obj", verts: 1311, quads: 1262, components: 1 },
    Expect { file: "makehuman-on-female/pants_on_female.obj", verts: 886, quads: 856, components: 1 },
    Expect { file: "makehuman-on-female/helper-skirt_on_female.obj", verts: 720, quads: 684, components: 1 },
];

#[test]
fn every_garment_loads_with_its_stated_topology() {
    for g in GARMENTS {
        let mesh = load_dm(&format!("garments/{}", g.file));
        let (tris, quads) = mesh.face_counts();
        assert_eq!((mesh.n_vertices(), quads, tris), (g.verts, g.quads, 0), "{}", g.file);
        let topo = Topology::new(&mesh).unwrap_or_else(|e| panic!("{}: {e}", g.file));
        assert_eq!(topo.n_components(), g.components, "{}", g.file);
        assert!(!topo.boundary_loops.is_empty(), "{}: garments have open boundaries", g.file);
        // Median edge ~2 cm (SOURCE.md): checks the decimetre conversion.
        let mut len: Vec<f32> =
            topo.edges.iter().map(|&[a, b]| (mesh.positions[a as usize] - mesh.positions[b as usize]).norm()).collect();
        len.sort_by(f32::total_cmp);
        let median = len[len.len() / 2];
        assert!((0.005..0.05).contains(&median), "{}: median edge {median} m", g.file);
        // The surface is Y-up and human-sized.
        let (lo, hi) = mesh.bounds().expect("non-empty");
        assert!(hi.y - lo.y > 0.1 && hi.y - lo.y < 1.8, "{}: height {} m", g.file, hi.y - lo.y);
    }
}

#[test]
fn helper_skirt_has_two_boundary_loops() {
    let mesh = load_dm("garments/makehuman-on-female/helper-skirt_on_female.obj");
    let topo = Topology::new(&mesh).expect("manifold");
    assert_eq!(topo.boundary_loops.len(), 2, "waist and hem");
    let total: usize = topo.boundary_loops.iter().map(Vec::len).sum();
    let on_boundary = topo.boundary_vertices().iter().filter(|&&b| b).count();
    assert_eq!(total, on_boundary, "no vertex repeats across loops");
}

#[test]
fn body_group_is_a_closed_manifold() {
    let base = load_dm("body/hm08-mpfb2/base.obj");
    assert_eq!((base.n_vertices(), base.n_faces()), (19_158, 18_486));
    let (body, old) = base.group_submesh("body").expect("group body");
    assert_eq!(body.n_vertices(), 13_380);
    assert_eq!(old.len(), 13_380);
    let topo = Topology::new(&body).expect("manifold body");
    assert!(topo.boundary_loops.is_empty(), "closed");
    assert_eq!(topo.n_components(), 1);
    // A closed orientable surface of genus 0 has V - E + F = 2.
    assert_eq!(topo.euler_characteristic(body.n_faces()), 2);
    let missing = base.group_submesh("no-such-group").expect_err("unknown group");
    assert!(missing.to_string().contains("helper-skirt"), "{missing}");
}

#[test]
fn garment_round_trips_through_obj() {
    let mesh = load_dm("garments/makehuman-on-female/skirt_pencil_on_female.obj");
    let mut buf = Vec::new();
    nuno_mesh::obj::write_obj(
        &mut buf,
        &mesh,
        nuno_mesh::obj::ObjWriteOptions { unit: LengthUnit::Decimetre, ..Default::default() },
    )
    .expect("write to memory");
    let text = String::from_utf8(buf).expect("utf8");
    let (back, _) = nuno_mesh::obj::parse_obj(&text, "mem".as_ref(), ObjReadOptions { unit: LengthUnit::Decimetre })
        .expect("reparse");
    assert_eq!(back.faces, mesh.faces);
    assert_eq!(back.face_uvs, mesh.face_uvs);
    for (a, b) in back.positions.iter().zip(&mesh.positions) {
        approx::assert_relative_eq!(a, b, epsilon = 1e-6);
    }
}

/// In metres nothing is scaled: what is read back is, to the bit, what was written
/// (positions, UVs, faces), including values `{}` and ryu spell differently. Normals
/// are normalized again as they are read.
#[test]
fn garment_round_trips_exactly_in_metres() {
    let mut mesh = load_dm("garments/makehuman-on-female/pants_on_female.obj");
    mesh.positions[0] = Vec3::new(1.0, -0.0, 1e-7);
    mesh.positions[1] = Vec3::new(1234.5679, f32::MIN_POSITIVE, -0.1);
    let normals: Vec<Vec3> = mesh.positions.iter().map(|p| p.normalize()).collect();
    let mut buf = Vec::new();
    let opts = nuno_mesh::obj::ObjWriteOptions { unit: LengthUnit::Metre, normals: Some(&normals), positions: None };
    nuno_mesh::obj::write_obj(&mut buf, &mesh, opts).expect("write to memory");
    let text = String::from_utf8(buf).expect("utf8");
    let (back, report) =
        nuno_mesh::obj::parse_obj(&text, "mem".as_ref(), ObjReadOptions { unit: LengthUnit::Metre }).expect("reparse");
    assert_eq!(back.positions, mesh.positions);
    assert_eq!(back.uvs, mesh.uvs);
    assert_eq!(back.faces, mesh.faces);
    assert_eq!(back.face_uvs, mesh.face_uvs);
    assert_eq!(report.vertex_normals.len(), normals.len());
    assert!(report.vertex_normals.iter().zip(&normals).all(|(a, b)| (a - b).norm() < 1e-6));
}

/// Every real garment, and the body, through binary PLY and back from a file: the same
/// positions to the bit (metres, and decimetres as MakeHuman's files are), the same
/// faces, quads kept; as decimetres the file is read back with that unit, through the
/// extension dispatch the CLI uses.
#[test]
fn real_meshes_round_trip_through_ply() {
    use nuno_mesh::ply::{PlyFaces, PlyWriteOptions, write_ply_file};
    let dir = nuno_testkit::scratch_dir("nuno-mesh-ply");
    let files = GARMENTS.iter().map(|g| format!("garments/{}", g.file)).chain(["body/derived/hm08_female.obj".into()]);
    for rel in files {
        let mesh = load_dm(&rel);
        let path = dir.join("mesh.ply");
        write_ply_file(&path, &mesh.positions, PlyFaces::Mesh(&mesh.faces), PlyWriteOptions::default())
            .unwrap_or_else(|e| panic!("{rel}: {e}"));
        let back = nuno_mesh::read_mesh(&path, LengthUnit::Metre).unwrap_or_else(|e| panic!("{rel}: {e}"));
        assert_eq!(back.positions, mesh.positions, "{rel}");
        assert_eq!(back.faces, mesh.faces, "{rel}");
        let dm = PlyWriteOptions { unit: LengthUnit::Decimetre, normals: None };
        write_ply_file(&path, &mesh.positions, PlyFaces::Mesh(&mesh.faces), dm)
            .unwrap_or_else(|e| panic!("{rel}: {e}"));
        let back = nuno_mesh::read_mesh(&path, LengthUnit::Decimetre).unwrap_or_else(|e| panic!("{rel}: {e}"));
        for (a, b) in back.positions.iter().zip(&mesh.positions) {
            approx::assert_relative_eq!(a, b, epsilon = 1e-6);
        }
    }
}

#[test]
fn blouse_needs_orientation_repair() {
    let path = shared_data("garments/makehuman-on-female/blouse_longsleeve_on_female.obj");
    let (mut mesh, _) = read_obj(&path, ObjReadOptions { unit: LengthUnit::Decimetre }).expect("loads");
    let e = Topology::new(&mesh).expect_err("as shipped, a patch is flipped");
    assert!(e.to_string().contains("same direction"), "{e}");
    let flipped = mesh.orient_consistently().expect("orientable");
    assert!(flipped > 0);
    Topology::new(&mesh).expect("consistent after repair");
    assert_eq!(mesh.orient_consistently().expect("still orientable"), 0, "idempotent");
}

/// After repair, garment faces point away from the body they were fitted on: the face
/// normal agrees with the normal of the nearest body vertex for almost every face.
#[test]
fn repaired_garments_face_outward() {
    let base = load_dm("body/derived/hm08_female.obj");
    let (body, _) = base.group_submesh("body").expect("group body");
    let mut body_normals = Vec::new();
    body.vertex_normals_into(&mut body_normals);
    for g in GARMENTS.iter().filter(|g| g.file.starts_with("makehuman-on-female")) {
        let mesh = load_dm(&format!("garments/{}", g.file));
        let mut agree = 0;
        for f in 0..mesh.n_faces() {
            let vs = mesh.faces[f].vertices();
            let c = vs.iter().map(|&v| mesh.positions[v as usize]).sum::<nuno_mesh::Vec3>() / vs.len() as f32;
            let nearest = (0..body.n_vertices())
                .min_by(|&a, &b| {
                    (body.positions[a] - c).norm_squared().total_cmp(&(body.positions[b] - c).norm_squared())
                })
                .expect("body has vertices");
            if mesh.face_vector_area(f).dot(&body_normals[nearest]) > 0.0 {
                agree += 1;
            }
        }
        let rate = agree as f64 / mesh.n_faces() as f64;
        assert!(rate > 0.95, "{}: only {:.1}% of faces point outward", g.file, rate * 100.0);
    }
}
