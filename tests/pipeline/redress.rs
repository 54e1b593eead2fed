//! Redressing: a garment made for one body dressed onto another, checked by an independent
//! inside test (ray parity) and clearance from the skin.

use crate::data::shared_data;
use hakka_museum::body::{BodyParams, BodyShape, Sex, Size, generate_body};
use hakka_museum::fit::redress::{RedressJob, RedressParams};
use hakka_museum::garment::{CardiganStyle, generate_cardigan};
use hakka_museum::geom::inside::InsideTest;
use hakka_museum::geom::io::{Format, ImportOptions, import};
use hakka_museum::job::{Budget, Job, Step};

fn makehuman(name: &str) -> hakka_museum::geom::TriMesh {
    let dir = shared_data().join("bodies/makehuman_hm08/derived");
    let bytes = std::fs::read(dir.join(format!("{name}.obj"))).unwrap();
    import(&bytes, Format::Obj, &ImportOptions::default(), &|_| None)
        .unwrap()
        .0
}

/// A MakeHuman suit's top as fitted to the young man (in `tests/data`), in metres.
fn fitted_top(suit: &str) -> hakka_museum::geom::TriMesh {
    let path = shared_data().join(format!(
        "garments/makehuman/fitted/{suit}__top__on_hm08_male_young.obj"
    ));
    import(
        &std::fs::read(path).unwrap(),
        Format::Obj,
        &ImportOptions::default(),
        &|_| None,
    )
    .unwrap()
    .0
}

/// Checks a dressed garment independently of the job: no vertex inside the body by ray
/// parity, 99 % of vertices at least the skin offset − 0.5 mm from the skin (BVH distance).
fn check_clear(
    name: &str,
    body: &hakka_museum::geom::TriMesh,
    dressed: &hakka_museum::geom::TriMesh,
) {
    let inside = InsideTest::new(body);
    let n_in = dressed
        .positions
        .iter()
        .filter(|&&p| inside.is_inside(p))
        .count();
    assert_eq!(n_in, 0, "{name}: vertices inside the body");
    let bvh = hakka_museum::geom::bvh::Bvh::new(body);
    let clear = dressed
        .positions
        .iter()
        .filter(|&&p| bvh.closest(p).is_none_or(|c| c.2 >= 0.0025))
        .count();
    let share = clear as f64 / dressed.positions.len() as f64;
    assert!(share >= 0.99, "{name}: only {share:.4} at 2.5 mm or more");
    let mut edges = std::collections::HashSet::new();
    for t in &dressed.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            edges.insert((a.min(b), a.max(b)));
        }
    }
    let crossing = edges
        .iter()
        .filter(|&&(a, b)| {
            bvh.segment_crossings(dressed.positions[a as usize], dressed.positions[b as usize]) > 0
        })
        .count();
    println!(
        "{name}: {crossing} of {} garment edges pass through the skin",
        edges.len()
    );
    // On MakeHuman bodies 15–26 long sleeve edges still cut across an elbow between two clear
    // ends (FitReport::edges_through_skin_after); never more than one in a thousand.
    assert!(
        crossing < edges.len() / 1000,
        "{name}: {crossing} edges through the skin"
    );
}

/// A cardigan made for size M, dressed onto S, L and XL mannequins and the three MakeHuman
/// bodies (decimetres, converted), stepped a unit at a time as the museum does: nothing inside,
/// clear of the skin, the drape kept (area within 1 %), every seam closed to 0.5 mm.
#[test]
fn a_cardigan_made_for_m_dressed_on_every_body() {
    let m = BodyShape::new(BodyParams::size(Sex::Female, Size::M)).unwrap();
    let garment = generate_cardigan(&m, &CardiganStyle::default(), 0.0)
        .unwrap()
        .mesh;
    let mut bodies: Vec<(String, hakka_museum::geom::TriMesh)> = [Size::S, Size::L, Size::XL]
        .iter()
        .map(|&s| {
            (
                format!("female {s:?} mannequin"),
                generate_body(BodyParams::size(Sex::Female, s))
                    .unwrap()
                    .mesh,
            )
        })
        .collect();
    for n in [
        "hm08_female_young",
        "hm08_male_young",
        "hm08_male_young_heavy",
    ] {
        bodies.push((n.to_string(), makehuman(n)));
    }
    for (name, body) in bodies {
        let mut job = RedressJob::new(body.clone(), garment.clone(), RedressParams::default());
        let mut steps = 0;
        let dressed = loop {
            steps += 1;
            match job.step(&mut Budget::units(1)) {
                Step::Done(r) => break r.unwrap_or_else(|e| panic!("{name}: {e}")),
                Step::Working(_) => {}
            }
        };
        let r = &dressed.report;
        println!(
            "{name}: {steps} steps, {}",
            serde_json::to_string(r).unwrap()
        );
        check_clear(&name, &body, &dressed.mesh);
        assert_eq!(r.penetrating_vertices_after, 0, "{name}");
        assert!(
            r.area_change_pct.abs() < 1.0,
            "{name}: area {}",
            r.area_change_pct
        );
        assert!(r.sewing_pairs > 50, "{name}: the collar is sewn on");
        assert!(
            r.max_seam_gap_mm <= 0.5,
            "{name}: seam gap {}",
            r.max_seam_gap_mm
        );
    }
}

/// The MakeHuman shirt fitted to the young man (about 4 % of its vertices lie inside its own
/// body as shipped) dressed onto the heavy one: nothing inside.
#[test]
fn the_makehuman_shirt_on_the_heavy_man() {
    let shirt = fitted_top("male_casualsuit06");
    let body = makehuman("hm08_male_young_heavy");
    let dressed = RedressJob::new(body.clone(), shirt, RedressParams::default())
        .run()
        .unwrap();
    println!("{}", serde_json::to_string(&dressed.report).unwrap());
    let inside = InsideTest::new(&body);
    assert_eq!(
        dressed
            .mesh
            .positions
            .iter()
            .filter(|&&p| inside.is_inside(p))
            .count(),
        0
    );
}

/// A cardigan dressed over the MakeHuman shirt (itself dressed first on the young man): the
/// cardigan clear of the skin and nowhere under the shirt, by segments cast through both garments.
#[test]
fn a_cardigan_over_the_makehuman_shirt() {
    use hakka_museum::fit::layer::{layered_body, vertices_under_layer};
    let shirt = fitted_top("male_casualsuit03");
    let body = makehuman("hm08_male_young");
    let inner = RedressJob::new(body.clone(), shirt, RedressParams::default())
        .run()
        .unwrap();
    let m = BodyShape::new(BodyParams::size(Sex::Female, Size::M)).unwrap();
    let cardigan = generate_cardigan(&m, &CardiganStyle::default(), 0.0)
        .unwrap()
        .mesh;
    let plain = RedressJob::new(body.clone(), cardigan.clone(), RedressParams::default())
        .run()
        .unwrap();
    let before = vertices_under_layer(&body, &inner.mesh, &plain.mesh);
    let layered = layered_body(&body, &inner.mesh);
    let outer = RedressJob::new(layered, cardigan, RedressParams::default())
        .run()
        .unwrap();
    let under = vertices_under_layer(&body, &inner.mesh, &outer.mesh);
    let gaps = hakka_museum::geom::bvh::Bvh::new(&inner.mesh).distances(&outer.mesh.positions);
    let mut sorted = gaps.clone();
    sorted.sort_by(f32::total_cmp);
    println!(
        "cardigan over shirt: {before} vertices under the shirt dressed alone, {under} dressed over it; gap to the shirt min {:.1} mm, p1 {:.1} mm; area {:+.2} %",
        sorted[0] * 1e3,
        sorted[sorted.len() / 100] * 1e3,
        outer.report.area_change_pct
    );
    check_clear("cardigan over shirt", &body, &outer.mesh);
    assert!(
        before > 0,
        "dressed alone, the cardigan should cut through the shirt somewhere"
    );
    assert_eq!(under, 0, "cardigan vertices under the shirt");
    assert!(
        sorted[sorted.len() / 100] >= 0.0025,
        "99 % at 2.5 mm from the shirt or more"
    );
    assert!(outer.report.area_change_pct.abs() < 2.0);
}

/// One unit a step gives the same garment as one unlimited step, bit for bit.
#[test]
fn stepping_in_units_gives_the_same_garment() {
    let s = BodyShape::new(BodyParams::size(Sex::Female, Size::S)).unwrap();
    let garment = generate_cardigan(&s, &CardiganStyle::default(), 0.0)
        .unwrap()
        .mesh;
    let body = makehuman("hm08_female_young");
    let whole = RedressJob::new(body.clone(), garment.clone(), RedressParams::default())
        .run()
        .unwrap();
    let mut job = RedressJob::new(body, garment, RedressParams::default());
    let stepped = loop {
        if let Step::Done(r) = job.step(&mut Budget::units(1)) {
            break r.unwrap();
        }
    };
    assert_eq!(whole.mesh.positions, stepped.mesh.positions);
}

/// A body lying down, and the harness's body with its arms held out level: refused in words
/// (or dressed clear of the skin), never a panic.
#[test]
fn a_body_lying_down_or_in_t_pose_is_refused_in_words() {
    let s = BodyShape::new(BodyParams::size(Sex::Female, Size::S)).unwrap();
    let garment = generate_cardigan(&s, &CardiganStyle::default(), 0.0)
        .unwrap()
        .mesh;
    let mut lying = generate_body(BodyParams::size(Sex::Female, Size::M))
        .unwrap()
        .mesh;
    for p in lying.positions.iter_mut() {
        *p = glam::Vec3::new(p.x, p.z, -p.y);
    }
    let t_pose = import(
        &std::fs::read(shared_data().join("peerbench/body_20k.obj")).unwrap(),
        Format::Obj,
        &ImportOptions::default(),
        &|_| None,
    )
    .unwrap()
    .0;
    for (name, body) in [("lying down", lying), ("T-pose", t_pose)] {
        match RedressJob::new(body.clone(), garment.clone(), RedressParams::default()).run() {
            Err(e) => {
                let msg = e.to_string();
                println!("{name}: refused: {msg}");
                assert!(msg.len() > 20, "{name}: {msg}");
            }
            Ok(d) => check_clear(name, &body, &d.mesh),
        }
    }
}

/// A visitor's avatar as the booths make it (MakeHuman's body morphed to a woman of 1.70 m with
/// size L's girths): its stature and girths come out as asked, and a cardigan made for M dresses
/// onto it clear of the skin.
#[test]
fn a_makehuman_avatar_made_to_a_visitors_size() {
    use hakka_museum::body::morph::MacroModel;
    use hakka_museum::fit::try_on::{AvatarSpec, TryOn};
    use hakka_museum::job::Job;
    let l = BodyParams::size(Sex::Female, Size::L);
    let spec = AvatarSpec {
        stature: Some(1.70),
        ..AvatarSpec::of_size(Sex::Female, Size::L)
    };
    let s = BodyShape::new(BodyParams::size(Sex::Female, Size::M)).unwrap();
    let garment = generate_cardigan(&s, &CardiganStyle::default(), 0.0)
        .unwrap()
        .mesh;
    let model = MacroModel::load(&MacroModel::default_dir()).unwrap();
    let tried = TryOn::new(spec, garment, RedressParams::default())
        .with_model(std::sync::Arc::new(model))
        .run()
        .unwrap();
    // The last unit rigs the avatar for posing, the garment weighted from its skin.
    let posable = tried.posable.as_ref().unwrap();
    assert_eq!(posable.rig.weights.len(), tried.avatar.positions.len());
    assert_eq!(posable.garment.len(), tried.dressed.mesh.positions.len());
    // Then the cloth settled on the avatar under its own weight: lower, nothing inside.
    let draped = tried.draped.as_ref().unwrap().as_ref().unwrap();
    println!("draped: {}", serde_json::to_string(draped).unwrap());
    assert_eq!(draped.vertices_inside_after, 0);
    assert!(draped.centroid_drop_mm > 5.0, "{draped:?}");
    let (avatar, dressed) = (tried.avatar, tried.dressed);
    let m = hakka_museum::body::measure::measure_body(&avatar)
        .unwrap()
        .measurements;
    for (key, want) in [
        (hakka_museum::body::measure::Measure::Stature, 1.70),
        (
            hakka_museum::body::measure::Measure::ChestGirth,
            l.chest_girth as f64,
        ),
        (
            hakka_museum::body::measure::Measure::WaistGirth,
            l.waist_girth as f64,
        ),
        (
            hakka_museum::body::measure::Measure::HipGirth,
            l.hip_girth as f64,
        ),
    ] {
        println!("{key}: {:.4} for {want:.4}", m[&key]);
        assert!(
            (m[&key] - want).abs() < 0.005,
            "{key}: {} vs {want}",
            m[&key]
        );
    }
    check_clear("morphed hm08 woman", &avatar, &dressed.mesh);
}

/// Signed distance's sign (the closest feature's pseudonormal) against ray parity, an
/// independent inside test, on the mannequin and the MakeHuman bodies: points 5 mm inside and
/// outside every tenth vertex, and points spread through the body's box.
#[test]
fn signed_distance_signs_agree_with_ray_parity_on_real_bodies() {
    use hakka_museum::geom::bvh::signed_distances;
    let mut bodies = vec![(
        "female M mannequin".to_string(),
        generate_body(BodyParams::size(Sex::Female, Size::M))
            .unwrap()
            .mesh,
    )];
    for n in ["hm08_female_young", "hm08_male_young_heavy"] {
        bodies.push((n.to_string(), makehuman(n)));
    }
    for (name, body) in bodies {
        let normals = body.compute_vertex_normals();
        let mut q: Vec<glam::Vec3> = Vec::new();
        for (p, n) in body.positions.iter().zip(&normals).step_by(10) {
            q.push(*p + *n * 0.005);
            q.push(*p - *n * 0.005);
        }
        let bb = body.bounding_box();
        let mut rng = crate::rng::Xorshift(5);
        let mut rnd = || rng.unit();
        for _ in 0..3000 {
            q.push(bb.min + bb.size() * glam::Vec3::new(rnd(), rnd(), rnd()));
        }
        let d = signed_distances(&body, &q);
        let parity = InsideTest::new(&body);
        let differ = q
            .iter()
            .zip(&d)
            .filter(|(p, d)| (**d < 0.0) != parity.is_inside(**p))
            .count();
        println!(
            "{name}: {differ} of {} signs differ from ray parity",
            q.len()
        );
        assert!(differ * 1000 <= q.len(), "{name}: {differ} of {}", q.len());
    }
}

/// Sizing against a law it must obey: the M cardigan widened or narrowed about its own axis by
/// s (heights unchanged) has its girth ratio scaled by s and its shoulder ratio nearly so, its
/// ease in centimetres the garment's girth less the body's; and the verdict follows seed 001's
/// bounds (shoulders within 5 %, girth within 3 %).
#[test]
fn sizing_follows_the_garment_s_width() {
    use hakka_museum::fit::redress::Verdict;
    let m = BodyShape::new(BodyParams::size(Sex::Female, Size::M)).unwrap();
    let body = generate_body(BodyParams::size(Sex::Female, Size::M))
        .unwrap()
        .mesh;
    let cardigan = generate_cardigan(&m, &CardiganStyle::default(), 0.0)
        .unwrap()
        .mesh;
    let c = cardigan.bounding_box().center();
    let fit = |s: f32| {
        let mut g = cardigan.clone();
        for p in &mut g.positions {
            p.x = c.x + (p.x - c.x) * s;
            p.z = c.z + (p.z - c.z) * s;
        }
        RedressJob::new(body.clone(), g, RedressParams::default())
            .run()
            .unwrap()
            .report
            .fit
    };
    let base = fit(1.0);
    println!("{}", serde_json::to_string(&base).unwrap());
    for s in [0.65f32, 0.75, 1.1] {
        let f = fit(s);
        println!("×{s}: {}", serde_json::to_string(&f).unwrap());
        assert_eq!(f.girth_at, base.girth_at);
        let girth = f.hip_girth_ratio / base.hip_girth_ratio;
        assert!(
            (girth - s as f64).abs() < 0.005 * s as f64,
            "girth ×{girth} for ×{s}"
        );
        let shoulders = f.shoulder_width_ratio / base.shoulder_width_ratio;
        assert!(
            (shoulders - s as f64).abs() < 0.03,
            "shoulders ×{shoulders} for ×{s}"
        );
        // Ease is garment minus body, so its change is the garment's own change.
        let body_girth_cm = base.girth_ease_cm / (base.hip_girth_ratio - 1.0);
        let garment_cm = base.hip_girth_ratio * body_girth_cm;
        let want = base.girth_ease_cm + (s as f64 - 1.0) * garment_cm;
        assert!(
            (f.girth_ease_cm - want).abs() < 0.5,
            "{} vs {want}",
            f.girth_ease_cm
        );
        let expected = if f.shoulder_width_ratio < 0.95 || f.hip_girth_ratio < 0.97 {
            Verdict::TooSmall
        } else if f.shoulder_width_ratio > 1.05 || f.hip_girth_ratio > 1.03 {
            Verdict::TooLarge
        } else {
            Verdict::Fits
        };
        assert_eq!(f.verdict, expected);
    }
    // The loose Hakka cut: some 20 cm or more of ease at the girth on the body it was made for.
    assert!(base.girth_ease_cm > 15.0, "{}", base.girth_ease_cm);
    assert_eq!(base.verdict, Verdict::TooLarge);
    assert_eq!(fit(0.65).verdict, Verdict::TooSmall);
}
