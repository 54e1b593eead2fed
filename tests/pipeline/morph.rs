//! Avatars from MakeHuman's macro targets (`body::morph`): the product rule against MakeHuman's
//! own morphed bodies, the phenotype solved to ANSUR II sizes, and damaged avatar folders.

use std::path::{Path, PathBuf};

use hakka_museum::body::morph::{MacroModel, MorphError, Phenotype};
use hakka_museum::body::resize::Targets;
use hakka_museum::body::{BodyParams, Sex, Size, measure::measure_body};

use crate::data::shared_data;

/// The `v` lines of an OBJ in file order, decimetres to metres.
fn obj_vertices(path: &Path) -> Vec<[f64; 3]> {
    crate::data::obj_v_lines(path)
        .into_iter()
        .map(|v| v.map(|c| c * 0.1))
        .collect()
}

fn model() -> MacroModel {
    MacroModel::load(&MacroModel::default_dir()).expect("assets/avatars holds the avatar data")
}

/// MakeHuman's own female, male and heavy male (in `tests/data`, made by MakeHuman's
/// modifier code) come out of our blend of the shipped targets vertex for vertex.
#[test]
fn macro_targets_reproduce_makehumans_own_bodies() {
    let m = model();
    let dir = shared_data().join("bodies/makehuman_hm08/derived");
    for (name, p, tol_mm) in [
        ("hm08_male_young", Phenotype::of_sex(Sex::Male), 0.01),
        (
            "hm08_male_young_heavy",
            Phenotype {
                weight: 1.0,
                ..Phenotype::of_sex(Sex::Male)
            },
            0.01,
        ),
        // 48 vertices (soles, lips) differ by up to 1.05 mm in MakeHuman's file.
        ("hm08_female_young", Phenotype::of_sex(Sex::Female), 1.5),
    ] {
        let want = obj_vertices(&dir.join(format!("{name}.obj")));
        let got = m.shape(&p).unwrap();
        assert_eq!(got.positions.len(), want.len());
        let worst = got
            .positions
            .iter()
            .zip(&want)
            .map(|(g, w)| {
                let d = [g.x as f64 - w[0], g.y as f64 - w[1], g.z as f64 - w[2]];
                (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
            })
            .fold(0.0, f64::max);
        println!("{name}: worst vertex {:.4} mm", worst * 1e3);
        assert!(worst * 1e3 <= tol_mm, "{name}: {:.4} mm", worst * 1e3);
    }
}

/// Women's and men's S and XL: the morph alone reaches the stature within 5 mm and the girths
/// within 3 cm (the model's range), heavier sizes take more weight, and the finished avatar
/// measures the size within 5 mm.
#[test]
fn avatars_are_solved_to_ansur_sizes() {
    let m = model();
    for sex in [Sex::Female, Sex::Male] {
        let mut last_weight = -1.0;
        for size in [Size::S, Size::XL] {
            let b = BodyParams::size(sex, size);
            let want = Targets {
                stature: Some(b.stature as f64),
                chest: Some(b.chest_girth as f64),
                waist: Some(b.waist_girth as f64),
                hip: Some(b.hip_girth as f64),
            };
            let t = std::time::Instant::now();
            let fitted = m.fit(sex, &want).unwrap();
            let p = fitted.phenotype;
            println!(
                "{sex:?} {size:?} in {:.2} s: height {:.3} weight {:.3} muscle {:.3}, bust {:+.2} waist {:+.2} hips {:+.2}",
                t.elapsed().as_secs_f64(),
                p.height,
                p.weight,
                p.muscle,
                p.bust,
                p.waist,
                p.hips
            );
            let got = measure_body(&fitted.mesh).unwrap().measurements;
            let only = fitted.model_only;
            for (key, w, o, tol) in [
                (
                    hakka_museum::body::measure::Measure::Stature,
                    want.stature,
                    only.stature,
                    0.005,
                ),
                (
                    hakka_museum::body::measure::Measure::ChestGirth,
                    want.chest,
                    only.chest,
                    0.03,
                ),
                (
                    hakka_museum::body::measure::Measure::WaistGirth,
                    want.waist,
                    only.waist,
                    0.03,
                ),
                (
                    hakka_museum::body::measure::Measure::HipGirth,
                    want.hip,
                    only.hip,
                    0.03,
                ),
            ] {
                let (w, o) = (w.unwrap(), o.unwrap());
                println!(
                    "  {key}: want {w:.4}, morph {o:.4} ({:+.1} cm), avatar {:.4}",
                    100.0 * (o - w),
                    got[&key]
                );
                assert!(
                    (o - w).abs() < tol,
                    "{sex:?} {size:?} {key}: morph {o} for {w}"
                );
                assert!(
                    (got[&key] - w).abs() < 0.005,
                    "{sex:?} {size:?} {key}: {} for {w}",
                    got[&key]
                );
            }
            assert!(p.weight > last_weight, "{sex:?} {size:?} is heavier");
            last_weight = p.weight;
        }
    }
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hakka-morph-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(d.join("macrodetails/height")).unwrap();
    std::fs::create_dir_all(d.join("macrodetails/proportions")).unwrap();
    std::fs::create_dir_all(d.join("measure")).unwrap();
    d
}

fn copy_avatar_folder(to: &Path, skip: &str) {
    let from = MacroModel::default_dir();
    for sub in [
        "",
        "macrodetails",
        "macrodetails/height",
        "macrodetails/proportions",
        "measure",
    ] {
        for e in std::fs::read_dir(from.join(sub)).unwrap() {
            let p = e.unwrap().path();
            let name = p.file_name().unwrap().to_str().unwrap().to_string();
            if p.is_file() && name != skip {
                std::fs::copy(&p, to.join(sub).join(&name)).unwrap();
            }
        }
    }
}

/// A missing target is named when a body needs it; a truncated target or base mesh is refused
/// at loading with its file (and line) named.
#[test]
fn damaged_avatar_folders_are_refused_in_words() {
    let d = scratch("missing");
    copy_avatar_folder(&d, "universal-male-young-maxmuscle-averageweight.target.gz");
    let m = MacroModel::load(&d).unwrap();
    assert!(m.shape(&Phenotype::of_sex(Sex::Male)).is_ok());
    let e = m
        .shape(&Phenotype {
            muscle: 0.8,
            ..Phenotype::of_sex(Sex::Male)
        })
        .unwrap_err();
    println!("{e}");
    assert!(matches!(e, MorphError::MissingTarget(_)));
    assert!(
        e.to_string()
            .contains("universal-male-young-maxmuscle-averageweight.target.gz")
    );

    // A target cut short mid-stream.
    let t = d.join("macrodetails/african-male-young.target.gz");
    let bytes = std::fs::read(&t).unwrap();
    std::fs::write(&t, &bytes[..bytes.len() / 2]).unwrap();
    let e = MacroModel::load(&d)
        .err()
        .expect("a truncated target is refused");
    println!("{e}");
    assert!(
        e.to_string().contains("african-male-young.target.gz"),
        "{e}"
    );
    std::fs::write(&t, &bytes).unwrap();

    // A base mesh cut short.
    let obj = d.join("hm08_base_body.obj");
    let text = std::fs::read_to_string(&obj).unwrap();
    std::fs::write(&obj, &text[..text.len() / 3]).unwrap();
    let e = MacroModel::load(&d)
        .err()
        .expect("a truncated body is refused");
    println!("{e}");
    assert!(e.to_string().contains("hm08_base_body.obj"), "{e}");
    let _ = std::fs::remove_dir_all(&d);
}
