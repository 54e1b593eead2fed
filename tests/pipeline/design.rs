//! Garment design by sketching on the body (seed 004): style lines drawn from the front and
//! from the back, closed into loops on the surface, the surface between them eased out into a
//! piece; on a cylinder (the band's area known exactly) and on a MakeHuman body (real data: a
//! tube top from under the arms to the waist, clear of the skin).

use glam::{Vec2, Vec3};
use hakka_museum::body::measure::{Landmark, Measure};
use hakka_museum::garment::design::{DesignError, DesignParams, Stroke, View, design};
use hakka_museum::geom::mesh::TriMesh;

/// A line across the view at height `y`, from u = −`half` to `half` (drawn past the outline).
fn across(view: View, y: f32, half: f32) -> Stroke {
    Stroke {
        view,
        points: (0..=20)
            .map(|k| Vec2::new(-half + 2.0 * half * k as f32 / 20.0, y))
            .collect(),
    }
}

#[test]
fn a_band_drawn_round_a_cylinder_is_the_cylinders_band_eased_out() {
    let (r, sides) = (0.15f32, 96usize);
    let body = hakka_museum::geom::primitives::cylinder(r, 1.0, sides, 100);
    let (y0, y1) = (0.3, 0.7);
    let strokes = [
        across(View::Front, y0, 0.2),
        across(View::Back, y0, 0.2),
        across(View::Front, y1, 0.2),
        across(View::Back, y1, 0.2),
    ];
    let p = DesignParams::default();
    let d = design(&body, &strokes, Vec3::new(0.0, 0.5, r), &p).unwrap();
    assert_eq!(d.loops.len(), 2);
    // Each loop lies on the cylinder at its height, all the way round.
    for (l, y) in d.loops.iter().zip([y0, y1]) {
        for q in l {
            assert!(
                (Vec3::new(q.x, 0.0, q.z).length() - r).abs() < 2e-3,
                "{q:?}"
            );
            assert!((q.y - y).abs() < 5e-3, "{q:?} for {y}");
        }
        let turn: f32 = (0..l.len())
            .map(|i| {
                let (a, b) = (l[i], l[(i + 1) % l.len()]);
                let (ta, tb) = (a.z.atan2(a.x), b.z.atan2(b.x));
                let mut dt = tb - ta;
                if dt > std::f32::consts::PI {
                    dt -= std::f32::consts::TAU;
                } else if dt < -std::f32::consts::PI {
                    dt += std::f32::consts::TAU;
                }
                dt
            })
            .sum();
        assert!((turn.abs() - std::f32::consts::TAU).abs() < 1e-3, "{turn}");
    }
    // The band: the polygon prism's side between the loops, its radius grown by the ease.
    let band = (y1 - y0) as f64
        * sides as f64
        * 2.0
        * (r + p.ease) as f64
        * (std::f64::consts::PI / sides as f64).sin();
    let area = d.piece.area();
    println!("band {area:.5} m² against {band:.5}");
    assert!((area - band).abs() / band < 0.01, "{area} vs {band}");
    assert_eq!(d.piece.boundary_loops().len(), 2);
    let bb = d.piece.bounding_box();
    assert!(
        (bb.min.y - y0).abs() < 0.01 && (bb.max.y - y1).abs() < 0.01,
        "{bb:?}"
    );
}

#[test]
fn a_tube_top_drawn_on_a_makehuman_body_stands_clear_of_it() {
    use hakka_museum::geom::io::{Format, ImportOptions, import};
    let path =
        crate::data::shared_data().join("bodies/makehuman_hm08/derived/hm08_female_young.obj");
    let body = import(
        &std::fs::read(&path).unwrap(),
        Format::Obj,
        &ImportOptions::default(),
        &|_| None,
    )
    .unwrap()
    .0;
    let m = hakka_museum::body::measure::measure_body(&body).unwrap();
    let (top, bottom) = (
        m.landmarks[&Landmark::Chest].position[1],
        m.landmarks[&Landmark::Waist].position[1],
    );
    // The torso between the arms: strokes from −12 to 12 cm across, front and back (the arms
    // hang farther out, so the lines cross the torso alone and meet at its sides).
    let half = m.frame.armpit_offset_x * 0.9;
    let strokes = [
        across(View::Front, top, half),
        across(View::Back, top, half),
        across(View::Front, bottom, half),
        across(View::Back, bottom, half),
    ];
    let p = DesignParams::default();
    let belly = Vec3::new(0.0, 0.5 * (top + bottom), 0.2);
    let d = design(&body, &strokes, belly, &p).unwrap_or_else(|e| panic!("{e}"));
    let piece = &d.piece;
    let girth = |y: f32| {
        hakka_museum::body::girth::torso_girth_at(
            &body,
            y,
            glam::Vec2::new(m.frame.axis[0] as f32, m.frame.axis[1] as f32),
        )
    };
    println!(
        "tube top: {} triangles, {:.3} m², {} rims, from {:.3} to {:.3} m; torso girths {:?} / {:?}",
        piece.triangles.len(),
        piece.area(),
        piece.boundary_loops().len(),
        piece.bounding_box().min.y,
        piece.bounding_box().max.y,
        girth(top).map(|g| g.tape),
        girth(bottom).map(|g| g.tape)
    );
    assert_eq!(piece.boundary_loops().len(), 2);
    // Between the lines, all the way round the torso: its area about the mean girth times the
    // height (within 15 %: the torso is no cylinder), and every vertex outside the skin.
    let h = (top - bottom) as f64;
    let mean_girth =
        0.5 * (m.measurements[&Measure::ChestGirth] + m.measurements[&Measure::WaistGirth]);
    let rough = mean_girth * h;
    assert!(
        (piece.area() - rough).abs() / rough < 0.15,
        "{} vs {rough}",
        piece.area()
    );
    let sdf = hakka_museum::geom::bvh::SignedBvh::new(&body);
    let d = sdf.distances(&piece.positions);
    let min = d.iter().copied().fold(f32::INFINITY, f32::min);
    println!("clearance from the skin: min {:.1} mm", min * 1e3);
    assert!(min > 0.5 * p.ease, "{min}");
}

#[test]
fn style_lines_that_do_not_close_are_refused_in_words() {
    let body = hakka_museum::geom::primitives::cylinder(0.15, 1.0, 48, 50);
    // Only the front half of a loop.
    let open = [across(View::Front, 0.5, 0.2)];
    let e = design(
        &body,
        &open,
        Vec3::new(0.0, 0.5, 0.15),
        &DesignParams::default(),
    )
    .unwrap_err();
    assert!(matches!(e, DesignError::Open(0, _)), "{e}");
    assert!(e.to_string().contains("do not close"));
    let one = [Stroke {
        view: View::Front,
        points: vec![Vec2::ZERO],
    }];
    assert_eq!(
        design(&body, &one, Vec3::ZERO, &DesignParams::default()).unwrap_err(),
        DesignError::Short(0, 1)
    );
    assert_eq!(
        design(
            &TriMesh::default(),
            &open,
            Vec3::ZERO,
            &DesignParams::default()
        )
        .unwrap_err(),
        DesignError::Empty
    );
}
