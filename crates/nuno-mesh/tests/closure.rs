//! Closures: the two edges of an opening that nearly meet are paired
//! (`Topology::closure_pairs`), on a synthetic slit tube and on the shared garments.

use nuno_mesh::obj::{ObjReadOptions, read_obj};
use nuno_mesh::{Face, LengthUnit, PolyMesh, Topology, Vec3};
use nuno_testkit::shared_data;

/// A tube of radius 0.1 m whose wall is cut along its length, the cut's edges `gap_m`
/// apart: `n_around` quads round, `n_along` along.
fn slit_tube(n_around: u32, n_along: u32, gap_m: f32) -> PolyMesh {
    let radius = 0.1f32;
    let open = gap_m / radius;
    let cols = n_around + 1;
    let mut m = PolyMesh::default();
    for k in 0..=n_along {
        for j in 0..cols {
            let a = (std::f32::consts::TAU - open) * j as f32 / n_around as f32;
            m.positions.push(Vec3::new(radius * a.cos(), 0.4 * k as f32 / n_along as f32, radius * a.sin()));
        }
    }
    for k in 0..n_along {
        for j in 0..n_around {
            let v = |j: u32, k: u32| k * cols + j;
            m.faces.push(Face::Quad([v(j, k), v(j + 1, k), v(j + 1, k + 1), v(j, k + 1)]));
        }
    }
    m
}

#[test]
fn the_edges_of_a_slit_are_paired_row_by_row() {
    let m = slit_tube(16, 5, 0.008);
    let topo = Topology::new(&m).expect("manifold");
    let pairs = topo.closure_pairs(&m.positions, 0.015);
    let cols = 17;
    let expected: Vec<[u32; 2]> = (0..=5).map(|k| [k * cols, k * cols + 16]).collect();
    assert_eq!(pairs, expected);
    // A wider gap than allowed, or a closed tube, has none.
    assert!(topo.closure_pairs(&m.positions, 0.006).is_empty());
    let tube = nuno_mesh::shapes::tube(16, 5, 0.1, 0.4);
    let t = Topology::new(&tube).expect("manifold");
    assert!(t.closure_pairs(&tube.positions, 0.015).is_empty(), "a hem's own neighbours are never paired");
}

#[test]
fn only_the_buttoned_garments_have_long_closures() {
    for (file, buttoned) in [
        ("garments/makehuman-on-female/blouse_longsleeve_on_female.obj", true),
        // Its T-shirt's hem lies within 15 mm of its trousers' waistband along 10 cm:
        // two pieces, layered, not an opening (it read as buttoned before closures
        // were kept within a piece).
        ("garments/makehuman-on-female/female_casualsuit01_on_female.obj", false),
        ("garments/makehuman-on-female/female_elegantsuit01_on_female.obj", true),
        ("garments/makehuman-on-female/pants_on_female.obj", false),
        ("garments/makehuman-on-female/skirt_pencil_on_female.obj", false),
        ("garments/makehuman-on-female/helper-skirt_on_female.obj", false),
        ("garments/makehuman-on-female/tshirt_on_female.obj", false),
    ] {
        let (mut m, _) = read_obj(&shared_data(file), ObjReadOptions { unit: LengthUnit::Decimetre })
            .unwrap_or_else(|e| panic!("{file}: {e}"));
        m.orient_consistently().unwrap_or_else(|e| panic!("{file}: {e}"));
        let topo = Topology::new(&m).unwrap_or_else(|e| panic!("{file}: {e}"));
        let pairs = topo.closure_pairs(&m.positions, 0.015);
        // The extent of the paired stretch of boundary: a placket runs the length of
        // the front; the pencil skirt's back vent (two pairs) is a few centimetres.
        let ends: Vec<Vec3> = pairs.iter().map(|&[a, _]| m.positions[a as usize]).collect();
        let extent = ends.iter().flat_map(|p| ends.iter().map(move |q| (p - q).norm())).fold(0.0f32, f32::max);
        eprintln!("{file}: {} closure pairs over {extent:.3} m", pairs.len());
        assert_eq!(extent > 0.10, buttoned, "{file}: {} pairs over {extent} m", pairs.len());
        for [a, b] in pairs {
            let d = (m.positions[a as usize] - m.positions[b as usize]).norm();
            assert!(d <= 0.015, "{file}: pair {a}–{b} {d} m apart");
        }
    }
}
