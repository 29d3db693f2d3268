//! The two body sources (glTF, MPFB) load, agree with each other, and survive bad input;
//! the compact format round-trips.

use nuno_body::gltf_load::load_gltf;
use nuno_body::mpfb::{MpfbSource, load_mpfb};
use nuno_body::{Body, BodyPoser, format};
use nuno_testkit::shared_data;

fn glb() -> Body {
    load_gltf(&shared_data("body/derived/hm08_female_cmu_mb.glb")).expect("glb loads")
}

fn mpfb() -> Body {
    load_mpfb(&MpfbSource::female_cmu(&shared_data("body/hm08-mpfb2"))).expect("mpfb builds")
}

/// Largest distance from a point of `a` to its nearest point of `b` (grid hashing).
fn max_nearest_distance(a: &[nuno_body::Vec3], b: &[nuno_body::Vec3]) -> f32 {
    use std::collections::HashMap;
    let cell = 0.01f32;
    let key =
        |p: &nuno_body::Vec3| ((p.x / cell).floor() as i32, (p.y / cell).floor() as i32, (p.z / cell).floor() as i32);
    let mut grid: HashMap<(i32, i32, i32), Vec<usize>> = HashMap::new();
    for (i, p) in b.iter().enumerate() {
        grid.entry(key(p)).or_default().push(i);
    }
    let mut worst = 0.0f32;
    for p in a {
        let (x, y, z) = key(p);
        let mut best = f32::INFINITY;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    for &i in grid.get(&(x + dx, y + dy, z + dz)).into_iter().flatten() {
                        best = best.min((b[i] - p).norm());
                    }
                }
            }
        }
        worst = worst.max(best);
    }
    worst
}

#[test]
fn gltf_body_is_as_documented() {
    let b = glb();
    assert_eq!(b.skin.rest.n_vertices(), 13_380);
    assert_eq!(b.skin.rest.face_counts(), (26_756, 0));
    assert_eq!(b.skeleton.len(), 31);
    assert!((b.floor_y() + 0.82).abs() < 0.01, "feet at y = {}", b.floor_y());
    assert!((1.55..1.65).contains(&b.height_m()), "{} m", b.height_m());
}

#[test]
fn mpfb_body_matches_the_gltf_rest_shape() {
    let (g, m) = (glb(), mpfb());
    assert_eq!(m.skin.rest.n_vertices(), 13_380);
    assert_eq!(m.skin.rest.face_counts(), (0, 13_378));
    let mut names_g: Vec<&String> = g.skeleton.names().iter().collect();
    let mut names_m: Vec<&String> = m.skeleton.names().iter().collect();
    names_g.sort();
    names_m.sort();
    assert_eq!(names_g, names_m, "same 31 CMU-named bones");
    for (j, n) in g.skeleton.names().iter().enumerate() {
        let k = m.skeleton.find(n).expect("same names");
        let d = (g.skeleton.rest_position(j) - m.skeleton.rest_position(k)).norm();
        assert!(d < 1e-4, "joint {n} differs by {d} m");
    }
    // Blender reordered the vertices, so compare the surfaces as point sets.
    let d1 = max_nearest_distance(&g.skin.rest.positions, &m.skin.rest.positions);
    let d2 = max_nearest_distance(&m.skin.rest.positions, &g.skin.rest.positions);
    assert!(d1 < 1e-4 && d2 < 1e-4, "rest shapes differ by {d1} / {d2} m");
    assert!(m.rest_tails.iter().all(Option::is_some), "MPFB knows every bone's tail");
}

#[test]
fn rest_pose_skins_to_the_rest_shape() {
    for body in [glb(), mpfb()] {
        let mut poser = BodyPoser::default();
        poser.pose(&body, &body.skeleton.rest_pose());
        let worst =
            poser.positions().iter().zip(&body.skin.rest.positions).map(|(a, b)| (a - b).norm()).fold(0.0, f32::max);
        assert!(worst < 1e-5, "{}: {worst}", body.name);
        // Normals point outward: the mean of normal · (p − centroid) is positive.
        let c = body.skin.rest.positions.iter().sum::<nuno_body::Vec3>() / 13_380.0;
        let out: f32 = poser.positions().iter().zip(poser.normals()).map(|(p, n)| n.dot(&(p - c))).sum();
        assert!(out > 0.0);
        // Positions alone: the same positions, to the bit, and the normals untouched.
        let mut bent = body.skeleton.rest_pose();
        bent.local_rotations[1] = nalgebra::UnitQuaternion::from_euler_angles(0.4, 0.2, 0.0);
        let mut alone = poser.clone();
        poser.pose(&body, &bent);
        alone.pose_positions(&body, &bent);
        assert_eq!(alone.positions(), poser.positions(), "{}", body.name);
        assert_ne!(alone.normals(), poser.normals(), "{}: normals of the rest pose kept", body.name);
    }
}

#[test]
fn compact_format_round_trips_and_rejects_corruption() {
    let body = mpfb();
    let bytes = format::to_bytes(&body);
    assert!(bytes.len() < 700_000, "compact: {} bytes", bytes.len());
    let back = format::from_bytes(&bytes, "mem.nbody".as_ref()).expect("reads back");
    assert_eq!(back.skeleton.names(), body.skeleton.names());
    assert_eq!(back.skin.rest.faces, body.skin.rest.faces);
    assert_eq!(back.skin.joints, body.skin.joints);
    // Weights are stored in 1/65535 steps, the rounding remainder folded into the
    // largest: each moves by at most three steps (4.6e-5).
    for (a, b) in back.skin.weights.iter().zip(&body.skin.weights) {
        for k in 0..4 {
            assert!((a[k] - b[k]).abs() < 5e-5, "{a:?} vs {b:?}");
        }
    }
    assert_eq!(back.skin.rest.positions, body.skin.rest.positions);
    // Corrupt the decompressed stream at many offsets: always an error naming the file, never a panic.
    let mut raw = Vec::new();
    std::io::Read::read_to_end(&mut flate2::read::GzDecoder::new(&bytes[..]), &mut raw).expect("gzip");
    for k in 0..64 {
        let at = (k * 104_729) % raw.len();
        for cut in [true, false] {
            let mut bad = raw.clone();
            if cut {
                bad.truncate(at);
            } else {
                bad[at] ^= 0xA5;
                bad[(at + 1) % raw.len()] ^= 0xFF;
            }
            let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
            std::io::Write::write_all(&mut gz, &bad).expect("in memory");
            let bad = gz.finish().expect("in memory");
            if let Err(e) = format::from_bytes(&bad, "bad.nbody".as_ref()) {
                assert!(e.to_string().starts_with("bad.nbody"), "{e}");
            }
        }
    }
    assert!(format::from_bytes(b"not gzip", "x.nbody".as_ref()).is_err());
}

#[test]
fn broken_gltf_is_an_error() {
    let bytes = std::fs::read(shared_data("body/derived/hm08_female_cmu_mb.glb")).expect("readable");
    let dir = nuno_testkit::scratch_dir("broken-glb");
    for (k, cut) in [12usize, 100, 5_000, bytes.len() / 2, bytes.len() - 10].into_iter().enumerate() {
        let p = dir.join(format!("cut{k}.glb"));
        std::fs::write(&p, &bytes[..cut]).expect("writable");
        let e = load_gltf(&p).expect_err("truncated");
        assert!(e.to_string().contains(&p.display().to_string()), "{e}");
    }
}

#[test]
fn malformed_mpfb_inputs_name_the_problem() {
    let dir = nuno_testkit::scratch_dir("bad-mpfb");
    let mut src = MpfbSource::female_cmu(&shared_data("body/hm08-mpfb2"));
    let bad_rig = dir.join("rig.json");
    std::fs::write(&bad_rig, r#"{"Hips": {"parent": "", "head": {"strategy": "CUBE", "cube_name": "joint-nowhere"}, "tail": {"strategy": "VERTEX", "vertex_index": 1}}}"#).expect("writable");
    src.rig = bad_rig;
    let e = load_mpfb(&src).expect_err("missing cube");
    assert!(e.to_string().contains("joint-nowhere"), "{e}");
    let mut src = MpfbSource::female_cmu(&shared_data("body/hm08-mpfb2"));
    let bad_target = dir.join("t.target.gz");
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    std::io::Write::write_all(&mut gz, b"0 0.1 0.2 0.3\n1 0.1 oops 0.3\n").expect("in memory");
    std::fs::write(&bad_target, gz.finish().expect("in memory")).expect("writable");
    src.targets = vec![(bad_target, 1.0)];
    let e = load_mpfb(&src).expect_err("bad target");
    assert!(e.to_string().contains("line 2"), "{e}");
}
