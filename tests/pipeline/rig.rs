//! The turntable driver against a simulated grbl 1.1 controller on a pseudo-terminal: the
//! driver opens a real serial device path (`/dev/pts/N`) with `serialport`, as it opens the rig's.

use crate::grbl_sim::{Fail, simulated_grbl};
use hakka_museum::scan::rig::{Rig, RigCommand, RigEvent, RigFault, RigTiming};
use std::time::{Duration, Instant};

fn open(path: &str) -> Rig {
    let port = serialport::new(path, 115_200)
        .timeout(Duration::from_millis(10))
        .open()
        .expect("the pseudo-terminal opens as a serial port");
    Rig::start(
        Box::new(port),
        RigTiming {
            poll: Duration::from_millis(20),
            timeout: Duration::from_millis(600),
        },
    )
}

/// Asks the table to turn by `degrees` at `speed` (degrees a minute).
fn turn(rig: &Rig, degrees: f64, speed: f64) {
    rig.commands
        .send(RigCommand::Turn { degrees, speed })
        .unwrap();
}

fn collect_until(rig: &Rig, done: impl Fn(&RigEvent) -> bool, limit: Duration) -> Vec<RigEvent> {
    let start = Instant::now();
    let mut out = Vec::new();
    while start.elapsed() < limit {
        if let Ok(e) = rig.events.recv_timeout(Duration::from_millis(50)) {
            let stop = done(&e);
            out.push(e);
            if stop {
                break;
            }
        }
    }
    out
}

#[test]
fn the_table_homes_and_turns_in_steps() {
    let (path, received, _keep) = simulated_grbl(Fail::None);
    let rig = open(&path);
    rig.commands.send(RigCommand::Home).unwrap();
    for _ in 0..3 {
        turn(&rig, 10.0, 600.0);
    }
    let events = collect_until(&rig, |_| false, Duration::from_millis(1500));
    let dones = events
        .iter()
        .filter(|e| matches!(e, RigEvent::Done(RigCommand::Turn { .. })))
        .count();
    assert!(
        events
            .iter()
            .any(|e| matches!(e, RigEvent::Connected { version } if version == "1.1h"))
    );
    let last = events.iter().rev().find_map(|e| {
        if let RigEvent::Angle(a) = e {
            Some(*a)
        } else {
            None
        }
    });
    assert_eq!(last, Some(30.0), "{events:?}");
    assert_eq!(dones, 3, "{events:?}");
    // A turn is done only once the table has arrived (a move starts a little after grbl
    // accepts it, with the status still Idle): no angle reported after the k-th turn's Done
    // is short of 10k degrees.
    let mut done = 0;
    for e in &events {
        match e {
            RigEvent::Done(RigCommand::Turn { .. }) => done += 1,
            RigEvent::Angle(a) => assert!(*a >= 10.0 * done as f64, "{events:?}"),
            _ => {}
        }
    }
    assert!(
        !events.iter().any(|e| matches!(e, RigEvent::Fault(_))),
        "{events:?}"
    );
    let got = String::from_utf8_lossy(&received.lock().unwrap()).to_string();
    assert!(
        got.contains("$H\n") && got.matches("G91 G1 X10.000 F600\nG4 P0\n").count() == 3,
        "{got}"
    );
}

#[test]
fn faults_halt_the_motor_and_say_what_to_do() {
    for (fail, check) in [
        (Fail::SilentAfterFirstTurn, "stopped answering"),
        (Fail::RefuseTurns, "refused"),
        (Fail::AlarmOnTurn, "alarm"),
    ] {
        let (path, received, _keep) = simulated_grbl(fail);
        let rig = open(&path);
        turn(&rig, 10.0, 600.0);
        turn(&rig, 10.0, 600.0);
        let events = collect_until(
            &rig,
            |e| matches!(e, RigEvent::Stopped { .. }),
            Duration::from_secs(3),
        );
        let fault = events
            .iter()
            .find_map(|e| {
                if let RigEvent::Fault(f) = e {
                    Some(f.clone())
                } else {
                    None
                }
            })
            .unwrap_or_else(|| panic!("no fault: {events:?}"));
        let advice = fault.advice();
        println!("{advice}");
        assert!(advice.contains(check), "{advice}");
        assert_eq!(advice.matches(". ").count(), 0, "one sentence: {advice}");
        if fail == Fail::SilentAfterFirstTurn {
            assert!(matches!(fault, RigFault::NoReply { .. }));
        }
        assert!(matches!(events.last(), Some(RigEvent::Stopped { .. })));
        // The motor was held and the controller reset.
        std::thread::sleep(Duration::from_millis(50));
        let got = received.lock().unwrap().clone();
        assert!(
            got.contains(&b'!') && got.contains(&0x18),
            "no feed hold and reset"
        );
    }
}

/// A Stop holds the table where it is (feed hold, then the reset that flushes the rest of the
/// turn) and keeps the connection: the table turns on from there.
#[test]
fn a_stop_holds_the_table_and_keeps_the_connection() {
    let (path, received, _keep) = simulated_grbl(Fail::None);
    let rig = open(&path);
    turn(&rig, 90.0, 1800.0);
    collect_until(
        &rig,
        |e| matches!(e, RigEvent::Angle(a) if *a > 5.0),
        Duration::from_secs(3),
    );
    rig.commands.send(RigCommand::Stop).unwrap();
    let events = collect_until(
        &rig,
        |e| matches!(e, RigEvent::Halted { .. }),
        Duration::from_secs(3),
    );
    let held = match events.last() {
        Some(RigEvent::Halted {
            last_angle: Some(a),
        }) => *a,
        _ => panic!("not held: {events:?}"),
    };
    assert!(held > 5.0 && held < 90.0, "{held}");
    assert!(
        !events.iter().any(|e| matches!(
            e,
            RigEvent::Done(_) | RigEvent::Fault(_) | RigEvent::Stopped { .. }
        )),
        "{events:?}"
    );
    turn(&rig, 10.0, 1800.0);
    let events = collect_until(
        &rig,
        |e| matches!(e, RigEvent::Done(RigCommand::Turn { .. })),
        Duration::from_secs(3),
    );
    assert!(
        matches!(events.last(), Some(RigEvent::Done(_))),
        "{events:?}"
    );
    let at = collect_until(
        &rig,
        |e| matches!(e, RigEvent::Angle(_)),
        Duration::from_secs(1),
    );
    assert!(
        matches!(at.last(), Some(RigEvent::Angle(a)) if (a - held - 10.0).abs() < 0.01),
        "{held} then {at:?}"
    );
    // The reset came only once the hold was complete (in motion it would lose the position).
    let got = String::from_utf8_lossy(&received.lock().unwrap()).to_string();
    let (hold, reset) = (got.find('!').unwrap(), got.find('\u{18}').unwrap());
    assert!(hold < reset, "{got:?}");
}

/// `scan --rig PORT`: the command line drives the table a step before each frame and takes the
/// angle the controller reports; when the controller goes quiet mid-scan, the scan stops with
/// the driver's one sentence and the frames taken so far are on disk.
#[test]
fn a_scan_driven_through_the_rig_and_one_that_loses_it() {
    let garment = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/collection");
    let first = std::fs::read_dir(&garment)
        .unwrap()
        .flatten()
        .map(|e| e.path().join("garment.glb"))
        .find(|p| p.exists())
        .unwrap();
    let dir = std::env::temp_dir().join(format!("hm-rig-scan-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let (path, received, _keep) = simulated_grbl(Fail::None);
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_hakka-museum"))
        .args([
            "scan",
            "--source",
            &format!("sim:{}", first.display()),
            "--rig",
            &path,
        ])
        .args([
            "--frames",
            "6",
            "--out",
            dir.join("scan.glb").to_str().unwrap(),
            "--json",
        ])
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{} (the controller received {:?})",
        String::from_utf8_lossy(&run.stderr),
        String::from_utf8_lossy(&received.lock().unwrap())
    );
    let r: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    let names: Vec<&str> = r["frames"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["name"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "rig 0.00°",
            "rig 60.00°",
            "rig 120.00°",
            "rig 180.00°",
            "rig 240.00°",
            "rig 300.00°"
        ]
    );
    let got = String::from_utf8_lossy(&received.lock().unwrap()).to_string();
    assert_eq!(got.matches("G91 G1 X60.000").count(), 5, "{got}");

    // Not asked to record: a live scan keeps its frames all the same, beside its output.
    let (path, _received, _keep) = simulated_grbl(Fail::SilentAfterFirstTurn);
    let rec = dir.join("lost.frames");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_hakka-museum"))
        .args([
            "scan",
            "--source",
            &format!("sim:{}", first.display()),
            "--rig",
            &path,
        ])
        .args(["--frames", "6"])
        .args(["--out", dir.join("lost.glb").to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!run.status.success());
    let msg = String::from_utf8_lossy(&run.stderr);
    println!("{msg}");
    // A note of where the frames go, then the failure on one line: what happened, what to
    // do, where the frames are and how to go on.
    let lines: Vec<&str> = msg.trim().lines().collect();
    assert_eq!(lines.len(), 2, "{msg}");
    assert!(lines[0].contains(&rec.display().to_string()), "{msg}");
    assert!(
        lines[1].contains("stopped answering")
            && lines[1].contains(&format!("--record {} --resume", rec.display())),
        "{msg}"
    );
    let kept = std::fs::read_dir(rec.join("depth")).unwrap().count();
    assert!(kept >= 1, "the frames taken are kept");
    assert!(
        !dir.join("lost.glb").exists(),
        "no half scan written as a result"
    );

    // The table plugged back in: the scan resumes from the next angle, the frames on disk
    // fused again, the new ones recorded after them.
    let (path, received, _keep) = simulated_grbl(Fail::None);
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_hakka-museum"))
        .args([
            "scan",
            "--source",
            &format!("sim:{}", first.display()),
            "--rig",
            &path,
        ])
        .args([
            "--frames",
            "6",
            "--record",
            rec.to_str().unwrap(),
            "--resume",
            "--json",
        ])
        .args(["--out", dir.join("resumed.glb").to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let r: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    let names: Vec<String> = r["frames"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["name"].as_str().unwrap().to_string())
        .collect();
    println!("resumed after {kept}: {names:?}");
    assert_eq!(names.len(), 6);
    let recorded = std::fs::read_to_string(rec.join("trajectory.log")).unwrap();
    assert_eq!(
        recorded.lines().count() / 5,
        6,
        "the recording now holds the whole turn"
    );
    let from = names.iter().filter(|n| n.starts_with("depth/")).count();
    assert!((1..6).contains(&from), "{names:?}");
    assert_eq!(names[from], format!("rig {:.2}°", 60.0 * from as f64));
    let got = String::from_utf8_lossy(&received.lock().unwrap()).to_string();
    assert!(
        got.contains(&format!("G91 G1 X{:.3}", 60.0 * from as f64)),
        "{got}"
    );
    assert_eq!(std::fs::read_dir(rec.join("depth")).unwrap().count(), 6);
}
