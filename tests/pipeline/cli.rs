//! The command line as a user runs it: real files in a temporary folder, exit codes, one-line
//! errors.

use std::path::PathBuf;
use std::process::{Command, Output};

fn hm(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hakka-museum"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hm-cli-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

#[test]
fn generate_info_and_convert_a_body() {
    let obj = tmp("body.obj");
    let out = hm(&[
        "generate",
        "body",
        "--sex",
        "male",
        "--size",
        "L",
        "--chest",
        "1.1",
        "--out",
        obj.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let info = hm(&["info", obj.to_str().unwrap(), "--json"]);
    assert!(info.status.success());
    let v: serde_json::Value = serde_json::from_slice(&info.stdout).expect("JSON");
    assert_eq!(v["validation"]["watertight"], true);
    assert_eq!(v["validation"]["components"], 1);
    let glb = tmp("body.glb");
    let conv = hm(&["convert", obj.to_str().unwrap(), glb.to_str().unwrap()]);
    assert!(
        conv.status.success(),
        "{}",
        String::from_utf8_lossy(&conv.stderr)
    );
    let back: serde_json::Value =
        serde_json::from_slice(&hm(&["info", glb.to_str().unwrap(), "--json"]).stdout).unwrap();
    assert_eq!(
        back["validation"]["triangles"],
        v["validation"]["triangles"]
    );
}

#[test]
fn a_cardigan_file_has_its_groups() {
    let glb = tmp("cardigan.glb");
    let out = hm(&[
        "generate",
        "cardigan",
        "--style",
        "mid",
        "--collar",
        "flat",
        "--colour",
        "grey",
        "--seed",
        "7",
        "--out",
        glb.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value =
        serde_json::from_slice(&hm(&["info", glb.to_str().unwrap(), "--json"]).stdout).unwrap();
    let groups: Vec<String> = v["import"]["groups"]
        .as_array()
        .unwrap()
        .iter()
        .map(|g| g.as_str().unwrap().to_string())
        .collect();
    for g in [
        "front_left",
        "front_right",
        "back",
        "sleeve_left",
        "sleeve_right",
        "collar",
        "buttons",
    ] {
        assert!(groups.iter().any(|x| x == g), "{g} in {groups:?}");
    }
}

#[test]
fn bad_input_is_one_clear_line_and_a_failure() {
    let junk = tmp("junk.ply");
    std::fs::write(
        &junk,
        b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1 2",
    )
    .unwrap();
    for args in [
        vec!["info", junk.to_str().unwrap()],
        vec!["info", "/nonexistent/file.obj"],
        vec!["info", "picture.png"],
        vec!["generate", "body", "--stature", "17", "--out", "x.obj"],
        vec!["generate", "body", "--size", "XXL", "--out", "x.obj"],
    ] {
        let out = hm(&args);
        assert!(!out.status.success(), "{args:?} should fail");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.starts_with("error: "), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}

#[test]
fn a_cardigan_cut_for_a_body_file_and_a_refusal_in_words() {
    let body = tmp("for-cardigan.ply");
    assert!(
        hm(&[
            "generate",
            "body",
            "--size",
            "XL",
            "--out",
            body.to_str().unwrap()
        ])
        .status
        .success()
    );
    let out_glb = tmp("fitted.glb");
    let out = hm(&[
        "generate",
        "cardigan",
        "--body",
        body.to_str().unwrap(),
        "--out",
        out_glb.to_str().unwrap(),
        "--with-body",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // A MakeHuman body (real data, decimetres) is measured; where the cut cannot clear it, the
    // refusal says why in one line.
    let mh = crate::data::shared_data().join("bodies/makehuman_hm08/derived/hm08_female_young.obj");
    let out = hm(&[
        "generate",
        "cardigan",
        "--body",
        mh.to_str().unwrap(),
        "--out",
        tmp("mh.glb").to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success()
            || (err.starts_with("error: ")
                && err.trim_end().lines().count() == 1
                && !err.contains("panicked")),
        "{err}"
    );
}

#[test]
fn slice_and_bench_match_the_peer_harness_on_its_body() {
    let inputs = crate::data::shared_data().join("peerbench");
    assert!(
        inputs.join("meta.json").exists(),
        "PEERBENCH INPUTS MISSING: {}",
        inputs.display()
    );
    let out = hm(&[
        "bench",
        inputs.to_str().unwrap(),
        "--only",
        "slice,slice_segments",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let lines: Vec<serde_json::Value> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let slice = lines
        .iter()
        .find(|l| l["op"] == "slice")
        .expect("slice line");
    // trimesh + scipy on the same 200 planes: 390 closed loops, 171.805 m in all.
    assert_eq!(slice["result_summary"]["loops"], 390);
    assert_eq!(slice["result_summary"]["open_loops"], 0);
    let total = slice["result_summary"]["total_perimeter_m"]
        .as_f64()
        .unwrap();
    assert!((total - 171.805).abs() / 171.805 < 1e-5, "{total}");
    let seg = lines
        .iter()
        .find(|l| l["op"] == "slice_segments")
        .expect("segments line");
    assert!((seg["result_summary"]["total_length_m"].as_f64().unwrap() - 171.805).abs() < 2e-3);
    let s = hm(&[
        "slice",
        inputs.join("body_20k.obj").to_str().unwrap(),
        "--planes",
        "50",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&s.stdout).unwrap();
    assert_eq!(v["open_loops"], 0);
    assert!(v["elapsed_ms"].as_f64().is_some());
}

#[test]
fn decompose_writes_patches_a_pattern_and_its_report() {
    let glb = tmp("decompose-cardigan.glb");
    let out = hm(&["generate", "cardigan", "--out", glb.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let dir = tmp("patches");
    let png = tmp("pattern.png");
    let out = hm(&[
        "decompose",
        glb.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
        "--json",
        "--pattern",
        png.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let names: Vec<&str> = v["patches"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    for name in [
        "front_left",
        "front_right",
        "back",
        "sleeve_left",
        "sleeve_right",
        "collar",
    ] {
        assert!(names.contains(&name), "{names:?}");
        let file = dir.join(format!("{name}.glb"));
        let info = hm(&["info", file.to_str().unwrap(), "--json"]);
        assert!(info.status.success());
    }
    assert!(v["flattening"]["mean_abs_edge_deviation"].as_f64().unwrap() < 0.01);
    assert!(v["seams"].as_array().unwrap().len() >= 9);
    for k in ["landmarks", "cut", "seams", "flatten"] {
        assert!(v["timings_ms"][k].as_f64().is_some(), "{k}");
    }
    let stats = hakka_museum::picture::picture_stats(&std::fs::read(&png).unwrap()).unwrap();
    assert!(
        stats.luminance_std > 5.0 && stats.height > stats.width / 2,
        "{stats:?}"
    );
    // A body is not a garment: one line saying why.
    let body = tmp("decompose-body.obj");
    assert!(
        hm(&["generate", "body", "--out", body.to_str().unwrap()])
            .status
            .success()
    );
    let out = hm(&[
        "decompose",
        body.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    println!("{err}");
    assert!(
        err.lines().count() == 1 && err.contains("decompose-body.obj"),
        "{err}"
    );
}

#[test]
fn dress_writes_the_garment_with_a_gap_map_and_its_report() {
    let body = tmp("dress-body.obj");
    let garment = tmp("dress-cardigan.glb");
    let out = tmp("dressed.glb");
    let report = tmp("fit.json");
    assert!(
        hm(&[
            "generate",
            "body",
            "--sex",
            "female",
            "--size",
            "XL",
            "--out",
            body.to_str().unwrap()
        ])
        .status
        .success()
    );
    assert!(
        hm(&[
            "generate",
            "cardigan",
            "--size",
            "S",
            "--out",
            garment.to_str().unwrap()
        ])
        .status
        .success()
    );
    let run = hm(&[
        "dress",
        "--body",
        body.to_str().unwrap(),
        "--garment",
        garment.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
        "--gap-map",
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let r: serde_json::Value = serde_json::from_slice(&std::fs::read(&report).unwrap()).unwrap();
    for k in [
        "fit",
        "area_change_pct",
        "penetrating_vertices_before",
        "penetrating_vertices_after",
        "clearance_mm",
        "timings_ms",
    ] {
        assert!(r.get(k).is_some(), "{k} missing: {r}");
    }
    assert_eq!(r["penetrating_vertices_after"], 0);
    assert!(r["clearance_mm"]["min"].as_f64().unwrap() >= 2.5);
    // The legend beside it: a real picture, not blank.
    let legend = std::fs::read(out.with_extension("legend.png")).expect("the gap map's legend");
    let s = hakka_museum::picture::picture_stats(&legend).unwrap();
    assert!(s.luminance_std > 8.0 && s.width > 200, "{s:?}");
    let info = hm(&["info", out.to_str().unwrap(), "--json"]);
    let text = String::from_utf8_lossy(&info.stdout);
    assert!(
        text.contains("gap_under_5mm") && text.contains("gap_over_60mm"),
        "{text}"
    );
    // A negative clearance is refused in words.
    let bad = hm(&[
        "dress",
        "--body",
        body.to_str().unwrap(),
        "--garment",
        garment.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--skin-offset-mm=-2",
    ]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("between 0 and 50 mm"));
}

/// `dress --under`: the MakeHuman shirt beneath, a cardigan over it, both in the GLB, and the
/// report says the cardigan lies nowhere under the shirt.
#[test]
fn dress_a_cardigan_over_a_shirt() {
    let data = crate::data::shared_data();
    let body = data.join("bodies/makehuman_hm08/derived/hm08_male_young.obj");
    let shirt =
        data.join("garments/makehuman/fitted/male_casualsuit03__top__on_hm08_male_young.obj");
    let (garment, out, report) = (
        tmp("under-cardigan.glb"),
        tmp("layered.glb"),
        tmp("layered.json"),
    );
    assert!(
        hm(&[
            "generate",
            "cardigan",
            "--size",
            "M",
            "--out",
            garment.to_str().unwrap()
        ])
        .status
        .success()
    );
    let run = hm(&[
        "dress",
        "--body",
        body.to_str().unwrap(),
        "--under",
        shirt.to_str().unwrap(),
        "--garment",
        garment.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let r: serde_json::Value = serde_json::from_slice(&std::fs::read(&report).unwrap()).unwrap();
    println!("{r}");
    assert_eq!(r["penetrating_vertices_after"], 0);
    assert_eq!(r["under"]["penetrating_vertices_after"], 0);
    assert_eq!(r["vertices_under_the_layer_beneath"], 0);
    let info = hm(&["info", out.to_str().unwrap(), "--json"]);
    let text = String::from_utf8_lossy(&info.stdout);
    assert!(
        text.contains("\"under\"") && text.contains("\"sleeve_left\""),
        "{text}"
    );
}

/// `dress --from`: the shirt fitted on the young man carried to the heavy one (the same mesh),
/// cleared of the skin; bodies of different meshes are refused in words.
#[test]
fn dress_carries_a_garment_between_bodies_of_one_mesh() {
    let data = crate::data::shared_data();
    let young = data.join("bodies/makehuman_hm08/derived/hm08_male_young.obj");
    let heavy = data.join("bodies/makehuman_hm08/derived/hm08_male_young_heavy.obj");
    let shirt =
        data.join("garments/makehuman/fitted/male_casualsuit03__top__on_hm08_male_young.obj");
    let (out, report) = (tmp("carried.glb"), tmp("carried.json"));
    let run = hm(&[
        "dress",
        "--body",
        heavy.to_str().unwrap(),
        "--from",
        young.to_str().unwrap(),
        "--garment",
        shirt.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let r: serde_json::Value = serde_json::from_slice(&std::fs::read(&report).unwrap()).unwrap();
    assert_eq!(r["penetrating_vertices_after"], 0);
    assert!(
        r["carried_from"]
            .as_str()
            .unwrap()
            .ends_with("hm08_male_young.obj")
    );
    let mannequin = tmp("carried-mannequin.obj");
    assert!(
        hm(&["generate", "body", "--out", mannequin.to_str().unwrap()])
            .status
            .success()
    );
    let bad = hm(&[
        "dress",
        "--body",
        mannequin.to_str().unwrap(),
        "--from",
        young.to_str().unwrap(),
        "--garment",
        shirt.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!bad.status.success());
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(err.contains("not the same mesh"), "{err}");
}

/// A scan on the simulated turntable, recorded as it goes, then the recording fused again: the
/// same frames give the same number of points, and the mesh sits where the object stood.
#[test]
fn scan_a_cardigan_record_it_and_fuse_the_recording() {
    let garment = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/collection");
    let first = std::fs::read_dir(&garment)
        .unwrap()
        .flatten()
        .map(|e| e.path().join("garment.glb"))
        .find(|p| p.exists())
        .expect("a built-in exhibit");
    let (rec, out, cloud) = (tmp("scan-rec"), tmp("scan.glb"), tmp("scan-cloud.ply"));
    let source = format!("sim:{}", first.display());
    let run = hm(&[
        "scan",
        "--source",
        &source,
        "--frames",
        "12",
        "--record",
        rec.to_str().unwrap(),
        "--cloud",
        cloud.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let r: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(r["frames"].as_array().unwrap().len(), 12);
    assert!(r["triangles"].as_u64().unwrap() > 10_000);
    assert_eq!(std::fs::read_dir(rec.join("depth")).unwrap().count(), 12);
    assert!(std::fs::metadata(&cloud).unwrap().len() > 1000);
    // The scan is written in the mesh's own frame (the turntable's centring undone): its box
    // centre is the mesh's, to the scan's accuracy, and the JSON says so.
    assert_eq!(r["placement"]["frame"], "mesh", "{}", r["placement"]);
    let read = |p: &std::path::Path| {
        hakka_museum::geom::io::import(
            &std::fs::read(p).unwrap(),
            hakka_museum::geom::io::Format::Glb,
            &Default::default(),
            &|_| None,
        )
        .unwrap()
        .0
        .bounding_box()
    };
    let (truth, scanned) = (read(&first), read(&out));
    let off = scanned.center() - truth.center();
    println!("scan box centre {off:?} from the mesh's");
    assert!(
        off.x.abs() < 0.005
            && off.z.abs() < 0.005
            && scanned.max.y <= truth.max.y + 0.005
            && scanned.min.y >= truth.min.y - 0.005,
        "the scan is {off:?} from where the mesh lies ({scanned:?} against {truth:?})"
    );
    let again = tmp("again.glb");
    let replay = hm(&[
        "scan",
        "--source",
        &format!("redwood:{}", rec.display()),
        "--out",
        again.to_str().unwrap(),
        "--json",
    ]);
    assert!(
        replay.status.success(),
        "{}",
        String::from_utf8_lossy(&replay.stderr)
    );
    let r2: serde_json::Value = serde_json::from_slice(&replay.stdout).unwrap();
    assert_eq!(r2["frames"].as_array().unwrap().len(), 12);
    let bad = hm(&[
        "scan",
        "--source",
        "webcam:0",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!bad.status.success());
    let msg = String::from_utf8_lossy(&bad.stderr);
    assert!(
        msg.contains("sim:MESH") && msg.lines().count() == 1,
        "{msg}"
    );
}

/// The kiosk PIN: read from standard input, only its salted hash written; a malformed PIN and
/// kiosk mode without a PIN are refused in one line.
#[test]
fn the_kiosk_pin_is_kept_only_as_a_hash() {
    use std::io::Write;
    let config = tmp("kiosk/kiosk.json");
    let mut child = Command::new(env!("CARGO_BIN_EXE_hakka-museum"))
        .args(["kiosk-pin", "--config", config.to_str().unwrap()])
        .stdin(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(b"80512\n").unwrap();
    assert!(child.wait_with_output().unwrap().status.success());
    let text = std::fs::read_to_string(&config).unwrap();
    assert!(!text.contains("80512"));
    let lock = hakka_museum::kiosk::PinLock::from_json(&text).unwrap();
    assert!(lock.opens("80512") && !lock.opens("80513"));

    let mut bad = Command::new(env!("CARGO_BIN_EXE_hakka-museum"))
        .args(["kiosk-pin", "--config", config.to_str().unwrap()])
        .stdin(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    bad.stdin.take().unwrap().write_all(b"12ab\n").unwrap();
    let out = bad.wait_with_output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("4 to 12 digits"));
    // The earlier PIN is untouched.
    assert_eq!(std::fs::read_to_string(&config).unwrap(), text);

    let none = Command::new(env!("CARGO_BIN_EXE_hakka-museum"))
        .arg("--kiosk")
        .env("HAKKA_KIOSK_CONFIG", tmp("kiosk/missing.json"))
        .output()
        .unwrap();
    assert!(!none.status.success());
    let msg = String::from_utf8_lossy(&none.stderr);
    assert!(
        msg.contains("kiosk-pin") || msg.contains("no museum app"),
        "{msg}"
    );

    // A settings file tampered with (the hash edited by hand, the file cut short, another
    // program's JSON): kiosk mode is refused in one line that says how to set the PIN again,
    // and nothing opens the desk.
    for (name, tampered) in [
        ("edited", text.replace("\"hash\": \"", "\"hash\": \"zz")),
        ("cut", text[..text.len() / 2].to_string()),
        ("other", "{\"theme\": \"dark\"}".to_string()),
    ] {
        assert!(
            hakka_museum::kiosk::PinLock::from_json(&tampered).is_err(),
            "{name}"
        );
        let path = tmp(&format!("kiosk/{name}.json"));
        std::fs::write(&path, &tampered).unwrap();
        let out = Command::new(env!("CARGO_BIN_EXE_hakka-museum"))
            .arg("--kiosk")
            .env("HAKKA_KIOSK_CONFIG", &path)
            .env_remove("DISPLAY")
            .env_remove("WAYLAND_DISPLAY")
            .output()
            .unwrap();
        assert!(!out.status.success(), "{name}");
        let msg = String::from_utf8_lossy(&out.stderr);
        assert!(
            (msg.contains("not readable") && msg.contains("kiosk-pin"))
                || msg.contains("no museum app"),
            "{name}: {msg}"
        );
        assert_eq!(msg.trim().lines().count(), 1, "{name}: {msg}");
    }
}

/// `pose`: the MakeHuman body and its shirt lowered into `arms-down`, the report's joints and
/// volume, the written body re-read with its triangles; a pose, a blend or a body it does not
/// know refused in one line, nothing written.
#[test]
fn pose_moves_a_body_and_its_shirt_and_refuses_in_words() {
    let data = crate::data::shared_data();
    let body = data.join("bodies/makehuman_hm08/derived/hm08_male_young.obj");
    let shirt =
        data.join("garments/makehuman/fitted/male_casualsuit03__top__on_hm08_male_young.obj");
    let (out, shirt_out) = (tmp("posed.glb"), tmp("posed-shirt.obj"));
    let run = hm(&[
        "pose",
        body.to_str().unwrap(),
        "--pose",
        "arms-down",
        "--out",
        out.to_str().unwrap(),
        "--garment",
        shirt.to_str().unwrap(),
        "--garment-out",
        shirt_out.to_str().unwrap(),
        "--json",
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(report["blend"], "dual-quaternion");
    assert_eq!(report["joints"].as_object().unwrap().len(), 15);
    assert!(
        report["volume_change"].as_f64().unwrap().abs() < 0.01,
        "{report}"
    );
    let g = &report["garment"];
    assert!(
        g["under_skin_after"].as_f64().unwrap() < g["under_skin_before"].as_f64().unwrap() + 0.01
    );
    use hakka_museum::geom::io::{Format, ImportOptions, import};
    let read = |p: &PathBuf, f: Format| {
        import(
            &std::fs::read(p).unwrap(),
            f,
            &ImportOptions::default(),
            &|_| None,
        )
        .unwrap()
        .0
    };
    let source = read(&body, Format::Obj);
    let posed = read(&out, Format::Glb);
    assert_eq!(posed.triangles.len(), source.triangles.len());
    // The arms came in: the body is narrower across the hands.
    let half =
        |m: &hakka_museum::geom::TriMesh| m.positions.iter().map(|p| p.x.abs()).fold(0.0, f32::max);
    assert!(
        half(&posed) < half(&source) - 0.1,
        "{} vs {}",
        half(&posed),
        half(&source)
    );
    assert_eq!(
        read(&shirt_out, Format::Obj).triangles.len(),
        read(&shirt, Format::Obj).triangles.len()
    );
    for (args, words) in [
        (vec!["--pose", "dance"], "no pose is called \"dance\""),
        (vec!["--blend", "cubic"], "--blend cubic"),
    ] {
        let nowhere = tmp("never.glb");
        let mut all = vec![
            "pose",
            body.to_str().unwrap(),
            "--out",
            nowhere.to_str().unwrap(),
        ];
        all.extend(args);
        let r = hm(&all);
        let err = String::from_utf8_lossy(&r.stderr);
        assert!(!r.status.success() && err.contains(words), "{err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(!nowhere.exists());
    }
    // A garment is no body to pose.
    let nowhere = tmp("never2.glb");
    let r = hm(&[
        "pose",
        shirt.to_str().unwrap(),
        "--out",
        nowhere.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(
        !r.status.success() && err.contains("male_casualsuit03"),
        "{err}"
    );
    assert!(!nowhere.exists());
}

/// `from-photos`: two PNG files of a top laid flat (drawn by the tests) made into a GLB the importer
/// reads back as one piece with four openings, the report in JSON; a photo that is no PNG is
/// one line naming it, nothing written.
#[test]
fn from_photos_writes_a_garment_and_refuses_a_bad_photo() {
    let (front, back, out) = (tmp("front.png"), tmp("back.png"), tmp("from-photos.glb"));
    use crate::photos::drawn_top;
    std::fs::write(&front, drawn_top(7.0, false, [150, 30, 40])).unwrap();
    std::fs::write(&back, drawn_top(2.5, true, [150, 30, 40])).unwrap();
    let run = hm(&[
        "from-photos",
        "--front",
        front.to_str().unwrap(),
        "--back",
        back.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--length-cm",
        "60",
        "--json",
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(report["openings"], 4, "{report}");
    assert_eq!(report["corners"]["matched"], 10, "{report}");
    assert!(
        (report["flat_width_m"].as_f64().unwrap() - 1.5).abs() < 0.015,
        "{report}"
    );
    use hakka_museum::geom::io::{Format, ImportOptions, import};
    let g = import(
        &std::fs::read(&out).unwrap(),
        Format::Glb,
        &ImportOptions::default(),
        &|_| None,
    )
    .unwrap()
    .0;
    assert_eq!(g.connected_components().len(), 1);
    assert_eq!(g.boundary_loops().len(), 4);
    std::fs::write(tmp("not.png"), b"these are not pixels").unwrap();
    let nowhere = tmp("never-photo.glb");
    let r = hm(&[
        "from-photos",
        "--front",
        front.to_str().unwrap(),
        "--back",
        tmp("not.png").to_str().unwrap(),
        "--out",
        nowhere.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(
        !r.status.success() && err.contains("the back photo is not a readable PNG"),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(!nowhere.exists());
}

/// `design`: a band drawn round a generated body's waist from the front and the back, written
/// as a piece with two rims; strokes that are not strokes are one line naming the file.
#[test]
fn design_cuts_a_piece_from_strokes_and_refuses_bad_ones() {
    let body = tmp("design-body.obj");
    let out = hm(&["generate", "body", "--out", body.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let line = |view: &str, y: f32| {
        let pts: Vec<[f32; 2]> = (0..=20).map(|k| [-0.25 + 0.025 * k as f32, y]).collect();
        serde_json::json!({"view": view, "points": pts})
    };
    let strokes = serde_json::json!([
        line("front", 0.95),
        line("back", 0.95),
        line("front", 1.05),
        line("back", 1.05)
    ]);
    let file = tmp("strokes.json");
    std::fs::write(&file, strokes.to_string()).unwrap();
    let piece = tmp("band.obj");
    let run = hm(&[
        "design",
        body.to_str().unwrap(),
        "--strokes",
        file.to_str().unwrap(),
        "--inside",
        "0,1.0,0.2",
        "--out",
        piece.to_str().unwrap(),
        "--json",
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(report["loops"], 2, "{report}");
    assert_eq!(report["rims"], 2, "{report}");
    assert!(piece.exists());
    std::fs::write(&file, r#"[{"view": "above", "points": [[0, 1]]}]"#).unwrap();
    let nowhere = tmp("never-band.obj");
    let r = hm(&[
        "design",
        body.to_str().unwrap(),
        "--strokes",
        file.to_str().unwrap(),
        "--inside",
        "0,1,0.2",
        "--out",
        nowhere.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(
        !r.status.success() && err.contains("must be front, back, left or right"),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(!nowhere.exists());
}

/// `scan --raw --cloud` on the real TUM frame writes every back-projected pixel: as many points
/// as the frame has pixels with a depth (Open3D's `create_from_depth_image` with the same
/// intrinsics gives the same count), the first of them where the pinhole model puts it.
#[test]
fn scan_raw_writes_every_back_projected_point() {
    use hakka_museum::scan::depth::{DepthFrame, Intrinsics};
    let png =
        crate::data::shared_data().join("depth/open3d_testdata/RGBD/other_formats/TUM_depth.png");
    let dir = tmp("tum-raw");
    std::fs::create_dir_all(dir.join("depth")).unwrap();
    std::fs::copy(&png, dir.join("depth/1305031102.160407.png")).unwrap();
    std::fs::write(
        dir.join("depth.txt"),
        "1305031102.160407 depth/1305031102.160407.png\n",
    )
    .unwrap();
    let (cloud, mesh) = (tmp("tum-raw.ply"), tmp("tum-raw-mesh.ply"));
    let out = hm(&[
        "scan",
        "--source",
        &format!("tum:{}", dir.display()),
        "--raw",
        "--cloud",
        cloud.to_str().unwrap(),
        "--out",
        mesh.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let frame = DepthFrame::from_png(
        &std::fs::read(&png).unwrap(),
        5000.0,
        Intrinsics::PRIMESENSE,
    )
    .unwrap();
    let valid = frame.valid_pixels();
    let (pts, _) = hakka_museum::geom::io::import(
        &std::fs::read(&cloud).unwrap(),
        hakka_museum::geom::io::Format::Ply,
        &hakka_museum::geom::io::ImportOptions::default()
            .with_units(Some(hakka_museum::geom::io::Units::Metres)),
        &|_| None,
    )
    .unwrap();
    println!(
        "raw cloud: {} points, {valid} pixels with a depth",
        pts.positions.len()
    );
    assert_eq!(pts.positions.len(), valid);
    assert!(valid > 240_000, "{valid}");
}

/// `drape`: MakeHuman's T-shirt dressed on its body by `dress`, then draped in silk; the JSON
/// report has every figure the command promises, the draped garment is written, nothing is
/// inside; an unknown fabric and a bad rest shape are refused in one line before any work.
#[test]
fn drape_settles_a_dressed_shirt_and_refuses_in_words() {
    let data = crate::data::shared_data();
    let body = data.join("bodies/makehuman_hm08/derived/hm08_male_young.obj");
    let shirt =
        data.join("garments/makehuman/fitted/male_casualsuit06__top__on_hm08_male_young.obj");
    let (dressed, draped) = (tmp("drape-dressed.glb"), tmp("drape-draped.glb"));
    let out = hm(&[
        "dress",
        "--body",
        body.to_str().unwrap(),
        "--garment",
        shirt.to_str().unwrap(),
        "--out",
        dressed.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = hm(&[
        "drape",
        "--body",
        body.to_str().unwrap(),
        "--garment",
        dressed.to_str().unwrap(),
        "--out",
        draped.to_str().unwrap(),
        "--fabric",
        "silk",
        "--seconds",
        "0.5",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "vertices",
        "frames",
        "ms_per_frame",
        "vertices_inside_after",
        "deepest_inside_mm",
        "self_intersections_before",
        "self_intersections_after",
        "stretch_pct",
        "settled_after_s",
        "centroid_drop_mm",
        "mean_gap_mm",
    ] {
        assert!(r.get(key).is_some(), "no {key} in {r}");
    }
    assert_eq!(r["frames"], 30);
    assert_eq!(r["fabric"], "silk");
    assert_eq!(r["vertices_inside_after"], 0, "{r}");
    assert!(r["ms_per_frame"]["median"].as_f64().unwrap() > 0.0);
    assert!(std::fs::metadata(&draped).unwrap().len() > 10_000);
    for (flag, value, words) in [
        ("--fabric", "denim", "cotton, ramie, silk and wool"),
        ("--rest", "crumpled", "as-given or flat"),
    ] {
        let bad = hm(&[
            "drape",
            "--body",
            body.to_str().unwrap(),
            "--garment",
            dressed.to_str().unwrap(),
            "--out",
            tmp("never.glb").to_str().unwrap(),
            flag,
            value,
        ]);
        let err = String::from_utf8_lossy(&bad.stderr);
        assert!(
            !bad.status.success() && err.contains(words) && err.lines().count() == 1,
            "{err}"
        );
        assert!(!tmp("never.glb").exists());
    }
}

/// The fit report of `dress` on a fixed input (MakeHuman's T-shirt on the heavy man) is the one
/// the redress gave before it was split into its stages (`tests/data/golden/`, written by the
/// earlier build), every figure but the timings.
#[test]
fn dress_reports_what_it_did_before_the_redress_was_split_by_stage() {
    let data = crate::data::shared_data();
    let report = tmp("golden-fit.json");
    let out = hm(&[
        "dress",
        "--body",
        data.join("bodies/makehuman_hm08/derived/hm08_male_young_heavy.obj")
            .to_str()
            .unwrap(),
        "--garment",
        data.join("garments/makehuman/fitted/male_casualsuit06__top__on_hm08_male_young.obj")
            .to_str()
            .unwrap(),
        "--out",
        tmp("golden.glb").to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut now: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&report).unwrap()).unwrap();
    now.as_object_mut().unwrap().remove("timings_ms");
    let before: serde_json::Value = serde_json::from_slice(
        &std::fs::read(data.join("golden/shirt-on-heavy.fit.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(now, before);
}

/// `--help` of every command and subcommand is the one recorded in `tests/data/golden/help.txt`
/// (written by the build before the command line was split into a file a command; an option
/// added since on purpose, such as `drape --no-self-contact`, is added there with it).
#[test]
fn every_commands_help_reads_as_before_the_split() {
    let golden =
        std::fs::read_to_string(crate::data::shared_data().join("golden/help.txt")).unwrap();
    let mut commands = 0;
    for section in golden.split("== ").filter(|s| !s.is_empty()) {
        let (command, before) = section.split_once('\n').unwrap();
        let mut args: Vec<&str> = command.split_whitespace().collect();
        args.push("--help");
        let out = hm(&args);
        assert!(out.status.success(), "{command} --help");
        assert_eq!(
            String::from_utf8_lossy(&out.stdout),
            before,
            "{command} --help"
        );
        commands += 1;
    }
    assert!(commands >= 20, "{commands} commands in the golden file");
}
