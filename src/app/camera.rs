//! The visitor's camera: walk (WASD or arrows, hold the right mouse button to look), click an
//! exhibit (or Tab) to fly to it and orbit (drag to turn, wheel to zoom), Escape to walk again.

use super::MuseumSystems;
use super::exhibits::{Exhibit, PLINTH_HEIGHT};
use super::hall::{HALL_RADIUS, column_centres};
pub use super::shared::{CameraMode, EYE_HEIGHT};
use crate::hall::{PLINTH_CLEARANCE, WALL_CLEARANCE};
use bevy::input::mouse::{AccumulatedMouseMotion, AccumulatedMouseScroll};
use bevy::prelude::*;
use bevy::window::PrimaryWindow;

pub(super) fn plugin(app: &mut App) {
    app.init_resource::<CameraMode>()
        .add_systems(Startup, spawn_camera)
        .add_systems(PostStartup, start_at_exhibit)
        .add_systems(
            Update,
            (pick_exhibit, keyboard_modes).in_set(MuseumSystems::Input),
        )
        .add_systems(Update, (walk, orbit).in_set(MuseumSystems::Move));
}

/// Walking speed (m/s); Shift doubles it.
const WALK_SPEED: f32 = 2.2;
/// Radians of turn per pixel of mouse motion.
const LOOK_SENSITIVITY: f32 = 0.004;

#[derive(Component)]
pub struct VisitorCamera;

fn spawn_camera(mut commands: Commands) {
    commands.spawn((
        Name::new("visitor camera"),
        Camera3d::default(),
        Projection::Perspective(PerspectiveProjection {
            fov: 60f32.to_radians(),
            ..default()
        }),
        VisitorCamera,
        Transform::from_xyz(0.0, EYE_HEIGHT, 5.0),
    ));
}

/// With `MuseumOptions::start_exhibit`, begin orbiting that exhibit.
fn start_at_exhibit(
    options: Res<super::MuseumOptions>,
    mut mode: ResMut<CameraMode>,
    exhibits: Query<(Entity, &Transform, &Exhibit)>,
) {
    let Some(id) = &options.start_exhibit else {
        return;
    };
    match exhibits.iter().find(|(_, _, ex)| &ex.manifest.id == id) {
        Some((e, t, _)) => orbit_exhibit(&mut mode, e, t.rotation.to_euler(EulerRot::YXZ).0),
        None => warn!("no exhibit '{id}' in the collection; starting in the hall"),
    }
}

fn look_rotation(yaw: f32, pitch: f32) -> Quat {
    Quat::from_euler(EulerRot::YXZ, yaw, pitch, 0.0)
}

fn walk(
    mut mode: ResMut<CameraMode>,
    keys: Res<ButtonInput<KeyCode>>,
    buttons: Res<ButtonInput<MouseButton>>,
    motion: Res<AccumulatedMouseMotion>,
    time: Res<Time>,
    exhibits: Query<&GlobalTransform, With<Exhibit>>,
    options: Res<super::MuseumOptions>,
    mut camera: Single<&mut Transform, With<VisitorCamera>>,
) {
    let CameraMode::Walk {
        position,
        yaw,
        pitch,
    } = mode.as_mut()
    else {
        return;
    };
    if buttons.pressed(MouseButton::Right) {
        *yaw -= motion.delta.x * LOOK_SENSITIVITY;
        *pitch = (*pitch - motion.delta.y * LOOK_SENSITIVITY).clamp(-1.3, 1.3);
    }
    let forward = Quat::from_rotation_y(*yaw) * Vec3::NEG_Z;
    let right = Quat::from_rotation_y(*yaw) * Vec3::X;
    let mut step = Vec3::ZERO;
    for (k, alt, d) in [
        (KeyCode::KeyW, KeyCode::ArrowUp, forward),
        (KeyCode::KeyS, KeyCode::ArrowDown, -forward),
        (KeyCode::KeyD, KeyCode::ArrowRight, right),
        (KeyCode::KeyA, KeyCode::ArrowLeft, -right),
    ] {
        if keys.pressed(k) || keys.pressed(alt) {
            step += d;
        }
    }
    let speed = if keys.pressed(KeyCode::ShiftLeft) {
        WALK_SPEED * 2.0
    } else {
        WALK_SPEED
    };
    let mut next = *position + step.normalize_or_zero() * speed * time.delta_secs();
    // No walking through the wall or into a plinth.
    let flat = Vec2::new(next.x, next.z);
    if flat.length() > HALL_RADIUS - WALL_CLEARANCE {
        let f = flat.normalize() * (HALL_RADIUS - WALL_CLEARANCE);
        next.x = f.x;
        next.z = f.y;
    }
    let obstacles = exhibits
        .iter()
        .map(|t| {
            (
                Vec2::new(t.translation().x, t.translation().z),
                PLINTH_CLEARANCE,
            )
        })
        .chain(column_centres().map(|c| (c, crate::hall::COLUMN_CLEARANCE)))
        // The booths' platforms and the scanner's turntable.
        .chain((0..options.booths).map(|i| {
            let t = crate::hall::booth_at(i, options.booths);
            (Vec2::new(t.x, t.z), crate::hall::BOOTH_CLEARANCE)
        }))
        .chain(std::iter::once((
            Vec2::new(crate::hall::TURNTABLE_AT.x, crate::hall::TURNTABLE_AT.z),
            crate::hall::TURNTABLE_CLEARANCE,
        )));
    for (c, clearance) in obstacles {
        let d = Vec2::new(next.x, next.z) - c;
        if d.length() < clearance {
            let p = c + d.normalize_or(Vec2::X) * clearance;
            next.x = p.x;
            next.z = p.y;
        }
    }
    *position = next;
    camera.translation = *position;
    camera.rotation = look_rotation(*yaw, *pitch);
}

fn orbit(
    mut mode: ResMut<CameraMode>,
    buttons: Res<ButtonInput<MouseButton>>,
    motion: Res<AccumulatedMouseMotion>,
    scroll: Res<AccumulatedMouseScroll>,
    time: Res<Time>,
    exhibits: Query<(&GlobalTransform, &Exhibit)>,
    mut camera: Single<&mut Transform, With<VisitorCamera>>,
) {
    let CameraMode::Orbit {
        exhibit,
        yaw,
        pitch,
        distance,
        ..
    } = mode.as_mut()
    else {
        return;
    };
    let Ok((t, ex)) = exhibits.get(*exhibit) else {
        *mode = CameraMode::default();
        return;
    };
    if buttons.pressed(MouseButton::Left) || buttons.pressed(MouseButton::Right) {
        *yaw -= motion.delta.x * LOOK_SENSITIVITY;
        *pitch = (*pitch - motion.delta.y * LOOK_SENSITIVITY).clamp(-0.6, 1.2);
    } else {
        // A slow turn, so the garment can be seen all round.
        *yaw += 0.15 * time.delta_secs();
    }
    *distance = (*distance * (1.0 - 0.1 * scroll.delta.y)).clamp(0.8, 6.0);
    let centre = t.translation() + Vec3::Y * (PLINTH_HEIGHT + 0.66 * (ex.height - PLINTH_HEIGHT));
    let offset =
        Quat::from_euler(EulerRot::YXZ, *yaw, -*pitch, 0.0) * Vec3::new(0.0, 0.0, *distance);
    camera.translation = centre + offset;
    camera.look_at(centre, Vec3::Y);
}

/// Flies to `exhibit`, remembering where the visitor was walking.
pub fn orbit_exhibit(mode: &mut CameraMode, exhibit: Entity, facing_yaw: f32) {
    let back_to = match &*mode {
        CameraMode::Orbit { back_to, .. } => back_to.clone(),
        walk => Box::new(walk.clone()),
    };
    *mode = CameraMode::Orbit {
        exhibit,
        yaw: facing_yaw,
        pitch: 0.12,
        distance: 2.0,
        back_to,
    };
}

fn pick_exhibit(
    mut mode: ResMut<CameraMode>,
    buttons: Res<ButtonInput<MouseButton>>,
    window: Single<&Window, With<PrimaryWindow>>,
    camera: Single<(&Camera, &GlobalTransform), With<VisitorCamera>>,
    exhibits: Query<(Entity, &GlobalTransform, &Exhibit)>,
    mut egui: bevy_egui::EguiContexts,
) {
    if !buttons.just_pressed(MouseButton::Left) || matches!(*mode, CameraMode::Orbit { .. }) {
        return;
    }
    if egui.ctx_mut().is_ok_and(|c| c.is_pointer_over_egui()) {
        return;
    }
    let Some(cursor) = window.cursor_position() else {
        return;
    };
    let (cam, cam_t) = *camera;
    let Ok(ray) = cam.viewport_to_world(cam_t, cursor) else {
        return;
    };
    // Each exhibit is a vertical cylinder of radius 0.6 m up to its height.
    let mut best: Option<(f32, Entity, f32)> = None;
    for (e, t, ex) in &exhibits {
        if let Some(d) =
            ray_hits_cylinder(ray.origin, *ray.direction, t.translation(), 0.6, ex.height)
            && best.is_none_or(|b| d < b.0)
        {
            best = Some((d, e, t.rotation().to_euler(EulerRot::YXZ).0));
        }
    }
    if let Some((_, e, yaw)) = best {
        orbit_exhibit(&mut mode, e, yaw);
    }
}

/// Distance along the ray to a vertical cylinder standing at `base`, if it is hit.
pub fn ray_hits_cylinder(
    origin: Vec3,
    dir: Vec3,
    base: Vec3,
    radius: f32,
    height: f32,
) -> Option<f32> {
    let o = Vec2::new(origin.x - base.x, origin.z - base.z);
    let d = Vec2::new(dir.x, dir.z);
    let a = d.length_squared();
    if a < 1e-12 {
        return None;
    }
    let b = o.dot(d);
    let c = o.length_squared() - radius * radius;
    let disc = b * b - a * c;
    if disc < 0.0 {
        return None;
    }
    let t = (-b - disc.sqrt()) / a;
    let t = if t < 0.0 { (-b + disc.sqrt()) / a } else { t };
    let y = origin.y + dir.y * t - base.y;
    (t >= 0.0 && (0.0..=height).contains(&y)).then_some(t)
}

fn keyboard_modes(
    mut mode: ResMut<CameraMode>,
    keys: Res<ButtonInput<KeyCode>>,
    exhibits: Query<(Entity, &GlobalTransform, &Exhibit)>,
) {
    if keys.just_pressed(KeyCode::Escape)
        && let CameraMode::Orbit { back_to, .. } = mode.as_ref()
    {
        let back = (**back_to).clone();
        *mode = back;
    }
    if keys.just_pressed(KeyCode::Tab) {
        let mut list: Vec<(usize, Entity, f32)> = exhibits
            .iter()
            .map(|(e, t, ex)| (ex.slot, e, t.rotation().to_euler(EulerRot::YXZ).0))
            .collect();
        list.sort_by_key(|x| x.0);
        if list.is_empty() {
            return;
        }
        let next = match mode.as_ref() {
            CameraMode::Orbit { exhibit, .. } => list
                .iter()
                .position(|x| x.1 == *exhibit)
                .map_or(0, |i| (i + 1) % list.len()),
            _ => 0,
        };
        orbit_exhibit(&mut mode, list[next].1, list[next].2);
    }
}
