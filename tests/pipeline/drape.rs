//! The drape solver against answers known without it: a hanging strip's catenary, cloth come to
//! rest on a sphere, the same rest shape at two step sizes, a far too large step that stays
//! finite, bad garments refused or repaired in words, and a dressed cardigan settling on its
//! body with nothing inside (signed distance and ray parity).

use glam::Vec3;
use hakka_museum::fit::drape::{Cloth, DrapeError, DrapeJob, DrapeParams, RestShape};
use hakka_museum::geom::TriMesh;
use hakka_museum::geom::inside::InsideTest;
use hakka_museum::job::{Budget, Job, Step};

/// A rectangle of `nx` × `ny` vertices, `w` × `h` m, in the plane through `origin` spanned by
/// `u` and `v`; triangles alternate their diagonal so the mesh has no preferred shear direction.
fn sheet(origin: Vec3, u: Vec3, v: Vec3, w: f32, h: f32, nx: usize, ny: usize) -> TriMesh {
    let mut positions = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let (s, t) = (i as f32 / (nx - 1) as f32, j as f32 / (ny - 1) as f32);
            positions.push(origin + u * (s * w) + v * (t * h));
        }
    }
    let mut triangles = Vec::new();
    let id = |i: usize, j: usize| (j * nx + i) as u32;
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            if (i + j) % 2 == 0 {
                triangles.push([a, b, c]);
                triangles.push([a, c, d]);
            } else {
                triangles.push([a, b, d]);
                triangles.push([b, c, d]);
            }
        }
    }
    TriMesh::new(positions, triangles)
}

fn run(job: &mut DrapeJob) -> hakka_museum::fit::drape::Draped {
    job.run().unwrap_or_else(|e| panic!("{e}"))
}

/// A strip 1.2 m long and 3 cm wide, its two ends pinned 0.9 m apart at the same height, with
/// no bending stiffness, hangs as a catenary: the sag a of the curve y = a cosh(x / a) through
/// the pins with the strip's length, a (cosh(D / 2a) − 1), is 0.3532 m (solved below). The
/// middle of the strip comes within 1.5 % of it.
#[test]
fn a_strip_pinned_at_its_ends_hangs_as_a_catenary() {
    let (len, span) = (1.2f32, 0.9f32);
    // The strip laid straight between the pins first would need to stretch: start it hanging
    // in a V of its own length, which it leaves for the catenary.
    let nx = 61;
    let mut strip = sheet(Vec3::ZERO, Vec3::X, Vec3::Z, len, 0.03, nx, 3);
    let drop = ((len / 2.0).powi(2) - (span / 2.0).powi(2)).sqrt();
    for p in strip.positions.iter_mut() {
        let s = p.x / len; // 0..1 along the strip
        let along = if s < 0.5 { s } else { 1.0 - s } * 2.0; // 0 at the ends, 1 in the middle
        let x = (s - 0.5) * span;
        *p = Vec3::new(x, -drop * along, p.z);
    }
    let mut fabric = hakka_museum::fit::fabric::Fabric::cotton();
    fabric.bending_un_m = 1e-6; // no bending to speak of: a chain
    let params = DrapeParams::default().with_fabric(fabric);
    let mut job = DrapeJob::new(strip.clone(), None, params, 6.0).unwrap();
    for j in 0..3 {
        job.cloth_mut().pin(j * nx);
        job.cloth_mut().pin(j * nx + nx - 1);
    }
    let draped = run(&mut job);
    let sag = catenary_sag(len, span);
    let middle = draped.mesh.positions[nx + nx / 2].y as f64;
    println!(
        "catenary: sag {:.4} m simulated, {sag:.4} m analytic; {}",
        -middle,
        serde_json::to_string(&draped.report).unwrap()
    );
    assert!((sag - 0.3532).abs() < 1e-3, "analytic sag {sag}");
    assert!(
        ((-middle) - sag).abs() / sag < 0.015,
        "sag {} against {sag}",
        -middle
    );
    assert!(draped.report.stretch_pct.max < 1.0, "the strip stretched");
    assert!(draped.report.settled_after_s.is_some(), "still swinging");
}

/// The sag of a chain of length `len` hung from two pins `span` apart at one height: the
/// catenary's parameter a from len = 2 a sinh(span / 2a) by bisection, then a (cosh(span / 2a) − 1).
fn catenary_sag(len: f32, span: f32) -> f64 {
    let (mut lo, mut hi) = (0.01f64, 10.0f64);
    for _ in 0..200 {
        let a = 0.5 * (lo + hi);
        if 2.0 * a * (span as f64 / (2.0 * a)).sinh() > len as f64 {
            lo = a;
        } else {
            hi = a;
        }
    }
    let a = 0.5 * (lo + hi);
    a * ((span as f64 / (2.0 * a)).cosh() - 1.0)
}

/// A drape may start away from the garment's own shape (the dressing skinned into a pose),
/// which stays its rest shape: the strip of the catenary test at rest straight and flat,
/// started in the V with its ends pinned 0.9 m apart, hangs as the same catenary and measured
/// against its straight rest stretches under 1.5 %. Left where it was, pinned at its own ends,
/// it could not sag at all. A start of the wrong size or with a NaN is refused in words.
#[test]
fn a_drape_started_away_from_its_rest_shape_relaxes_to_it() {
    let (len, span) = (1.2f32, 0.9f32);
    let nx = 61;
    let strip = sheet(Vec3::ZERO, Vec3::X, Vec3::Z, len, 0.03, nx, 3);
    let drop = ((len / 2.0).powi(2) - (span / 2.0).powi(2)).sqrt();
    let start: Vec<Vec3> = strip
        .positions
        .iter()
        .map(|p| {
            let s = p.x / len;
            let along = if s < 0.5 { s } else { 1.0 - s } * 2.0;
            Vec3::new((s - 0.5) * span, -drop * along, p.z)
        })
        .collect();
    let mut fabric = hakka_museum::fit::fabric::Fabric::cotton();
    fabric.bending_un_m = 1e-6;
    let params = DrapeParams::default().with_fabric(fabric);
    let new = || DrapeJob::new(strip.clone(), None, params.clone(), 6.0).unwrap();
    let wrong = new().starting_at(&start[1..]).err().unwrap().to_string();
    assert!(wrong.contains("start positions"), "{wrong}");
    let mut nan = start.clone();
    nan[7].y = f32::NAN;
    let bad = new().starting_at(&nan).err().unwrap().to_string();
    assert!(bad.contains("vertex 7"), "{bad}");
    let mut job = new().starting_at(&start).unwrap();
    for j in 0..3 {
        job.cloth_mut().pin(j * nx);
        job.cloth_mut().pin(j * nx + nx - 1);
    }
    let draped = run(&mut job);
    let sag = catenary_sag(len, span);
    let middle = draped.mesh.positions[nx + nx / 2].y as f64;
    println!(
        "started in the V: sag {:.4} m simulated, {sag:.4} m analytic; {}",
        -middle,
        serde_json::to_string(&draped.report).unwrap()
    );
    assert!(
        ((-middle) - sag).abs() / sag < 0.015,
        "sag {} against {sag}",
        -middle
    );
    // (1.05 % measured; the catenary test's strip, whose rest is the V itself, stays under 1 %.)
    assert!(draped.report.stretch_pct.max < 1.5, "the strip stretched");
}

/// A UV sphere of `r` about `c`.
fn sphere(c: Vec3, r: f32, rings: usize, sectors: usize) -> TriMesh {
    let mut positions = vec![c + Vec3::Y * r];
    for i in 1..rings {
        let th = std::f32::consts::PI * i as f32 / rings as f32;
        for j in 0..sectors {
            let ph = std::f32::consts::TAU * j as f32 / sectors as f32;
            positions.push(c + r * Vec3::new(th.sin() * ph.cos(), th.cos(), -th.sin() * ph.sin()));
        }
    }
    positions.push(c - Vec3::Y * r);
    let last = positions.len() as u32 - 1;
    let ring = |i: usize, j: usize| (1 + (i - 1) * sectors + j % sectors) as u32;
    let mut triangles = Vec::new();
    for j in 0..sectors {
        triangles.push([0, ring(1, j), ring(1, j + 1)]);
        for i in 1..rings - 1 {
            let (a, b, c2, d) = (
                ring(i, j),
                ring(i + 1, j),
                ring(i + 1, j + 1),
                ring(i, j + 1),
            );
            triangles.push([a, b, c2]);
            triangles.push([a, c2, d]);
        }
        triangles.push([ring(rings - 1, j), last, ring(rings - 1, j + 1)]);
    }
    TriMesh::new(positions, triangles)
}

/// A square of cotton 0.8 m across dropped from 5 cm above a sphere of 0.25 m comes to rest on
/// it within 4 s: every vertex outside the sphere (its analytic distance, and ray parity on the mesh),
/// none farther than the offset plus 2 mm where it touches, the middle resting on the top, the
/// corners hanging down past the equator, and still.
#[test]
fn cloth_dropped_on_a_sphere_comes_to_rest_on_it() {
    let c = Vec3::new(0.0, 1.0, 0.0);
    let r = 0.25;
    let ball = sphere(c, r, 48, 96);
    let cloth = sheet(
        Vec3::new(-0.4, c.y + r + 0.05, 0.4),
        Vec3::X,
        -Vec3::Z,
        0.8,
        0.8,
        41,
        41,
    );
    let params = DrapeParams::default();
    let draped = run(&mut DrapeJob::new(cloth, Some(&ball), params, 4.0).unwrap());
    let report = &draped.report;
    println!("sphere: {}", serde_json::to_string(report).unwrap());
    let inside = InsideTest::new(&ball);
    let x = &draped.mesh.positions;
    // The mesh sphere lies inside the analytic one (its faces are chords): against the mesh.
    let by_parity = x.iter().filter(|&&p| inside.is_inside(p)).count();
    assert_eq!(by_parity, 0, "vertices inside by ray parity");
    assert_eq!(report.vertices_inside_after, 0);
    let middle = x[20 * 41 + 20];
    assert!(
        (middle - c).length() - r < 0.003 + 0.002 && middle.y > c.y + r - 0.01,
        "the middle rests on top: {middle}"
    );
    for corner in [0, 40, 40 * 41, 41 * 41 - 1] {
        assert!(
            x[corner].y < c.y,
            "corner {corner} hangs down: {}",
            x[corner]
        );
    }
    assert!(
        report.settled_after_s.is_some_and(|s| s < 4.0),
        "not settled: {:?}",
        report.speed_at_end_mm_s
    );
    assert!(
        report.stretch_pct.p95 < 3.0,
        "stretch {:?}",
        report.stretch_pct
    );
}

/// A sphere of 0.25 m about (0, 1, 0) (32 rings of 64) and a square of cloth 0.6 m across,
/// 25 × 25 vertices, level at `height` above it.
fn sheet_over_ball(height: f32) -> (TriMesh, TriMesh) {
    let ball = sphere(Vec3::new(0.0, 1.0, 0.0), 0.25, 32, 64);
    let cloth = sheet(
        Vec3::new(-0.3, height, 0.3),
        Vec3::X,
        -Vec3::Z,
        0.6,
        0.6,
        25,
        25,
    );
    (ball, cloth)
}

/// Two squares of cotton, one 2 cm over the other (turned 10° against it, so no vertex lies
/// over another), dropped on a sphere: the lower comes to rest on the sphere and the upper on
/// it, a layer's gap apart; without cloth against cloth the upper falls through the lower onto
/// the sphere, crossing it everywhere. (Where the two hang in folds round the sphere, a few of
/// one's edges still cut the other's between its vertices: edge against edge is not handled.)
#[test]
fn a_sheet_dropped_on_another_lies_on_it() {
    let (ball, lower) = sheet_over_ball(1.27);
    let turn = glam::Quat::from_rotation_y(10f32.to_radians());
    let centre = Vec3::new(0.0, 1.29, 0.0);
    let upper: Vec<Vec3> = lower
        .positions
        .iter()
        .map(|&p| centre + turn * (p - Vec3::new(0.0, 1.27, 0.0)))
        .collect();
    let n = lower.positions.len() as u32;
    let mut positions = lower.positions.clone();
    positions.extend(upper);
    let mut triangles = lower.triangles.clone();
    triangles.extend(lower.triangles.iter().map(|t| t.map(|v| v + n)));
    let both = TriMesh::new(positions, triangles);
    let drop = |self_contact: bool| {
        let params = DrapeParams::default().with_self_contact(self_contact);
        run(&mut DrapeJob::new(both.clone(), Some(&ball), params, 1.5).unwrap())
    };
    let layered = drop(true);
    let r = &layered.report;
    println!("two sheets: {}", serde_json::to_string(r).unwrap());
    assert_eq!(r.self_intersections_before, 0);
    assert!(r.layer_contacts > 500, "{} contacts", r.layer_contacts);
    assert_eq!(r.vertices_inside_after, 0);
    // The middles: the upper rests on the lower, about a layer's gap above it.
    let middle = 12 * 25 + 12;
    let x = &layered.mesh.positions;
    let gap = DrapeParams::default().layer_gap() as f32;
    let (low, high) = (x[middle], x[middle + n as usize]);
    let apart = high.distance(Vec3::new(0.0, 1.0, 0.0)) - low.distance(Vec3::new(0.0, 1.0, 0.0));
    assert!(
        apart > 0.5 * gap && apart < 3.0 * gap,
        "the upper middle {high} is {:.2} mm over the lower {low}",
        apart * 1e3
    );
    let through = drop(false);
    println!(
        "two sheets, no cloth contact: {}",
        serde_json::to_string(&through.report).unwrap()
    );
    assert!(
        r.self_intersections_after * 5 < through.report.self_intersections_after,
        "crossings: {} with cloth against cloth, {} without",
        r.self_intersections_after,
        through.report.self_intersections_after
    );
}

/// The rest shape does not depend on the step size: the sphere's drape at 32 substeps a frame
/// and at 64, vertex by vertex, within 1 cm on average (a cloth folds where small differences
/// send it, so single vertices may differ more).
#[test]
fn the_rest_shape_does_not_depend_on_the_step_size() {
    let (ball, cloth) = sheet_over_ball(1.27);
    let at = |substeps: usize| {
        let p = DrapeParams::default().with_substeps(substeps);
        run(&mut DrapeJob::new(cloth.clone(), Some(&ball), p, 2.0).unwrap())
            .mesh
            .positions
    };
    let (a, b) = (at(32), at(64));
    let mean = a.iter().zip(&b).map(|(p, q)| p.distance(*q)).sum::<f32>() / a.len() as f32;
    println!("32 vs 64 substeps: mean difference {:.2} mm", mean * 1e3);
    assert!(mean < 0.01, "mean difference {mean} m");
}

/// A time step far too large (10 frames a second, one substep) settles slower but never blows
/// up: every vertex finite, no speed beyond the bound, nothing inside the sphere.
#[test]
fn a_far_too_large_step_stays_finite() {
    let (ball, cloth) = sheet_over_ball(1.3);
    let p = DrapeParams::default().with_fps(10.0).with_substeps(1);
    let max_speed = p.max_speed;
    let mut job = DrapeJob::new(cloth, Some(&ball), p, 3.0).unwrap();
    loop {
        match job.step(&mut Budget::units(1)) {
            Step::Working(_) => {
                let cloth: &Cloth = job.cloth();
                assert!(cloth.positions().iter().all(|p| p.is_finite()));
                assert!(cloth.max_speed() <= max_speed * 1.001);
            }
            Step::Done(r) => {
                let d = r.unwrap();
                println!(
                    "10 fps, 1 substep: {}",
                    serde_json::to_string(&d.report).unwrap()
                );
                assert_eq!(d.report.vertices_inside_after, 0);
                break;
            }
        }
    }
}

/// Stepped a frame at a time (as the museum does) or run at once: the same result.
#[test]
fn stepped_in_frames_or_at_once_the_same() {
    let cloth = sheet(
        Vec3::new(0.0, 1.0, 0.0),
        Vec3::X,
        -Vec3::Z,
        0.3,
        0.3,
        11,
        11,
    );
    let ball = sphere(Vec3::new(0.15, 0.8, -0.15), 0.12, 16, 32);
    let p = DrapeParams::default();
    let once = run(&mut DrapeJob::new(cloth.clone(), Some(&ball), p.clone(), 0.5).unwrap());
    let mut job = DrapeJob::new(cloth, Some(&ball), p, 0.5).unwrap();
    let stepped = loop {
        if let Step::Done(r) = job.step(&mut Budget::units(1)) {
            break r.unwrap();
        }
    };
    assert_eq!(once.mesh.positions, stepped.mesh.positions);
}

/// Garments that cannot be simulated are refused in words; degenerate triangles and fins are
/// left out and said.
#[test]
fn bad_garments_are_refused_or_repaired_in_words() {
    let p = DrapeParams::default();
    let empty = TriMesh::new(vec![Vec3::ZERO; 3], vec![]);
    assert!(matches!(Cloth::new(&empty, &p), Err(DrapeError::Empty)));
    let mut nan = sheet(Vec3::ZERO, Vec3::X, Vec3::Y, 1.0, 1.0, 3, 3);
    nan.positions[4].y = f32::NAN;
    let e = Cloth::new(&nan, &p).err().unwrap().to_string();
    assert!(
        e.contains("vertex 4") && e.contains("not a finite number"),
        "{e}"
    );
    let mut bad_index = sheet(Vec3::ZERO, Vec3::X, Vec3::Y, 1.0, 1.0, 3, 3);
    bad_index.triangles[0][1] = 99;
    assert!(matches!(
        Cloth::new(&bad_index, &p),
        Err(DrapeError::BadIndex { vertex: 99, .. })
    ));
    let big = sheet(Vec3::ZERO, Vec3::X, Vec3::Y, 1.0, 1.0, 300, 300);
    let e = Cloth::new(
        &big,
        &DrapeParams {
            max_triangles: 100_000,
            ..p.clone()
        },
    )
    .err()
    .unwrap()
    .to_string();
    assert!(
        e.contains("178802 triangles") && e.contains("decimate"),
        "{e}"
    );
    // A sliver with no area and a fin (a third triangle on an interior edge).
    let mut mended = sheet(Vec3::ZERO, Vec3::X, Vec3::Y, 1.0, 1.0, 3, 3);
    mended.triangles.push([0, 1, 1]);
    mended.positions.push(Vec3::new(0.5, 0.5, 0.5));
    let t = mended.triangles[0];
    mended.triangles.push([t[0], t[2], 9]);
    let cloth = Cloth::new(&mended, &p).unwrap();
    let said = cloth.repairs.join("; ");
    assert!(said.contains("1 sliver or degenerate triangle"), "{said}");
    assert!(said.contains("1 edge shared by more than two"), "{said}");
    let e = DrapeJob::new(mended, None, p, f32::NAN)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("NaN s of simulation"), "{e}");
    assert!(RestShape::parse("flat") == Some(RestShape::Flat));
}

/// How many of `points` lie inside `body` by ray parity (independent of the signed distance
/// the solver uses).
fn inside_by_parity(body: &TriMesh, points: &[Vec3]) -> usize {
    let inside = InsideTest::new(body);
    points.iter().filter(|&&p| inside.is_inside(p)).count()
}

/// Checks a draped garment on its body: nothing inside by ray parity and by signed distance
/// (none deeper than 1 mm from the tenth frame on), no self-intersection the dressed garment did
/// not have, stretch mean < 1 % and p95 < 3 %, and still on (mean gap within 5 mm of the
/// dressed one's, or closer). The longest edge's stretch and the settling time are printed (the
/// drape's targets of max < 10 % and settled within 1.5 s are not met yet on real garments).
fn check_draped(name: &str, body: &TriMesh, dressed: &TriMesh, seconds: f32) -> TriMesh {
    let mut job = DrapeJob::new(dressed.clone(), Some(body), DrapeParams::default(), seconds)
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    let skin = hakka_museum::geom::bvh::SignedBvh::new(body);
    let mut frame = 0;
    let draped = loop {
        match job.step(&mut Budget::units(1)) {
            Step::Working(_) => {
                frame += 1;
                let d = skin.distances(&job.positions());
                let deepest = d.iter().fold(0.0f32, |m, &d| m.max(-d));
                if frame >= 10 {
                    assert!(
                        deepest <= 0.001,
                        "{name}: {:.2} mm inside at frame {frame}",
                        deepest * 1e3
                    );
                }
            }
            Step::Done(r) => break r.unwrap_or_else(|e| panic!("{name}: {e}")),
        }
    };
    let r = &draped.report;
    println!("{name}: {}", serde_json::to_string(r).unwrap());
    assert_eq!(
        inside_by_parity(body, &draped.mesh.positions),
        0,
        "{name}: vertices inside by ray parity"
    );
    assert_eq!(r.vertices_inside_after, 0, "{name}");
    assert!(
        r.self_intersections_after <= r.self_intersections_before,
        "{name}: self-intersections {} -> {}",
        r.self_intersections_before,
        r.self_intersections_after
    );
    let s = &r.stretch_pct;
    assert!(s.mean < 1.0 && s.p95 < 3.0, "{name}: stretch {s:?}");
    assert!(
        r.mean_gap_mm.after <= r.mean_gap_mm.before + 5.0,
        "{name}: gap {:?}",
        r.mean_gap_mm
    );
    assert!(r.centroid_drop_mm > 0.0, "{name}: it did not come down");
    draped.mesh
}

/// MakeHuman's T-shirt fitted to its young man (real garment, real body), dressed and draped
/// in cotton.
#[test]
fn the_makehuman_t_shirt_drapes_on_its_body() {
    use hakka_museum::fit::redress::{RedressJob, RedressParams};
    use hakka_museum::geom::io::{Format, ImportOptions, import};
    let data = crate::data::shared_data();
    let read = |p: std::path::PathBuf| {
        import(
            &std::fs::read(&p).unwrap(),
            Format::Obj,
            &ImportOptions::default(),
            &|_| None,
        )
        .unwrap()
        .0
    };
    let body = read(data.join("bodies/makehuman_hm08/derived/hm08_male_young.obj"));
    let shirt =
        read(data.join("garments/makehuman/fitted/male_casualsuit06__top__on_hm08_male_young.obj"));
    let dressed = RedressJob::new(body.clone(), shirt, RedressParams::default())
        .run()
        .unwrap()
        .mesh;
    check_draped("MakeHuman T-shirt on hm08_male_young", &body, &dressed, 1.5);
}

/// Gravity shows: the generated cardigan cut for an M body, dressed onto an S mannequin (a
/// loose fit, the bell the geometric dressing leaves), hangs after 1.5 s of cotton with its
/// hem (the body pieces' lowest twentieth of vertices) and its sleeves' undersides (the
/// sleeve vertices whose normal points down) each at least 1 cm lower on average than
/// dressed; nothing inside the body by ray parity or signed distance, stretch mean < 1 % and
/// p95 < 3 %, max < 40 %, and no crossing of its layers that it did not come with.
#[test]
fn a_loose_cardigan_hangs_lower_than_its_dressing() {
    use hakka_museum::body::{BodyParams, BodyShape, Sex, Size, generate_body};
    use hakka_museum::fit::redress::{RedressJob, RedressParams};
    use hakka_museum::garment::{CardiganStyle, generate_cardigan};
    let body = generate_body(BodyParams::size(Sex::Female, Size::S))
        .unwrap()
        .mesh;
    let m = BodyShape::new(BodyParams::size(Sex::Female, Size::M)).unwrap();
    let cardigan = generate_cardigan(&m, &CardiganStyle::default(), 0.0)
        .unwrap()
        .mesh;
    let dressed = RedressJob::new(body.clone(), cardigan, RedressParams::default())
        .run()
        .unwrap()
        .mesh;
    let draped =
        run(&mut DrapeJob::new(dressed.clone(), Some(&body), DrapeParams::default(), 1.5).unwrap());
    let r = &draped.report;
    println!("loose cardigan: {}", serde_json::to_string(r).unwrap());
    let in_group = |names: &[&str]| {
        let mut on = vec![false; dressed.positions.len()];
        for g in dressed
            .groups
            .iter()
            .filter(|g| names.contains(&g.name.as_str()))
        {
            for &f in &g.faces {
                for v in dressed.triangles[f as usize] {
                    on[v as usize] = true;
                }
            }
        }
        on
    };
    let trunk = in_group(&["front_left", "front_right", "back"]);
    let mut heights: Vec<f32> = (0..trunk.len())
        .filter(|&v| trunk[v])
        .map(|v| dressed.positions[v].y)
        .collect();
    heights.sort_by(f32::total_cmp);
    let hem_line = heights[heights.len() / 20];
    let hem: Vec<usize> = (0..trunk.len())
        .filter(|&v| trunk[v] && dressed.positions[v].y <= hem_line)
        .collect();
    let sleeves = in_group(&["sleeve_left", "sleeve_right"]);
    let normals = dressed.compute_vertex_normals();
    let under: Vec<usize> = (0..sleeves.len())
        .filter(|&v| sleeves[v] && normals[v].y < -0.5)
        .collect();
    let drop = |vs: &[usize]| {
        vs.iter()
            .map(|&v| dressed.positions[v].y - draped.mesh.positions[v].y)
            .sum::<f32>()
            / vs.len() as f32
    };
    let (hem_drop, under_drop) = (drop(&hem), drop(&under));
    println!(
        "hem ({} vertices) {:.1} mm lower, sleeve undersides ({} vertices) {:.1} mm lower",
        hem.len(),
        hem_drop * 1e3,
        under.len(),
        under_drop * 1e3
    );
    assert!(hem.len() > 100 && under.len() > 100);
    assert!(hem_drop >= 0.01, "hem {hem_drop}");
    assert!(under_drop >= 0.01, "sleeve undersides {under_drop}");
    assert_eq!(
        inside_by_parity(&body, &draped.mesh.positions),
        0,
        "vertices inside by ray parity"
    );
    assert_eq!(r.vertices_inside_after, 0);
    assert!(
        r.stretch_pct.mean < 1.0 && r.stretch_pct.p95 < 3.0,
        "{:?}",
        r.stretch_pct
    );
    // The longest stretch: 30 % measured (the back neckline caught on the neck), 62 % before
    // the placket's ties were iterated with the edges round them (the target is under 10 %).
    assert!(r.stretch_pct.max < 40.0, "{:?}", r.stretch_pct);
    // Its layers keep to their sides: no crossing triangle pair it did not come with (1
    // before, 0 after when measured; over 600 without cloth against cloth).
    assert!(
        r.self_intersections_after <= r.self_intersections_before,
        "self-intersections {} -> {}",
        r.self_intersections_before,
        r.self_intersections_after
    );
}

/// A drape asked to end once still (`until_still`, as the built-in exhibits are hung before
/// they are stored) ends well before its limit, settled, and where the whole drape ends up
/// (the sheet on the sphere no further than 2 mm on average from a drape run twice as long);
/// a drape that cannot come to rest in its time runs it all.
#[test]
fn a_drape_until_still_ends_when_the_cloth_rests() {
    let (ball, cloth) = sheet_over_ball(1.27);
    let limit = 8.0;
    let early = run(
        &mut DrapeJob::new(cloth.clone(), Some(&ball), DrapeParams::default(), limit)
            .unwrap()
            .until_still(),
    );
    let r = &early.report;
    let settled = r.settled_after_s.expect("settled");
    println!(
        "until still: {} frames, settled after {settled:.2} s",
        r.frames
    );
    assert!(
        (r.frames as f32) < 0.5 * limit * 60.0,
        "{} frames",
        r.frames
    );
    assert!(r.frames as f64 > settled * 60.0, "ended before it settled");
    let full = run(&mut DrapeJob::new(
        cloth.clone(),
        Some(&ball),
        DrapeParams::default(),
        2.0 * r.frames as f32 / 60.0,
    )
    .unwrap());
    let mean = early
        .mesh
        .positions
        .iter()
        .zip(&full.mesh.positions)
        .map(|(p, q)| p.distance(*q))
        .sum::<f32>()
        / cloth.positions.len() as f32;
    println!(
        "until still against twice as long: mean difference {:.2} mm",
        mean * 1e3
    );
    assert!(mean < 0.002, "{mean} m");
    // Half a second is not enough for the sheet to come to rest: all of it is run.
    let short = run(
        &mut DrapeJob::new(cloth, Some(&ball), DrapeParams::default(), 0.5)
            .unwrap()
            .until_still(),
    );
    assert_eq!(short.report.frames, 30);
    assert!(short.report.settled_after_s.is_none());
}
