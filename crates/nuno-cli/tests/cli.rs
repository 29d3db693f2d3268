//! The `nuno` binary end to end: demo, play, import-body, and their errors.

use std::process::Command;

fn nuno() -> Command {
    Command::new(env!("CARGO_BIN_EXE_nuno"))
}

#[test]
fn play_writes_posed_body_frames() {
    let out = nuno_testkit::scratch_dir("cli-play");
    let clip = nuno_testkit::shared_data("mocap/cmu-mb/09_11.bvh");
    let o = nuno()
        .args(["play", "--clip"])
        .arg(&clip)
        .args(["--seconds", "0.2", "--fps", "20", "--out"])
        .arg(&out)
        .output()
        .expect("runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("5 frames") && stdout.contains("CmuMotionBuilder"), "{stdout}");
    let (mesh, _) = nuno::mesh::obj::read_obj(&out.join("body_00004.obj"), Default::default()).expect("valid OBJ");
    assert_eq!(mesh.n_vertices(), 13_380);
}

#[test]
fn errors_name_the_problem() {
    let o = nuno().args(["play", "--clip", "/no/such.bvh"]).output().expect("runs");
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("/no/such.bvh"));
    let bad = nuno_testkit::scratch_dir("cli-bad").join("bad.bvh");
    std::fs::write(&bad, "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0\n").expect("writable");
    let o = nuno().args(["play", "--clip"]).arg(&bad).output().expect("runs");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("bad.bvh:4: unexpected end of file"), "{err}");
    let o = nuno().args(["play", "--body", "/no/body.glb", "--clip"]).arg(&bad).output().expect("runs");
    assert!(String::from_utf8_lossy(&o.stderr).contains("/no/body.glb"));
    // `gpu-check --frames 0` compared nothing and reported a match.
    let o = nuno().args(["gpu-check", "--frames", "0"]).output().expect("runs");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("--frames 0: nothing to compare"), "{err}");
    // `render --height 100000` aborted on a 30 GB image; `--view inf` said "Zero width
    // not allowed".
    let tri = bad.with_file_name("tri.obj");
    std::fs::write(&tri, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").expect("writable");
    for (args, says) in [
        (["--height", "100000"], "--height 100000 must be 16 to 4096 pixels"),
        (["--view", "inf"], "--view \"inf\": an azimuth must be a finite number of degrees"),
    ] {
        let png = tri.with_extension("png");
        let o = nuno().arg("render").arg(&tri).args(args).arg("--out").arg(&png).output().expect("runs");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains(says), "{args:?}: {err}");
    }
    for (flag, value, says) in [
        ("--forearms", "legs", "--forearms \"legs\": use sleeves or all"),
        ("--fit", "snug", "--fit \"snug\": use auto, as-modelled or out-of-body"),
        ("--blow-up", "ignore", "--blow-up \"ignore\": use restart or error"),
    ] {
        let o = nuno().args(["simulate", "--garment", "/unused.obj", "--clip", "/unused.bvh", flag, value]).output();
        let err = String::from_utf8_lossy(&o.expect("runs").stderr).into_owned();
        assert!(err.contains(says), "{err}");
    }
    // A `--seconds` of NaN used to run no frames and succeed, and `play` took a negative
    // one for zero.
    let clip = nuno_testkit::shared_data("mocap/cmu-mb/09_11.bvh");
    for cmd in [&["play"][..], &["simulate", "--garment", "/unused.obj"][..]] {
        for (arg, shown) in [("--seconds=nan", "NaN"), ("--seconds=-1", "-1")] {
            let o = nuno().args(cmd).arg("--clip").arg(&clip).arg(arg).output().expect("runs");
            let err = String::from_utf8_lossy(&o.stderr);
            let says = format!("--seconds {shown} must be a finite number >= 0");
            assert!(!o.status.success() && err.contains(&says), "{cmd:?} {arg}: {err}");
        }
    }
}

#[test]
fn demo_runs_without_data() {
    let out = nuno_testkit::scratch_dir("cli-demo");
    let o = nuno()
        .args(["demo", "--frames", "10", "--out"])
        .arg(&out)
        .env("NUNO_DATA", "/nonexistent")
        .output()
        .expect("runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("10 frames"));
}

#[test]
fn simulate_writes_coarse_and_detail_frames_and_render_draws_them() {
    let out = nuno_testkit::scratch_dir("cli-simulate");
    let skirt = nuno_testkit::shared_data("garments/makehuman-on-female/skirt_pencil_on_female.obj");
    let clip = nuno_testkit::shared_data("mocap/cmu-mb/02_01.bvh");
    let o = nuno()
        .args(["simulate", "--garment"])
        .arg(&skirt)
        .arg("--clip")
        .arg(&clip)
        .args(["--seconds", "0.0", "--every", "30", "--out"])
        .arg(&out)
        .output()
        .expect("runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("penetration") && stdout.contains("wrinkle"), "per-stage table: {stdout}");
    let detail = out.join("detail0_00030.obj");
    let text = std::fs::read_to_string(&detail).expect("detail frame written");
    assert!(text.lines().any(|l| l.starts_with("vn ")), "detail OBJ carries shading normals");
    let (mesh, _) = nuno::mesh::obj::read_obj(&detail, Default::default()).expect("valid OBJ");
    let (coarse, _) = nuno::mesh::obj::read_obj(&out.join("coarse0_00030.obj"), Default::default()).expect("OBJ");
    assert!(
        mesh.n_vertices() > 20 * coarse.n_vertices(),
        "{} detail vs {} coarse",
        mesh.n_vertices(),
        coarse.n_vertices()
    );
    // The detail surface is lit with its shading normals; `--flat` shades its faces.
    let render = |name: &str, extra: &[&str]| {
        let png = out.join(name);
        let o = nuno()
            .arg("render")
            .arg(out.join("body_00030.obj"))
            .arg(&detail)
            .arg("--out")
            .arg(&png)
            .args(["--height", "200"])
            .args(extra)
            .output()
            .expect("runs");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(std::fs::metadata(&png).expect("png written").len() > 1000);
        png
    };
    let (png, flat) = (render("frame.png", &[]), render("frame_flat.png", &["--flat"]));
    let read = |p: &std::path::Path| std::fs::read(p).expect("png written");
    assert_ne!(read(&png), read(&flat), "smooth and flat shading differ");
    let o =
        nuno().args(["simulate", "--garment"]).arg(&skirt).arg("--clip").arg(&clip).args(["--write", "all"]).output();
    let err = String::from_utf8_lossy(&o.expect("runs").stderr).into_owned();
    assert!(err.contains("--write \"all\""), "{err}");
}

#[test]
fn simulate_steps_several_garments_in_parallel() {
    let out = nuno_testkit::scratch_dir("cli-parallel");
    let garment = |name: &str| nuno_testkit::shared_data(&format!("garments/makehuman-on-female/{name}"));
    let o = nuno()
        .args(["simulate", "--garment"])
        .arg(garment("skirt_pencil_on_female.obj"))
        .arg("--garment")
        .arg(garment("blouse_longsleeve_on_female.obj"))
        .arg("--clip")
        .arg(nuno_testkit::shared_data("mocap/cmu-mb/02_01.bvh"))
        .args(["--seconds", "0.0", "--every", "0", "--coarse-only", "--parallel", "--out"])
        .arg(&out)
        .output()
        .expect("runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    // The stage times are summed over the threads; the wall line is the frame's.
    assert!(stdout.contains("wall") && stdout.contains("60 frames"), "{stdout}");
    // The blouse is modelled partly inside the body; the run says so and what to do.
    let stderr = String::from_utf8_lossy(&o.stderr);
    let blouse = stderr.lines().find(|l| l.starts_with("blouse_longsleeve_on_female")).expect("a line per garment");
    assert!(
        blouse.contains("particles lie inside the body at rest") && blouse.contains("--fit out-of-body"),
        "{blouse}"
    );
}
