//! The motor panel's side of the scanner desk (seed 000 §4.1's motor control panel): the live
//! turntable's controller connected on a serial port, homed, turned by so many degrees at a
//! chosen speed, stopped; its angle and state followed from the driver's events every frame.
//! A scan on the turntable opens the port itself, so the panel lets go of it first.

use crate::scan::rig::{Rig, RigCommand, RigEvent};
use bevy::prelude::*;
use std::sync::Mutex;

#[derive(Clone, Debug, PartialEq)]
pub enum MotorAction {
    Connect {
        port: String,
    },
    Home,
    /// Turn by this many degrees at this speed (degrees a minute).
    Turn {
        degrees: f64,
        speed: f64,
    },
    /// Feed hold: the table stops at once and the driver lets go of the port.
    Stop,
    Disconnect,
}

/// What the table is doing, as the panel says it.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum MotorState {
    #[default]
    Disconnected,
    /// The port is open; waiting for the controller's banner.
    Connecting {
        port: String,
    },
    Ready {
        port: String,
        version: String,
    },
    Moving {
        port: String,
        version: String,
        what: String,
    },
    /// The driver stopped after a fault (its one sentence) or a stop.
    Stopped {
        why: String,
    },
}

impl MotorState {
    /// The port of a connected table (empty when there is none).
    fn port(&self) -> String {
        match self {
            MotorState::Connecting { port }
            | MotorState::Ready { port, .. }
            | MotorState::Moving { port, .. } => port.clone(),
            _ => String::new(),
        }
    }

    /// The controller's grbl version, once its banner came (empty before).
    fn version(&self) -> String {
        match self {
            MotorState::Ready { version, .. } | MotorState::Moving { version, .. } => {
                version.clone()
            }
            _ => String::new(),
        }
    }

    /// One line for the panel.
    pub fn describe(&self) -> String {
        match self {
            MotorState::Disconnected => "未连接 not connected".into(),
            MotorState::Connecting { port } => format!("connecting to {port}…"),
            MotorState::Ready { port, version } => format!("ready on {port} (grbl {version})"),
            MotorState::Moving { what, .. } => format!("{what}…"),
            MotorState::Stopped { why } => why.clone(),
        }
    }
}

#[derive(Default)]
pub struct MotorDesk {
    /// The driver while connected (a `Mutex` only to make the desk shareable between systems:
    /// one system uses it at a time).
    rig: Option<Mutex<Rig>>,
    pub state: MotorState,
    /// The table's angle from the controller's last status report (degrees).
    pub angle: Option<f64>,
}

impl MotorDesk {
    pub fn connected(&self) -> bool {
        self.rig.is_some()
    }

    /// Lets go of the port (the driver holds the motor as it stops).
    pub fn disconnect(&mut self) {
        self.rig = None;
        if !matches!(self.state, MotorState::Stopped { .. }) {
            self.state = MotorState::Disconnected;
        }
    }

    pub fn apply(&mut self, action: &MotorAction) {
        let port = self.state.port();
        let (command, what) = match action {
            MotorAction::Connect { port } => {
                self.rig = None;
                self.angle = None;
                match connect(port) {
                    Ok(rig) => {
                        self.rig = Some(Mutex::new(rig));
                        self.state = MotorState::Connecting { port: port.clone() };
                    }
                    Err(why) => self.state = MotorState::Stopped { why },
                }
                return;
            }
            MotorAction::Disconnect => {
                self.disconnect();
                return;
            }
            MotorAction::Home => (RigCommand::Home, "homing".to_string()),
            MotorAction::Turn { degrees, speed } => (
                RigCommand::Turn {
                    degrees: *degrees,
                    speed: speed.clamp(1.0, 36_000.0),
                },
                format!("turning by {degrees:.1}°"),
            ),
            MotorAction::Stop => (RigCommand::Stop, String::new()),
        };
        let Some(rig) = self.rig.as_ref() else {
            self.state = MotorState::Stopped {
                why: "The turntable is not connected; choose its port and connect first.".into(),
            };
            return;
        };
        let sent = rig
            .lock()
            .is_ok_and(|r| r.commands.try_send(command.clone()).is_ok());
        match sent {
            true if command == RigCommand::Stop => {}
            true => {
                let version = self.state.version();
                self.state = MotorState::Moving {
                    port,
                    version,
                    what,
                }
            }
            false => {
                self.rig = None;
                self.state = MotorState::Stopped {
                    why: "The turntable's driver is gone; connect it again.".into(),
                };
            }
        }
    }

    /// Takes in what the driver has said since the last frame.
    pub fn follow(&mut self) {
        let Some(rig) = self.rig.as_ref() else {
            return;
        };
        let events: Vec<RigEvent> = match rig.lock() {
            Ok(r) => r.events.try_iter().collect(),
            Err(_) => Vec::new(),
        };
        let port = self.state.port();
        for e in events {
            match e {
                RigEvent::Connected { version } => {
                    self.state = MotorState::Ready {
                        port: port.clone(),
                        version,
                    };
                }
                RigEvent::Angle(a) => self.angle = Some(a),
                RigEvent::Done(_) => {
                    if let MotorState::Moving { version, .. } = &self.state {
                        self.state = MotorState::Ready {
                            port: port.clone(),
                            version: version.clone(),
                        };
                    }
                }
                RigEvent::Fault(f) => self.state = MotorState::Stopped { why: f.advice() },
                RigEvent::Halted { last_angle } => {
                    self.angle = last_angle.or(self.angle);
                    self.state = MotorState::Ready {
                        port: port.clone(),
                        version: self.state.version(),
                    };
                }
                RigEvent::Stopped { last_angle } => {
                    self.angle = last_angle.or(self.angle);
                    if !matches!(self.state, MotorState::Stopped { .. }) {
                        self.state = MotorState::Stopped {
                            why: match last_angle {
                                Some(a) => {
                                    format!("Disconnected at {a:.1}°; connect again to go on.")
                                }
                                None => "Disconnected; connect again to go on.".into(),
                            },
                        };
                    }
                    self.rig = None;
                    return;
                }
            }
        }
    }
}

#[cfg(feature = "rig")]
fn connect(port: &str) -> Result<Rig, String> {
    crate::scan::turntable::connect(port)
}

#[cfg(not(feature = "rig"))]
fn connect(port: &str) -> Result<Rig, String> {
    Err(format!(
        "this build of the museum cannot drive a turntable (on {port}); build it with the rig feature"
    ))
}

/// The motor's events, every frame.
pub(super) fn follow_motor(mut desk: ResMut<super::ScannerDesk>) {
    if desk.motor.connected() {
        desk.motor.follow();
    }
}
