//! The embedded demo runs with no data files and settles on the sphere.

use nuno::Stage;
use nuno::demo::SphereDemo;

#[test]
fn sphere_demo_drapes_and_writes_frames() {
    let out = nuno_testkit::scratch_dir("sphere-demo");
    let demo = SphereDemo { frames: 120, out_dir: Some(out.clone()), ..Default::default() };
    let mut seen = 0;
    let run = demo.run(|_| seen += 1).expect("runs");
    assert_eq!(seen, 120);
    assert_eq!(run.files.len(), 121, "sphere + one OBJ per frame");
    assert!(run.files.iter().all(|f| f.exists()));
    // Draped: the centre rests on top of the sphere (centre 0.35, radius 0.35), the
    // corners hang below its equator, nothing is inside it or below the floor.
    let p = &run.final_positions;
    let centre = p[p.len() / 2];
    assert!((centre.y - 0.70).abs() < 0.02, "centre at {}", centre.y);
    assert!(p[0].y < 0.35, "corner hangs at {}", p[0].y);
    for x in p {
        let d = (x - nuno::mesh::Vec3::new(0.0, 0.35, 0.0)).norm();
        assert!(d >= 0.35 - 1e-4 && x.y >= -1e-5, "particle inside the sphere or floor: {x:?}");
    }
    assert_eq!(run.table.frames(), 120);
    assert!(run.table.mean_ms(Stage::Integrate) > 0.0 && run.table.mean_ms(Stage::Collide) > 0.0);
    let table = run.table.to_string();
    assert!(table.contains("integrate") && table.contains("collide") && table.contains("120 frames"), "{table}");
}

#[test]
fn sphere_demo_refuses_absurd_particle_counts() {
    for particles in [0, 8, nuno::demo::MAX_DEMO_PARTICLES + 1, u32::MAX] {
        let demo = SphereDemo { particles, frames: 1, ..Default::default() };
        let Err(e) = demo.run(|_| ()) else { panic!("{particles} particles accepted") };
        assert!(e.to_string().contains(&format!("particles = {particles}")), "{e}");
    }
    let smallest = SphereDemo { particles: 9, frames: 1, ..Default::default() };
    assert_eq!(smallest.run(|_| ()).expect("runs").final_positions.len(), 9);
}
