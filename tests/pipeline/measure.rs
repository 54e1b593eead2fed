//! Measuring bodies from slice loops: generated bodies against their parameters, analytic
//! shapes, the MakeHuman bodies (real data), and a T-pose refused in words.

use crate::data::shared_data;
use glam::Vec3;
use hakka_museum::body::measure::{Landmark, Measure};
use hakka_museum::body::measure::{MeasureError, measure_body};
use hakka_museum::body::parametric::mesh_of_shape;
use hakka_museum::body::{BodyParams, BodyShape, Sex, Size, generate_body};
use hakka_museum::geom::io::{Format, ImportOptions, import};
use hakka_museum::geom::primitives::elliptic_cylinder;
use hakka_museum::geom::slice::{Plane, slice};

#[test]
fn generated_bodies_measure_as_asked_within_5_mm() {
    for sex in [Sex::Female, Sex::Male] {
        for size in Size::ALL {
            let p = BodyParams::size(sex, size);
            let b = generate_body(p).unwrap();
            let m = measure_body(&b.mesh).unwrap_or_else(|e| panic!("{sex:?} {size:?}: {e}"));
            // The mannequin's thighs overlap just below its loft: the legs part some centimetres
            // under the requested crotch height, and the measure reports where they part.
            let crotch = m.measurements[&Measure::CrotchHeight];
            assert!(
                crotch < p.crotch_height as f64 + 0.01 && crotch > p.crotch_height as f64 - 0.10,
                "{sex:?} {size:?} crotch {crotch:.3} vs {:.3}",
                p.crotch_height
            );
            for (name, want) in [
                (Measure::Stature, p.stature),
                (Measure::ChestGirth, p.chest_girth),
                (Measure::WaistGirth, p.waist_girth),
                (Measure::HipGirth, p.hip_girth),
            ] {
                let got = m.measurements[&name];
                println!("{sex:?} {size:?} {name}: {got:.4} vs {want:.4}");
                assert!(
                    (got - want as f64).abs() < 0.005,
                    "{sex:?} {size:?} {name}: {got:.4} vs {want:.4}"
                );
            }
        }
    }
}

#[test]
fn an_elliptic_cylinder_girth_is_exact() {
    let (a, b) = (0.16f64, 0.11f64);
    let c = elliptic_cylinder(a as f32, b as f32, 1.0, 720, 3);
    let plane = Plane::horizontal(0.4);
    let loops = slice(&c.positions, &c.triangles, &plane);
    assert_eq!(loops.len(), 1);
    let h = ((a - b) / (a + b)).powi(2);
    let ramanujan =
        std::f64::consts::PI * (a + b) * (1.0 + 3.0 * h / (10.0 + (4.0 - 3.0 * h).sqrt()));
    let g = loops[0].hull_perimeter(&plane);
    assert!(
        (g - ramanujan).abs() / ramanujan < 1e-4,
        "{g} vs {ramanujan}"
    );
}

#[test]
fn makehuman_bodies_have_landmarks_in_anatomical_order() {
    let dir = shared_data().join("bodies/makehuman_hm08/derived");
    for name in [
        "hm08_base_body",
        "hm08_female_young",
        "hm08_male_young",
        "hm08_male_young_heavy",
    ] {
        let bytes = std::fs::read(dir.join(format!("{name}.obj"))).unwrap();
        let (mesh, report) =
            import(&bytes, Format::Obj, &ImportOptions::default(), &|_| None).unwrap();
        assert_eq!(format!("{:?}", report.units_detected), "Decimetres");
        let m = measure_body(&mesh).unwrap_or_else(|e| panic!("{name}: {e}"));
        let bb = mesh.bounding_box();
        assert!((m.measurements[&Measure::Stature] - bb.size().y as f64).abs() < 0.005);
        let y = |k: Landmark| m.landmarks[&k].position[1];
        let order = [
            Landmark::AnkleLeft,
            Landmark::KneeLeft,
            Landmark::Crotch,
            Landmark::Hip,
            Landmark::Waist,
            Landmark::Chest,
            Landmark::ArmpitLeft,
            Landmark::ShoulderLeft,
            Landmark::Neck,
            Landmark::HeadTop,
        ];
        for w in order.windows(2) {
            assert!(
                y(w[0]) < y(w[1]),
                "{name}: {} ({}) should be below {} ({})",
                w[0],
                y(w[0]),
                w[1],
                y(w[1])
            );
        }
        for (l, r) in [
            (Landmark::AnkleLeft, Landmark::AnkleRight),
            (Landmark::KneeLeft, Landmark::KneeRight),
            (Landmark::ArmpitLeft, Landmark::ArmpitRight),
            (Landmark::ShoulderLeft, Landmark::ShoulderRight),
            (Landmark::NeckLeft, Landmark::NeckRight),
            (Landmark::WristLeft, Landmark::WristRight),
            (Landmark::UpperArmLeft, Landmark::UpperArmRight),
        ] {
            let (pl, pr) = (
                Vec3::from(m.landmarks[&l].position),
                Vec3::from(m.landmarks[&r].position),
            );
            let mirrored = Vec3::new(-pr.x, pr.y, pr.z);
            assert!(
                pl.distance(mirrored) < 0.01,
                "{name}: {l} {pl:?} vs {r} {pr:?}"
            );
        }
        let g = |k: Measure| m.measurements[&k];
        assert!(
            g(Measure::AnkleGirth) < g(Measure::CalfGirth)
                && g(Measure::CalfGirth) < g(Measure::ThighGirth),
            "{name}: {:?}",
            m.measurements
        );
        assert!(
            (0.25..0.5).contains(&g(Measure::NeckGirth))
                && (0.7..1.3).contains(&g(Measure::ChestGirth))
                && (0.6..1.3).contains(&g(Measure::WaistGirth))
                && (0.33..0.48).contains(&g(Measure::ShoulderWidth))
                && (0.40..0.75).contains(&g(Measure::ArmLength))
                && (0.35..0.6).contains(&g(Measure::BackLength)),
            "{name}: {:?}",
            m.measurements
        );
        // Across the arm, the wrist is its thinnest, the upper arm thicker.
        assert!(
            g(Measure::WristGirth) < g(Measure::UpperArmGirth) && g(Measure::WristGirth) > 0.1,
            "{name}: {:?}",
            m.measurements
        );
        // The neck points lie on the neck loop: front ahead of back, sides apart.
        let p = |k: Landmark| Vec3::from(m.landmarks[&k].position);
        assert!(p(Landmark::NeckFront).z > p(Landmark::NeckBack).z + 0.05);
        assert!(p(Landmark::NeckLeft).x > p(Landmark::NeckRight).x + 0.05);
        // Only the young woman has a fold under the bust; it lies between waist and bust point.
        if name == "hm08_female_young" {
            let ub = g(Measure::UnderBustGirth);
            assert!(
                ub < g(Measure::ChestGirth) && ub > g(Measure::WaistGirth),
                "{ub}"
            );
            assert!(
                y(Landmark::UnderBust) < y(Landmark::BustPoint)
                    && y(Landmark::UnderBust) > y(Landmark::Waist)
            );
        }
    }
}

#[test]
fn a_t_pose_is_refused_with_a_reason() {
    let mut shape = BodyShape::new(BodyParams::size(Sex::Female, Size::M)).unwrap();
    for (i, side) in [1.0f32, -1.0].into_iter().enumerate() {
        let [up, fore] = &mut shape.arms[i];
        let dir = Vec3::new(side, 0.0, 0.0);
        let len_u = (up.b - up.a).length();
        let len_f = (fore.b - fore.a).length();
        up.b = up.a + dir * len_u;
        fore.a = up.b;
        fore.b = fore.a + dir * len_f;
        shape.hands[i].0 = fore.b + dir * 0.09;
        shape.hands[i].1 = [dir, Vec3::Y, Vec3::Z];
    }
    let mesh = mesh_of_shape(&shape);
    let e = measure_body(&mesh).unwrap_err();
    assert_eq!(e, MeasureError::NoArmpits);
    assert!(e.to_string().contains("A-pose"));
}

#[test]
fn segmentation_labels_every_face_with_one_piece_per_limb() {
    use hakka_museum::body::segment::{BodyPart, segment_body};
    let dir = shared_data().join("bodies/makehuman_hm08/derived");
    let mut meshes = vec![(
        "generated F M".to_string(),
        generate_body(BodyParams::size(Sex::Female, Size::M))
            .unwrap()
            .mesh,
    )];
    for name in ["hm08_female_young", "hm08_male_young_heavy"] {
        let bytes = std::fs::read(dir.join(format!("{name}.obj"))).unwrap();
        meshes.push((
            name.to_string(),
            import(&bytes, Format::Obj, &ImportOptions::default(), &|_| None)
                .unwrap()
                .0,
        ));
    }
    for (name, mesh) in meshes {
        let m = measure_body(&mesh).unwrap();
        let labels = segment_body(&mesh, &m);
        assert_eq!(labels.len(), mesh.triangles.len());
        for part in BodyPart::ALL {
            let faces: Vec<u32> = (0..labels.len() as u32)
                .filter(|&f| labels[f as usize] == part)
                .collect();
            assert!(!faces.is_empty(), "{name}: no {part:?}");
            let pieces = mesh.submesh(&faces).connected_components().len();
            println!("{name} {part:?}: {} faces, {pieces} piece(s)", faces.len());
            if part != BodyPart::Torso && part != BodyPart::HeadNeck {
                assert_eq!(pieces, 1, "{name}: {part:?} in {pieces} pieces");
            }
        }
    }
}

#[test]
fn the_chart_labels_every_measured_level() {
    let b = generate_body(BodyParams::size(Sex::Male, Size::M)).unwrap();
    let m = measure_body(&b.mesh).unwrap();
    let svg = hakka_museum::body::chart::measurement_chart_svg(&b.mesh, &m);
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    for (label, key) in [
        (Landmark::Chest, Measure::ChestGirth),
        (Landmark::Waist, Measure::WaistGirth),
        (Landmark::Hip, Measure::HipGirth),
        (Landmark::Neck, Measure::NeckGirth),
    ] {
        let text = format!("{label} {:.1} cm", m.measurements[&key] * 100.0);
        assert!(svg.contains(&text), "missing '{text}'");
    }
    assert!(svg.matches("<circle").count() >= 2 * m.landmarks.len());
    for row in ["肩宽 shoulder width", "臂长 arm length", "背长 back length"] {
        assert!(svg.contains(row), "missing '{row}'");
    }
    // As a picture: drawn to the SVG's size, not blank, the silhouettes' colour present.
    let png = hakka_museum::picture::svg_to_png(&svg, 1.0).unwrap();
    let stats = hakka_museum::picture::picture_stats(&png).unwrap();
    let w: f32 = svg
        .split("width=\"")
        .nth(1)
        .unwrap()
        .split('"')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert_eq!(stats.width, w.ceil() as u32);
    assert!(stats.luminance_std > 20.0, "{stats:?}");
}

/// The arm and shoulder rules against the mannequin's own construction: its wrist joint and the
/// radii of its round-cone limbs are known exactly.
#[test]
fn arms_and_shoulders_of_generated_bodies_match_their_construction() {
    use hakka_museum::body::BodyShape;
    for sex in [Sex::Female, Sex::Male] {
        for size in Size::ALL {
            let p = BodyParams::size(sex, size);
            let shape = BodyShape::new(p).unwrap();
            let b = generate_body(p).unwrap();
            let m = measure_body(&b.mesh).unwrap();
            let g = |k: Measure| m.measurements[&k];
            let at = |k: Landmark| Vec3::from(m.landmarks[&k].position);
            let [upper, fore] = shape.arms[0];
            let wrist_joint = fore.b;
            let tau = std::f64::consts::TAU;
            // Upper arm: the cone's radius where the section's centre projects onto its axis.
            let axis = upper.b - upper.a;
            let t = ((at(Landmark::UpperArmLeft) - upper.a).dot(axis) / axis.length_squared())
                .clamp(0.0, 1.0);
            let r_upper = upper.ra + (upper.rb - upper.ra) * t;
            let report = format!(
                "{sex:?} {size:?}: shoulder {:.4} vs {:.4}; arm {:.4} vs {:.4}; wrist at {:.3} from joint, girth {:.4} vs {:.4}; upper arm {:.4} vs {:.4}",
                g(Measure::ShoulderWidth),
                p.shoulder_width,
                g(Measure::ArmLength),
                p.arm_length,
                at(Landmark::WristLeft).distance(wrist_joint),
                g(Measure::WristGirth),
                tau * fore.rb as f64,
                g(Measure::UpperArmGirth),
                tau * r_upper as f64,
            );
            println!("{report}");
            // The shoulder point is a corner of the outline, the acromion a bone under it.
            assert!(
                (g(Measure::ShoulderWidth) - p.shoulder_width as f64).abs() < 0.015,
                "{report}"
            );
            assert!(
                (g(Measure::ArmLength) - p.arm_length as f64).abs() < 0.035,
                "{report}"
            );
            assert!(
                at(Landmark::WristLeft).distance(wrist_joint) < 0.025,
                "{report}"
            );
            // The hand's smooth union thickens the wrist a little (the polygon of a sampled circle is
            // a little shorter than the circle).
            let wrist_ratio = g(Measure::WristGirth) / (tau * fore.rb as f64);
            assert!((0.99..1.04).contains(&wrist_ratio), "{report}");
            assert!(
                (g(Measure::UpperArmGirth) / (tau * r_upper as f64) - 1.0).abs() < 0.01,
                "{report}"
            );
            // Back length follows the back from the neck to the waist: at least their height
            // apart, and not much more on an upright mannequin.
            let drop = (m.landmarks[&Landmark::NeckBack].position[1]
                - m.landmarks[&Landmark::Waist].position[1]) as f64;
            assert!(
                g(Measure::BackLength) >= drop - 0.005 && g(Measure::BackLength) < 1.08 * drop,
                "{sex:?} {size:?}: back {} vs drop {drop}",
                g(Measure::BackLength)
            );
            // The mannequin has no breasts: no under-bust is invented, and the note says why.
            assert!(!m.measurements.contains_key(&Measure::UnderBustGirth));
            assert!(m.notes.iter().any(|n| n.contains("under-bust")));
        }
    }
}

/// The trouser split: four parts below the waist whose areas add up to the lower body's, each one
/// piece, neighbours meeting on shared rim points.
#[test]
fn the_body_below_the_waist_splits_into_four_trouser_parts() {
    use hakka_museum::body::segment::{BodyPart, TrouserPart, segment_body, trouser_parts};
    let dir = shared_data().join("bodies/makehuman_hm08/derived");
    let bytes = std::fs::read(dir.join("hm08_female_young.obj")).unwrap();
    let mh = import(&bytes, Format::Obj, &ImportOptions::default(), &|_| None)
        .unwrap()
        .0;
    let generated = generate_body(BodyParams::size(Sex::Male, Size::L))
        .unwrap()
        .mesh;
    for (name, mesh) in [("hm08_female_young", mh), ("generated M L", generated)] {
        let m = measure_body(&mesh).unwrap();
        let labels = segment_body(&mesh, &m);
        let parts = trouser_parts(&mesh, &m, &labels);
        assert_eq!(
            parts.iter().map(|p| p.0).collect::<Vec<_>>(),
            TrouserPart::ALL.to_vec()
        );
        // The area below the waist of the torso and legs, from the faces wholly below it.
        let waist_y = m.landmarks[&Landmark::Waist].position[1];
        let crotch = Vec3::from(m.landmarks[&Landmark::Crotch].position);
        let below: f64 = (0..mesh.triangles.len())
            .filter(|&f| {
                labels[f] != BodyPart::ArmLeft
                    && labels[f] != BodyPart::ArmRight
                    && labels[f] != BodyPart::HeadNeck
                    && mesh.corners(f).iter().all(|p| p.y < waist_y)
            })
            .map(|f| mesh.face_area(f) as f64)
            .sum();
        let total: f64 = parts.iter().map(|(_, p)| p.area()).sum();
        println!("{name}: parts {total:.4} m², faces wholly below {below:.4} m²");
        assert!(total >= below && total < below * 1.02, "{name}");
        // A cut point is kept 2 % of an edge from either end (no sliver triangles), so rims
        // lie within a millimetre of their planes.
        let tol = 1e-3;
        for (part, piece) in &parts {
            let bb = piece.bounding_box();
            assert!(
                bb.max.y <= waist_y + tol,
                "{name} {part:?} {} vs {waist_y}",
                bb.max.y
            );
            let (left, front) = (
                matches!(part, TrouserPart::FrontLeft | TrouserPart::BackLeft),
                matches!(part, TrouserPart::FrontLeft | TrouserPart::FrontRight),
            );
            if left {
                assert!(bb.min.x >= crotch.x - tol)
            } else {
                assert!(bb.max.x <= crotch.x + tol)
            }
            if front {
                assert!(bb.min.z >= crotch.z - tol)
            } else {
                assert!(bb.max.z <= crotch.z + tol)
            }
            let pieces = piece.connected_components().len();
            assert_eq!(pieces, 1, "{name} {part:?} in {pieces} pieces");
        }
        // Front and back of the left leg meet on the coronal plane at identical points.
        let bits = |p: &hakka_museum::geom::TriMesh| -> std::collections::HashSet<[u32; 3]> {
            p.positions
                .iter()
                .map(|v| v.to_array().map(f32::to_bits))
                .collect()
        };
        let shared: Vec<[u32; 3]> = bits(&parts[0].1)
            .intersection(&bits(&parts[2].1))
            .copied()
            .collect();
        assert!(
            shared.len() > 20,
            "{name}: {} shared rim points",
            shared.len()
        );
        for v in shared {
            assert!((f32::from_bits(v[2]) - crotch.z).abs() < tol);
        }
    }
}

/// Cutting a real body along a line drawn on it: a ring of surface points round the left knee
/// takes the lower leg off, with coincident rims.
#[test]
fn a_ring_drawn_round_a_real_knee_takes_the_lower_leg_off() {
    use hakka_museum::geom::cut::cut_along_polyline;
    let dir = shared_data().join("bodies/makehuman_hm08/derived");
    let bytes = std::fs::read(dir.join("hm08_male_young.obj")).unwrap();
    let mesh = import(&bytes, Format::Obj, &ImportOptions::default(), &|_| None)
        .unwrap()
        .0;
    let m = measure_body(&mesh).unwrap();
    let knee = Vec3::from(m.landmarks[&Landmark::KneeLeft].position);
    let plane = Plane::horizontal(knee.y);
    let ring = slice(&mesh.positions, &mesh.triangles, &plane)
        .into_iter()
        .filter(|l| l.closed && l.centroid().x > 0.0)
        .min_by(|a, b| {
            a.centroid()
                .distance(knee)
                .total_cmp(&b.centroid().distance(knee))
        })
        .unwrap();
    let points: Vec<Vec3> = ring.positions().step_by(3).collect();
    let (cut, _) = cut_along_polyline(&mesh, &points, true, 0.0).unwrap();
    let mut pieces = cut.connected_components();
    pieces.sort_by_key(|p| p.len());
    assert_eq!(pieces.len(), 2);
    let lower = cut.submesh(&pieces[0]);
    let bb = lower.bounding_box();
    assert!(
        (bb.max.y - knee.y).abs() < 0.003,
        "{} vs {}",
        bb.max.y,
        knee.y
    );
    assert!(
        bb.min.y <= mesh.bounding_box().min.y + 1e-4,
        "the foot goes with it"
    );
    assert!((cut.area() - mesh.area()).abs() / mesh.area() < 1e-6);
}
