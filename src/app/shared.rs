//! What the desks share: the camera's mode (the kiosk's tour and the booths move it), the
//! curator's lock (the kiosk closes it, the desks read it), and the messages one desk sends
//! another (the scanner hands a scan to the curator, the kiosk clears the booths, the curator
//! tells the hall its collection changed). One place, so no desk imports another.

use super::MuseumOptions;
use bevy::prelude::*;
use std::path::PathBuf;

/// Eye height of a walking visitor (m).
pub const EYE_HEIGHT: f32 = 1.6;

/// Where the visitor's camera is: walking the hall, or orbiting an exhibit (and where to walk
/// back to).
#[derive(Resource, Debug, Clone, PartialEq)]
pub enum CameraMode {
    Walk {
        position: Vec3,
        yaw: f32,
        pitch: f32,
    },
    Orbit {
        exhibit: Entity,
        yaw: f32,
        pitch: f32,
        distance: f32,
        back_to: Box<CameraMode>,
    },
}

impl Default for CameraMode {
    fn default() -> Self {
        // In the courtyard, looking across at the exhibits that face it.
        CameraMode::Walk {
            position: Vec3::new(0.0, EYE_HEIGHT + 0.4, 5.0),
            yaw: 0.0,
            pitch: -0.13,
        }
    }
}

/// The visitors have gone: booths are cleared and the desk locked.
#[derive(Message, Debug, Clone, Copy)]
pub struct ResetVisitors;

/// Whether the curator's desk may be shown (always, outside kiosk mode).
#[derive(Resource, Debug, Default)]
pub struct CuratorLock {
    pub unlocked: bool,
}

impl CuratorLock {
    pub fn open(&self, options: &MuseumOptions) -> bool {
        options.kiosk.is_none() || self.unlocked
    }
}

/// The collection on disk has changed (the curator's desk published, hid or removed an
/// exhibit): the hall is filled again from it.
#[derive(Message, Debug, Clone, Copy)]
pub struct CollectionChanged;

/// What a curator asks of the desk.
#[derive(Message, Debug, Clone)]
pub enum CuratorAction {
    /// Read a file and examine it (validation, decomposition, measurements).
    Read(PathBuf),
    /// Make a garment from two photos of it laid flat (`garment::photo`), the garment's length
    /// given (m), and examine it as a file read.
    FromPhotos {
        front: PathBuf,
        back: PathBuf,
        length: f32,
    },
    /// Publish the file read last under this record.
    Publish(Box<crate::collection::Exhibit>),
    /// Hide an exhibit from the hall, or show it again.
    SetHidden {
        id: String,
        hidden: bool,
    },
    Remove {
        id: String,
    },
    /// Put back what the last remove or hide took away.
    Undo,
}
