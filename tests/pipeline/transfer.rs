//! Style-maintaining transfer (`fit::transfer`) against MakeHuman's own answer: the shirt fitted
//! on the young man carried to the heavy man, compared with MakeHuman's `.mhclo` fitting rule
//! applied to the heavy man (each shirt vertex tied to three vertices of the body's helper mesh
//! plus a scaled offset), then cleared of the skin.

use std::io::Read;
use std::path::Path;

use glam::Vec3;
use hakka_museum::body::Sex;
use hakka_museum::body::morph::{MacroModel, Phenotype};
use hakka_museum::fit::redress::{RedressJob, RedressParams};
use hakka_museum::fit::transfer::transfer;
use hakka_museum::geom::TriMesh;
use hakka_museum::geom::inside::InsideTest;
use hakka_museum::geom::io::{Format, ImportOptions, import};
use hakka_museum::job::Job;

use crate::data::shared_data;

/// Every vertex of MakeHuman's `base.obj` (body and helpers), decimetres, morphed by the
/// phenotype's targets over all their vertices (helpers included: the `.mhclo` rule needs them).
fn full_morph(p: &Phenotype) -> Vec<Vec3> {
    let base = shared_data().join("bodies/makehuman_hm08/base.obj");
    let mut v: Vec<Vec3> = crate::data::obj_v_lines(&base)
        .into_iter()
        .map(|c| Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32))
        .collect();
    let dir = MacroModel::default_dir();
    for (name, w) in p.target_weights() {
        let path = if let Some(m) = name.strip_prefix("measure/") {
            dir.join("measure").join(format!("{m}.target.gz"))
        } else {
            dir.join("macrodetails").join(format!("{name}.target.gz"))
        };
        let mut text = String::new();
        flate2::read::GzDecoder::new(std::fs::File::open(&path).unwrap())
            .read_to_string(&mut text)
            .unwrap();
        for l in text
            .lines()
            .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        {
            let f: Vec<&str> = l.split_whitespace().collect();
            let i: usize = f[0].parse().unwrap();
            let o = Vec3::new(
                f[1].parse().unwrap(),
                f[2].parse().unwrap(),
                f[3].parse().unwrap(),
            );
            v[i] += w * o;
        }
    }
    v
}

/// MakeHuman's `.mhclo` rule: Σ wᵢ V[vᵢ] + offset scaled per axis by the body's own distances
/// between the file's reference vertices; metres.
fn mhclo_fit(path: &Path, body: &[Vec3]) -> Vec<Vec3> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut scale = [1.0f32; 3];
    let mut out = Vec::new();
    let mut in_verts = false;
    for line in text.lines() {
        let f: Vec<&str> = line.split_whitespace().collect();
        match f.first().copied() {
            Some(axis @ ("x_scale" | "y_scale" | "z_scale")) => {
                let k = (axis.as_bytes()[0] - b'x') as usize;
                let (a, b): (usize, usize) = (f[1].parse().unwrap(), f[2].parse().unwrap());
                let den: f32 = f[3].parse().unwrap();
                scale[k] = (body[a][k] - body[b][k]).abs() / den;
            }
            Some("verts") => in_verts = true,
            _ if in_verts && f.len() == 9 => {
                let n: Vec<f32> = f.iter().map(|s| s.parse().unwrap()).collect();
                let p = body[n[0] as usize] * n[3]
                    + body[n[1] as usize] * n[4]
                    + body[n[2] as usize] * n[5]
                    + Vec3::new(n[6] * scale[0], n[7] * scale[1], n[8] * scale[2]);
                out.push(p * 0.1);
            }
            _ if in_verts && f.len() == 1 && f[0].parse::<usize>().is_ok() => {
                out.push(body[f[0].parse::<usize>().unwrap()] * 0.1);
            }
            _ if in_verts && !f.is_empty() => in_verts = false,
            _ => {}
        }
    }
    out
}

fn nearest(points: &[Vec3], p: Vec3) -> (usize, f32) {
    points
        .iter()
        .enumerate()
        .map(|(i, q)| (i, q.distance(p)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap()
}

#[test]
fn the_shirt_carried_to_the_heavy_man_as_makehuman_fits_it() {
    let data = shared_data().join("garments/makehuman");
    let mhclo = data.join("male_casualsuit03/male_casualsuit03.mhclo");
    let young_p = Phenotype::of_sex(Sex::Male);
    let heavy_p = Phenotype {
        weight: 1.0,
        ..young_p
    };
    let young_fit = mhclo_fit(&mhclo, &full_morph(&young_p));
    let heavy_fit = mhclo_fit(&mhclo, &full_morph(&heavy_p));
    assert_eq!(young_fit.len(), 2499, "one place per garment vertex");
    // Our reading of the rule gives the shipped fitted top (made by MakeHuman's rule) back.
    let bytes =
        std::fs::read(data.join("fitted/male_casualsuit03__top__on_hm08_male_young.obj")).unwrap();
    let shirt: TriMesh = import(&bytes, Format::Obj, &ImportOptions::default(), &|_| None)
        .unwrap()
        .0;
    let matched: Vec<usize> = shirt
        .positions
        .iter()
        .map(|&p| {
            let (i, d) = nearest(&young_fit, p);
            assert!(d < 1e-4, "a shipped shirt vertex {d} m from the rule's");
            i
        })
        .collect();

    let model = MacroModel::load(&MacroModel::default_dir()).unwrap();
    let young = model.shape(&young_p).unwrap();
    let heavy = model.shape(&heavy_p).unwrap();
    let carried = transfer(&young, &heavy, &shirt).unwrap();
    let dev = |m: &TriMesh| {
        let mut d: Vec<f32> = m
            .positions
            .iter()
            .zip(&matched)
            .map(|(p, &i)| p.distance(heavy_fit[i]))
            .collect();
        d.sort_by(f32::total_cmp);
        (
            d.iter().sum::<f32>() / d.len() as f32,
            d[d.len() * 95 / 100],
        )
    };
    let (mean, p95) = dev(&carried);
    let (mean0, p95_0) = dev(&shirt);
    println!(
        "against MakeHuman's fit on the heavy man: carried mean {:.1} mm, p95 {:.1} mm; left as it was {:.1} / {:.1} mm",
        mean * 1e3,
        p95 * 1e3,
        mean0 * 1e3,
        p95_0 * 1e3
    );
    assert!(
        mean < 0.6 * mean0 && p95 < 0.6 * p95_0,
        "the transfer follows the body"
    );
    assert!(mean < 0.005 && p95 < 0.012);

    // Then cleared of the skin where it is kept: nothing inside, the drape kept.
    let params = RedressParams {
        keep_placement: true,
        ..RedressParams::default()
    };
    let dressed = RedressJob::new(heavy.clone(), carried, params)
        .run()
        .unwrap();
    println!("{}", serde_json::to_string(&dressed.report).unwrap());
    let inside = InsideTest::new(&heavy);
    let n_in = dressed
        .mesh
        .positions
        .iter()
        .filter(|&&p| inside.is_inside(p))
        .count();
    assert_eq!(n_in, 0);
    let (mean_d, p95_d) = dev(&dressed.mesh);
    // Dressing afresh (placed by landmarks and ICP) is further from MakeHuman's fit.
    let fresh = RedressJob::new(heavy, shirt.clone(), RedressParams::default())
        .run()
        .unwrap();
    let (mean_f, p95_f) = dev(&fresh.mesh);
    let area = 100.0 * (dressed.mesh.area() / shirt.area() - 1.0);
    let mut theirs = shirt.clone();
    theirs.positions = matched.iter().map(|&i| heavy_fit[i]).collect();
    let their_area = 100.0 * (theirs.area() / shirt.area() - 1.0);
    println!(
        "cleared of the skin: mean {:.1} mm, p95 {:.1} mm from MakeHuman's fit (dressed afresh: {:.1} / {:.1} mm); area {area:+.2} % (MakeHuman's {their_area:+.2} %)",
        mean_d * 1e3,
        p95_d * 1e3,
        mean_f * 1e3,
        p95_f * 1e3
    );
    assert!(
        (area - their_area).abs() < 3.0,
        "the shirt grows as MakeHuman's does"
    );
    assert!(
        mean_d < mean_f,
        "transfer keeps the style better than dressing afresh"
    );
}
