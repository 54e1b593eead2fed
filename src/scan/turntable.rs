//! A scan driven through the live turntable: before each frame the controller turns the table
//! one step (`scan::rig`), and the frame is taken at the angle the controller reports once the
//! table is idle — with the simulated camera of `scan::sim` following that angle when no depth
//! camera is attached. A fault of the rig ends the scan with the driver's one-sentence advice;
//! the frames taken so far have already gone wherever the scan records them.

use super::rig::{Rig, RigCommand, RigEvent};
use super::sim::SimRig;
use super::sources::{Captured, FrameSource, SourceError};
use std::time::{Duration, Instant};

/// Opens the turntable's controller on serial `port` (115200 baud, grbl) and drives a scan of
/// `frames` steps with `camera` following the table, resuming after frame `from`. The error is
/// a sentence for the person at the rig.
#[cfg(feature = "rig")]
pub fn open_driven(
    port: &str,
    camera: SimRig,
    frames: usize,
    from: usize,
) -> Result<DrivenScan, String> {
    Ok(DrivenScan::new(connect(port)?, camera, frames).starting_at(from))
}

/// As [`open_driven`], going on from the frames already whole in the recording `dir` (`None`:
/// from the start; [`super::recording::resumed`]): they come first, then the table turns to the
/// next frame's angle. Returns the source and how many frames were on disk.
#[cfg(feature = "rig")]
pub fn open_resumed(
    port: &str,
    camera: SimRig,
    frames: usize,
    dir: Option<&std::path::Path>,
) -> Result<(Box<dyn FrameSource>, usize), String> {
    super::recording::resumed(dir, frames, |k| {
        Ok(Box::new(open_driven(port, camera, frames, k)?) as Box<dyn FrameSource>)
    })
}

/// The driver started on the turntable's controller at serial `port` (115200 baud, grbl); the
/// error is a sentence for the person at the rig.
#[cfg(feature = "rig")]
pub fn connect(port: &str) -> Result<Rig, String> {
    let serial = serialport::new(port, 115_200)
        .timeout(Duration::from_millis(20))
        .open()
        .map_err(|e| {
            format!(
                "the turntable's port {port} could not be opened ({e}); check the cable and the port's name"
            )
        })?;
    Ok(Rig::start(
        Box::new(serial),
        super::rig::RigTiming::default(),
    ))
}

/// The serial ports this machine has, by name (for choosing the turntable's).
#[cfg(feature = "rig")]
pub fn serial_ports() -> Vec<String> {
    serialport::available_ports()
        .map(|ports| ports.into_iter().map(|p| p.port_name).collect())
        .unwrap_or_default()
}

pub struct DrivenScan {
    rig: Rig,
    camera: SimRig,
    frames: usize,
    next: usize,
    /// Table speed (degrees a minute).
    pub speed: f64,
    /// How long one step may take before the scan gives up on the table.
    pub step_timeout: Duration,
    angle: Option<f64>,
    homed: bool,
    /// Frames already taken before this run (a resumed scan): the table turns past them first.
    skip: usize,
}

impl DrivenScan {
    pub fn new(rig: Rig, camera: SimRig, frames: usize) -> DrivenScan {
        DrivenScan {
            rig,
            camera,
            frames,
            next: 0,
            speed: 1800.0,
            step_timeout: Duration::from_secs(30),
            angle: None,
            homed: false,
            skip: 0,
        }
    }

    /// Resumes a scan whose first `k` frames were taken: after homing, the table turns to the
    /// angle of frame `k` before the first frame of this run.
    pub fn starting_at(mut self, k: usize) -> DrivenScan {
        self.skip = k.min(self.frames);
        self.next = self.skip;
        self
    }

    /// Waits until `cmd` is done and the table has reported its angle since (the reports
    /// before may be from the last moment of the move); a fault or a stop is the scan's end.
    fn wait_done(&mut self, cmd: &RigCommand) -> Result<(), SourceError> {
        let start = Instant::now();
        let mut done = false;
        loop {
            let left = self.step_timeout.saturating_sub(start.elapsed());
            if left.is_zero() {
                return Err(SourceError::Rig(format!(
                    "The turntable did not finish its turn within {} s; check that nothing blocks it, then resume the scan.",
                    self.step_timeout.as_secs()
                )));
            }
            match self
                .rig
                .events
                .recv_timeout(left.min(Duration::from_millis(200)))
            {
                Ok(RigEvent::Angle(a)) => {
                    self.angle = Some(a);
                    if done {
                        return Ok(());
                    }
                }
                Ok(RigEvent::Done(c)) if &c == cmd => done = true,
                Ok(RigEvent::Fault(f)) => return Err(SourceError::Rig(f.advice())),
                Ok(RigEvent::Halted { .. }) => {
                    return Err(SourceError::Rig(
                        "The turntable was stopped; resume the scan to go on.".into(),
                    ));
                }
                Ok(RigEvent::Stopped { .. }) => {
                    return Err(SourceError::Rig(
                        "The turntable's driver stopped; plug the table back in and resume the scan."
                            .into(),
                    ));
                }
                Ok(_) | Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {}
                Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                    return Err(SourceError::Rig(
                        "The turntable's driver is gone; plug the table back in and resume the scan."
                            .into(),
                    ));
                }
            }
        }
    }

    fn command(&mut self, cmd: RigCommand) -> Result<(), SourceError> {
        self.rig.commands.send(cmd.clone()).map_err(|_| {
            SourceError::Rig(
                "The turntable's driver is gone; plug the table back in and resume the scan."
                    .into(),
            )
        })?;
        self.wait_done(&cmd)
    }
}

impl FrameSource for DrivenScan {
    fn next_frame(&mut self) -> Option<Result<Captured, SourceError>> {
        if self.next >= self.frames {
            return None;
        }
        if !self.homed {
            if let Err(e) = self.command(RigCommand::Home) {
                self.next = self.frames;
                return Some(Err(e));
            }
            self.homed = true;
            if self.skip > 0 {
                let to = 360.0 * self.skip as f64 / self.frames as f64;
                if let Err(e) = self.command(RigCommand::Turn {
                    degrees: to,
                    speed: self.speed,
                }) {
                    self.next = self.frames;
                    return Some(Err(e));
                }
            }
        } else {
            let step = 360.0 / self.frames as f64;
            if let Err(e) = self.command(RigCommand::Turn {
                degrees: step,
                speed: self.speed,
            }) {
                self.next = self.frames;
                return Some(Err(e));
            }
        }
        let angle = self.angle.unwrap_or(0.0);
        self.next += 1;
        let mut c = self.camera.capture(angle);
        c.name = format!("rig {angle:.2}°");
        Some(Ok(c))
    }

    fn remaining(&self) -> Option<usize> {
        Some(self.frames - self.next)
    }
}
