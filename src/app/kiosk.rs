//! The public display: the guided tour (G, or by itself after a minute without a visitor in
//! kiosk mode), which flies to every exhibit in turn and shows its text; the visitor state reset
//! when the tour starts on its own (booths cleared, the curator's desk locked again); and the
//! curator's desk behind the PIN whose hash `hakka-museum kiosk-pin` wrote.

use super::MuseumOptions;
use super::camera::{CameraMode, orbit_exhibit};
use super::exhibits::Exhibit;
pub use super::shared::{CuratorLock, ResetVisitors};
use bevy::input::mouse::AccumulatedMouseMotion;
use bevy::prelude::*;

pub(super) fn plugin(app: &mut App) {
    app.init_resource::<Attendance>()
        .init_resource::<CuratorLock>()
        .add_message::<ResetVisitors>()
        .add_systems(
            Update,
            (watch_visitors, attract, run_tour)
                .chain()
                .in_set(super::MuseumSystems::Input),
        );
}

/// Seconds each exhibit is shown on the tour.
pub const TOUR_STEP_S: f64 = 12.0;
/// Seconds without a visitor before a kiosk plays the tour by itself.
pub const IDLE_S: f64 = 60.0;

/// When a visitor last did anything, and the tour if it is playing.
#[derive(Resource, Debug)]
pub struct Attendance {
    pub last_input: f64,
    pub idle_after: f64,
    pub tour: Option<Tour>,
}

impl Default for Attendance {
    fn default() -> Self {
        Attendance {
            last_input: 0.0,
            idle_after: IDLE_S,
            tour: None,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tour {
    /// The exhibit shown now (its slot), and since when.
    pub at: usize,
    pub since: f64,
    /// Started by the kiosk's idle timer (it stops at the next touch and starts again later).
    pub attract: bool,
}

fn watch_visitors(
    time: Res<Time<Real>>,
    keys: Option<Res<ButtonInput<KeyCode>>>,
    buttons: Option<Res<ButtonInput<MouseButton>>>,
    motion: Option<Res<AccumulatedMouseMotion>>,
    mut attendance: ResMut<Attendance>,
    mut mode: ResMut<CameraMode>,
) {
    let now = time.elapsed_secs_f64();
    let toggled = keys.as_ref().is_some_and(|k| k.just_pressed(KeyCode::KeyG));
    let touched = keys
        .as_ref()
        .is_some_and(|k| k.get_just_pressed().len() > 0)
        || buttons
            .as_ref()
            .is_some_and(|b| b.get_just_pressed().len() > 0)
        || motion
            .as_ref()
            .is_some_and(|m| m.delta.length_squared() > 0.0);
    if touched {
        attendance.last_input = now;
    }
    if toggled {
        attendance.tour = match attendance.tour {
            Some(_) => {
                *mode = CameraMode::default();
                None
            }
            None => Some(Tour {
                at: usize::MAX,
                since: f64::MIN,
                attract: false,
            }),
        };
    } else if touched && attendance.tour.is_some_and(|t| t.attract) {
        // A visitor: the attract loop gives way.
        attendance.tour = None;
        *mode = CameraMode::default();
    }
}

fn attract(
    time: Res<Time<Real>>,
    options: Res<MuseumOptions>,
    mut attendance: ResMut<Attendance>,
    mut lock: ResMut<CuratorLock>,
    mut reset: MessageWriter<ResetVisitors>,
) {
    if options.kiosk.is_none() || attendance.tour.is_some() {
        return;
    }
    let now = time.elapsed_secs_f64();
    if now - attendance.last_input > attendance.idle_after {
        attendance.tour = Some(Tour {
            at: usize::MAX,
            since: f64::MIN,
            attract: true,
        });
        lock.unlocked = false;
        reset.write(ResetVisitors);
    }
}

fn run_tour(
    time: Res<Time<Real>>,
    mut attendance: ResMut<Attendance>,
    mut mode: ResMut<CameraMode>,
    exhibits: Query<(Entity, &Transform, &Exhibit)>,
) {
    let now = time.elapsed_secs_f64();
    let Some(tour) = attendance.tour.as_mut() else {
        return;
    };
    if now - tour.since < TOUR_STEP_S {
        return;
    }
    let mut ring: Vec<(Entity, &Transform, &Exhibit)> = exhibits.iter().collect();
    if ring.is_empty() {
        return;
    }
    ring.sort_by_key(|e| e.2.slot);
    let next = if tour.at == usize::MAX {
        0
    } else {
        (tour.at + 1) % ring.len()
    };
    let (e, t, _) = ring[next];
    orbit_exhibit(&mut mode, e, t.rotation.to_euler(EulerRot::YXZ).0);
    tour.at = next;
    tour.since = now;
}
