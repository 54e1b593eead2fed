//! The try-on booths, headless: a request dresses a collection cardigan onto an avatar while the
//! app keeps updating; the stages arrive as components in order, the garment's mesh moves, and
//! the fit report says nothing is inside the avatar. Two booths work at once.

use bevy::prelude::*;
use hakka_museum::app::try_on::{
    Booth, BoothState, Dressed, PipelineFrameTime, Positioned, TryOnRequest,
};
use hakka_museum::body::pose::PoseName;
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
                "Dressed",
                "Draped"
            ]
            .iter()
            .filter(|st| s.stages.contains(st))
            .copied()
            .collect::<Vec<_>>(),
            "stages in order"
        );
        assert!(s.stages.contains(&"Dressed") && s.stages.contains(&"Sized"));
        // Then the cloth settled on the avatar under its own weight, off the frame, with
        // nothing left inside the body and the garment lower than dressed.
        let drape = match &s.drape {
            Some(Ok(r)) => r,
            other => panic!("booth {}: no drape: {other:?}", b.index),
        };
        assert!(s.stages.contains(&"Draped"), "booth {}", b.index);
        assert_eq!(drape.vertices_inside_after, 0, "booth {}", b.index);
        assert!(drape.centroid_drop_mm > 5.0, "booth {}: {drape:?}", b.index);
        println!(
            "booth {}: drape {}",
            b.index,
            serde_json::to_string(drape).unwrap()
        );
    }
    assert!(
        saw_positioned_before_dressed.iter().any(|&x| x),
        "stages arrive one by one"
    );
    // The visitor lowers the avatar's arms: over the next frames the avatar and its cardigan
    // move together (the hands come in towards the body, the sleeves with them), the hall
    // running meanwhile; back to the A-pose, both are where they were dressed.
    let spread = |app: &mut App| {
        let world = app.world_mut();
        use hakka_museum::app::try_on::{AvatarMesh, GarmentMesh};
        let mut q = world.query_filtered::<(&Mesh3d, &ChildOf, Has<AvatarMesh>), Or<(With<AvatarMesh>, With<GarmentMesh>)>>();
        let meshes: Vec<(AssetId<Mesh>, Entity, bool)> = q
            .iter(world)
            .map(|(m, c, a)| (m.id(), c.parent(), a))
            .collect();
        let mut booths = world.query::<(Entity, &Booth)>();
        let first = booths.iter(world).find(|b| b.1.index == 0).unwrap().0;
        let assets = world.resource::<Assets<Mesh>>();
        let mut out = [0.0f32; 2];
        // The avatar's positions, then the garment's.
        let mut positions: [Vec<[f32; 3]>; 2] = Default::default();
        for (id, parent, avatar) in meshes {
            if parent != first {
                continue;
            }
            let Some(mesh) = assets.get(id) else { continue };
            let Some(bevy::mesh::VertexAttributeValues::Float32x3(p)) =
                mesh.attribute(Mesh::ATTRIBUTE_POSITION)
            else {
                continue;
            };
            // Half the width across the hands (avatar) or cuffs (garment).
            let half = p.iter().map(|v| v[0].abs()).fold(0.0, f32::max);
            out[usize::from(!avatar)] = half;
            positions[usize::from(!avatar)] = p.clone();
        }
        (out, positions.concat(), positions[0].len())
    };
    let (rest, rest_positions, _) = spread(&mut app);
    assert!(rest[0] > 0.3 && rest[1] > 0.3, "{rest:?}");
    let pose_until_still = |app: &mut App, pose: PoseName| {
        {
            let world = app.world_mut();
            let mut q = world.query::<&mut Booth>();
            for mut b in q.iter_mut(world) {
                if b.index == 0 {
                    b.pose = pose;
                }
            }
        }
        let start = Instant::now();
        let mut dearest = Duration::ZERO;
        let mut frames_clearing = 0;
        loop {
            app.update();
            let world = app.world_mut();
            dearest = dearest.max(world.resource::<PipelineFrameTime>().0);
            let mut q = world.query::<(&Booth, &BoothState)>();
            let (_, s) = q.iter(world).find(|(b, _)| b.index == 0).unwrap();
            let p = s.posing.as_ref().expect("a dressed booth can pose");
            if let Err(why) = &p.posable {
                panic!("the avatar could not be rigged: {why}");
            }
            if p.clearing_in_flight() {
                frames_clearing += 1;
            }
            if p.to_name == pose && p.t >= 1.0 && p.cleared {
                break;
            }
            assert!(
                start.elapsed() < Duration::from_secs(20),
                "the pose did not finish"
            );
            std::thread::sleep(Duration::from_millis(5));
        }
        // What a frame pays on the main thread to move the avatar and its cardigan is
        // reported, not asserted (a busy machine would fail a time limit); what is asserted is
        // that the heavy part, clearing the cloth of the skin, ran while frames went on.
        println!(
            "{pose}: dearest frame's try-on work {dearest:?}; {frames_clearing} frames ran while the cloth was cleared off the main thread"
        );
        if pose != PoseName::APose {
            assert!(
                frames_clearing >= 1,
                "{pose}: the clearing held up the frame instead of running beside it"
            );
        }
    };
    pose_until_still(&mut app, PoseName::ArmsDown);
    let (down, down_positions, avatar_n) = spread(&mut app);
    // Once there, the cloth has been brought clear of the posed skin: no cardigan vertex inside
    // the avatar (the avatar's vertices come first in `spread`'s list, then the garment's).
    {
        let world = app.world_mut();
        let mut q = world.query::<(&Booth, &BoothState)>();
        let (_, s) = q.iter(world).find(|(b, _)| b.index == 0).unwrap();
        let p = s.posing.as_ref().unwrap();
        let body = hakka_museum::geom::mesh::TriMesh::new(
            down_positions[..avatar_n]
                .iter()
                .map(|p| Vec3::from(*p))
                .collect(),
            p.avatar().triangles.clone(),
        );
        let sdf = hakka_museum::geom::bvh::SignedBvh::new(&body);
        let cloth: Vec<Vec3> = down_positions[avatar_n..]
            .iter()
            .map(|p| Vec3::from(*p))
            .collect();
        let inside = sdf.distances(&cloth).iter().filter(|&&d| d < 0.0).count();
        println!("arms down: {inside} cardigan vertices inside the avatar once cleared");
        assert_eq!(inside, 0);
        // The gap map is the pose's now: each vertex's distance to the posed skin.
        let posed = p
            .posed_gap
            .as_ref()
            .expect("the pose's gaps once the cloth has hung");
        let want = sdf.distances(&cloth);
        assert_eq!(posed.len(), want.len());
        let off = posed
            .iter()
            .zip(&want)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0f32, f32::max);
        assert!(
            off < 1e-4,
            "the posed gap map is {off} m off the posed skin"
        );
    }
    println!(
        "half-width across the hands {:.3} → {:.3} m, cuffs {:.3} → {:.3} m",
        rest[0], down[0], rest[1], down[1]
    );
    assert!(
        down[0] < rest[0] - 0.1 && down[1] < rest[1] - 0.1,
        "{rest:?} → {down:?}"
    );
    pose_until_still(&mut app, PoseName::APose);
    let (back, back_positions, _) = spread(&mut app);
    assert!((back[0] - rest[0]).abs() < 1e-4 && (back[1] - rest[1]).abs() < 1e-4);
    assert_eq!(back_positions.len(), rest_positions.len());
    let worst = back_positions
        .iter()
        .zip(&rest_positions)
        .map(|(a, b)| Vec3::from(*a).distance(Vec3::from(*b)))
        .fold(0.0, f32::max);
    assert!(worst < 1e-4, "{worst}");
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
/// Load: eight booths dressing at once in a hall of sixty exhibits (the built-in six, ten times
/// over). The main thread's time a frame (the whole update: the hall, the labels' data, the
/// booths' systems) and the booths' own share are reported as p99 and worst; what is asserted
/// is the work: all sixty exhibits stand, all eight visitors are dressed with nothing inside,
/// and the dressing ran beside the frames, not on them.
#[test]
fn eight_try_ons_in_a_hall_of_sixty_keep_the_frame_light() {
    use hakka_museum::app::exhibits::Exhibit;
    use hakka_museum::app::try_on::PipelineFrameTime;
    let hall = std::env::temp_dir().join(format!("hm-sixty-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&hall);
    let ids = crate::common::builtin_ids();
    for k in 0..10 {
        for id in &ids {
            let to = hall.join(format!("{id}-{k}"));
            crate::common::copy_dir(&crate::common::builtin().join(id), &to);
            let ron = std::fs::read_to_string(to.join("exhibit.ron")).unwrap();
            let ron = ron.replacen(&format!("id: \"{id}\""), &format!("id: \"{id}-{k}\""), 1);
            std::fs::write(to.join("exhibit.ron"), ron).unwrap();
        }
    }
    let mut app = crate::common::headless_with_booths(&hall, None, 8);
    app.update();
    let standing = app
        .world_mut()
        .query::<&Exhibit>()
        .iter(app.world())
        .count();
    assert_eq!(standing, 10 * ids.len());
    let people = [
        AvatarSpec::of_size(Sex::Female, Size::S),
        AvatarSpec::of_size(Sex::Female, Size::XL),
        AvatarSpec::of_size(Sex::Male, Size::M),
        AvatarSpec::of_size(Sex::Male, Size::L),
    ];
    for i in 0..8 {
        app.world_mut().write_message(TryOnRequest {
            booth: i,
            avatar: people[i % people.len()],
            garment: format!("{}-{}", ids[i % ids.len()], i),
        });
    }
    let start = Instant::now();
    let (mut spent, mut frames) = (Vec::new(), Vec::new());
    loop {
        let t = Instant::now();
        app.update();
        frames.push(t.elapsed());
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
        if done == 8 {
            break;
        }
        assert!(
            start.elapsed() < Duration::from_secs(400),
            "the booths did not finish"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    let p99 = |v: &mut Vec<Duration>| {
        v.sort();
        (v[v.len() * 99 / 100], *v.last().unwrap())
    };
    let on_main: Duration = spent.iter().sum();
    let ((fp99, fworst), (bp99, bworst)) = (p99(&mut frames), p99(&mut spent));
    println!(
        "eight booths in a hall of {standing} dressed in {:?} over {} frames: main thread a frame p99 {fp99:?} (worst {fworst:?}); the booths' systems p99 {bp99:?} (worst {bworst:?}), {on_main:?} in all",
        start.elapsed(),
        frames.len()
    );
    // Run on the main thread, the dressing would be nearly all of the time, however busy the
    // machine; beside the frames it is a small part.
    assert!(
        on_main < start.elapsed() / 4,
        "the booths' work took {on_main:?} of the frames' {:?}: it held the frame up",
        start.elapsed()
    );
    let _ = std::fs::remove_dir_all(&hall);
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
