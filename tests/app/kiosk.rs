//! Kiosk mode, headless: after the idle time the guided tour plays by itself, flying to the
//! exhibits in turn, the booths are emptied and the curator's desk locks again; without kiosk
//! mode nothing starts by itself.

use bevy::prelude::*;
use hakka_museum::app::MuseumOptions;
use hakka_museum::app::camera::CameraMode;
use hakka_museum::app::exhibits::Exhibit;
use hakka_museum::app::kiosk::{Attendance, CuratorLock};
use hakka_museum::app::try_on::BoothState;
use std::time::{Duration, Instant};

fn app(kiosk: bool) -> App {
    let lock = kiosk.then(|| hakka_museum::kiosk::PinLock::new("2468", [3; 16]).unwrap());
    let mut app = crate::common::headless(&crate::common::builtin(), lock);
    app.update();
    app.world_mut().resource_mut::<Attendance>().idle_after = 0.3;
    app
}

#[test]
fn the_attract_loop_plays_after_idle_and_clears_the_booths() {
    let mut app = app(true);
    app.world_mut().resource_mut::<CuratorLock>().unlocked = true;
    {
        let world = app.world_mut();
        let mut q = world.query::<&mut BoothState>();
        for mut s in q.iter_mut(world) {
            s.stages.push("Sized");
        }
    }
    let start = Instant::now();
    while app.world().resource::<Attendance>().tour.is_none() {
        app.update();
        std::thread::sleep(Duration::from_millis(10));
        assert!(start.elapsed() < Duration::from_secs(5), "no attract loop");
    }
    app.update();
    let tour = app.world().resource::<Attendance>().tour.unwrap();
    assert!(tour.attract);
    assert!(
        !app.world().resource::<CuratorLock>().unlocked,
        "the desk locks again"
    );
    let exhibit = match app.world().resource::<CameraMode>() {
        CameraMode::Orbit { exhibit, .. } => *exhibit,
        other => panic!("the tour flies to an exhibit: {other:?}"),
    };
    let slot = app.world().get::<Exhibit>(exhibit).unwrap().slot;
    assert_eq!(slot, 0, "the tour begins at the first exhibit");
    let world = app.world_mut();
    let mut q = world.query::<&BoothState>();
    assert!(
        q.iter(world).all(|s| s.stages.is_empty()),
        "the booths are emptied"
    );
}

#[test]
fn outside_kiosk_mode_nothing_starts_by_itself() {
    let mut app = app(false);
    let start = Instant::now();
    while start.elapsed() < Duration::from_millis(600) {
        app.update();
        std::thread::sleep(Duration::from_millis(10));
    }
    assert!(app.world().resource::<Attendance>().tour.is_none());
    assert!(
        app.world()
            .resource::<CuratorLock>()
            .open(app.world().resource::<MuseumOptions>())
    );
}
