//! Redressing: a garment made for one body dressed onto another, checked by an independent
//! inside test (ray parity) and clearance from the skin.

use crate::data::shared_data;
use hakka_museum::body::{BodyParams, BodyShape, Sex, Size, generate_body};
use hakka_museum::fit::redress::{RedressJob, RedressParams};
use hakka_museum::garment::{CardiganStyle, generate_cardigan};
use hakka_museum::geom::inside::InsideTest;
use hakka_museum::geom::io::{Format, ImportOptions, import};
use hakka_museum::job::{Budget, Job, Step};

#[test]
fn a_small_cardigan_dressed_on_a_larger_body_ends_clear_of_the_skin() {
    let small = BodyShape::new(BodyParams::size(Sex::Female, Size::S)).unwrap();
    let garment = generate_cardigan(&small, &CardiganStyle::default(), 0.0)
        .unwrap()
        .mesh;
    let dir = shared_data().join("bodies/makehuman_hm08/derived");
    let bytes = std::fs::read(dir.join("hm08_female_young.obj")).unwrap();
    let mh = import(&bytes, Format::Obj, &ImportOptions::default(), &|_| None)
        .unwrap()
        .0;
    let large = generate_body(BodyParams::size(Sex::Female, Size::XL))
        .unwrap()
        .mesh;
    for (name, body) in [("female XL mannequin", large), ("hm08_female_young", mh)] {
        let mut job = RedressJob::new(body.clone(), garment.clone(), RedressParams::default());
        // Stepped a unit at a time, as the museum does.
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
        // Independently of the job: no garment vertex inside the body.
        let inside = InsideTest::new(&body);
        let n_in = dressed
            .mesh
            .positions
            .iter()
            .filter(|&&p| inside.is_inside(p))
            .count();
        assert_eq!(n_in, 0, "{name}");
        assert_eq!(r.penetrating_vertices_after, 0, "{name}");
        assert!(r.clearance_mm.min >= 2.5, "{name}: {:?}", r.clearance_mm);
        // The drape is kept: the cloth's area changes little.
        assert!(
            r.area_change_pct.abs() < 3.0,
            "{name}: {}",
            r.area_change_pct
        );
    }
}
