//! The live turntable rig: a driver thread that talks grbl over any byte port (a serial port
//! in the museum, a pseudo-terminal in the tests) and the rest of the program through bounded
//! channels. It polls `?` for the table's angle, sends G-code within grbl's buffer, and on any
//! fault (no reply in time, `error:N`, `ALARM:N`, the port gone) holds the motor (`!`, then a
//! soft reset), reports the fault in one sentence and stops, keeping the last known angle so a
//! resumed scan can continue from it. A Stop asked for holds the table the same way but keeps
//! the connection: the controller's reset flushes what was queued, and the table takes new
//! commands at once.

use super::grbl::{
    self, FEED_HOLD, LineReader, MachineState, Response, SOFT_RESET, STATUS_QUERY, Sender,
};
use std::io::{ErrorKind, Read, Write};
use std::sync::mpsc::{Receiver, SyncSender, TryRecvError, sync_channel};
use std::time::{Duration, Instant};

/// A byte port: a serial port, or anything that reads with a short timeout and writes.
pub trait Port: Read + Write + Send {}
impl<T: Read + Write + Send> Port for T {}

#[derive(Clone, Debug, PartialEq)]
pub enum RigCommand {
    Home,
    /// Turn the table by this many degrees at this speed (degrees a minute).
    Turn {
        degrees: f64,
        speed: f64,
    },
    /// Hold the table where it is and drop what was queued; the connection stays.
    Stop,
    /// Hold the table and close the connection (the driver ends).
    Disconnect,
}

#[derive(Clone, Debug, PartialEq)]
pub enum RigFault {
    NoReply { seconds: f64 },
    Refused { code: u8 },
    Alarm { code: u8 },
    Lost(String),
}

impl RigFault {
    /// One sentence: what happened and what to do.
    pub fn advice(&self) -> String {
        match self {
            RigFault::NoReply { seconds } => format!(
                "The turntable stopped answering for {seconds:.1} s; check its cable and power, then resume the scan."
            ),
            RigFault::Refused { code } => format!(
                "The turntable refused a command ({}); the scan is paused, resume it when the table is idle.",
                grbl::error_text(*code)
            ),
            RigFault::Alarm { code } => format!(
                "The turntable raised an alarm ({}); clear the table, home it, then resume the scan.",
                grbl::alarm_text(*code)
            ),
            RigFault::Lost(why) => format!(
                "The turntable's connection was lost ({why}); plug it back in and resume the scan."
            ),
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum RigEvent {
    Connected {
        version: String,
    },
    /// The table's angle (degrees) from a status report.
    Angle(f64),
    /// A command was carried out (for a turn: the motion has finished).
    Done(RigCommand),
    Fault(RigFault),
    /// The table was held at a Stop and stands at this angle (if reported); the connection
    /// stays (the controller's banner follows its reset).
    Halted {
        last_angle: Option<f64>,
    },
    /// The driver has ended (after a fault or a Disconnect).
    Stopped {
        last_angle: Option<f64>,
    },
}

#[derive(Clone, Copy, Debug)]
pub struct RigTiming {
    /// How often the angle is asked for.
    pub poll: Duration,
    /// How long without any reply counts as the rig gone quiet.
    pub timeout: Duration,
}

impl Default for RigTiming {
    fn default() -> Self {
        RigTiming {
            poll: Duration::from_millis(100),
            timeout: Duration::from_secs(2),
        }
    }
}

pub struct Rig {
    pub commands: SyncSender<RigCommand>,
    pub events: Receiver<RigEvent>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Rig {
    /// Starts the driver thread on `port`.
    pub fn start(port: Box<dyn Port>, timing: RigTiming) -> Rig {
        let (ctx, crx) = sync_channel(16);
        let (etx, erx) = sync_channel(256);
        let thread = std::thread::spawn(move || drive(port, crx, etx, timing));
        Rig {
            commands: ctx,
            events: erx,
            thread: Some(thread),
        }
    }
}

impl Drop for Rig {
    fn drop(&mut self) {
        let _ = self.commands.try_send(RigCommand::Disconnect);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// The lines for a command. A turn is followed by a zero dwell: grbl answers `G4` only once
/// every motion before it has finished, so that `ok` (not the first Idle status, which grbl may
/// report before the move has begun) says the table has arrived. `$H` is answered when homing
/// is over.
fn gcode(cmd: &RigCommand) -> Vec<String> {
    match cmd {
        RigCommand::Home => vec!["$H".into()],
        RigCommand::Turn { degrees, speed } => {
            vec![grbl::turn(*degrees, *speed), grbl::SYNC.into()]
        }
        RigCommand::Stop | RigCommand::Disconnect => Vec::new(),
    }
}

/// Bytes out, flushed at once (grbl's real-time bytes must not wait in a buffer).
fn send(port: &mut Box<dyn Port>, bytes: &[u8]) -> std::io::Result<()> {
    port.write_all(bytes).and_then(|_| port.flush())
}

/// A read that found nothing yet (the port's timeout), not a fault.
fn quiet(e: &std::io::Error) -> bool {
    matches!(
        e.kind(),
        ErrorKind::TimedOut | ErrorKind::WouldBlock | ErrorKind::Interrupted
    )
}

fn drive(
    port: Box<dyn Port>,
    commands: Receiver<RigCommand>,
    events: SyncSender<RigEvent>,
    timing: RigTiming,
) {
    let mut d = Driver {
        port,
        reader: LineReader::default(),
        sender: Sender::default(),
        queue: Default::default(),
        waiting: Default::default(),
        last_angle: None,
        last_reply: Instant::now(),
        last_poll: Instant::now() - timing.poll,
        events,
        timing,
    };
    loop {
        match commands.try_recv() {
            Ok(RigCommand::Disconnect) | Err(TryRecvError::Disconnected) => {
                let at = halt(&mut d.port, &mut d.reader, true).or(d.last_angle);
                let _ = d.events.send(RigEvent::Stopped { last_angle: at });
                return;
            }
            Ok(RigCommand::Stop) => {
                d.hold();
                continue;
            }
            Ok(c) => d.enqueue(c),
            Err(TryRecvError::Empty) => {}
        }
        if let Err(f) = d.step() {
            return d.fault(f);
        }
    }
}

/// The driving thread's state: the port, what is queued and sent, what was last heard.
struct Driver {
    port: Box<dyn Port>,
    reader: LineReader,
    sender: Sender,
    /// Lines to send and lines sent, each with the command it completes (on its last line).
    queue: std::collections::VecDeque<(String, Option<RigCommand>)>,
    waiting: std::collections::VecDeque<Option<RigCommand>>,
    last_angle: Option<f64>,
    last_reply: Instant,
    last_poll: Instant,
    events: SyncSender<RigEvent>,
    timing: RigTiming,
}

impl Driver {
    /// Held and reset: nothing queued or sent is carried out any more.
    fn hold(&mut self) {
        let at = halt(&mut self.port, &mut self.reader, true).or(self.last_angle);
        self.queue.clear();
        self.waiting.clear();
        self.sender.reset();
        self.last_angle = at;
        self.last_reply = Instant::now();
        let _ = self.events.send(RigEvent::Halted { last_angle: at });
    }

    fn enqueue(&mut self, c: RigCommand) {
        let lines = gcode(&c);
        let last = lines.len().saturating_sub(1);
        for (i, line) in lines.into_iter().enumerate() {
            self.queue.push_back((line, (i == last).then(|| c.clone())));
        }
    }

    /// One round: what fits in grbl's buffer sent, the status asked for when it is time, the
    /// replies read; a fault ends the drive.
    fn step(&mut self) -> Result<(), RigFault> {
        let lost = |e: std::io::Error| RigFault::Lost(e.to_string());
        while let Some((line, _)) = self.queue.front() {
            match self.sender.try_send(line) {
                Ok(Some(bytes)) => {
                    send(&mut self.port, &bytes).map_err(lost)?;
                    let done = self.queue.pop_front().expect("front").1;
                    self.waiting.push_back(done);
                }
                _ => break,
            }
        }
        if self.last_poll.elapsed() >= self.timing.poll {
            send(&mut self.port, &[STATUS_QUERY]).map_err(lost)?;
            self.last_poll = Instant::now();
        }
        let mut buf = [0u8; 256];
        match self.port.read(&mut buf) {
            Ok(0) => return Err(RigFault::Lost("the port closed".into())),
            Ok(n) => {
                self.last_reply = Instant::now();
                for line in self.reader.push(&buf[..n]) {
                    self.reply(&line)?;
                }
            }
            Err(e) if quiet(&e) => {}
            Err(e) => return Err(lost(e)),
        }
        if self.last_reply.elapsed() > self.timing.timeout {
            return Err(RigFault::NoReply {
                seconds: self.last_reply.elapsed().as_secs_f64(),
            });
        }
        Ok(())
    }

    /// One line from the controller: a command done, refused, an alarm, its banner or its
    /// status (the angle).
    fn reply(&mut self, line: &str) -> Result<(), RigFault> {
        match grbl::parse_line(line) {
            Response::Ok => {
                self.sender.answered();
                if let Some(Some(c)) = self.waiting.pop_front() {
                    let _ = self.events.send(RigEvent::Done(c));
                }
            }
            Response::Error(code) => {
                self.sender.answered();
                return Err(RigFault::Refused { code });
            }
            Response::Alarm(code) => return Err(RigFault::Alarm { code }),
            Response::Banner(version) => {
                self.sender.reset();
                let _ = self.events.send(RigEvent::Connected { version });
            }
            Response::Status(st) => {
                if let Some(p) = st.mpos.or(st.wpos) {
                    self.last_angle = Some(p[0]);
                    let _ = self.events.try_send(RigEvent::Angle(p[0]));
                }
                if st.state == MachineState::Alarm {
                    return Err(RigFault::Alarm { code: 0 });
                }
            }
            Response::Feedback(_) | Response::Other(_) => {}
        }
        Ok(())
    }

    /// Hold the motor, then reset: the table must not keep turning unattended. A controller
    /// that still answers is let come to rest first (a reset while it moves loses its
    /// position); one that does not is reset at once.
    fn fault(mut self, f: RigFault) {
        let answering = matches!(f, RigFault::Refused { .. } | RigFault::Alarm { .. });
        let last = halt(&mut self.port, &mut self.reader, answering).or(self.last_angle);
        let _ = self.events.send(RigEvent::Fault(f));
        let _ = self.events.send(RigEvent::Stopped { last_angle: last });
    }
}

/// Feed hold, then (when the controller answers) its status polled until the hold is complete
/// or the table idle, for at most a second, then a soft reset, which flushes what was queued
/// and, after a completed hold, keeps the position. The angle at rest, if reported.
fn halt(port: &mut Box<dyn Port>, reader: &mut LineReader, wait: bool) -> Option<f64> {
    let _ = send(port, &[FEED_HOLD]);
    let mut at = None;
    let start = Instant::now();
    let mut buf = [0u8; 256];
    'rest: while wait && start.elapsed() < Duration::from_secs(1) {
        if send(port, &[STATUS_QUERY]).is_err() {
            break;
        }
        let asked = Instant::now();
        while asked.elapsed() < Duration::from_millis(50) {
            let n = match port.read(&mut buf) {
                Ok(0) => break 'rest,
                Ok(n) => n,
                Err(e) if quiet(&e) => continue,
                Err(_) => break 'rest,
            };
            for line in reader.push(&buf[..n]) {
                if let Response::Status(st) = grbl::parse_line(&line) {
                    if let Some(p) = st.mpos.or(st.wpos) {
                        at = Some(p[0]);
                    }
                    let held = st.state == MachineState::Hold && st.substate == Some(0);
                    if held || matches!(st.state, MachineState::Idle | MachineState::Alarm) {
                        break 'rest;
                    }
                }
            }
        }
    }
    let _ = send(port, &[SOFT_RESET]);
    at
}
