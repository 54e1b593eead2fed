//! The collection store: atomic writes, broken exhibits skipped with a reason, ANSUR numbers.

use crate::data::shared_data;
use hakka_museum::body::sizes::{ANSUR_COLUMNS, Sex, ansur};
use hakka_museum::collection::builtin::{build_exhibit, builtin_exhibits};
use hakka_museum::collection::store::remove_exhibit;
use hakka_museum::collection::{load_collection, write_exhibit};
use std::path::PathBuf;

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hm-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn written_exhibits_load_and_broken_ones_are_skipped() {
    let dir = temp_dir("store");
    let defs = builtin_exhibits();
    let (ex, glb) = build_exhibit(&defs[0]).unwrap();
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

#[test]
fn the_built_in_collection_is_committed_and_whole() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/collection");
    let c = load_collection(&dir).unwrap();
    assert!(c.skipped.is_empty(), "{:?}", c.skipped);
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
