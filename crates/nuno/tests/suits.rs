//! Two-piece garments (the shared MakeHuman suits: a top over trousers, shorts or a
//! skirt) on the default body: each piece hangs on the body by its own top loop, and
//! no closure ties one piece to the other.

mod common;

use nuno::{MotionSource, Scene, SceneParams};

/// Only the garment's highest loop used to be attached (the top's neck): the bottom
/// hung on collision and friction alone, slid, and tore at the hips (CMU 02_01, 2 s:
/// the casual suit 02's peak strain 322% then, 110% now).
#[test]
fn each_piece_of_a_suit_hangs_by_its_own_top_loop() {
    for name in
        ["female_casualsuit01_on_female.obj", "female_casualsuit02_on_female.obj", "female_elegantsuit01_on_female.obj"]
    {
        let spec = common::coarse_garment(name);
        let body = nuno::assets::default_body().expect("embedded body");
        let scene = Scene::new(body, MotionSource::Rest, vec![spec], SceneParams::default()).expect("builds");
        let g = &scene.garments()[0];
        let (piece, n_pieces) = g.cage_topology.components();
        assert_eq!(n_pieces, 2, "{name}: a top and a bottom");
        let x = &g.cage.mesh.positions;
        for p in 0..n_pieces {
            let attached: Vec<u32> =
                g.attached().iter().map(|&(v, _)| v).filter(|&v| piece[v as usize] as usize == p).collect();
            assert!(attached.len() >= 6, "{name}: piece {p} has {} attached particles", attached.len());
            // At the piece's top: within the attachment band of its highest particle.
            let top = (0..x.len()).filter(|&v| piece[v] as usize == p).map(|v| x[v].y).fold(f32::MIN, f32::max);
            assert!(attached.iter().all(|&v| x[v as usize].y > top - 0.10), "{name}: piece {p} attached below its top");
        }
        // Closures close openings within a piece: the casual suit 01's T-shirt hem lies
        // within 15 mm of its trousers' waistband along 10 cm, and was tied to it (3
        // pairs). The elegant suit's blouse keeps its buttoned front.
        assert!(
            g.closures.iter().all(|&[a, b]| piece[a as usize] == piece[b as usize]),
            "{name}: a closure ties two pieces"
        );
        assert_eq!(!g.closures.is_empty(), name.contains("elegantsuit"), "{name}: {} closure pairs", g.closures.len());
    }
}
