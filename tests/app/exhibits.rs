//! The exhibits plugin: one entity per readable exhibit, broken ones skipped with a reason.

use bevy::prelude::*;
use hakka_museum::app::exhibits::{Exhibit, SkippedExhibits};
use std::path::{Path, PathBuf};

#[test]
fn an_exhibit_entity_per_entry_and_broken_entries_skipped() {
    let builtin = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/collection");
    let dir = std::env::temp_dir().join(format!("hm-app-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    crate::common::copy_dir(&builtin, &dir);
    let entries = std::fs::read_dir(&dir).unwrap().count();
    // One broken garment file (a GLB header and nothing else) and one unreadable manifest.
    let first = std::fs::read_dir(&dir)
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    std::fs::write(
        first.join("garment.glb"),
        b"glTF\x02\x00\x00\x00\x0c\x00\x00\x00",
    )
    .unwrap();
    std::fs::create_dir_all(dir.join("zz-unreadable")).unwrap();
    std::fs::write(dir.join("zz-unreadable/exhibit.ron"), "not ron").unwrap();

    let mut app = crate::common::headless(&dir, None);
    app.update();
    let world = app.world_mut();
    let shown = world.query::<&Exhibit>().iter(world).count();
    let skipped = &world.resource::<SkippedExhibits>().0;
    println!("shown {shown}, skipped {skipped:?}");
    assert_eq!(shown, entries - 1);
    assert_eq!(skipped.len(), 2);
    assert!(
        skipped
            .iter()
            .any(|(_, why)| why.contains("garment could not be read"))
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_missing_collection_is_a_notice_not_a_crash() {
    let mut app = crate::common::headless(Path::new("/nonexistent/collection"), None);
    app.update();
    let world = app.world_mut();
    assert_eq!(world.query::<&Exhibit>().iter(world).count(), 0);
    assert_eq!(world.resource::<SkippedExhibits>().0.len(), 1);
}

#[test]
fn clicking_rays_hit_the_exhibit_cylinder() {
    use hakka_museum::app::camera::ray_hits_cylinder;
    let hit = ray_hits_cylinder(Vec3::new(0.0, 1.0, 5.0), Vec3::NEG_Z, Vec3::ZERO, 0.6, 2.0);
    assert!((hit.unwrap() - 4.4).abs() < 1e-5);
    assert!(
        ray_hits_cylinder(Vec3::new(0.0, 3.0, 5.0), Vec3::NEG_Z, Vec3::ZERO, 0.6, 2.0).is_none()
    );
    assert!(
        ray_hits_cylinder(Vec3::new(1.0, 1.0, 5.0), Vec3::NEG_Z, Vec3::ZERO, 0.6, 2.0).is_none()
    );
}
