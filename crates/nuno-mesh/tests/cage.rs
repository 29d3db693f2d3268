//! Coarse cages on every refitted garment: target met, boundaries kept, nothing
//! degenerate, quad-dominant, symmetric where the garment is.

use nuno_mesh::cage::{CageParams, build_cage};
use nuno_mesh::obj::{ObjReadOptions, read_obj};
use nuno_mesh::{LengthUnit, PolyMesh, Topology};
use nuno_testkit::shared_data;

/// Every garment of `makehuman-on-female/`.
const GARMENTS: [&str; 9] = [
    "blouse_longsleeve_on_female.obj",
    "skirt_pencil_on_female.obj",
    "tshirt_on_female.obj",
    "pants_on_female.obj",
    "helper-skirt_on_female.obj",
    "helper-tights_on_female.obj",
    "female_casualsuit01_on_female.obj",
    "female_casualsuit02_on_female.obj",
    "female_elegantsuit01_on_female.obj",
];

fn load(name: &str) -> PolyMesh {
    let (mut m, _) = read_obj(
        &shared_data(&format!("garments/makehuman-on-female/{name}")),
        ObjReadOptions { unit: LengthUnit::Decimetre },
    )
    .expect("loads");
    m.orient_consistently().expect("orientable");
    m
}

fn area(m: &PolyMesh) -> f32 {
    (0..m.n_faces()).map(|f| m.face_area(f)).sum()
}

#[test]
fn cages_meet_their_targets_and_keep_boundaries() {
    for name in GARMENTS {
        let g = load(name);
        let gt = Topology::new(&g).expect("manifold");
        let params = CageParams::for_area(area(&g));
        let cage = build_cage(&g, &params).unwrap_or_else(|e| panic!("{name}: {e}"));
        let n = cage.mesh.n_vertices();
        let target = params.target_vertices.min(g.n_vertices());
        let (tris, quads) = cage.mesh.face_counts();
        let ct = Topology::new(&cage.mesh).expect("cage is manifold");
        let lens: Vec<f32> = ct
            .edges
            .iter()
            .map(|&[a, b]| (cage.mesh.positions[a as usize] - cage.mesh.positions[b as usize]).norm())
            .collect();
        let (lo, hi) = lens.iter().fold((f32::MAX, 0.0f32), |(lo, hi), &l| (lo.min(l), hi.max(l)));
        eprintln!(
            "{name}: {} v → {n} (target {target}), {quads} quads + {tris} tris, symmetric {}, edges {:.1}–{:.1} cm, area {:.2} m²",
            g.n_vertices(),
            cage.symmetric,
            100.0 * lo,
            100.0 * hi,
            area(&g)
        );
        assert!((n as f32 - target as f32).abs() <= 0.1 * target as f32, "{name}: {n} vertices for target {target}");
        cage.mesh.validate().unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(quads > tris, "{name}: quad-dominant");
        // Boundaries: the same loops (but those of components too small for the cage),
        // made of original boundary vertices, in order.
        let in_cage = {
            let mut kept = vec![false; g.n_vertices()];
            cage.original_vertex.iter().for_each(|&v| kept[v as usize] = true);
            kept
        };
        let kept_loops = gt.boundary_loops.iter().filter(|l| l.iter().any(|&v| in_cage[v as usize])).count();
        assert_eq!(ct.boundary_loops.len(), kept_loops, "{name}");
        let dropped_loops = gt.boundary_loops.len() - kept_loops;
        assert_eq!(dropped_loops > 0, cage.dropped_components > 0, "{name}: loops go only with their component");
        let on_boundary = gt.boundary_vertices();
        for lp in &ct.boundary_loops {
            assert!(lp.len() >= 6, "{name}: a loop shrank to {}", lp.len());
            let orig: Vec<u32> = lp.iter().map(|&v| cage.original_vertex[v as usize]).collect();
            assert!(orig.iter().all(|&v| on_boundary[v as usize]), "{name}: loop vertex not on the garment boundary");
            let gl = gt.boundary_loops.iter().find(|l| l.contains(&orig[0])).expect("a garment loop");
            let pos: Vec<usize> = orig.iter().map(|v| gl.iter().position(|w| w == v).expect("same loop")).collect();
            let ascending = pos.windows(2).filter(|w| w[1] > w[0]).count();
            assert!(ascending + 1 >= pos.len() - 1, "{name}: loop order kept");
        }
        // Faces are not slivers.
        for f in 0..cage.mesh.n_faces() {
            let a = cage.mesh.face_area(f);
            assert!(a > 1e-5, "{name}: face {f} area {a}");
        }
        // The casual suit 02 carries a 3 cm chest print as a piece of its own, and its
        // shorts modelled detail (belt loops) far finer than the cage: the print is left
        // out, the detail collapsed (before: 43 cage vertices on the print, 96 cage edges
        // under 5 mm, the shortest 0.7 mm). No other garment needs either.
        let suit02 = name.starts_with("female_casualsuit02");
        assert_eq!(cage.dropped_components, usize::from(suit02), "{name}");
        assert_eq!(cage.fine_detail_collapsed, suit02, "{name}");
        if suit02 {
            assert!(cage.shortest_edge_m() > 0.005, "{name}: {} m", cage.shortest_edge_m());
        }
        // Every garment vertex maps to a face near it.
        for (i, &f) in cage.face_of_vertex.iter().enumerate() {
            let face = cage.mesh.faces[f as usize];
            let w = cage.weights_of_vertex[i];
            let x: nuno_mesh::Vec3 =
                face.vertices().iter().enumerate().map(|(k, &v)| w[k] * cage.mesh.positions[v as usize]).sum();
            assert!(
                (x - g.positions[i]).norm() < 0.06,
                "{name}: vertex {i} maps {} m away",
                (x - g.positions[i]).norm()
            );
        }
        // Cloth lengths along the garment are at least the chords; most are close to
        // them. The blouse's collar folds back on itself, so a cage edge across the fold
        // has 2.7× its chord of cloth under it, and the elegant suit's (the same blouse,
        // its collar folded tighter) 3.9× across 13.5 mm (measured; none elsewhere above
        // 1.7×).
        let cl = cage.cloth_lengths(&g, &ct);
        let mut ratios: Vec<f32> = cl.iter().zip(&lens).map(|(&c, &l)| c / l).collect();
        assert!(
            ratios.iter().all(|&r| (1.0 - 1e-5..4.0).contains(&r)),
            "{name}: a cloth length below its chord or beyond 4×"
        );
        ratios.sort_by(f32::total_cmp);
        assert!(ratios[ratios.len() * 99 / 100] < 1.7, "{name}: 99th percentile {}", ratios[ratios.len() * 99 / 100]);
    }
}

#[test]
fn symmetric_garments_give_symmetric_cages() {
    // The skirts and tights are mirror images of themselves to 0.1 mm; the refit moved
    // the pants, blouse and T-shirt off their mirrors by mm to cm, so they are not.
    for name in ["skirt_pencil_on_female.obj", "helper-skirt_on_female.obj", "helper-tights_on_female.obj"] {
        let g = load(name);
        let cage = build_cage(&g, &CageParams::for_area(area(&g))).expect("builds");
        assert!(cage.symmetric, "{name} is mirror-symmetric");
        let p = &cage.mesh.positions;
        let unmatched =
            p.iter().filter(|x| !p.iter().any(|y| (nuno_mesh::Vec3::new(-x.x, x.y, x.z) - y).norm() < 1e-3)).count();
        assert_eq!(unmatched, 0, "{name}: every cage vertex has its mirror");
    }
}

#[test]
fn impossible_targets_are_errors() {
    let g = load("skirt_pencil_on_female.obj");
    let e = build_cage(&g, &CageParams { target_vertices: 2, ..CageParams::for_area(1.0) }).expect_err("too few");
    assert!(e.to_string().contains("at least 4"), "{e}");
}

#[test]
fn a_piece_smaller_than_a_cage_vertex_rides_on_the_rest() {
    // A 1 m sheet and, 1 mm above it, a 1 cm label of its own: at 40 cage vertices each
    // stands for 250 cm² of cloth, and the label holds 1 cm².
    let sheet = nuno_mesh::shapes::grid(12, 12, 1.0, 1.0, 0.0);
    let label = nuno_mesh::shapes::grid(3, 3, 0.01, 0.01, 0.001);
    let g = PolyMesh::joined(&[sheet.clone(), label.clone()]);
    let cage = build_cage(&g, &CageParams { target_vertices: 40, ..CageParams::for_area(area(&g)) }).expect("builds");
    assert_eq!((cage.dropped_components, cage.dropped_vertices), (1, label.n_vertices()));
    assert!(cage.original_vertex.iter().all(|&v| (v as usize) < sheet.n_vertices()), "no cage vertex on the label");
    assert!((cage.mesh.n_vertices() as f32 - 40.0).abs() <= 4.0, "{} vertices", cage.mesh.n_vertices());
    // The label's vertices map onto the sheet's cage faces, 1 mm under them.
    for i in sheet.n_vertices()..g.n_vertices() {
        let face = cage.mesh.faces[cage.face_of_vertex[i] as usize];
        let w = cage.weights_of_vertex[i];
        let x: nuno_mesh::Vec3 =
            face.vertices().iter().enumerate().map(|(k, &v)| w[k] * cage.mesh.positions[v as usize]).sum();
        assert!(((x - g.positions[i]).norm() - 0.001).abs() < 1e-4, "label vertex {i}");
    }
    // Two pieces of cloth each worth cage vertices are both kept.
    let other = nuno_mesh::shapes::grid(6, 6, 0.5, 0.5, 0.2);
    let both = PolyMesh::joined(&[sheet.clone(), other]);
    let cage =
        build_cage(&both, &CageParams { target_vertices: 40, ..CageParams::for_area(area(&both)) }).expect("builds");
    assert_eq!(cage.dropped_components, 0);
    assert!(cage.original_vertex.iter().any(|&v| (v as usize) >= sheet.n_vertices()), "the second sheet has vertices");
}
