//! The scanner desk, headless: a collection cardigan scanned on the simulated turntable while
//! the app runs, the live cloud growing frame by frame, the fused mesh on the table, then handed
//! to the curator's desk, which examines it.

use bevy::prelude::*;
use hakka_museum::app::curator::Desk;
use hakka_museum::app::scanner::{ScannerAction, ScannerDesk};
use std::time::{Duration, Instant};

#[test]
fn a_cardigan_scanned_and_sent_to_the_curator() {
    let mut app = crate::common::headless(&crate::common::builtin(), None);
    app.update();
    let id = crate::common::builtin_ids().remove(0);
    app.world_mut().write_message(ScannerAction::ScanExhibit {
        id: id.clone(),
        frames: 12,
    });
    let start = Instant::now();
    let mut growth = Vec::new();
    let mut slowest = Duration::ZERO;
    loop {
        let t = Instant::now();
        app.update();
        slowest = slowest.max(t.elapsed());
        let desk = app.world().resource::<ScannerDesk>();
        if growth.last() != Some(&desk.cloud_points) && desk.cloud_points > 0 {
            growth.push(desk.cloud_points);
        }
        if let Some(r) = &desk.result {
            let r = r.as_ref().expect("the scan succeeds");
            println!(
                "{} triangles, cloud grew {growth:?}, slowest frame {slowest:?}",
                r.triangles
            );
            assert!(r.triangles > 5_000);
            assert_eq!(r.frames.len(), 12);
            let v = desk
                .depth
                .as_ref()
                .expect("the depth display shows the last frame");
            assert!(
                v.object_pixels > 1000 && v.near > 0.3 && v.far > v.near,
                "{v:?}"
            );
            break;
        }
        assert!(start.elapsed() < Duration::from_secs(120));
        std::thread::sleep(Duration::from_millis(5));
    }
    assert!(
        growth.len() >= 3,
        "the cloud grows frame by frame: {growth:?}"
    );
    assert!(growth.windows(2).all(|w| w[1] > w[0]));
    // The scan runs beside the frames: no frame waits for it (a scan of 12 frames on the main
    // thread would hold one frame for seconds). The bound is loose, as the machine may be busy
    // with other tests; the frame time itself is measured by the booths' test and the bench.
    assert!(slowest < Duration::from_millis(1500), "{slowest:?}");
    app.world_mut().write_message(ScannerAction::SendToDesk);
    let start = Instant::now();
    loop {
        app.update();
        if let Some(x) = &app.world().resource::<Desk>().examined {
            let x = x.as_ref().expect("the desk reads the scan");
            println!("{:?}", x.report);
            assert!(x.report[0].contains("triangles"));
            break;
        }
        assert!(start.elapsed() < Duration::from_secs(60));
        std::thread::sleep(Duration::from_millis(5));
    }
    // The point-cloud settings reach the next scan: voxels twice as large, a quarter the
    // triangles or so.
    let first = app
        .world()
        .resource::<ScannerDesk>()
        .result
        .as_ref()
        .unwrap()
        .as_ref()
        .unwrap()
        .triangles;
    let mut coarse = app.world().resource::<ScannerDesk>().settings;
    coarse.tsdf.voxel *= 2.0;
    coarse.tsdf.trunc *= 2.0;
    app.world_mut()
        .write_message(ScannerAction::Settings(coarse));
    app.update();
    let voxel = app.world().resource::<ScannerDesk>().settings.tsdf.voxel;
    assert!((voxel - coarse.tsdf.voxel).abs() < 1e-9);
    app.world_mut().write_message(ScannerAction::ScanExhibit {
        id: id.clone(),
        frames: 12,
    });
    let start = Instant::now();
    let second = loop {
        app.update();
        if let Some(r) = &app.world().resource::<ScannerDesk>().result {
            break r.as_ref().expect("the coarse scan succeeds").triangles;
        }
        assert!(start.elapsed() < Duration::from_secs(120));
        std::thread::sleep(Duration::from_millis(5));
    };
    println!("5 mm voxels: {first} triangles; 10 mm: {second}");
    assert!(second * 2 < first, "{second} vs {first}");
    // A turntable port that is not there: said in words, the desk free again.
    app.world_mut().write_message(ScannerAction::ScanOnRig {
        id: id.clone(),
        frames: 12,
        port: "/dev/no-such-turntable".into(),
        resume: false,
    });
    app.update();
    let desk = app.world().resource::<ScannerDesk>();
    assert!(
        matches!(&desk.result, Some(Err(why)) if why.contains("could not be opened")),
        "{:?}",
        desk.result.as_ref().map(|r| r.as_ref().err())
    );
    assert!(!desk.busy());
    // An unknown exhibit: said in words.
    app.world_mut().write_message(ScannerAction::ScanExhibit {
        id: "../../etc".into(),
        frames: 12,
    });
    app.update();
    let desk = app.world().resource::<ScannerDesk>();
    assert!(matches!(&desk.result, Some(Err(why)) if why.contains("not an exhibit")));
}

/// The motor panel on a simulated grbl controller behind a pseudo-terminal: connected, turned,
/// homed, stopped mid-turn; an alarm and a missing port said in words.
#[cfg(feature = "rig")]
#[test]
fn the_motor_panel_turns_homes_and_stops_the_table() {
    use crate::grbl_sim::{Fail, simulated_grbl};
    use hakka_museum::app::scanner::{MotorAction, MotorState};
    let mut app = crate::common::headless(&crate::common::builtin(), None);
    app.update();
    let act = |app: &mut App, a: MotorAction| {
        app.world_mut().write_message(ScannerAction::Motor(a));
        app.update();
    };
    // Runs the app until `done` holds of the motor's state and angle.
    let until = |app: &mut App, what: &str, done: &dyn Fn(&MotorState, Option<f64>) -> bool| {
        let start = Instant::now();
        loop {
            app.update();
            let m = &app.world().resource::<ScannerDesk>().motor;
            if done(&m.state, m.angle) {
                return;
            }
            assert!(
                start.elapsed() < Duration::from_secs(10),
                "{what}: {:?} at {:?}",
                m.state,
                m.angle
            );
            std::thread::sleep(Duration::from_millis(5));
        }
    };
    let ready = |s: &MotorState| matches!(s, MotorState::Ready { .. });

    let (port, received, _keep) = simulated_grbl(Fail::None);
    act(&mut app, MotorAction::Connect { port: port.clone() });
    until(
        &mut app,
        "connect",
        &|s, _| matches!(s, MotorState::Ready { version, .. } if version == "1.1h"),
    );
    act(
        &mut app,
        MotorAction::Turn {
            degrees: 30.0,
            speed: 1800.0,
        },
    );
    assert!(matches!(
        app.world().resource::<ScannerDesk>().motor.state,
        MotorState::Moving { .. }
    ));
    until(&mut app, "turn", &|s, a| ready(s) && a == Some(30.0));
    act(&mut app, MotorAction::Home);
    until(&mut app, "home", &|s, a| ready(s) && a == Some(0.0));
    // Stopped a little way into a long turn: held at once, still connected, and it turns on
    // from where it stands.
    act(
        &mut app,
        MotorAction::Turn {
            degrees: 90.0,
            speed: 1800.0,
        },
    );
    until(&mut app, "start", &|_, a| a.is_some_and(|a| a > 5.0));
    act(&mut app, MotorAction::Stop);
    until(&mut app, "stop", &|s, a| {
        ready(s) && a.is_some_and(|a| a > 5.0 && a < 90.0)
    });
    let m = &app.world().resource::<ScannerDesk>().motor;
    assert!(m.connected());
    let held = m.angle.expect("the angle at rest");
    act(
        &mut app,
        MotorAction::Turn {
            degrees: 10.0,
            speed: 1800.0,
        },
    );
    until(&mut app, "turn after the stop", &|s, a| {
        ready(s) && a.is_some_and(|a| (a - held - 10.0).abs() < 0.01)
    });
    // Feed hold, and the reset that flushes the rest of the turn only once the hold is
    // complete (a reset in motion would lose the position: the controller's alarm 3).
    let got = String::from_utf8_lossy(&received.lock().unwrap()).to_string();
    assert!(
        got.contains("G91 G1 X30.000 F1800\nG4 P0\n") && got.contains("$H\n"),
        "{got}"
    );
    let hold = got.rfind('!').expect("a feed hold");
    let reset = got.rfind('\u{18}').expect("a soft reset");
    assert!(hold < reset, "{got:?}");

    // An alarm on the turn: the panel says what happened and what to do.
    let (port, _received, _keep2) = simulated_grbl(Fail::AlarmOnTurn);
    act(&mut app, MotorAction::Connect { port });
    until(&mut app, "connect again", &|s, _| ready(s));
    act(
        &mut app,
        MotorAction::Turn {
            degrees: 10.0,
            speed: 600.0,
        },
    );
    until(
        &mut app,
        "alarm",
        &|s, _| matches!(s, MotorState::Stopped { why } if why.contains("alarm") && why.contains("home it")),
    );
    // A port that is not there.
    act(
        &mut app,
        MotorAction::Connect {
            port: "/dev/no-such-turntable".into(),
        },
    );
    let m = &app.world().resource::<ScannerDesk>().motor;
    assert!(
        matches!(&m.state, MotorState::Stopped { why } if why.contains("could not be opened")),
        "{:?}",
        m.state
    );
    // Turning with nothing connected is refused in words.
    act(
        &mut app,
        MotorAction::Turn {
            degrees: 10.0,
            speed: 600.0,
        },
    );
    let m = &app.world().resource::<ScannerDesk>().motor;
    assert!(matches!(&m.state, MotorState::Stopped { why } if why.contains("not connected")));
}

/// A scan on the turntable whose controller goes quiet after the first turn: the desk says so,
/// with where the frames are kept; plugged back in, "resume" fuses the frames on disk and the
/// table goes on from the next angle.
#[cfg(feature = "rig")]
#[test]
fn a_scan_on_the_turntable_stops_and_resumes_at_the_desk() {
    use crate::grbl_sim::{Fail, simulated_grbl};
    let mut app = crate::common::headless(&crate::common::builtin(), None);
    let scans = std::env::temp_dir().join(format!("hm-desk-scans-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&scans);
    app.world_mut().resource_mut::<ScannerDesk>().scans_dir = Some(scans.clone());
    app.update();
    let id = crate::common::builtin_ids().remove(0);
    let run = |app: &mut App| {
        let start = Instant::now();
        loop {
            app.update();
            if let Some(r) = &app.world().resource::<ScannerDesk>().result {
                return r.as_ref().map(|r| r.frames.len()).map_err(|e| e.clone());
            }
            assert!(start.elapsed() < Duration::from_secs(120));
            std::thread::sleep(Duration::from_millis(5));
        }
    };
    let (port, _received, _keep) = simulated_grbl(Fail::SilentAfterFirstTurn);
    app.world_mut().write_message(ScannerAction::ScanOnRig {
        id: id.clone(),
        frames: 6,
        port,
        resume: false,
    });
    let why = run(&mut app).expect_err("the table went quiet");
    println!("{why}");
    let dir = scans.join(&id);
    assert!(
        why.contains("stopped answering") && why.contains(&dir.display().to_string()),
        "{why}"
    );
    let kept = hakka_museum::scan::recording::posed_frames(&dir).len();
    assert!(kept >= 1, "the frames taken are kept");
    let desk = app.world().resource::<ScannerDesk>();
    assert_eq!(
        desk.resumable.as_ref().map(|r| r.0.as_str()),
        Some(id.as_str())
    );
    // A new scan that cannot start (no such port) costs the kept frames nothing.
    app.world_mut().write_message(ScannerAction::ScanOnRig {
        id: id.clone(),
        frames: 6,
        port: "/dev/no-such-turntable".into(),
        resume: false,
    });
    app.update();
    assert_eq!(
        hakka_museum::scan::recording::posed_frames(&dir).len(),
        kept
    );

    let (port, received, _keep2) = simulated_grbl(Fail::None);
    app.world_mut().write_message(ScannerAction::ScanOnRig {
        id: id.clone(),
        frames: 6,
        port,
        resume: true,
    });
    assert_eq!(run(&mut app), Ok(6));
    // The frames on disk came first; the table turned only for the rest.
    let got = String::from_utf8_lossy(&received.lock().unwrap()).to_string();
    assert_eq!(got.matches("G4 P0").count(), 6 - kept, "{got}");
    assert_eq!(hakka_museum::scan::recording::posed_frames(&dir).len(), 6);
    assert!(app.world().resource::<ScannerDesk>().resumable.is_none());
    let _ = std::fs::remove_dir_all(&scans);
}
