//! The parametric body: girths as asked, watertight, one component, sizes from ANSUR II.

use glam::Vec2;
use hakka_museum::body::girth::torso_girth_at;
use hakka_museum::body::{BodyParams, Sex, Size, generate_body};
use hakka_museum::geom::validate;

#[test]
fn every_size_has_the_requested_girths_and_is_watertight() {
    for sex in [Sex::Female, Sex::Male] {
        for size in Size::ALL {
            let p = BodyParams::size(sex, size);
            let b = generate_body(p).expect("size bodies are valid");
            let r = validate(&b.mesh);
            assert!(r.watertight, "{sex:?} {size:?}: {:?}", r.problems());
            assert_eq!(r.components, 1, "{sex:?} {size:?}");
            assert_eq!(r.degenerate_triangles, 0, "{sex:?} {size:?}");
            assert!(
                (10_000..=30_000).contains(&r.triangles),
                "{sex:?} {size:?}: {} triangles",
                r.triangles
            );
            assert!(b.mesh.signed_volume() > 0.0);
            let bb = b.mesh.bounding_box();
            assert!(bb.min.y.abs() < 1e-6, "feet on y = 0");
            assert!(
                (bb.max.y - p.stature).abs() < 0.003,
                "stature {} vs {}",
                bb.max.y,
                p.stature
            );
            let l = b.shape.levels;
            for (name, y, want) in [
                ("neck", l.neck, p.neck_girth),
                ("chest", l.chest, p.chest_girth),
                ("waist", l.waist, p.waist_girth),
                ("hip", l.hip, p.hip_girth),
            ] {
                let zc = b.shape.torso.centre_z.eval(y);
                let g = torso_girth_at(&b.mesh, y, Vec2::new(0.0, zc))
                    .unwrap_or_else(|| panic!("{sex:?} {size:?}: no loop at the {name}"));
                let err = (g.tape - want as f64).abs();
                println!(
                    "{sex:?} {size:?} {name}: want {want:.4} got {:.4} (loop {:.4}) err {:.2} mm, {} tris",
                    g.tape,
                    g.loop_perimeter,
                    err * 1e3,
                    r.triangles
                );
                assert!(
                    err < 0.002,
                    "{sex:?} {size:?} {name}: {:.4} vs {want:.4}",
                    g.tape
                );
            }
        }
    }
}
