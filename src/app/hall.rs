//! The hall (its plan is `crate::hall`'s): a round building recalling a Hakka tulou (土楼) — a
//! rammed-earth ring wall with a timber gallery on red columns, open to the sky — with a stone
//! floor and light.

use bevy::prelude::*;

pub(super) fn plugin(app: &mut App) {
    app.insert_resource(GlobalAmbientLight {
        color: Color::srgb(1.0, 0.95, 0.88),
        brightness: 350.0,
        ..default()
    })
    .add_systems(Startup, spawn_hall);
}

use crate::hall::{COLUMN_RING, COLUMNS, WALL_HEIGHT, WALL_SEGMENTS};
pub use crate::hall::{HALL_RADIUS, column_centres};

fn srgb([r, g, b]: [f32; 3]) -> Color {
    Color::srgb(r, g, b)
}

fn spawn_hall(
    mut commands: Commands,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    let floor = materials.add(StandardMaterial {
        base_color: srgb(crate::hall::FLOOR_SRGB),
        perceptual_roughness: 0.9,
        ..default()
    });
    commands.spawn((
        Name::new("floor"),
        Mesh3d(meshes.add(Circle::new(HALL_RADIUS + 1.0))),
        MeshMaterial3d(floor),
        Transform::from_rotation(Quat::from_rotation_x(-std::f32::consts::FRAC_PI_2)),
    ));
    // A paved inner courtyard ring in a darker stone.
    let ring = materials.add(StandardMaterial {
        base_color: srgb(crate::hall::COURTYARD_SRGB),
        perceptual_roughness: 0.95,
        ..default()
    });
    commands.spawn((
        Name::new("courtyard"),
        Mesh3d(meshes.add(Annulus::new(3.0, 3.4))),
        MeshMaterial3d(ring),
        Transform::from_xyz(0.0, 0.002, 0.0)
            .with_rotation(Quat::from_rotation_x(-std::f32::consts::FRAC_PI_2)),
    ));
    let earth = materials.add(StandardMaterial {
        base_color: srgb(crate::hall::EARTH_SRGB),
        perceptual_roughness: 1.0,
        ..default()
    });
    let seg_len = std::f32::consts::TAU * (HALL_RADIUS + 0.5) / WALL_SEGMENTS as f32 + 0.05;
    let wall = meshes.add(Cuboid::new(seg_len, WALL_HEIGHT, 1.0));
    for i in 0..WALL_SEGMENTS {
        let a = std::f32::consts::TAU * i as f32 / WALL_SEGMENTS as f32;
        let r = HALL_RADIUS + 0.5;
        commands.spawn((
            Mesh3d(wall.clone()),
            MeshMaterial3d(earth.clone()),
            Transform::from_xyz(r * a.sin(), WALL_HEIGHT * 0.5, r * a.cos())
                .with_rotation(Quat::from_rotation_y(a)),
        ));
    }
    // The timber gallery: a ring of beams on red columns.
    let timber = materials.add(StandardMaterial {
        base_color: srgb(crate::hall::TIMBER_SRGB),
        perceptual_roughness: 0.55,
        ..default()
    });
    let column = meshes.add(Cylinder::new(
        crate::hall::COLUMN_RADIUS,
        crate::hall::COLUMN_HEIGHT,
    ));
    for c in column_centres() {
        commands.spawn((
            Mesh3d(column.clone()),
            MeshMaterial3d(timber.clone()),
            Transform::from_xyz(c.x, 0.5 * crate::hall::COLUMN_HEIGHT, c.y),
        ));
    }
    let beam_len = std::f32::consts::TAU * COLUMN_RING / COLUMNS as f32 + 0.1;
    let beam = meshes.add(Cuboid::new(beam_len, 0.35, 0.4));
    let gallery = meshes.add(Cuboid::new(beam_len, 0.12, HALL_RADIUS - COLUMN_RING + 0.6));
    for i in 0..COLUMNS {
        let a = std::f32::consts::TAU * i as f32 / COLUMNS as f32;
        let rot = Quat::from_rotation_y(a);
        commands.spawn((
            Mesh3d(beam.clone()),
            MeshMaterial3d(timber.clone()),
            Transform::from_xyz(COLUMN_RING * a.sin(), 3.3, COLUMN_RING * a.cos())
                .with_rotation(rot),
        ));
        let mid = 0.5 * (COLUMN_RING + HALL_RADIUS);
        commands.spawn((
            Mesh3d(gallery.clone()),
            MeshMaterial3d(timber.clone()),
            Transform::from_xyz(mid * a.sin(), 3.45, mid * a.cos()).with_rotation(rot),
        ));
    }
    // Sunlight through the open courtyard, and a warm lamp over each plinth (added with exhibits).
    commands.spawn((
        DirectionalLight {
            illuminance: 9000.0,
            shadow_maps_enabled: true,
            ..default()
        },
        Transform::from_xyz(4.0, 12.0, 6.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    commands.spawn((
        PointLight {
            intensity: 2.0e6,
            range: 30.0,
            color: Color::srgb(1.0, 0.9, 0.75),
            ..default()
        },
        Transform::from_xyz(0.0, 5.5, 0.0),
    ));
}
