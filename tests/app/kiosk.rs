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

/// The kiosk left to run (its soak): cycle after cycle two visitors try cardigans on in the
/// booths (dressed and draped), leave, and the attract loop plays and empties the booths. Run in
/// a process of its own (its memory is then its own): no booth's work fails and the floor of
/// the resident memory after the warm-up (the first cycle) grows by under 5 % to the end in a
/// long soak (`scripts/soak.sh` runs it for an hour, `HAKKA_SOAK_MINUTES`, and prints the
/// curve), under 25 % in the 6 cycles of the app tests; and after every cycle the world holds
/// as many entities and meshes as after the first.
#[test]
fn the_kiosk_soaks_with_its_memory_flat() {
    use hakka_museum::app::try_on::TryOnRequest;
    use hakka_museum::body::{Sex, Size};
    use hakka_museum::fit::try_on::AvatarSpec;
    const NAME: &str = "kiosk::the_kiosk_soaks_with_its_memory_flat";
    let minutes: Option<f64> = std::env::var("HAKKA_SOAK_MINUTES")
        .ok()
        .map(|m| m.parse().expect("HAKKA_SOAK_MINUTES: minutes"));
    if std::env::var_os("HAKKA_SOAK_CHILD").is_none() {
        let mut child = std::process::Command::new(std::env::current_exe().unwrap());
        child
            .args([NAME, "--exact", "--nocapture", "--test-threads=1"])
            .env("HAKKA_SOAK_CHILD", "1");
        // A long soak shows its curve as it goes; the short one's is printed at the end.
        if minutes.is_some() {
            assert!(child.status().unwrap().success());
        } else {
            let out = child.output().unwrap();
            print!("{}", String::from_utf8_lossy(&out.stdout));
            assert!(
                out.status.success(),
                "{}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
        return;
    }
    let ids = crate::common::builtin_ids();
    let people = [
        AvatarSpec::of_size(Sex::Female, Size::S),
        AvatarSpec::of_size(Sex::Male, Size::L),
        AvatarSpec::of_size(Sex::Female, Size::XL),
        AvatarSpec::of_size(Sex::Male, Size::M),
    ];
    let mut app = app(true);
    let start = Instant::now();
    let mut curve: Vec<f64> = Vec::new();
    let mut counts: Vec<(u32, usize)> = Vec::new();
    for cycle in 0.. {
        let done = match minutes {
            Some(m) => start.elapsed().as_secs_f64() > m * 60.0 && cycle >= WARM_UP + 4,
            None => cycle == 6,
        };
        if done {
            break;
        }
        // Two visitors: the tour gives way and each booth dresses a cardigan.
        let arrive = |app: &mut App| {
            let now = app.world().resource::<Time<Real>>().elapsed_secs_f64();
            let mut a = app.world_mut().resource_mut::<Attendance>();
            a.tour = None;
            a.last_input = now;
        };
        arrive(&mut app);
        for booth in 0..2 {
            let k = 2 * cycle + booth;
            app.world_mut().write_message(TryOnRequest {
                booth,
                avatar: people[k % people.len()],
                garment: ids[k % ids.len()].clone(),
            });
        }
        let began = Instant::now();
        loop {
            arrive(&mut app);
            app.update();
            let world = app.world_mut();
            let mut q = world.query::<&BoothState>();
            let states: Vec<_> = q.iter(world).collect();
            for s in &states {
                if let Some(Err(e)) = &s.result {
                    panic!("cycle {cycle}: {e}");
                }
                if let Some(Err(e)) = &s.drape {
                    panic!("cycle {cycle}: the drape: {e}");
                }
            }
            if states.iter().all(|s| s.drape.is_some()) {
                break;
            }
            assert!(
                began.elapsed() < Duration::from_secs(300),
                "cycle {cycle}: the booths did not finish"
            );
            std::thread::sleep(Duration::from_millis(2));
        }
        // They leave: after the idle time the attract loop plays and empties the booths.
        let left = Instant::now();
        loop {
            app.update();
            let world = app.world_mut();
            let mut q = world.query::<&BoothState>();
            let empty = q
                .iter(world)
                .all(|s| s.stages.is_empty() && s.result.is_none());
            if empty
                && app
                    .world()
                    .resource::<Attendance>()
                    .tour
                    .is_some_and(|t| t.attract)
            {
                break;
            }
            assert!(
                left.elapsed() < Duration::from_secs(10),
                "cycle {cycle}: no attract loop"
            );
            std::thread::sleep(Duration::from_millis(5));
        }
        for _ in 0..30 {
            app.update();
        }
        // The lowest of five readings a few frames apart: the allocator's figure swings.
        let mut rss = f64::INFINITY;
        for _ in 0..5 {
            for _ in 0..5 {
                app.update();
            }
            std::thread::sleep(Duration::from_millis(40));
            rss = rss.min(resident_mb());
        }
        let (entities, meshes) = (
            app.world().entities().len(),
            app.world().resource::<Assets<Mesh>>().len(),
        );
        println!(
            "soak: cycle {cycle} at {:.0} s: {rss:.1} MB resident, {entities} entities, {meshes} meshes",
            start.elapsed().as_secs_f64()
        );
        curve.push(rss);
        counts.push((entities, meshes));
    }
    // Nothing the booths made stays behind them: as many entities and meshes after every
    // cycle as after the first.
    assert!(
        counts.iter().all(|&c| c == counts[0]),
        "entities and meshes: {counts:?}"
    );
    // What is left after the allocator's own swing is what a leak raises: the floor, the
    // lowest of the first cycles after the warm-up against the lowest of as many at the end
    // (two each in 6 cycles, a quarter of a long soak's). A long soak's warm-up is its first
    // `WARM_UP` cycles (the floor rose 7 % over the first 20 of a 30-minute soak and then
    // stayed); the short one's, its first.
    let floor = |c: &[f64]| c.iter().copied().fold(f64::INFINITY, f64::min);
    let warm_up = if minutes.is_some() { WARM_UP } else { 1 };
    let k = ((curve.len() - warm_up) / 4).max(2);
    let (warm, end) = (
        floor(&curve[warm_up..warm_up + k]),
        floor(&curve[curve.len() - k..]),
    );
    println!(
        "soak: {} cycles in {:.0} s; the floor after the warm-up {warm:.1} MB, at the end {end:.1} MB ({:+.1} %)",
        curve.len(),
        start.elapsed().as_secs_f64(),
        (end / warm - 1.0) * 100.0
    );
    // An hour's soak holds it to 5 %; six cycles are too few to read the floor that finely
    // (their readings swing by a fifth), so they hold it to a quarter: what the booths keep in
    // the world is counted exactly above.
    let bound = if minutes.is_some() { 1.05 } else { 1.25 };
    assert!(
        end < warm * bound,
        "memory grew from {warm:.1} to {end:.1} MB: {curve:?}"
    );
}

/// A long soak's warm-up (cycles): by then each booth has dressed each of the avatar and
/// cardigan pairs it is given (they repeat every 6 cycles) twice.
const WARM_UP: usize = 12;

/// This process's resident memory (MB), from `/proc/self/status`, after the allocator has
/// given its free pages back (glibc keeps freed memory in each thread's arena otherwise, and
/// the figure swings by a fifth from cycle to cycle with the threads' timing).
fn resident_mb() -> f64 {
    unsafe extern "C" {
        fn malloc_trim(pad: usize) -> i32;
    }
    // SAFETY: glibc's malloc_trim only releases free memory; any thread may call it.
    unsafe { malloc_trim(0) };
    let status = std::fs::read_to_string("/proc/self/status").unwrap();
    let kb: f64 = status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .expect("VmRSS in /proc/self/status");
    kb / 1024.0
}
