//! The curator's desk, headless: a real garment file read and examined off the frame, published
//! with its record, then removed, put back by undo, hidden and shown, the hall refilled from
//! disk after each change.

use bevy::prelude::*;
use hakka_museum::app::curator::{CuratorAction, Desk};
use hakka_museum::app::exhibits::Exhibit;
use hakka_museum::collection::{Exhibit as Record, Text};
use std::path::PathBuf;
use std::time::{Duration, Instant};

fn shown(app: &mut App) -> usize {
    let world = app.world_mut();
    world.query::<&Exhibit>().iter(world).count()
}

/// Updates the app until the desk has examined what it was given (off the frame), within `limit`.
fn until_examined(app: &mut App, limit: Duration) {
    let start = Instant::now();
    while app.world().resource::<Desk>().examined.is_none() {
        app.update();
        assert!(
            start.elapsed() < limit,
            "the desk did not answer in {limit:?}"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// A copy of the built-in collection in a fresh temporary folder named for the test.
fn collection_copy(name: &str) -> PathBuf {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let dir = std::env::temp_dir().join(format!("hm-desk{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    crate::common::copy_dir(&root.join("assets/collection"), &dir);
    dir
}

fn act(app: &mut App, a: CuratorAction) {
    app.world_mut().write_message(a);
    app.update();
    app.update();
}

#[test]
fn a_file_read_published_removed_undone_and_hidden() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let dir = collection_copy("");
    let mut app = crate::common::headless(&dir, None);
    app.update();
    let before = shown(&mut app);
    assert!(before >= 2);

    // A real garment from elsewhere: the MakeHuman shirt, in decimetres.
    let shirt = root.join(
        "tests/data/garments/makehuman/fitted/male_casualsuit06__top__on_hm08_male_young.obj",
    );
    assert!(shirt.exists(), "REAL DATA MISSING: {}", shirt.display());
    act(&mut app, CuratorAction::Read(shirt));
    until_examined(&mut app, Duration::from_secs(60));
    {
        let desk = app.world().resource::<Desk>();
        let x = desk.examined.as_ref().unwrap().as_ref().unwrap();
        println!("{:?}\n{:?}\n{:?}", x.report, x.patches, x.measurements);
        assert!(x.report[0].contains("triangles"));
        assert!(
            x.report[1].contains("decimetres in the file"),
            "{:?}",
            x.report
        );
        let names: Vec<&str> = x
            .patches
            .as_ref()
            .unwrap()
            .iter()
            .map(|p| p.0.as_str())
            .collect();
        assert!(
            names.contains(&"sleeve_left") && names.contains(&"back"),
            "{names:?}"
        );
        assert!(x.measurements.chest_girth_m > 0.8 && x.measurements.chest_girth_m < 1.6);
    }
    let record = Record {
        id: "shirt-from-makehuman".into(),
        title: Text::new("衬衫", "A shirt"),
        description: Text::new("", ""),
        accession: "T-1".into(),
        date: "2026".into(),
        region: Text::new("", ""),
        provenance: "MakeHuman (CC0)".into(),
        credits: "".into(),
        category: "garment".into(),
        style: None,
        mannequin: None,
        measurements: Default::default(),
        hidden: false,
        colour: None,
        fabric: None,
    };
    act(&mut app, CuratorAction::Publish(Box::new(record.clone())));
    assert_eq!(
        shown(&mut app),
        before + 1,
        "{:?}",
        app.world().resource::<Desk>().notice
    );
    assert!(dir.join("shirt-from-makehuman/garment.glb").exists());
    // The same id published again replaces it, and undo gives the first back.
    let first_record = std::fs::read(dir.join("shirt-from-makehuman/exhibit.ron")).unwrap();
    let mut again = record.clone();
    again.title = Text::new("衬衫二", "The shirt again");
    act(&mut app, CuratorAction::Publish(Box::new(again)));
    assert!(
        app.world()
            .resource::<Desk>()
            .notice
            .as_deref()
            .unwrap()
            .contains("replaced")
    );
    act(&mut app, CuratorAction::Undo);
    assert_eq!(
        std::fs::read(dir.join("shirt-from-makehuman/exhibit.ron")).unwrap(),
        first_record
    );
    assert_eq!(shown(&mut app), before + 1);

    act(
        &mut app,
        CuratorAction::Remove {
            id: "shirt-from-makehuman".into(),
        },
    );
    assert_eq!(shown(&mut app), before);
    act(&mut app, CuratorAction::Undo);
    assert_eq!(shown(&mut app), before + 1);

    let first = app.world().resource::<Desk>().listing[0].0.clone();
    act(
        &mut app,
        CuratorAction::SetHidden {
            id: first.clone(),
            hidden: true,
        },
    );
    assert_eq!(shown(&mut app), before);
    assert!(
        app.world()
            .resource::<Desk>()
            .listing
            .iter()
            .any(|l| l.0 == first && l.2)
    );
    act(&mut app, CuratorAction::Undo);
    assert_eq!(shown(&mut app), before + 1);
    // Undoing the publication withdraws the new exhibit.
    act(&mut app, CuratorAction::Undo);
    assert_eq!(shown(&mut app), before);
    assert!(!dir.join("shirt-from-makehuman").exists());
    // Nothing left to undo: said, nothing changes.
    act(&mut app, CuratorAction::Undo);
    assert_eq!(
        app.world().resource::<Desk>().notice.as_deref(),
        Some("nothing to undo")
    );
    // Publishing an unreadable file's record is refused in words.
    act(&mut app, CuratorAction::Read(dir.join("missing.obj")));
    until_examined(&mut app, Duration::from_secs(20));
    let desk = app.world().resource::<Desk>();
    assert!(
        matches!(&desk.examined, Some(Err(why)) if why.contains("could not be read")),
        "{:?}",
        desk.examined.as_ref().map(|e| e.as_ref().err())
    );
}

/// Two photos of a red top laid flat (drawn by the tests, written as PNG files) made into a garment at
/// the desk off the frame: examined like a file (its patches, its measurements), published with
/// the photos' colour, and shown in the hall.
#[test]
fn a_garment_made_from_two_photos_is_published() {
    let dir = collection_copy("-photos");
    let (front, back) = (dir.join("front.png"), dir.join("back.png"));
    use crate::photos::drawn_top;
    std::fs::write(&front, drawn_top(7.0, false, [150, 30, 40])).unwrap();
    std::fs::write(&back, drawn_top(2.5, true, [150, 30, 40])).unwrap();
    let mut app = crate::common::headless(&dir, None);
    app.update();
    let before = shown(&mut app);
    act(
        &mut app,
        CuratorAction::FromPhotos {
            front,
            back,
            length: 0.60,
        },
    );
    until_examined(&mut app, Duration::from_secs(60));
    {
        let desk = app.world().resource::<Desk>();
        let x = desk.examined.as_ref().unwrap().as_ref().unwrap();
        println!("{:?}\n{:?}\n{:?}", x.report, x.patches, x.measurements);
        assert!(
            x.report[1].starts_with("made from photos: 150 × 60 cm"),
            "{:?}",
            x.report
        );
        let mut names: Vec<&str> = x
            .patches
            .as_ref()
            .unwrap()
            .iter()
            .map(|p| p.0.as_str())
            .collect();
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
        // The photos' red, as a linear colour.
        let c = x.colour.unwrap();
        assert!(c[0] > 0.25 && c[1] < 0.03 && c[2] < 0.04, "{c:?}");
    }
    let record = Record {
        id: "red-top-from-photos".into(),
        title: Text::new("红上衣", "A red top, from photos"),
        description: Text::new("", ""),
        accession: "P-1".into(),
        date: "2026".into(),
        region: Text::new("", ""),
        provenance: "two photos".into(),
        credits: "".into(),
        category: "garment".into(),
        style: None,
        mannequin: None,
        measurements: Default::default(),
        hidden: false,
        colour: None,
        fabric: None,
    };
    act(&mut app, CuratorAction::Publish(Box::new(record)));
    assert_eq!(
        shown(&mut app),
        before + 1,
        "{:?}",
        app.world().resource::<Desk>().notice
    );
    let ron = std::fs::read_to_string(dir.join("red-top-from-photos/exhibit.ron")).unwrap();
    assert!(ron.contains("colour"), "{ron}");
    // A photo that is not there: said in words, the desk still works.
    act(
        &mut app,
        CuratorAction::FromPhotos {
            front: dir.join("missing.png"),
            back: dir.join("back.png"),
            length: 0.6,
        },
    );
    until_examined(&mut app, Duration::from_secs(20));
    match app.world().resource::<Desk>().examined.as_ref().unwrap() {
        Err(why) => assert!(why.contains("missing.png could not be read"), "{why}"),
        Ok(_) => panic!("a missing photo was read"),
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// An exhibit whose record names a fabric the museum does not have (edited by hand on disk): the
/// hall shows it all the same, and the desk says what is wrong with it in words.
#[test]
fn the_desk_names_an_exhibit_of_an_unknown_fabric() {
    let dir = collection_copy("-fabric");
    let id = "blue-mid-collarless";
    let manifest = dir.join(id).join("exhibit.ron");
    let mut record: Record = ron::from_str(&std::fs::read_to_string(&manifest).unwrap()).unwrap();
    record.fabric = Some("denim".into());
    std::fs::write(&manifest, ron::to_string(&record).unwrap()).unwrap();
    let mut app = crate::common::headless(&dir, None);
    app.update();
    app.update();
    let shown_now = shown(&mut app);
    let desk = app.world().resource::<Desk>();
    assert_eq!(shown_now, desk.listing.iter().filter(|l| !l.2).count());
    assert!(desk.listing.iter().any(|l| l.0 == id), "{:?}", desk.listing);
    assert_eq!(desk.notes.len(), 1, "{:?}", desk.notes);
    assert!(
        desk.notes[0].contains(id) && desk.notes[0].contains("'denim'"),
        "{}",
        desk.notes[0]
    );
    let _ = std::fs::remove_dir_all(&dir);
}
