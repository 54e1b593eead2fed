//! A garment from two photos (seed 003): photos drawn here of a long-sleeved top laid flat on a
//! plain background (known sizes, noise in both colours, the back's neckline higher), and the
//! generated cardigan and MakeHuman's shirt photographed front and back by an orthographic
//! camera (their own outlines), each made into a 3D garment whose outline, rims and sizes are
//! checked against what was photographed.

use crate::rng::Xorshift;
use glam::DVec2;
use hakka_museum::garment::photo::{PhotoError, PhotoParams, garment_from_photos};
use hakka_museum::geom::mesh::TriMesh;
use hakka_museum::geom::slice::point_in_polygon;

use crate::photos::png_of as png;

/// A long-sleeved top laid flat, in cm, y down from its top, x from its left: body 50 wide and
/// 60 long, sleeves 50 out each side and 18 deep, a round neck opening 16 wide and `neck` deep.
fn top_outline(neck: f64) -> Vec<DVec2> {
    let mut p: Vec<(f64, f64)> = vec![(0.0, 0.0)];
    for k in 0..=24 {
        let a = std::f64::consts::PI * k as f64 / 24.0;
        p.push((75.0 - 8.0 * a.cos(), neck * a.sin()));
    }
    p.extend([
        (150.0, 0.0),
        (150.0, 18.0),
        (100.0, 18.0),
        (100.0, 60.0),
        (50.0, 60.0),
        (50.0, 18.0),
        (0.0, 18.0),
    ]);
    p.into_iter().map(|(x, y)| DVec2::new(x, y)).collect()
}

/// The top photographed: 4 px per cm, a 40 px margin, turned by `turn` degrees, noisy colours.
fn photo_of(outline: &[DVec2], turn: f64, mirror: bool, seed: u64) -> Vec<u8> {
    let (ppcm, margin) = (4.0, 60.0);
    let (w, h) = (
        (150.0 * ppcm + 2.0 * margin) as usize,
        (150.0 * ppcm + 2.0 * margin) as usize,
    );
    let rng = std::cell::RefCell::new(Xorshift(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1));
    let (c, s) = (turn.to_radians().cos(), turn.to_radians().sin());
    let centre = DVec2::new(75.0, 30.0);
    png(w, h, |x, y| {
        // The pixel's place on the garment (cm), turned back and mirrored.
        let mut q = DVec2::new(x as f64 - w as f64 / 2.0, y as f64 - h as f64 / 2.0) / ppcm;
        q = DVec2::new(c * q.x + s * q.y, -s * q.x + c * q.y);
        if mirror {
            q.x = -q.x;
        }
        let q = q + centre;
        let n = (rng.borrow_mut().unit_f64() * 16.0) as i32 - 8;
        let cl = |v: i32| (v + n).clamp(0, 255) as u8;
        if point_in_polygon(outline, q) {
            [cl(40), cl(70), cl(150)]
        } else {
            [cl(235), cl(232), cl(225)]
        }
    })
}

fn rims(m: &TriMesh) -> Vec<Vec<u32>> {
    m.boundary_loops()
}

#[test]
fn a_top_laid_flat_is_made_from_its_two_photos() {
    let front = photo_of(&top_outline(7.0), 6.0, false, 1);
    let back = photo_of(&top_outline(2.5), -4.0, true, 2);
    let p = PhotoParams {
        length: 0.60,
        sleeve_drop: 0.0,
        ..PhotoParams::default()
    };
    let g = garment_from_photos(&front, &back, &p).unwrap();
    let r = &g.report;
    println!(
        "corners {} / {}, matched {}, width {:.3} m, edges {:?}, colour {:?}, area ×{:.3}",
        r.corners_front, r.corners_back, r.matched, r.flat_width, r.edges, r.colour, r.area_ratio
    );
    // Turned upright and to scale: 1.50 m across the sleeves for 0.60 m of length.
    assert!((r.flat_width - 1.50).abs() < 0.015, "{}", r.flat_width);
    // Ten corners (neck 2, cuffs 4, underarms 2, hem 2), all paired: four borders (neck, hem,
    // cuffs) and six sewn pieces (sleeve tops, underarms, sides).
    assert_eq!(r.matched, 10);
    assert_eq!(r.edges.iter().filter(|e| !e.sewn).count(), 4);
    assert_eq!(r.edges.iter().filter(|e| e.sewn).count(), 6);
    // Sewn into one piece with four openings: the neck, the hem, two cuffs.
    let m = &g.mesh;
    assert_eq!(m.connected_components().len(), 1);
    assert_eq!(
        rims(m).len(),
        4,
        "{:?}",
        rims(m).iter().map(|l| l.len()).collect::<Vec<_>>()
    );
    assert_eq!(m.edge_adjacency().non_manifold_edges().count(), 0);
    // The front is in front, the back behind, the depth at most the asked 7 cm each way.
    let front = m.group("front").unwrap();
    let z_front: f32 = front
        .faces
        .iter()
        .map(|&f| m.corners(f as usize).iter().map(|p| p.z).sum::<f32>())
        .sum::<f32>()
        / (3 * front.faces.len()) as f32;
    assert!(z_front > 0.02, "{z_front}");
    assert!(m.positions.iter().all(|p| p.z.abs() <= 0.0701));
    // The garment's colour is the photos' blue, not the background.
    let [cr, cg, cb] = r.colour.map(|c| c as i32);
    assert!(
        (cr - 40).abs() < 6 && (cg - 70).abs() < 6 && (cb - 150).abs() < 6,
        "{:?}",
        r.colour
    );
    // Seen from the front, the garment covers the front photo's outline: 0.6 m long, 1.5 m wide.
    let bb = m.bounding_box();
    assert!(
        (bb.size().y - 0.60).abs() < 0.01 && (bb.size().x - 1.50).abs() < 0.015,
        "{:?}",
        bb.size()
    );
}

#[test]
fn the_sleeves_come_down_to_the_a_pose_without_tearing() {
    let front = photo_of(&top_outline(7.0), 0.0, false, 3);
    let back = photo_of(&top_outline(2.5), 0.0, true, 4);
    let level = garment_from_photos(
        &front,
        &back,
        &PhotoParams {
            length: 0.6,
            sleeve_drop: 0.0,
            ..Default::default()
        },
    )
    .unwrap();
    let down = garment_from_photos(
        &front,
        &back,
        &PhotoParams {
            length: 0.6,
            ..Default::default()
        },
    )
    .unwrap();
    let (a, b) = (&level.mesh, &down.mesh);
    assert_eq!(a.triangles, b.triangles);
    // Every edge within the seed's stretch limit (1 + r)^±1, r = 0.4.
    let mut worst = 1.0f32;
    for t in &a.triangles {
        for k in 0..3 {
            let (i, j) = (t[k] as usize, t[(k + 1) % 3] as usize);
            let r = b.positions[i].distance(b.positions[j])
                / a.positions[i].distance(a.positions[j]).max(1e-9);
            worst = worst.max(r.max(1.0 / r));
        }
    }
    println!("worst edge stretch lowering the sleeves 40°: ×{worst:.3}");
    assert!(worst < 1.4, "{worst}");
    // The cuffs came down: the ends of the sleeves now below the underarms (0.42 m up).
    let cuff = |m: &TriMesh, side: f32| {
        let far = m
            .positions
            .iter()
            .map(|p| p.x * side)
            .fold(f32::MIN, f32::max);
        m.positions
            .iter()
            .filter(|p| p.x * side > far - 0.05)
            .map(|p| p.y)
            .sum::<f32>()
            / m.positions
                .iter()
                .filter(|p| p.x * side > far - 0.05)
                .count() as f32
    };
    for side in [1.0, -1.0] {
        assert!(
            cuff(a, side) > 0.45 && cuff(b, side) < 0.30,
            "{} {}",
            cuff(a, side),
            cuff(b, side)
        );
    }
    // A garment the decomposition cuts into its sleeves and body, and the try-on dresses.
    let d = hakka_museum::garment::decompose::decompose_with(b, false).unwrap();
    let mut names: Vec<&str> = d.patches.iter().map(|p| p.name.name()).collect();
    names.sort_unstable();
    assert_eq!(
        names,
        [
            "back",
            "front_left",
            "front_right",
            "sleeve_left",
            "sleeve_right"
        ]
    );
    let body = hakka_museum::body::generate_body(hakka_museum::body::BodyParams::size(
        hakka_museum::body::Sex::Male,
        hakka_museum::body::Size::L,
    ))
    .unwrap()
    .mesh;
    use hakka_museum::job::Job;
    let dressed = hakka_museum::fit::redress::RedressJob::new(body, b.clone(), Default::default())
        .run()
        .unwrap();
    println!("dressed: {:?}", dressed.report.fit);
    assert_eq!(dressed.report.penetrating_vertices_after, 0);
}

/// An orthographic photo of `mesh` seen from the front (or from behind, `back`): its triangles
/// filled in `colour` at `px` pixels per metre on a plain background, 40 px of margin.
fn photograph(mesh: &TriMesh, back: bool, px: f32, colour: [u8; 3]) -> Vec<u8> {
    let bb = mesh.bounding_box();
    let margin = 40.0;
    let (w, h) = (
        (bb.size().x * px + 2.0 * margin) as usize,
        (bb.size().y * px + 2.0 * margin) as usize,
    );
    let mut inside = vec![false; w * h];
    let to_px = |p: glam::Vec3| {
        let x = if back { bb.max.x - p.x } else { p.x - bb.min.x };
        DVec2::new(
            (x * px + margin) as f64,
            ((bb.max.y - p.y) * px + margin) as f64,
        )
    };
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|v| to_px(mesh.positions[v as usize]));
        let (lo, hi) = (a.min(b).min(c), a.max(b).max(c));
        let area = (b - a).perp_dot(c - a);
        if area.abs() < 1e-12 {
            continue;
        }
        for y in lo.y.floor().max(0.0) as usize..(hi.y.ceil() as usize).min(h) {
            for x in lo.x.floor().max(0.0) as usize..(hi.x.ceil() as usize).min(w) {
                let q = DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
                let u = (q - a).perp_dot(c - a) / area;
                let v = (b - a).perp_dot(q - a) / area;
                if u >= 0.0 && v >= 0.0 && u + v <= 1.0 {
                    inside[y * w + x] = true;
                }
            }
        }
    }
    png(w, h, |x, y| {
        if inside[y * w + x] {
            colour
        } else {
            [238, 236, 230]
        }
    })
}

/// Real data: MakeHuman's shirt (on its A-pose body, sleeves already down) photographed front
/// and back, and the generated cardigan likewise: each made again from its photos at its own
/// length comes out as wide as it is, sewn into one piece with its neck, hem and cuffs open.
#[test]
fn a_shirt_and_a_cardigan_are_made_again_from_their_photos() {
    use hakka_museum::geom::io::{Format, ImportOptions, import};
    let path = crate::data::shared_data()
        .join("garments/makehuman/fitted/male_casualsuit03__top__on_hm08_male_young.obj");
    let shirt = import(
        &std::fs::read(&path).unwrap(),
        Format::Obj,
        &ImportOptions::default(),
        &|_| None,
    )
    .unwrap()
    .0;
    let shape = hakka_museum::body::BodyShape::new(hakka_museum::body::BodyParams::size(
        hakka_museum::body::Sex::Female,
        hakka_museum::body::Size::M,
    ))
    .unwrap();
    let cardigan = hakka_museum::garment::generate_cardigan(
        &shape,
        &hakka_museum::garment::CardiganStyle::default(),
        0.0,
    )
    .unwrap()
    .mesh;
    for (name, mesh) in [
        ("MakeHuman shirt", &shirt),
        ("generated cardigan", &cardigan),
    ] {
        let front = photograph(mesh, false, 400.0, [60, 90, 160]);
        let back = photograph(mesh, true, 400.0, [60, 90, 160]);
        let size = mesh.bounding_box().size();
        let p = PhotoParams {
            length: size.y,
            sleeve_drop: 0.0,
            ..PhotoParams::default()
        };
        let g = garment_from_photos(&front, &back, &p).unwrap_or_else(|e| panic!("{name}: {e}"));
        let r = &g.report;
        let openings = g.mesh.boundary_loops().len();
        println!(
            "{name}: {:.3} m wide (was {:.3}), corners {} / {}, matched {}, sewn {}, open {}, openings {openings}",
            r.flat_width,
            size.x,
            r.corners_front,
            r.corners_back,
            r.matched,
            r.edges.iter().filter(|e| e.sewn).count(),
            r.edges.iter().filter(|e| !e.sewn).count()
        );
        assert!((r.flat_width - size.x as f64).abs() < 0.01, "{name}");
        assert_eq!(g.mesh.connected_components().len(), 1, "{name}");
        assert_eq!(openings, 4, "{name}");
    }
}

#[test]
fn bad_photos_are_refused_in_words() {
    let good = photo_of(&top_outline(7.0), 0.0, false, 5);
    let blank = png(200, 200, |_, _| [230, 230, 230]);
    let cropped = png(200, 200, |x, _| {
        if x < 120 {
            [40, 70, 150]
        } else {
            [230, 230, 230]
        }
    });
    let p = PhotoParams::default();
    assert_eq!(
        garment_from_photos(&blank, &good, &p).unwrap_err(),
        PhotoError::NoGarment("front")
    );
    assert_eq!(
        garment_from_photos(&good, &cropped, &p).unwrap_err(),
        PhotoError::Cropped("back")
    );
    match garment_from_photos(b"not a png", &good, &p).unwrap_err() {
        PhotoError::Decode("front", _) => {}
        e => panic!("{e}"),
    }
    // A picture bigger than a camera's is refused before it is unpacked (a PNG of one colour
    // compresses to kilobytes whatever its size).
    let huge = {
        let mut out = Vec::new();
        {
            let mut e = png::Encoder::new(&mut out, 5_000, 3_000);
            e.set_color(png::ColorType::Grayscale);
            e.set_depth(png::BitDepth::Eight);
            let mut w = e.write_header().unwrap();
            w.write_image_data(&vec![200u8; 5_000 * 3_000]).unwrap();
        }
        out
    };
    match garment_from_photos(&good, &huge, &p).unwrap_err() {
        PhotoError::Decode("back", why) => assert!(why.contains("12 megapixels"), "{why}"),
        e => panic!("{e}"),
    }
    // A square of cloth has four corners, not a top's.
    let square = png(300, 300, |x, y| {
        if (50..250).contains(&x) && (50..250).contains(&y) {
            [40, 70, 150]
        } else {
            [230, 230, 230]
        }
    });
    let e = garment_from_photos(&square, &square, &p).unwrap_err();
    assert!(matches!(e, PhotoError::FewCorners("front", 4)), "{e}");
    assert!(e.to_string().contains("corners"));
    let e = garment_from_photos(&good, &good, &PhotoParams { length: 5.0, ..p }).unwrap_err();
    assert!(e.to_string().contains("length"), "{e}");
    // Photos the fuzzer made (front and back the same) whose panel outline crosses itself:
    // refused in words (the triangulator panicked on them).
    let tangled =
        std::fs::read(crate::data::shared_data().join("fuzz/photo_png/tangled-outline.png"))
            .unwrap();
    let e = garment_from_photos(&tangled, &tangled, &p).err();
    assert!(matches!(e, Some(PhotoError::Tangled(_))), "{e:?}");
}
