//! Coarse cages on every refitted garment: target met, boundaries kept, nothing
//! degenerate, quad-dominant, symmetric where the garment is.

use nuno_mesh::cage::{CageParams, build_cage};
use nuno_mesh::obj::{ObjReadOptions, read_obj};
use nuno_mesh::{LengthUnit, PolyMesh, Topology};
use nuno_testkit::shared_data;

const GARMENTS: [&str; 6] = [
    "blouse_longsleeve_on_female.obj",
    "skirt_pencil_on_female.obj",
    "tshirt_on_female.obj",
    "pants_on_female.obj",
    "helper-skirt_on_female.obj",
    "helper-tights_on_female.obj",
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
        // Boundaries: same loops, made of original boundary vertices, in order.
        assert_eq!(ct.boundary_loops.len(), gt.boundary_loops.len(), "{name}");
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
        // has 2.7× its chord of cloth under it (measured; none elsewhere above 1.7×).
        let cl = cage.cloth_lengths(&g, &ct);
        let mut ratios: Vec<f32> = cl.iter().zip(&lens).map(|(&c, &l)| c / l).collect();
        assert!(
            ratios.iter().all(|&r| (1.0 - 1e-5..3.0).contains(&r)),
            "{name}: a cloth length below its chord or beyond 3×"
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
