//! Parity goldens of the canonical scenes: where the sheet ends up after 2 s with each
//! integrator at the default settings. Deterministic; tolerances in
//! testdata/golden/TOLERANCES; re-bless only with `cargo xtask golden --bless`.

use nuno_coarse::scenes::{self, SceneConfig, SceneKind};
use nuno_coarse::{IntegratorKind, Material, SimParams};

#[test]
fn golden_canonical_scenes() {
    let mut values = Vec::new();
    for kind in SceneKind::ALL {
        for integrator in IntegratorKind::ALL {
            let config = SceneConfig::with_particles(kind, 289);
            let params = SimParams::for_integrator(integrator);
            let mut scene = scenes::build(&config, &Material::default(), &params).expect("builds");
            let mut max_strain = 0.0f32;
            for _ in 0..120 {
                max_strain = max_strain.max(scene.cloth.step(1.0 / 60.0, &mut scene.hook).expect("stable").max_strain);
            }
            let x = &scene.cloth.state().x;
            let key = |what: &str| format!("coarse.{}.{}.{what}", kind.name(), integrator.name());
            let n = x.len();
            for (what, p) in [("centre", x[n / 2]), ("corner_far", x[n - 1])] {
                for (axis, c) in ["x", "y", "z"].iter().zip(p.iter()) {
                    values.push((key(&format!("{what}.{axis}")), f64::from(*c)));
                }
            }
            let e = scene.cloth.model().energy(scene.cloth.state(), params.gravity_m_per_s2);
            values.push((key("energy_j"), f64::from(e.total_j())));
            values.push((key("max_strain"), f64::from(max_strain)));
        }
    }
    nuno_testkit::golden_values("coarse_scenes.txt", &values);
}
