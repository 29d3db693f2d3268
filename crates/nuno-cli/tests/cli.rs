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
    let (mesh, obj) = nuno::mesh::obj::read_obj(&out.join("body_00004.obj"), Default::default()).expect("valid OBJ");
    assert_eq!(mesh.n_vertices(), 13_380);
    // The same frames as PLY: the same positions to the bit, and the normals.
    let o = nuno()
        .args(["play", "--clip"])
        .arg(&clip)
        .args(["--seconds", "0.2", "--fps", "20", "--format", "ply", "--out"])
        .arg(&out)
        .output()
        .expect("runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (ply, report) = nuno::mesh::ply::read_ply(&out.join("body_00004.ply"), Default::default()).expect("PLY");
    assert_eq!(ply.positions, mesh.positions);
    assert_eq!(ply.faces, mesh.faces);
    assert!(report.vertex_normals.iter().zip(&obj.vertex_normals).all(|(a, b)| (a - b).norm() < 1e-6));
    assert_eq!(report.vertex_normals.len(), 13_380);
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
        (["--gpu", "--height=3000"], "the GPU draws at most 2048 pixels a side"),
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
        ("--cage", "3", "--cage \"3\": use auto, own or a particle count of at least 4"),
        ("--segments", "0", "--segments 0 must be 1 to 32 segments per coarse edge"),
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
    // The same frames as PLY, for both scenes: the same positions to the bit.
    for (scene, stem) in [("tryon", "detail0_00009"), ("sphere", "cloth_00009")] {
        let run = |format: &str| {
            let dir = out.join(format!("{scene}-{format}"));
            let o = nuno()
                .args(["demo", "--frames", "10", "--scene", scene, "--format", format, "--out"])
                .arg(&dir)
                .env("NUNO_DATA", "/nonexistent")
                .output()
                .expect("runs");
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            dir
        };
        let (obj, ply) = (run("obj"), run("ply"));
        let (a, _) = nuno::mesh::obj::read_obj(&obj.join(format!("{stem}.obj")), Default::default()).expect("OBJ");
        let (b, _) = nuno::mesh::ply::read_ply(&ply.join(format!("{stem}.ply")), Default::default()).expect("PLY");
        assert_eq!((a.positions, a.faces), (b.positions, b.faces), "{scene}");
    }
    let o = nuno().args(["demo", "--frames", "1", "--format", "stl"]).output().expect("runs");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("--format \"stl\": use obj or ply"), "{err}");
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
    // `--gpu` draws the same frame with `draw.wgsl`: the same image but for pixels on
    // triangle edges (the rasteriser's fill rule) and rounding.
    if nuno_gpu::require_gpu("render --gpu").is_some() {
        for (cpu, args) in [(&png, &["--gpu"][..]), (&flat, &["--gpu", "--flat"][..])] {
            let gpu = render("frame_gpu.png", args);
            let (a, b) = (image::open(cpu).expect("png").to_rgb8(), image::open(&gpu).expect("png").to_rgb8());
            assert_eq!(a.dimensions(), b.dimensions());
            let differ =
                a.pixels().zip(b.pixels()).filter(|(p, q)| p.0.iter().zip(q.0).any(|(x, y)| x.abs_diff(y) > 2)).count();
            let n = (a.width() * a.height()) as usize;
            eprintln!("render {args:?}: {differ} of {n} pixels differ from the CPU's by more than 2/255");
            assert!(differ * 100 <= n, "{args:?}: {differ} of {n} pixels differ");
        }
    }
    // The speed–accuracy knobs: a coarser cage and fewer segments per edge, counted in
    // the garment's line.
    let counts = |extra: &[&str]| {
        let o = nuno()
            .args(["simulate", "--garment"])
            .arg(&skirt)
            .arg("--clip")
            .arg(&clip)
            .args(["--seconds", "0.0", "--every", "0"])
            .args(extra)
            .output()
            .expect("runs");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        let number_before = |word: &str| -> usize {
            let at = err.find(word).unwrap_or_else(|| panic!("{word:?} in {err}"));
            err[..at].split_whitespace().last().and_then(|n| n.parse().ok()).unwrap_or_else(|| panic!("{err}"))
        };
        (number_before(" particles"), number_before(" detail vertices"))
    };
    let (particles, detail) = counts(&[]);
    let (fewer, coarser) = counts(&["--cage", "150", "--segments", "3"]);
    assert!(fewer.abs_diff(150) <= 15 && fewer < particles, "{fewer} particles against {particles}");
    // 3 segments: 9 detail triangles per coarse one against 36.
    assert!(coarser * 3 < detail, "{coarser} detail vertices against {detail}");
    let o =
        nuno().args(["simulate", "--garment"]).arg(&skirt).arg("--clip").arg(&clip).args(["--write", "all"]).output();
    let err = String::from_utf8_lossy(&o.expect("runs").stderr).into_owned();
    assert!(err.contains("--write \"all\""), "{err}");
}

/// `--format ply` writes binary PLY frames that read back as the OBJ frames of the same
/// run do (the same positions to the bit, the same faces, the detail surface's shading
/// normals), and `render` draws them; a garment may itself be a PLY file.
#[test]
fn simulate_writes_ply_frames_that_match_its_obj_frames() {
    let out = nuno_testkit::scratch_dir("cli-simulate-ply");
    let skirt = nuno_testkit::shared_data("garments/makehuman-on-female/skirt_pencil_on_female.obj");
    let clip = nuno_testkit::shared_data("mocap/cmu-mb/02_01.bvh");
    let run = |garment: &std::path::Path, format: &str| {
        let dir = out.join(format);
        let o = nuno()
            .args(["simulate", "--garment"])
            .arg(garment)
            .arg("--clip")
            .arg(&clip)
            .args(["--seconds", "0.0", "--every", "30", "--format", format, "--out"])
            .arg(&dir)
            .output()
            .expect("runs");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        dir
    };
    let (obj, ply) = (run(&skirt, "obj"), run(&skirt, "ply"));
    for stem in ["body_00030", "coarse0_00030", "detail0_00030"] {
        let (a, ra) = nuno::mesh::obj::read_obj(&obj.join(format!("{stem}.obj")), Default::default()).expect("OBJ");
        let (b, rb) = nuno::mesh::ply::read_ply(&ply.join(format!("{stem}.ply")), Default::default()).expect("PLY");
        assert_eq!(a.positions, b.positions, "{stem}");
        assert_eq!(a.faces, b.faces, "{stem}");
        assert_eq!(ra.vertex_normals.len(), rb.vertex_normals.len(), "{stem}");
        assert!(ra.vertex_normals.iter().zip(&rb.vertex_normals).all(|(x, y)| (x - y).norm() < 1e-6), "{stem}");
    }
    let png = out.join("ply.png");
    let o = nuno()
        .arg("render")
        .arg(ply.join("body_00030.ply"))
        .arg(ply.join("detail0_00030.ply"))
        .arg("--out")
        .arg(&png)
        .args(["--height", "100"])
        .output()
        .expect("runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // The garment as PLY (decimetres, as the OBJ is): the same run.
    let (mesh, _) = nuno::mesh::obj::read_obj(&skirt, Default::default()).expect("OBJ");
    let as_ply = out.join("skirt_pencil_on_female.ply");
    let opts = nuno::mesh::ply::PlyWriteOptions::default();
    nuno::mesh::ply::write_ply_file(&as_ply, &mesh.positions, nuno::mesh::ply::PlyFaces::Mesh(&mesh.faces), opts)
        .expect("writes");
    let again = run(&as_ply, "ply");
    let read = |d: &std::path::Path| nuno::mesh::ply::read_ply(&d.join("coarse0_00030.ply"), Default::default());
    assert_eq!(read(&again).expect("PLY").0.positions, read(&ply).expect("PLY").0.positions);
    let o =
        nuno().args(["simulate", "--garment"]).arg(&skirt).arg("--clip").arg(&clip).args(["--format", "fbx"]).output();
    let err = String::from_utf8_lossy(&o.expect("runs").stderr).into_owned();
    assert!(err.contains("--format \"fbx\": use obj or ply"), "{err}");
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
