//! The collection store: atomic writes, broken exhibits skipped with a reason, ANSUR numbers.

use crate::data::shared_data;
use hakka_museum::body::sizes::{ANSUR_COLUMNS, Sex, ansur};
use hakka_museum::collection::builtin::{build_exhibit, builtin_exhibits};
use hakka_museum::collection::store::remove_exhibit;
use hakka_museum::collection::{load_collection, write_exhibit};
use std::path::PathBuf;

/// A cardigan made by the CLI's `generate cardigan`, beside `dir` (its extension `name`).
fn generated_cardigan(dir: &std::path::Path, name: &str) -> PathBuf {
    let garment = dir.with_extension(name);
    let made = std::process::Command::new(env!("CARGO_BIN_EXE_hakka-museum"))
        .args(["generate", "cardigan", "--out", garment.to_str().unwrap()])
        .status()
        .unwrap();
    assert!(made.success());
    garment
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hm-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn written_exhibits_load_and_broken_ones_are_skipped() {
    let dir = temp_dir("store");
    let defs = builtin_exhibits();
    let built = build_exhibit(&defs[0], None).unwrap();
    let (ex, glb) = (built.exhibit, built.glb);
    write_exhibit(&dir, &ex, &glb).unwrap();
    // Rewriting replaces the exhibit whole.
    let mut ex2 = ex.clone();
    ex2.title.en = "renamed".into();
    write_exhibit(&dir, &ex2, &glb).unwrap();
    // A broken manifest, a missing garment, and a leftover temporary folder of a killed write.
    std::fs::create_dir_all(dir.join("broken")).unwrap();
    std::fs::write(dir.join("broken/exhibit.ron"), "(id: \"broken\", title: ").unwrap();
    std::fs::write(dir.join("broken/garment.glb"), b"glTF....").unwrap();
    std::fs::create_dir_all(dir.join("no-garment")).unwrap();
    std::fs::write(
        dir.join("no-garment/exhibit.ron"),
        ron::to_string(&ex).unwrap(),
    )
    .unwrap();
    std::fs::create_dir_all(dir.join(".tmp-half-123")).unwrap();
    let c = load_collection(&dir).unwrap();
    assert_eq!(c.exhibits.len(), 1);
    assert_eq!(c.exhibits[0].exhibit.title.en, "renamed");
    assert_eq!(c.skipped.len(), 2, "{:?}", c.skipped);
    assert!(
        c.skipped
            .iter()
            .any(|s| s.reason.contains("not a valid exhibit description"))
    );
    assert!(
        c.skipped
            .iter()
            .any(|s| s.reason.contains("garment.glb could not be read"))
    );
    assert!(remove_exhibit(&dir, &ex.id).unwrap());
    assert_eq!(load_collection(&dir).unwrap().exhibits.len(), 0);
    assert!(
        write_exhibit(
            &dir,
            &hakka_museum::collection::Exhibit {
                id: "../evil".into(),
                ..ex
            },
            &glb
        )
        .is_err()
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A fabric the museum does not have: refused when the exhibit is written, with the collection
/// unchanged; in a manifest edited by hand, the piece is shown and tried on in cotton and the
/// load says so.
#[test]
fn an_exhibit_of_an_unknown_fabric_is_refused_or_shown_in_cotton() {
    let dir = temp_dir("fabric");
    let built = build_exhibit(&builtin_exhibits()[0], None).unwrap();
    let (mut ex, glb) = (built.exhibit, built.glb);
    ex.fabric = Some("silk".into());
    write_exhibit(&dir, &ex, &glb).unwrap();
    let mut denim = ex.clone();
    denim.fabric = Some("denim".into());
    let err = write_exhibit(&dir, &denim, &glb).unwrap_err().to_string();
    assert!(
        err.contains("'denim'")
            && err.contains("cotton, ramie, silk, wool")
            && err.contains("unchanged"),
        "{err}"
    );
    let c = load_collection(&dir).unwrap();
    assert_eq!(c.exhibits[0].exhibit.fabric.as_deref(), Some("silk"));
    assert!(c.notes.is_empty(), "{:?}", c.notes);
    // Edited by hand on disk.
    let manifest = dir.join(&ex.id).join("exhibit.ron");
    std::fs::write(&manifest, ron::to_string(&denim).unwrap()).unwrap();
    let c = load_collection(&dir).unwrap();
    assert_eq!(c.exhibits.len(), 1, "{:?}", c.skipped);
    assert_eq!(c.exhibits[0].exhibit.fabric, None);
    assert_eq!(c.notes.len(), 1);
    assert!(
        c.notes[0].contains(&ex.id)
            && c.notes[0].contains("'denim'")
            && c.notes[0].contains("in cotton"),
        "{}",
        c.notes[0]
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_built_in_collection_is_committed_and_whole() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/collection");
    let c = load_collection(&dir).unwrap();
    assert!(c.skipped.is_empty(), "{:?}", c.skipped);
    assert!(c.notes.is_empty(), "{:?}", c.notes);
    assert!(c.exhibits.len() >= 6);
    for e in &c.exhibits {
        assert!(!e.exhibit.title.zh.is_empty() && !e.exhibit.title.en.is_empty());
    }
}

#[test]
fn baked_ansur_numbers_match_the_csv() {
    let dir = shared_data().join("anthropometry/ansur_ii");
    for (sex, file) in [
        (Sex::Female, "ANSUR_II_FEMALE_Public.csv"),
        (Sex::Male, "ANSUR_II_MALE_Public.csv"),
    ] {
        let bytes = std::fs::read(dir.join(file)).unwrap();
        let text = String::from_utf8_lossy(&bytes);
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let rows: Vec<Vec<&str>> = lines
            .map(|l| l.split(',').collect())
            .filter(|r: &Vec<&str>| r.len() == header.len())
            .collect();
        let s = ansur(sex);
        let baked = [
            s.stature,
            s.neck_girth,
            s.chest_girth,
            s.waist_girth,
            s.hip_girth,
            s.shoulder_width,
            s.arm_length,
            s.crotch_height,
        ];
        for ((name, cols), (mean, sd)) in ANSUR_COLUMNS.iter().zip(baked) {
            let idx: Vec<usize> = cols
                .iter()
                .map(|c| {
                    header
                        .iter()
                        .position(|h| h == c)
                        .unwrap_or_else(|| panic!("column {c}"))
                })
                .collect();
            let values: Vec<f64> = rows
                .iter()
                .map(|r| {
                    idx.iter()
                        .map(|&i| r[i].parse::<f64>().unwrap())
                        .sum::<f64>()
                        / 1000.0
                })
                .collect();
            let m = values.iter().sum::<f64>() / values.len() as f64;
            let sdev =
                (values.iter().map(|v| (v - m).powi(2)).sum::<f64>() / values.len() as f64).sqrt();
            assert!(
                (m - mean).abs() < 0.0006,
                "{sex:?} {name}: mean {m} vs baked {mean}"
            );
            // Summed columns (arm length) bake the fully correlated deviation: a bound only.
            let tol = if cols.len() > 1 { 0.006 } else { 0.0006 };
            assert!(
                (sdev - sd).abs() < tol,
                "{sex:?} {name}: sd {sdev} vs baked {sd}"
            );
        }
    }
}

/// `collection import` killed (SIGKILL) at random moments: the collection only ever lists whole
/// exhibits; an exhibit being replaced is always there, old or new, never missing or half.
#[test]
fn a_kill_at_any_moment_of_an_import_leaves_only_whole_exhibits() {
    use std::process::{Command, Stdio};
    let dir = temp_dir("kill");
    let bin = env!("CARGO_BIN_EXE_hakka-museum");
    let garment = generated_cardigan(&dir, "cardigan.glb");
    let import = |id: &str, title: &str| {
        Command::new(bin)
            .args(["collection", "import", garment.to_str().unwrap(), "--dir"])
            .arg(&dir)
            .args(["--id", id, "--title-en", title, "--title-zh", "衫"])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap()
    };
    // One exhibit imported whole first: it is being replaced in the killed runs.
    assert!(import("kept", "first").wait().unwrap().success());
    // The file's own cloth colour comes with it, into the record and the exhibit's GLB.
    let file_colour = hakka_museum::geom::io::import(
        &std::fs::read(&garment).unwrap(),
        hakka_museum::geom::io::Format::Glb,
        &Default::default(),
        &|_| None,
    )
    .unwrap()
    .1
    .base_colour;
    assert!(file_colour.is_some());
    let c = load_collection(&dir).unwrap();
    assert_eq!(c.exhibits[0].exhibit.colour, file_colour);
    let mut seed = 0x2545_F491_4F6C_DD1Du64;
    let mut killed_mid = 0;
    for round in 0..24 {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        let delay = std::time::Duration::from_micros(seed % 80_000);
        let new_id = format!("new-{round}");
        let mut a = import("kept", &format!("replacement {round}"));
        let mut b = import(&new_id, "new");
        std::thread::sleep(delay);
        let _ = a.kill();
        let _ = b.kill();
        let (sa, sb) = (a.wait().unwrap(), b.wait().unwrap());
        killed_mid += (!sa.success()) as usize + (!sb.success()) as usize;
        let c = load_collection(&dir).unwrap();
        assert!(c.skipped.is_empty(), "round {round}: {:?}", c.skipped);
        let ids: Vec<&str> = c.exhibits.iter().map(|e| e.exhibit.id.as_str()).collect();
        assert!(
            ids.contains(&"kept"),
            "round {round}: the replaced exhibit vanished: {ids:?}"
        );
        for e in &c.exhibits {
            assert!(e.garment_glb.starts_with(b"glTF") && e.garment_glb.len() > 10_000);
        }
        // What is listed is what a new process lists too (nothing hidden in temporary folders).
        let names: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().to_string())
            .filter(|n| !n.starts_with('.'))
            .collect();
        assert_eq!(
            names.len(),
            ids.len(),
            "round {round}: {names:?} vs {ids:?}"
        );
    }
    println!("{killed_mid} of 48 imports were killed before they finished");
    assert!(
        killed_mid > 0,
        "no import was ever interrupted: the test proved nothing"
    );
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_file(&garment);
}

/// A writer killed between its two renames leaves the previous version aside: the next reader
/// puts it back; a finished swap's leftover and a dead writer's temporary folder are cleared.
#[test]
fn a_version_left_aside_by_a_dead_writer_is_put_back() {
    let dir = temp_dir("aside");
    let defs = builtin_exhibits();
    let built = build_exhibit(&defs[0], None).unwrap();
    let (ex, glb) = (built.exhibit, built.glb);
    write_exhibit(&dir, &ex, &glb).unwrap();
    // No process has this id (above Linux's pid_max).
    let dead = 999_999_999u32;
    std::fs::rename(dir.join(&ex.id), dir.join(format!(".old-{}-{dead}", ex.id))).unwrap();
    std::fs::create_dir_all(dir.join(format!(".tmp-other-{dead}"))).unwrap();
    let c = load_collection(&dir).unwrap();
    assert_eq!(c.exhibits.len(), 1);
    assert_eq!(c.exhibits[0].exhibit.id, ex.id);
    assert!(!dir.join(format!(".tmp-other-{dead}")).exists());
    assert!(!dir.join(format!(".old-{}-{dead}", ex.id)).exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// A disk that fills during a save, as the file-size limit makes it (writes past 32 KiB fail,
/// the limit's signal ignored): `collection import` says in words that the exhibit could not be
/// written and the collection is unchanged, and it is: the exhibit it was replacing stays whole
/// and nothing half-written is left in the folder. `convert` over an existing file leaves it as
/// it was. Killed by the limit's signal instead (a crash during the save), the same holds.
#[test]
fn a_full_disk_or_a_crash_during_a_save_loses_nothing() {
    use std::process::Command;
    let dir = temp_dir("full");
    let bin = env!("CARGO_BIN_EXE_hakka-museum");
    let garment = generated_cardigan(&dir, "full-cardigan.glb");
    assert!(std::fs::metadata(&garment).unwrap().len() > 64 * 1024);
    let import = |limited: Option<&str>, title: &str| {
        let mut c = Command::new("sh");
        let script = match limited {
            // 64 blocks of 512 bytes; with the signal ignored a write past it fails as a full
            // disk does, without it the process is killed mid-write.
            Some(trap) => format!("{trap} ulimit -f 64; exec \"$0\" \"$@\""),
            None => "exec \"$0\" \"$@\"".into(),
        };
        c.args(["-c", &script, bin])
            .args(["collection", "import", garment.to_str().unwrap(), "--dir"])
            .arg(&dir)
            .args(["--id", "kept", "--title-en", title, "--title-zh", "衫"]);
        c.output().unwrap()
    };
    assert!(import(None, "first").status.success());
    let before = load_collection(&dir).unwrap();
    let glb_before = before.exhibits[0].garment_glb.clone();
    let whole = |why: &str| {
        let c = load_collection(&dir).unwrap();
        assert!(c.skipped.is_empty(), "{why}: {:?}", c.skipped);
        assert_eq!(c.exhibits.len(), 1, "{why}");
        assert_eq!(c.exhibits[0].exhibit.title.en, "first", "{why}");
        assert_eq!(c.exhibits[0].garment_glb, glb_before, "{why}");
    };
    let full = import(Some("trap '' XFSZ;"), "replacement");
    assert!(!full.status.success());
    let said = String::from_utf8_lossy(&full.stderr);
    assert!(
        said.contains("could not write the exhibit")
            && said.contains("the collection is unchanged"),
        "{said}"
    );
    whole("disk full");
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names,
        vec!["kept".to_string()],
        "nothing half-written is left"
    );

    let crashed = import(Some(""), "replacement");
    assert!(!crashed.status.success(), "killed by the file-size signal");
    whole("crash mid-write");

    // A converted file over an existing one: the old file stays, no temporary beside it.
    let out = dir.with_extension("full-out.obj");
    std::fs::write(&out, b"v 0 0 0\n").unwrap();
    let conv = Command::new("sh")
        .args(["-c", "trap '' XFSZ; ulimit -f 64; exec \"$0\" \"$@\"", bin])
        .args(["convert", garment.to_str().unwrap(), out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!conv.status.success());
    assert!(String::from_utf8_lossy(&conv.stderr).contains(out.to_str().unwrap()));
    assert_eq!(std::fs::read(&out).unwrap(), b"v 0 0 0\n");
    let beside: Vec<String> = std::fs::read_dir(out.parent().unwrap())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(&format!("hm-full-{}.full-out", std::process::id())))
        .collect();
    assert_eq!(beside.len(), 1, "{beside:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A collection folder that cannot be written (a read-only disk for root, who may write any
/// folder; a folder without write permission for anyone else): the museum's `collection list`
/// still reads it; `import` and `remove` each say in words that it cannot be written and that
/// the collection is unchanged, and it is, byte for byte.
#[test]
fn a_read_only_collection_is_read_and_left_unchanged() {
    use std::process::Command;
    let dir = temp_dir("read-only");
    let bin = env!("CARGO_BIN_EXE_hakka-museum");
    let garment = generated_cardigan(&dir, "ro-cardigan.glb");
    let g = garment.to_str().unwrap();
    let import = [
        "collection",
        "import",
        g,
        "--id",
        "kept",
        "--title-en",
        "K",
        "--title-zh",
        "衫",
    ];
    let first = Command::new(bin)
        .args(import)
        .arg("--dir")
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    let snapshot = || {
        let mut files: Vec<(String, Vec<u8>)> = Vec::new();
        for e in std::fs::read_dir(&dir).unwrap() {
            let e = e.unwrap();
            for f in std::fs::read_dir(e.path()).unwrap() {
                let f = f.unwrap().path();
                files.push((f.display().to_string(), std::fs::read(&f).unwrap()));
            }
        }
        files.sort();
        files
    };
    let before = snapshot();
    // The folder made unwritable for the command only; the script says so and stops if it is
    // still writable, so the test cannot pass on a folder that was never read-only.
    let script = r#"
probe() { if touch "$D/.probe" 2>/dev/null; then rm -f "$D/.probe"; echo "still writable" >&2; exit 99; fi; }
if [ "$(id -u)" = 0 ]; then
  exec unshare -m sh -c 'mount --bind "$D" "$D" && mount -o remount,bind,ro "$D" && if touch "$D/.probe" 2>/dev/null; then exit 99; fi && exec "$@"' sh "$@"
fi
chmod a-w "$D"/* "$D"; probe; "$@"; rc=$?; chmod u+w "$D" "$D"/*; exit $rc"#;
    let read_only = |args: &[&str]| {
        Command::new("sh")
            .args(["-c", script, "sh", bin])
            .args(args)
            .env("D", &dir)
            .output()
            .unwrap()
    };
    let d = dir.to_str().unwrap();
    let list = read_only(&["collection", "list", "--collection", d]);
    assert!(
        list.status.success(),
        "{}",
        String::from_utf8_lossy(&list.stderr)
    );
    assert!(String::from_utf8_lossy(&list.stdout).contains("kept"));
    let mut second = import.to_vec();
    second[4] = "another";
    for (what, args) in [
        ("import", [&second[..], &["--collection", d]].concat()),
        (
            "remove",
            vec!["collection", "remove", "--collection", d, "kept"],
        ),
    ] {
        let out = read_only(&args);
        assert_ne!(
            out.status.code(),
            Some(99),
            "the folder could not be made read-only"
        );
        assert!(
            !out.status.success(),
            "{what} succeeded in a read-only folder"
        );
        let said = String::from_utf8_lossy(&out.stderr);
        assert!(
            (said.contains("read-only disk") || said.contains("may not write"))
                && said.contains("the collection is unchanged")
                && !said.contains("panicked"),
            "{what}: {said}"
        );
        assert_eq!(snapshot(), before, "{what} changed the collection");
    }
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_file(&garment);
}
