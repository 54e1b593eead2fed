//! The try-on booths, headless: a request dresses a collection cardigan onto an avatar while the
//! app keeps updating; the stages arrive as components in order, the garment's mesh moves, and
//! the fit report says nothing is inside the avatar. Two booths work at once.

use bevy::prelude::*;
use hakka_museum::app::try_on::{Booth, BoothState, Dressed, Positioned, TryOnRequest};
use hakka_museum::body::{Sex, Size};
use hakka_museum::fit::try_on::AvatarSpec;
use std::time::{Duration, Instant};

#[test]
fn two_booths_dress_their_visitors_while_the_hall_runs() {
    let mut app = crate::common::headless(&crate::common::builtin(), None);
    app.update();
    let ids = crate::common::builtin_ids();
    assert!(ids.len() >= 2);
    app.world_mut().write_message(TryOnRequest {
        booth: 0,
        avatar: AvatarSpec::of_size(Sex::Female, Size::L),
        garment: ids[0].clone(),
    });
    let mut own = AvatarSpec::of_size(Sex::Male, Size::M);
    own.stature = Some(1.80);
    own.chest = Some(1.02);
    app.world_mut().write_message(TryOnRequest {
        booth: 1,
        avatar: own,
        garment: ids[1].clone(),
    });
    let start = Instant::now();
    let mut slowest = Duration::ZERO;
    let mut saw_positioned_before_dressed = [false; 2];
    loop {
        let t = Instant::now();
        app.update();
        slowest = slowest.max(t.elapsed());
        let world = app.world_mut();
        let mut q = world.query::<(&Booth, &BoothState, Has<Positioned>, Has<Dressed>)>();
        let mut done = 0;
        for (b, s, positioned, dressed) in q.iter(world) {
            if positioned && !dressed {
                saw_positioned_before_dressed[b.index] = true;
            }
            match &s.result {
                Some(Ok(_)) if dressed => done += 1,
                Some(Err(e)) => panic!("booth {}: {e}", b.index),
                _ => {}
            }
        }
        if done == 2 {
            break;
        }
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "the booths did not finish"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    println!(
        "both dressed in {:?}; slowest frame {slowest:?}",
        start.elapsed()
    );
    // The work ran off the frame: no update waited for a whole stage.
    assert!(slowest < Duration::from_millis(250), "{slowest:?}");
    let world = app.world_mut();
    let mut q = world.query::<(&Booth, &BoothState)>();
    for (b, s) in q.iter(world) {
        let Some(Ok(d)) = &s.result else {
            unreachable!()
        };
        assert_eq!(d.report.penetrating_vertices_after, 0, "booth {}", b.index);
        assert_eq!(
            s.stages,
            [
                "Analysed",
                "Sized",
                "Positioned",
                "Sewn",
                "Recovered",
                "Dressed"
            ]
            .iter()
            .filter(|st| s.stages.contains(st))
            .copied()
            .collect::<Vec<_>>(),
            "stages in order"
        );
        assert!(s.stages.contains(&"Dressed") && s.stages.contains(&"Sized"));
    }
    assert!(
        saw_positioned_before_dressed.iter().any(|&x| x),
        "stages arrive one by one"
    );
    // A request for something that is not in the collection: said in words, nothing breaks.
    app.world_mut().write_message(TryOnRequest {
        booth: 0,
        avatar: AvatarSpec::of_size(Sex::Female, Size::S),
        garment: "../etc".into(),
    });
    app.update();
    let world = app.world_mut();
    let mut q = world.query::<(&Booth, &BoothState)>();
    let (_, s) = q.iter(world).find(|(b, _)| b.index == 0).unwrap();
    match &s.result {
        Some(Err(why)) => assert!(why.contains("not an exhibit"), "{why}"),
        _ => panic!("refused in words"),
    }
}

/// Four booths dressing at once: what the frame pays for them on the main thread (the systems'
/// own measure, `PipelineFrameTime`) stays a few milliseconds; the p99 and worst are printed.
#[test]
fn four_try_ons_at_once_keep_the_frame_light() {
    use hakka_museum::app::try_on::PipelineFrameTime;
    let mut app = crate::common::headless_with_booths(&crate::common::builtin(), None, 4);
    app.update();
    let ids = crate::common::builtin_ids();
    let people = [
        AvatarSpec::of_size(Sex::Female, Size::S),
        AvatarSpec::of_size(Sex::Female, Size::XL),
        AvatarSpec::of_size(Sex::Male, Size::M),
        AvatarSpec::of_size(Sex::Male, Size::L),
    ];
    for (i, avatar) in people.into_iter().enumerate() {
        app.world_mut().write_message(TryOnRequest {
            booth: i,
            avatar,
            garment: ids[i % ids.len()].clone(),
        });
    }
    let start = Instant::now();
    let mut spent = Vec::new();
    loop {
        app.update();
        spent.push(app.world().resource::<PipelineFrameTime>().0);
        let world = app.world_mut();
        let mut q = world.query::<(&Booth, &BoothState)>();
        let mut done = 0;
        for (b, s) in q.iter(world) {
            match &s.result {
                Some(Ok(d)) => {
                    assert_eq!(d.report.penetrating_vertices_after, 0, "booth {}", b.index);
                    done += 1;
                }
                Some(Err(e)) => panic!("booth {}: {e}", b.index),
                None => {}
            }
        }
        if done == 4 {
            break;
        }
        assert!(
            start.elapsed() < Duration::from_secs(180),
            "the booths did not finish"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    spent.sort();
    let p99 = spent[spent.len() * 99 / 100];
    let worst = *spent.last().unwrap();
    println!(
        "four booths dressed in {:?} over {} frames: pipeline systems p99 {p99:?}, worst {worst:?}",
        start.elapsed(),
        spent.len()
    );
    // Generous, so a loaded CI machine cannot fail it; the figure above is the measure.
    assert!(p99 < Duration::from_millis(25), "p99 {p99:?}");
}

/// Labels behind a booth's avatar are hidden: a sight line through a booth is blocked, one over
/// its top or beside it is not.
#[test]
fn an_avatar_hides_what_lies_behind_it() {
    use hakka_museum::app::try_on::booth_transform;
    let booth_hides = |a: Vec3, b: Vec3| {
        hakka_museum::app::try_on::booth_hides(
            a,
            b,
            (0..2).map(|i| booth_transform(i, 2).translation),
        )
    };
    let c = booth_transform(0, 2).translation;
    let out = c.normalize_or_zero() * 4.0;
    let eye = Vec3::new(out.x, 1.6, out.z);
    let beyond = Vec3::new(-out.x, 1.4, -out.z);
    assert!(booth_hides(eye, beyond), "straight through booth 0");
    assert!(
        !booth_hides(eye + Vec3::Y * 2.0, beyond + Vec3::Y * 2.0),
        "over the top"
    );
    let side = Vec3::new(-c.z, 0.0, c.x).normalize() * 3.0;
    assert!(!booth_hides(eye + side, beyond + side), "beside it");
    assert!(!booth_hides(eye, eye.lerp(c, 0.5)), "short of it");
}
