//! `nuno gpu-check` end to end: the GPU's surface (PN evaluation, eq. 2, shading
//! normals) against the CPU pipeline's on the embedded try-on scene and on a real
//! garment and clip, and drawn (`draw.wgsl` against its twin). Skips without an adapter; fails without one under
//! `NUNO_REQUIRE_GPU=1`.

use std::process::Command;

fn gpu_check(test: &str, args: &[&str]) -> Option<String> {
    // The adapter check runs here, so a missing one skips (or fails) like every GPU test.
    nuno_gpu::require_gpu(test)?;
    let out = Command::new(env!("CARGO_BIN_EXE_nuno")).arg("gpu-check").args(args).output().expect("runs nuno");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(out.status.success(), "{test}: {stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    eprintln!("{stdout}");
    Some(stdout)
}

#[test]
fn the_gpu_surface_matches_the_cpu_pipeline_on_the_embedded_scene() {
    let Some(out) = gpu_check("the_gpu_surface_matches_the_cpu_pipeline_on_the_embedded_scene", &["--frames", "20"])
    else {
        return;
    };
    assert!(out.contains("long skirt: 17352 detail vertices, 20 frames"), "{out}");
    assert!(out.contains("long skirt: drawn on the GPU against the CPU every 10 frames"), "{out}");
    assert!(out.contains("GPU matches CPU"), "{out}");
}

#[test]
fn the_gpu_surface_matches_the_cpu_pipeline_on_real_pants() {
    let garment = nuno_testkit::shared_data("garments/makehuman-on-female/pants_on_female.obj");
    let clip = nuno_testkit::shared_data("mocap/cmu-mb/02_01.bvh");
    let args =
        ["--frames", "70", "--garment", garment.to_str().expect("utf-8"), "--clip", clip.to_str().expect("utf-8")];
    let Some(out) = gpu_check("the_gpu_surface_matches_the_cpu_pipeline_on_real_pants", &args) else { return };
    assert!(out.contains("pants_on_female: 13430 detail vertices, 70 frames"), "{out}");
    assert!(out.contains("pants_on_female: drawn on the GPU against the CPU every 10 frames"), "{out}");
    assert!(out.contains("GPU matches CPU"), "{out}");
}

#[test]
fn the_tolerance_decides_the_exit_status() {
    if nuno_gpu::require_gpu("the_tolerance_decides_the_exit_status").is_none() {
        return;
    }
    let run =
        |args: &[&str]| Command::new(env!("CARGO_BIN_EXE_nuno")).arg("gpu-check").args(args).output().expect("runs");
    // Zero tolerance: the run fails exactly when some normal differs at all (on
    // lavapipe they differ by ~1e-7: the GPU fuses multiply-adds).
    let out = run(&["--frames", "5", "--normal-tolerance", "0"]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let within: f32 = stdout
        .split("normals within ")
        .nth(1)
        .and_then(|s| s.split(';').next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("a normal difference is reported: {stdout}"));
    assert_eq!(out.status.success(), within == 0.0, "{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    if !out.status.success() {
        assert!(String::from_utf8_lossy(&out.stderr).contains("differ beyond"));
    }
    // A tolerance that is not a length is refused, naming the option.
    let out = run(&["--frames", "5", "--position-tolerance=-1"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--position-tolerance"), "names the option");
    let out = run(&["--frames", "5", "--pixel-tolerance", "2"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--pixel-tolerance 2: must be a share"), "names the option");
}
