//! A grbl 1.1 controller simulated on the master side of a pseudo-terminal, for the tests of
//! the turntable driver (core) and the motor panel (app): the driver opens the slave side as a
//! real serial device (`/dev/pts/N`).
#![allow(dead_code)]

use std::io::{Read, Write};
use std::os::fd::FromRawFd;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

#[derive(Clone, Copy, PartialEq)]
pub enum Fail {
    None,
    SilentAfterFirstTurn,
    RefuseTurns,
    AlarmOnTurn,
}

/// What the simulated controller's table is doing.
struct Table {
    angle: f64,
    target: f64,
    /// A move planned but not begun: grbl answers `ok` for a motion line when it is planned,
    /// and its status says Idle until the motion starts.
    starts_at: Option<Instant>,
    last: Instant,
    /// A `G4` or `$H` waiting for the table to arrive, and the lines received behind it.
    synchronising: bool,
    held: std::collections::VecDeque<String>,
    turns: usize,
    /// A feed hold: the table stands where it is until resumed or reset.
    hold: bool,
}

/// How long a planned move waits before it starts.
const START_DELAY: Duration = Duration::from_millis(80);

impl Table {
    fn advance(&mut self) {
        let now = Instant::now();
        let dt = now.duration_since(self.last).as_secs_f64();
        self.last = now;
        if self.starts_at.is_some_and(|t| now >= t) {
            self.starts_at = None;
        }
        if self.starts_at.is_none() && !self.hold {
            let step = 100.0 * dt;
            self.angle = if (self.target - self.angle).abs() <= step {
                self.target
            } else {
                self.angle + step * (self.target - self.angle).signum()
            };
        }
    }
    fn arrived(&self) -> bool {
        self.starts_at.is_none() && self.angle == self.target
    }
    /// One G-code line; returns the reply (None while it waits behind a sync).
    fn line(&mut self, l: String, fail: Fail) -> Option<&'static [u8]> {
        if self.synchronising {
            self.held.push_back(l);
            return None;
        }
        if l == "$H" {
            self.target = 0.0;
            self.synchronising = true;
            None
        } else if l == "G4 P0" {
            self.synchronising = true;
            None
        } else if let Some(x) = l.strip_prefix("G91 G1 X") {
            self.turns += 1;
            match fail {
                Fail::RefuseTurns => Some(b"error:9\r\n"),
                Fail::AlarmOnTurn => Some(b"ALARM:1\r\n"),
                _ => {
                    let d: f64 = x.split_whitespace().next().unwrap().parse().unwrap();
                    self.target += d;
                    self.starts_at = Some(Instant::now() + START_DELAY);
                    Some(b"ok\r\n")
                }
            }
        } else {
            Some(b"error:20\r\n")
        }
    }
}

/// A grbl controller in a thread on the pty's master side: banner, `ok` per line (a motion
/// line's when it is planned, a `G4`'s and `$H`'s when the table has arrived), status reports
/// with the table moving 100°/s towards its target once a move has started, and the faults of
/// `fail`. Records what it received.
pub fn simulated_grbl(fail: Fail) -> (String, Arc<Mutex<Vec<u8>>>, std::fs::File) {
    let (mut master, mut slave) = (0, 0);
    let mut name = [0 as libc::c_char; 128];
    let rc = unsafe {
        libc::openpty(
            &mut master,
            &mut slave,
            name.as_mut_ptr(),
            std::ptr::null(),
            std::ptr::null(),
        )
    };
    assert_eq!(rc, 0, "openpty");
    // A serial line, not a terminal: no echo or line editing even before the driver opens it
    // (a terminal's default echo would hand the controller its own banner back).
    unsafe {
        let mut t: libc::termios = std::mem::zeroed();
        libc::tcgetattr(slave, &mut t);
        libc::cfmakeraw(&mut t);
        libc::tcsetattr(slave, libc::TCSANOW, &t);
    }
    let path = unsafe { std::ffi::CStr::from_ptr(name.as_ptr()) }
        .to_string_lossy()
        .to_string();
    let slave_keep = unsafe { std::fs::File::from_raw_fd(slave) };
    let received = Arc::new(Mutex::new(Vec::new()));
    let rec = received.clone();
    std::thread::spawn(move || {
        let mut m = unsafe { std::fs::File::from_raw_fd(master) };
        let mut w = m.try_clone().unwrap();
        let _ = w.write_all(b"\r\nGrbl 1.1h ['$' for help]\r\n");
        let mut table = Table {
            angle: 0.0,
            target: 0.0,
            starts_at: None,
            last: Instant::now(),
            synchronising: false,
            held: Default::default(),
            turns: 0,
            hold: false,
        };
        let mut line = Vec::new();
        let mut buf = [0u8; 64];
        loop {
            let n = match m.read(&mut buf) {
                Ok(0) | Err(_) => return,
                Ok(n) => n,
            };
            rec.lock().unwrap().extend_from_slice(&buf[..n]);
            table.advance();
            if fail == Fail::SilentAfterFirstTurn && table.turns >= 1 {
                continue;
            }
            // A sync done: its `ok`, then the lines held behind it.
            while table.synchronising && table.arrived() {
                table.synchronising = false;
                let _ = w.write_all(b"ok\r\n");
                while !table.synchronising
                    && let Some(l) = table.held.pop_front()
                {
                    if let Some(reply) = table.line(l, fail) {
                        let _ = w.write_all(reply);
                    }
                }
            }
            for &b in &buf[..n] {
                match b {
                    b'?' => {
                        let state = if table.hold {
                            "Hold:0"
                        } else if table.angle == table.target {
                            "Idle"
                        } else {
                            "Run"
                        };
                        // A little noise on the line, as cheap cables give.
                        let _ = w.write_all(
                            format!(
                                "<{state}|MPos:{:.3},0.000,0.000|FS:360,0>\r\n\x00",
                                table.angle
                            )
                            .as_bytes(),
                        );
                    }
                    b'!' => table.hold = !table.arrived(),
                    b'~' => table.hold = false,
                    0x18 => {
                        // A reset flushes what was queued; in motion (not held) it loses the
                        // position, as grbl's alarm 3 says.
                        let moving = !table.arrived() && !table.hold;
                        table.target = table.angle;
                        (table.starts_at, table.hold) = (None, false);
                        table.synchronising = false;
                        table.held.clear();
                        let _ = w.write_all(b"\r\nGrbl 1.1h ['$' for help]\r\n");
                        if moving {
                            let _ = w.write_all(b"ALARM:3\r\n");
                        }
                    }
                    b'\n' => {
                        let l = String::from_utf8_lossy(&line).to_string();
                        line.clear();
                        if let Some(reply) = table.line(l, fail) {
                            let _ = w.write_all(reply);
                        }
                    }
                    b => line.push(b),
                }
            }
        }
    });
    (path, received, slave_keep)
}
