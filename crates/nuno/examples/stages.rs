//! Per-stage table for the benchmark scene (300-particle long skirt, sway).
use nuno::*;
fn main() {
    let body = nuno::assets::default_body().unwrap();
    let motion = nuno::motion::sway(&body).unwrap();
    let mut spec = GarmentSpec::new("long skirt", nuno::assets::default_garment().unwrap());
    spec.cage = CageChoice::Vertices(300);
    let mut s = Scene::new(
        body,
        MotionSource::Direct(motion),
        vec![spec],
        SceneParams { playback: nuno::body::motion::Playback::Loop, ..Default::default() },
    )
    .unwrap();
    for _ in 0..90 {
        s.step(1.0 / 60.0).unwrap();
    }
    let mut t = StageTable::default();
    for _ in 0..300 {
        t.push(&s.step(1.0 / 60.0).unwrap());
    }
    println!("{t}");
}
