//! The procedural cardigan: groups, size, clearance from its body (independent ray-parity test
//! over every vertex), consistent winding, determinism.

use hakka_museum::body::{BodyParams, Sex, Size, generate_body};
use hakka_museum::garment::cardigan::GROUP_ORDER;
use hakka_museum::garment::{CardiganStyle, Collar, Colour, Length, generate_cardigan};
use hakka_museum::geom::inside::InsideTest;
use hakka_museum::geom::validate;

fn styles() -> Vec<CardiganStyle> {
    let mut v = Vec::new();
    for (i, (length, collar)) in [
        (Length::Short, Collar::Stand),
        (Length::Mid, Collar::Flat),
        (Length::Short, Collar::None),
    ]
    .into_iter()
    .enumerate()
    {
        v.push(CardiganStyle {
            length,
            collar,
            colour: [Colour::Blue, Colour::Black, Colour::Grey][i],
            edging: i == 1,
            seed: i as u64 + 3,
        });
    }
    v
}

#[test]
fn cardigans_stay_clear_of_their_bodies_with_every_group() {
    for (sex, size) in [
        (Sex::Female, Size::M),
        (Sex::Female, Size::XL),
        (Sex::Male, Size::S),
    ] {
        let body = generate_body(BodyParams::size(sex, size)).expect("body");
        let inside = InsideTest::new(&body.mesh);
        for style in styles() {
            let c = generate_cardigan(&body.shape, &style, 0.0).expect("cardigan");
            let m = &c.mesh;
            let r = validate(m);
            println!(
                "{sex:?} {size:?} {style:?}: {} triangles, {} boundary loops, {} components",
                r.triangles, r.boundary_loops, r.components
            );
            assert!((8_000..=40_000).contains(&r.triangles));
            assert_eq!(r.non_manifold_edges, 0, "{:?}", r.problems());
            assert_eq!(r.inconsistent_winding_edges, 0, "{:?}", r.problems());
            assert_eq!(r.degenerate_triangles, 0, "{:?}", r.problems());
            assert!(r.boundary_edges > 0, "a cardigan is an open surface");
            for name in GROUP_ORDER {
                let want = !(name == "collar" && style.collar == Collar::None);
                assert_eq!(
                    m.group(name).is_some_and(|g| !g.faces.is_empty()),
                    want,
                    "{name}"
                );
            }
            assert_eq!(
                m.groups.iter().map(|g| g.faces.len()).sum::<usize>(),
                m.triangles.len(),
                "every face in one group"
            );
            let inside_count = m.positions.iter().filter(|&&p| inside.is_inside(p)).count();
            assert_eq!(
                inside_count, 0,
                "{sex:?} {size:?} {style:?}: {inside_count} vertices inside the body"
            );
            let crossing = hakka_museum::geom::intersect::self_intersections(m, 5);
            assert!(
                crossing.is_empty(),
                "{sex:?} {size:?} {style:?}: self-intersections {crossing:?}, first at {}",
                crossing.first().map_or(glam::Vec3::NAN, |&(f, _)| {
                    m.triangles[f as usize]
                        .iter()
                        .map(|&v| m.positions[v as usize])
                        .sum::<glam::Vec3>()
                        / 3.0
                })
            );
            // 12 buttons, each a closed disc: 6 pairs.
            let buttons = m.submesh(&m.group("buttons").unwrap().faces);
            let discs = buttons.connected_components();
            assert_eq!(discs.len(), 12);
            // Each sits on the placket or the side seam: the cloth nearest it is the fronts' or
            // the back's, never a sleeve's.
            let mut on_sleeve = vec![None; m.positions.len()];
            for g in &m.groups {
                for &f in &g.faces {
                    for v in m.triangles[f as usize] {
                        if g.name != "buttons" && g.name != "collar" {
                            on_sleeve[v as usize] = Some(g.name.starts_with("sleeve"));
                        }
                    }
                }
            }
            for disc in &discs {
                let c = disc
                    .iter()
                    .flat_map(|&f| buttons.triangles[f as usize])
                    .map(|v| buttons.positions[v as usize])
                    .sum::<glam::Vec3>()
                    / (3 * disc.len()) as f32;
                let nearest = (0..m.positions.len())
                    .filter(|&v| on_sleeve[v].is_some())
                    .min_by(|&a, &b| {
                        m.positions[a]
                            .distance(c)
                            .total_cmp(&m.positions[b].distance(c))
                    })
                    .unwrap();
                assert_eq!(
                    on_sleeve[nearest],
                    Some(false),
                    "{sex:?} {size:?} {style:?}: a button at {c} is on a sleeve"
                );
            }
        }
    }
}

#[test]
fn same_arguments_same_cardigan() {
    let body = generate_body(BodyParams::size(Sex::Female, Size::S)).expect("body");
    let style = CardiganStyle::default();
    let a = generate_cardigan(&body.shape, &style, 0.0).unwrap().mesh;
    let b = generate_cardigan(&body.shape, &style, 0.0).unwrap().mesh;
    assert_eq!(a, b);
    let c = generate_cardigan(&body.shape, &CardiganStyle { seed: 99, ..style }, 0.0)
        .unwrap()
        .mesh;
    assert_ne!(a.positions, c.positions, "the seed changes the drape");
}
