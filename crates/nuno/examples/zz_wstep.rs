use nuno::{CageChoice, GarmentSpec, MotionSource, Scene, SceneParams};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let body = nuno::assets::default_body()?;
    let motion = nuno::motion::sway(&body)?;
    let mut spec = GarmentSpec::new("long skirt", nuno::assets::default_garment()?);
    spec.cage = CageChoice::Vertices(322);
    let params = SceneParams { playback: nuno::body::motion::Playback::Loop, ..Default::default() };
    let mut scene = Scene::new(body, MotionSource::Direct(motion), vec![spec], params)?;
    for _ in 0..90 {
        scene.step(1.0 / 60.0)?;
    }
    let mut recs = Vec::new();
    for _ in 0..40 {
        let before = scene.garments()[0].detail_surface().unwrap().wrinkles().clone();
        scene.step(1.0 / 60.0)?;
        let g = &scene.garments()[0];
        let ds = g.detail_surface().unwrap();
        let mut stress = Vec::new();
        g.cloth.model().compression_tensors(g.positions(), ds.params().stretch_weight, &mut stress);
        recs.push((before, ds.pn().clone(), stress, ds.floors().to_vec()));
    }
    let g = &scene.garments()[0];
    let ds = g.detail_surface().unwrap();
    let (tess, wp) = (ds.tessellation(), ds.params().wrinkle.clone());
    let mut times = Vec::new();
    let mut check = 0.0f64;
    let mut stime = Vec::new();
    for rep in 0..15 {
        let mut t = 0.0;
        let mut ts = 0.0;
        for (before, pn, stress, floor) in &recs {
            let mut w = before.clone();
            let t0 = Instant::now();
            w.step(tess, pn, stress, floor, 1.0 / 60.0, &wp)?;
            t += t0.elapsed().as_secs_f64();
            let t1 = Instant::now();
            w.shade(tess, pn, &wp);
            ts += t1.elapsed().as_secs_f64();
            if rep == 0 {
                let mut hsh = check.to_bits();
                for v in w
                    .heights()
                    .iter()
                    .copied()
                    .chain(w.normals().iter().flat_map(|n| [n.x, n.y, n.z]))
                    .chain(w.positions().iter().flat_map(|n| [n.x, n.y, n.z]))
                {
                    hsh = (hsh ^ v.to_bits() as u64).wrapping_mul(0x100000001b3);
                }
                check = f64::from_bits(hsh >> 12);
            }
        }
        times.push(t * 1e3 / recs.len() as f64);
        stime.push(ts * 1e3 / recs.len() as f64);
    }
    times.sort_by(|a, b| a.partial_cmp(b).unwrap());
    stime.sort_by(|a, b| a.partial_cmp(b).unwrap());
    println!("step median {:.4} ms min {:.4}  shade median {:.4}  check {:e}", times[7], times[0], stime[7], check);
    Ok(())
}
