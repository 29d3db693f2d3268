use nuno::body::bvh::Bvh;
use nuno::mesh::LengthUnit;
use nuno::mesh::obj::{ObjReadOptions, read_obj};
use nuno::{GarmentSpec, MotionSource, Scene, SceneParams};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let garment = args.get(1).cloned().unwrap_or("blouse_longsleeve_on_female.obj".into());
    let clip = args.get(2).cloned().unwrap_or("02_01".into());
    let seconds: f64 = args.get(3).map(|s| s.parse().unwrap()).unwrap_or(2.0);
    let body = nuno::assets::default_body()?;
    let c = Bvh::read(std::path::Path::new(&format!("/work/shared/data/mocap/cmu-mb/{clip}.bvh")))?
        .to_clip(Default::default())?;
    let (g, _) = read_obj(
        std::path::Path::new(&format!("/work/shared/data/garments/makehuman-on-female/{garment}")),
        ObjReadOptions { unit: LengthUnit::Decimetre },
    )?;
    let params = SceneParams::default();
    let frames = ((seconds + f64::from(params.blend_in_s)) * 60.0) as usize;
    let mut scene =
        Scene::new(body, MotionSource::Retargeted(c, Default::default()), vec![GarmentSpec::new(&garment, g)], params)?;
    for f in 0..frames {
        scene.step(1.0 / 60.0)?;
        if f % 2 != 1 {
            continue;
        }
        let depths = scene.detail_penetration(0);
        let gm = &scene.garments()[0];
        let ds = gm.detail_surface().unwrap();
        let tess = ds.tessellation();
        for (d, &dep) in depths.iter().enumerate() {
            if dep > 0.002 {
                let cl = ds.clearances().iter().find(|c| c.vertex as usize == d);
                let (t, _) = tess.owner(d);
                println!(
                    "f {f} d {d} depth {:.1} mm h {:.1} floor {:.1} base {:.1} clear {:?} owner {t} edge {:?} coarse {}",
                    1e3 * dep,
                    1e3 * ds.heights()[d],
                    1e3 * ds.floors()[d],
                    1e3 * ds.base_distances()[d],
                    cl.map(|c| (1e3 * c.height_m, 1e3 * c.offset.norm())),
                    tess.edge_of(d),
                    d < tess.n_coarse()
                );
            }
        }
    }
    Ok(())
}
