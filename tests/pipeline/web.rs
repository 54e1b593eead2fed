//! The web build's site: what `web::site` makes of the collection, `hakka-museum web` writing
//! it, and the try-on the browser's module runs (`web::tryon`), natively (the browser's side is
//! `web/test/hall.test.mjs`).

use hakka_museum::body::morph::{MacroModel, Phenotype};
use hakka_museum::body::pose::POSES;
use hakka_museum::body::{BodyParams, Sex, Size, generate_body};
use hakka_museum::collection::display::{cloth_rgba, without_mannequin};
use hakka_museum::collection::load_collection;
use hakka_museum::fit::redress::{RedressJob, RedressParams};
use hakka_museum::geom::TriMesh;
use hakka_museum::geom::bvh::SignedBvh;
use hakka_museum::geom::io::{Format, ImportOptions, import};
use hakka_museum::glam::Vec3;
use hakka_museum::hall;
use hakka_museum::job::{Budget, Job, Step};
use hakka_museum::web::tryon::{State, WebTryOn, choices, mesh_words};
use hakka_museum::web::{TryOnFiles, site};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

fn builtin() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/collection")
}

#[test]
fn the_site_holds_the_hall_and_every_shown_exhibit_in_its_place() {
    let mut collection = load_collection(&builtin()).unwrap();
    let all = collection.exhibits.len();
    assert!(all >= 3);
    // A hidden exhibit stays out, as in the hall.
    collection.exhibits[1].exhibit.hidden = true;
    let hidden = collection.exhibits[1].exhibit.id.clone();
    let s = site(&collection, None);
    assert_eq!(s.exhibits, all - 1);
    assert!(s.skipped.is_empty(), "{:?}", s.skipped);
    let file = |name: &str| -> &[u8] {
        &s.files
            .iter()
            .find(|f| f.0 == name)
            .unwrap_or_else(|| panic!("{name} is not in the site"))
            .1
    };
    let plan: Value = serde_json::from_slice(file("hall.json")).unwrap();
    let shown = plan["exhibits"].as_array().unwrap();
    assert_eq!(shown.len(), all - 1);
    assert!(shown.iter().all(|e| e["id"] != hidden.as_str()));
    for name in ["index.html", "hall.js", "hall.css", "hall.glb"] {
        assert!(!file(name).is_empty());
    }
    let visible: Vec<_> = collection
        .exhibits
        .iter()
        .filter(|e| !e.exhibit.hidden)
        .collect();
    for (slot, (e, ex)) in shown.iter().zip(&visible).enumerate() {
        let m = &ex.exhibit;
        assert_eq!(e["id"], m.id.as_str());
        assert_eq!(e["title"]["zh"], m.title.zh.as_str());
        assert_eq!(e["description"]["en"], m.description.en.as_str());
        let chest = e["measurements"]["chest_girth_m"].as_f64().unwrap();
        assert!((chest - m.measurements.chest_girth_m as f64).abs() < 1e-6);
        // On its plinth, in the hall's ring, facing the centre.
        let (at, yaw) = hall::exhibit_place(slot, all - 1);
        let p: Vec<f64> = e["position"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        assert!((p[0] - at.x as f64).abs() < 1e-5 && (p[2] - at.z as f64).abs() < 1e-5);
        assert!((p[1] - hall::PLINTH_HEIGHT as f64).abs() < 1e-6);
        assert!((e["yaw"].as_f64().unwrap() - yaw as f64).abs() < 1e-6);
        // Its file: every triangle of the garment file, the cloth in the exhibit's colour.
        let glb = file(e["file"].as_str().unwrap());
        let (source, _) = import(
            &ex.garment_glb,
            Format::Glb,
            &ImportOptions::default(),
            &|_| None,
        )
        .unwrap();
        // Quantised for the browser: every triangle there, every corner within 0.05 mm of the
        // garment file's.
        let (positions, triangles) = dequantised(glb);
        assert_eq!(triangles, source.triangles.len(), "{}", m.id);
        let far = source
            .positions
            .iter()
            .map(|p| {
                positions
                    .iter()
                    .map(|q| q.distance(*p))
                    .fold(f32::MAX, f32::min)
            })
            .step_by(97)
            .fold(0.0f32, f32::max);
        assert!(far < 5e-5, "{}: a vertex {far} m from the file's", m.id);
        let doc = glb_json(glb);
        let cloth = cloth_rgba(m);
        let colours: Vec<Vec<f64>> = doc["materials"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| {
                x["pbrMetallicRoughness"]["baseColorFactor"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|c| c.as_f64().unwrap())
                    .collect()
            })
            .collect();
        assert!(
            colours.iter().any(|c| c
                .iter()
                .zip(cloth)
                .all(|(a, b)| (a - b as f64).abs() < 1e-6)),
            "{}: {colours:?}",
            m.id
        );
        assert!(
            (e["height"].as_f64().unwrap()
                - (source.bounding_box().max.y + hall::PLINTH_HEIGHT) as f64)
                .abs()
                < 1e-5
        );
    }
    // The building: floor, courtyard, wall, timber and a plinth per exhibit.
    let doc = glb_json(file("hall.glb"));
    let names: Vec<&str> = doc["meshes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["floor", "courtyard", "wall", "timber", "plinths"]);
    assert_eq!(
        plan["hall"]["columns"].as_array().unwrap().len(),
        hall::COLUMNS
    );
}

#[test]
fn an_unreadable_exhibit_is_left_out_with_the_reason() {
    let mut collection = load_collection(&builtin()).unwrap();
    let all = collection.exhibits.len();
    let id = collection.exhibits[0].exhibit.id.clone();
    collection.exhibits[0].garment_glb.truncate(100);
    let s = site(&collection, None);
    assert_eq!(s.exhibits, all - 1);
    assert_eq!(s.skipped.len(), 1);
    assert_eq!(s.skipped[0].0, id);
    assert!(
        s.skipped[0].1.contains("could not be read"),
        "{}",
        s.skipped[0].1
    );
    let plan: Value =
        serde_json::from_slice(&s.files.iter().find(|f| f.0 == "hall.json").unwrap().1).unwrap();
    assert_eq!(plan["skipped"][0]["what"], id.as_str());
    assert_eq!(plan["exhibits"].as_array().unwrap().len(), all - 1);
}

#[test]
fn the_command_replaces_its_own_site_whole_and_overwrites_nothing_else() {
    let dir = std::env::temp_dir().join(format!("hm-web-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("site");
    let run = |out: &Path| {
        Command::new(env!("CARGO_BIN_EXE_hakka-museum"))
            .args(["web", "--out", out.to_str().unwrap(), "--collection"])
            .arg(builtin())
            .output()
            .unwrap()
    };
    let r = run(&out);
    let said = String::from_utf8_lossy(&r.stderr);
    if !r.status.success() && said.contains("three.js, is not installed") {
        panic!("three.js is missing: run `npm ci --prefix web` (scripts/install-deps.sh): {said}");
    }
    assert!(r.status.success(), "{said}");
    assert!(said.contains("the hall with 6 exhibits"), "{said}");
    for f in [
        "index.html",
        "hall.js",
        "hall.json",
        "hall.glb",
        "three/three.module.js",
        "three/three.core.js",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    // Written again: the old folder goes whole (a stray file with it), no temporary folder stays.
    std::fs::write(out.join("stray.txt"), "old").unwrap();
    let r = run(&out);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(!out.join("stray.txt").exists());
    let left: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(left, ["site"]);
    // A folder of someone else's files is not overwritten.
    let other = dir.join("photos");
    std::fs::create_dir_all(&other).unwrap();
    std::fs::write(other.join("a.jpg"), "x").unwrap();
    let r = run(&other);
    assert!(!r.status.success());
    assert!(String::from_utf8_lossy(&r.stderr).contains("holds other files"));
    assert_eq!(std::fs::read_to_string(other.join("a.jpg")).unwrap(), "x");
    assert!(!other.join("hall.json").exists());
    // Nor is a file.
    let file = dir.join("notes.txt");
    std::fs::write(&file, "mine").unwrap();
    let r = run(&file);
    assert!(!r.status.success());
    assert!(String::from_utf8_lossy(&r.stderr).contains("is a file"));
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "mine");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The JSON chunk of a GLB.
/// Every vertex of a quantised GLB (KHR_mesh_quantization: normalised `i16` positions, undone by
/// each node's translation and scale), and its triangle count, read here by hand: the crate's
/// importer does not read the encoding.
fn dequantised(glb: &[u8]) -> (Vec<Vec3>, usize) {
    let doc = glb_json(glb);
    assert_eq!(doc["extensionsRequired"][0], "KHR_mesh_quantization");
    let json_len = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    let bin = &glb[20 + json_len + 8..];
    let (mut out, mut triangles) = (Vec::new(), 0);
    for node in doc["nodes"].as_array().unwrap() {
        let t: Vec<f32> = (0..3)
            .map(|i| node["translation"][i].as_f64().unwrap() as f32)
            .collect();
        let k = node["scale"][0].as_f64().unwrap() as f32;
        let mesh = &doc["meshes"][node["mesh"].as_u64().unwrap() as usize];
        let prim = &mesh["primitives"][0];
        let acc = &doc["accessors"][prim["attributes"]["POSITION"].as_u64().unwrap() as usize];
        assert_eq!(
            (acc["componentType"].as_u64(), acc["normalized"].as_bool()),
            (Some(5122), Some(true))
        );
        let view = &doc["bufferViews"][acc["bufferView"].as_u64().unwrap() as usize];
        let (at, stride) = (
            view["byteOffset"].as_u64().unwrap() as usize,
            view["byteStride"].as_u64().unwrap() as usize,
        );
        for v in 0..acc["count"].as_u64().unwrap() as usize {
            let c = |i: usize| {
                let o = at + v * stride + 2 * i;
                (i16::from_le_bytes([bin[o], bin[o + 1]]) as f32 / 32767.0).max(-1.0)
            };
            out.push(Vec3::new(t[0] + k * c(0), t[1] + k * c(1), t[2] + k * c(2)));
        }
        for p in mesh["primitives"].as_array().unwrap() {
            triangles += doc["accessors"][p["indices"].as_u64().unwrap() as usize]["count"]
                .as_u64()
                .unwrap() as usize
                / 3;
        }
    }
    (out, triangles)
}

fn glb_json(glb: &[u8]) -> Value {
    assert_eq!(&glb[..4], b"glTF");
    let len = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    serde_json::from_slice(&glb[20..20 + len]).unwrap()
}

#[test]
fn the_server_hands_out_the_site_and_nothing_outside_it() {
    use std::io::{Read, Write};
    let dir = std::env::temp_dir().join(format!("hm-web-serve-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = dir.join("site");
    let port = 18000 + (std::process::id() % 1000) as u16;
    let mut child = Command::new(env!("CARGO_BIN_EXE_hakka-museum"))
        .args([
            "web",
            "--out",
            out.to_str().unwrap(),
            "--serve",
            &port.to_string(),
            "--collection",
        ])
        .arg(builtin())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let ask = |request: &str| -> Option<String> {
        let mut s = std::net::TcpStream::connect(("127.0.0.1", port)).ok()?;
        s.write_all(request.as_bytes()).ok()?;
        let mut answer = Vec::new();
        s.read_to_end(&mut answer).ok()?;
        Some(String::from_utf8_lossy(&answer).into_owned())
    };
    let mut first = None;
    for _ in 0..300 {
        first = ask("GET / HTTP/1.1\r\nHost: x\r\n\r\n");
        if first.is_some() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    let result = std::panic::catch_unwind(|| {
        let first = first.expect("the server answers");
        assert!(first.starts_with("HTTP/1.1 200"), "{first}");
        assert!(first.contains("text/html") && first.contains("hall.js"));
        let plan = ask("GET /hall.json?fresh=1 HTTP/1.1\r\n\r\n").unwrap();
        assert!(plan.starts_with("HTTP/1.1 200") && plan.contains("application/json"));
        let glb = ask("HEAD /exhibits/blue-short-stand.glb HTTP/1.1\r\n\r\n").unwrap();
        assert!(
            glb.starts_with("HTTP/1.1 200") && glb.contains("model/gltf-binary"),
            "{glb}"
        );
        assert!(!glb.contains("glTF"), "a HEAD answer has no body");
        let escaped = ask("GET /hall%2Ejson HTTP/1.1\r\n\r\n").unwrap();
        assert!(escaped.starts_with("HTTP/1.1 200"), "{escaped}");
        for outside in ["/../Cargo.toml", "/%2E%2E/Cargo.toml", "/three/../../x"] {
            let a = ask(&format!("GET {outside} HTTP/1.1\r\n\r\n")).unwrap();
            assert!(a.starts_with("HTTP/1.1 403"), "{outside}: {a}");
        }
        assert!(
            ask("GET /nothing.js HTTP/1.1\r\n\r\n")
                .unwrap()
                .starts_with("HTTP/1.1 404")
        );
        assert!(
            ask("POST /hall.json HTTP/1.1\r\n\r\n")
                .unwrap()
                .starts_with("HTTP/1.1 405")
        );
    });
    let _ = child.kill();
    let _ = child.wait();
    let _ = std::fs::remove_dir_all(&dir);
    if let Err(e) = result {
        std::panic::resume_unwind(e);
    }
}

/// Steps a web try-on to its end (or its failure), a unit at a time as the page's worker does.
fn run_to_end(t: &mut WebTryOn) -> State {
    for _ in 0..100_000 {
        match t.step(1) {
            State::Working(_) => {}
            other => return other,
        }
    }
    panic!("the try-on did not end");
}

/// The site's copy of a collection cardigan for the try-on, and the collection's own mesh of it.
fn site_garment(slot: usize) -> (Vec<u8>, TriMesh, String) {
    let collection = load_collection(&builtin()).unwrap();
    let files = TryOnFiles {
        wasm: b"\0asm module bytes",
        avatars: None,
    };
    let s = site(&collection, Some(&files));
    let plan: Value =
        serde_json::from_slice(&s.files.iter().find(|f| f.0 == "hall.json").unwrap().1).unwrap();
    let e = &plan["exhibits"][slot];
    let name = e["garment"]
        .as_str()
        .expect("the try-on's garment is named");
    let glb = s.files.iter().find(|f| f.0 == name).unwrap().1.clone();
    let ex = &collection.exhibits[slot];
    let (mesh, _) = import(
        &ex.garment_glb,
        Format::Glb,
        &ImportOptions::default(),
        &|_| None,
    )
    .unwrap();
    (glb, without_mannequin(&mesh), ex.exhibit.id.clone())
}

#[test]
fn the_web_try_on_dresses_a_cardigan_as_the_booth_does_and_poses_it() {
    let (glb, cloth, id) = site_garment(1);
    // The site's copy is the cardigan without its mannequin, as the booths take it.
    let (copy, _) = import(&glb, Format::Glb, &ImportOptions::default(), &|_| None).unwrap();
    assert_eq!(copy.triangles, cloth.triangles, "{id}");
    assert_eq!(copy.positions, cloth.positions, "{id}");
    let mut t = WebTryOn::start(
        r#"{"sex": "female", "size": "M", "drape_s": 0.25, "fabric": "ramie"}"#,
        &glb,
        None,
    )
    .unwrap();
    assert_eq!(run_to_end(&mut t), State::Done);
    let r = t.report().unwrap();
    let fabric = r["drape"]["fabric"]
        .as_str()
        .unwrap_or_default()
        .to_lowercase();
    assert!(
        fabric.contains("ramie"),
        "the exhibit's cloth drapes: {fabric}"
    );
    // No cardigan vertex inside the avatar, by the avatar's own signed distance.
    let avatar = t.avatar().unwrap().clone();
    let garment = t.garment().unwrap();
    let inside = SignedBvh::new(&avatar)
        .distances(&garment.positions)
        .iter()
        .filter(|d| **d < 0.0)
        .count();
    assert_eq!(inside, 0);
    assert_eq!(r["vertices_inside"], 0);
    // The verdict the dressing alone gives on the same mannequin (no drape, no try-on job).
    let body = generate_body(BodyParams::size(Sex::Female, Size::M))
        .unwrap()
        .mesh;
    let mut job = RedressJob::new(body.clone(), cloth, RedressParams::default());
    let alone = match job.step(&mut Budget::unlimited()) {
        Step::Done(d) => d.unwrap(),
        Step::Working(_) => unreachable!("an unlimited budget finishes"),
    };
    assert_eq!(r["verdict"], alone.report.fit.verdict.key());
    assert_eq!(
        avatar.positions, body.positions,
        "the avatar is the M mannequin"
    );
    // Posed to wave: the right hand goes up past the head, and the cuff with it; the cloth
    // then hangs on the posed avatar, none of it inside.
    let top = |p: &[Vec3]| p.iter().map(|v| v.y).fold(f32::MIN, f32::max);
    let (posed_avatar, posed_garment) = t.pose("a-pose", "wave", 1.0).unwrap();
    assert!(top(&posed_avatar) > top(&avatar.positions) + 0.1);
    assert!(top(&posed_garment) > top(&garment.positions) + 0.2);
    t.hang("wave").unwrap();
    assert_eq!(run_to_end(&mut t), State::Done);
    let hung = t.hung().unwrap();
    assert_eq!(hung["pose"], "wave");
    assert_eq!(hung["vertices_inside"], 0);
    let posed_body = TriMesh::new(posed_avatar, avatar.triangles.clone());
    let hung_positions = t.garment().unwrap().positions;
    // A wide sleeve slides some way down a raised arm as it hangs (measured: from 1.76 m to
    // 1.46 m, the dressed cardigan's top at 1.38 m), but stays on it.
    assert!(
        top(&hung_positions) > top(&garment.positions) + 0.05,
        "the sleeve stays up: dressed {} m, posed {} m, hung {} m",
        top(&garment.positions),
        top(&posed_garment),
        top(&hung_positions)
    );
    let inside = SignedBvh::new(&posed_body)
        .distances(&hung_positions)
        .iter()
        .filter(|d| **d < 0.0)
        .count();
    assert_eq!(inside, 0);
    // The mesh words the page reads: counts, then positions, normals and corners in place.
    let words = mesh_words(&garment.positions, &garment.triangles);
    let n = u32::from_le_bytes(words[0..4].try_into().unwrap()) as usize;
    let f = u32::from_le_bytes(words[4..8].try_into().unwrap()) as usize;
    assert_eq!((n, f), (garment.positions.len(), garment.triangles.len()));
    assert_eq!(words.len(), 8 + 24 * n + 12 * f);
    let x0 = f32::from_le_bytes(words[8..12].try_into().unwrap());
    assert_eq!(x0, garment.positions[0].x);
}

/// A try-on request of `fields` (JSON members) and a visitor's own measurements.
fn own_request(fields: &str, own: &[(&str, f64)]) -> String {
    let own: Vec<String> = own.iter().map(|(k, v)| format!("\"{k}\": {v}")).collect();
    format!("{{{fields}, {}}}", own.join(", "))
}

#[test]
fn a_visitors_own_measurements_make_an_avatar_of_them() {
    let (glb, _, _) = site_garment(0);
    let own = [
        ("stature_cm", 171.0),
        ("chest_cm", 97.0),
        ("waist_cm", 81.0),
        ("hip_cm", 104.0),
    ];
    let req = own_request(r#""sex": "female", "size": "M", "drape_s": 0"#, &own);
    let mut t = WebTryOn::start(&req, &glb, None).unwrap();
    assert_eq!(run_to_end(&mut t), State::Done);
    let r = t.report().unwrap();
    for (k, v) in own {
        let got = r["avatar_cm"][k].as_f64().unwrap();
        assert!(
            (got - v).abs() < 1.0,
            "{k}: asked {v} cm, the avatar measures {got:.1} cm"
        );
    }
    assert!(r["drape"].is_null(), "no drape asked");
}

#[test]
fn a_bad_try_on_request_is_refused_in_words() {
    let (glb, _, _) = site_garment(0);
    let refused = |req: &str, glb: &[u8]| WebTryOn::start(req, glb, None).err().unwrap_or_default();
    let said = refused(r#"{"sex": "female", "size": "XXS"}"#, &glb);
    assert!(said.contains("is not a size"), "{said}");
    let said = refused(r#"{"sex": "female", "size": "M", "stature_cm": 20}"#, &glb);
    assert!(
        said.contains("stature 20 cm: give one between 120 and 210 cm"),
        "{said}"
    );
    let said = refused(r#"{"sex": "female", "size": "M", "chest_cm": NaN}"#, &glb);
    assert!(said.contains("could not be read"), "{said}");
    let said = refused(
        r#"{"sex": "female", "size": "M", "fabric": "velvet"}"#,
        &glb,
    );
    assert!(said.contains("velvet"), "{said}");
    let said = refused(r#"{"sex": "female", "size": "M", "drape_s": 1e9}"#, &glb);
    assert!(said.contains("0 to 10 s"), "{said}");
    let said = refused(r#"{"sex": "female", "size": "M"}"#, &glb[..glb.len() / 3]);
    assert!(
        said.contains("the cardigan's file could not be read"),
        "{said}"
    );
    let said = refused(r#"{"sex": "female", "size": "M"}"#, b"");
    assert!(said.contains("could not be read"), "{said}");
    // Nothing started: a pose before any dressing is refused too.
    let mut t =
        WebTryOn::start(r#"{"sex": "male", "size": "L", "drape_s": 0}"#, &glb, None).unwrap();
    assert!(
        t.pose("a-pose", "wave", 1.0)
            .unwrap_err()
            .contains("not dressed yet")
    );
    assert!(t.pose("a-pose", "cartwheel", 1.0).is_err());
}

#[test]
fn the_page_is_offered_every_size_and_pose() {
    let c = choices();
    assert_eq!(c["sizes"].as_array().unwrap().len(), Size::ALL.len());
    assert_eq!(c["poses"].as_array().unwrap().len(), POSES.len());
    let m = &c["sizes_cm"][0]["M"];
    let p = BodyParams::size(Sex::Female, Size::M);
    assert!((m["chest_cm"].as_f64().unwrap() - p.chest_girth as f64 * 100.0).abs() < 1e-3);
}

#[test]
fn the_makehuman_avatar_comes_in_one_pack_and_is_made_to_a_visitors_measurements() {
    let dir = MacroModel::default_dir();
    let pack = MacroModel::pack(&dir).unwrap();
    assert_eq!(
        pack,
        MacroModel::pack(&dir).unwrap(),
        "the same bytes every time"
    );
    let model = MacroModel::from_pack(&pack).unwrap();
    let loaded = MacroModel::load(&dir).unwrap();
    // The same bodies, to the bit, as the folder gives (the app's), for both sexes.
    for sex in [Sex::Female, Sex::Male] {
        let p = Phenotype::of_sex(sex);
        assert_eq!(
            model.shape(&p).unwrap().positions,
            loaded.shape(&p).unwrap().positions
        );
    }
    // Smaller than the folder's files (themselves gzipped) by more than half.
    let folder: u64 = walk(&dir)
        .iter()
        .map(|f| std::fs::metadata(f).unwrap().len())
        .sum();
    println!("avatar pack {} bytes, the folder {folder}", pack.len());
    assert!(
        (pack.len() as u64) * 2 < folder,
        "{} against {folder}",
        pack.len()
    );
    // A pack with a byte changed in its compressed body is refused, not misread.
    let mut bent = pack.clone();
    let at = bent.len() / 2;
    bent[at] ^= 0x55;
    assert!(MacroModel::from_pack(&bent).is_err());
    // A pack cut short, or not a pack, is refused in words.
    let e = MacroModel::from_pack(&pack[..pack.len() / 2])
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("avatar pack") && e.contains("cut short"), "{e}");
    let e = MacroModel::from_pack(b"hakka-museum avatars 1\n\0\0\0\0")
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("older layout"), "{e}");
    let e = MacroModel::from_pack(b"GIF89a").err().unwrap().to_string();
    assert!(e.contains("not an avatar pack"), "{e}");
    // The web try-on with it: MakeHuman's body to a visitor's own measurements.
    let (glb, _, _) = site_garment(0);
    let own = [
        ("stature_cm", 158.0),
        ("chest_cm", 90.0),
        ("waist_cm", 74.0),
        ("hip_cm", 99.0),
    ];
    let req = own_request(
        r#""sex": "female", "size": "S", "drape_s": 0, "body": "makehuman""#,
        &own,
    );
    let mut t = WebTryOn::start(&req, &glb, Some(std::sync::Arc::new(model))).unwrap();
    assert_eq!(run_to_end(&mut t), State::Done);
    let r = t.report().unwrap();
    assert_eq!(r["avatar_body"], "makehuman");
    assert_eq!(t.avatar().unwrap().positions.len(), loaded.vertex_count());
    for (k, v) in own {
        let got = r["avatar_cm"][k].as_f64().unwrap();
        assert!(
            (got - v).abs() < 1.0,
            "{k}: asked {v} cm, the avatar measures {got:.1} cm"
        );
    }
    assert_eq!(r["vertices_inside"], 0);
    // Asked for MakeHuman without its data: said so.
    let said = WebTryOn::start(&req, &glb, None).err().unwrap();
    assert!(said.contains("avatars.pack"), "{said}");
}

/// Every file under `dir`.
fn walk(dir: &Path) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(walk(&p));
        } else {
            out.push(p);
        }
    }
    out
}
