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

use crate::hall::{Block, gallery_blocks, wall_blocks};
pub use crate::hall::{HALL_RADIUS, column_centres};

fn srgb([r, g, b]: [f32; 3]) -> Color {
    Color::srgb(r, g, b)
}

fn spawn_hall(
    mut commands: Commands,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    spawn_floor(&mut commands, &mut meshes, &mut materials);
    spawn_building(&mut commands, &mut meshes, &mut materials);
    spawn_lights(&mut commands);
}

/// The stone floor and the darker paved ring of the courtyard.
fn spawn_floor(
    commands: &mut Commands,
    meshes: &mut Assets<Mesh>,
    materials: &mut Assets<StandardMaterial>,
) {
    let floor = materials.add(StandardMaterial {
        base_color: srgb(crate::hall::FLOOR_SRGB),
        perceptual_roughness: 0.9,
        ..default()
    });
    commands.spawn((
        Name::new("floor"),
        Mesh3d(meshes.add(Circle::new(crate::hall::FLOOR_RADIUS))),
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
        Mesh3d(meshes.add(Annulus::new(
            crate::hall::COURTYARD_INNER,
            crate::hall::COURTYARD_OUTER,
        ))),
        MeshMaterial3d(ring),
        Transform::from_xyz(0.0, crate::hall::COURTYARD_LIFT, 0.0)
            .with_rotation(Quat::from_rotation_x(-std::f32::consts::FRAC_PI_2)),
    ));
}

/// The rammed-earth ring wall, the timber gallery's beams and its red columns.
fn spawn_building(
    commands: &mut Commands,
    meshes: &mut Assets<Mesh>,
    materials: &mut Assets<StandardMaterial>,
) {
    let earth = materials.add(StandardMaterial {
        base_color: srgb(crate::hall::EARTH_SRGB),
        perceptual_roughness: 1.0,
        ..default()
    });
    // One mesh per size of block, shared by the blocks of that size.
    let mut shapes: Vec<(Vec3, Handle<Mesh>)> = Vec::new();
    let mut spawn_block =
        |commands: &mut Commands, b: Block, material: &Handle<StandardMaterial>| {
            let mesh = match shapes.iter().find(|s| s.0 == b.size) {
                Some(s) => s.1.clone(),
                None => {
                    let h = meshes.add(Cuboid::from_size(b.size));
                    shapes.push((b.size, h.clone()));
                    h
                }
            };
            commands.spawn((
                Mesh3d(mesh),
                MeshMaterial3d(material.clone()),
                Transform::from_translation(b.centre).with_rotation(Quat::from_rotation_y(b.yaw)),
            ));
        };
    for b in wall_blocks() {
        spawn_block(commands, b, &earth);
    }
    // The timber gallery: a ring of beams on red columns.
    let timber = materials.add(StandardMaterial {
        base_color: srgb(crate::hall::TIMBER_SRGB),
        perceptual_roughness: 0.55,
        ..default()
    });
    for b in gallery_blocks() {
        spawn_block(commands, b, &timber);
    }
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
}

/// Sunlight through the open courtyard, and a warm lamp over the centre (each plinth's lamp
/// comes with its exhibit).
fn spawn_lights(commands: &mut Commands) {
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
