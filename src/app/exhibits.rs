//! Loading the collection into the world: one `Exhibit` entity per readable exhibit, each with
//! its mannequin and cardigan meshes as children; unreadable ones listed in `SkippedExhibits`.

use super::MuseumOptions;
use super::convert::to_bevy_mesh;
pub use super::shared::CollectionChanged;
use crate::collection::{Exhibit as Manifest, load_collection};
use crate::geom::TriMesh;
use crate::geom::io::{Format, ImportOptions, import};
use bevy::prelude::*;

pub(super) fn plugin(app: &mut App) {
    app.init_resource::<SkippedExhibits>()
        .add_message::<CollectionChanged>()
        .add_systems(Startup, spawn_exhibits)
        .add_systems(Update, reload_exhibits.in_set(super::MuseumSystems::Input));
}

fn reload_exhibits(
    mut changed: MessageReader<CollectionChanged>,
    mut commands: Commands,
    existing: Query<Entity, With<Exhibit>>,
    options: Res<MuseumOptions>,
    meshes: ResMut<Assets<Mesh>>,
    materials: ResMut<Assets<StandardMaterial>>,
    mut skipped: ResMut<SkippedExhibits>,
) {
    if changed.read().count() == 0 {
        return;
    }
    for e in &existing {
        commands.entity(e).despawn();
    }
    skipped.0.clear();
    spawn_exhibits(commands, options, meshes, materials, skipped);
}

/// An exhibit in the hall.
#[derive(Component, Debug, Clone)]
pub struct Exhibit {
    pub manifest: Manifest,
    /// Index in the hall's ring, 0-based.
    pub slot: usize,
    /// Height of the garment's top above the floor (m), for labels and the orbit camera.
    pub height: f32,
}

/// An exhibit's cardigan without its mannequin, in the exhibit's frame less the plinth (as the
/// file has it), for the measuring tools.
#[derive(Component, Debug, Clone)]
pub struct ExhibitGarment(pub TriMesh);

pub use crate::collection::display::{cloth_rgba, without_mannequin};

/// The exhibit `id` in the hall and its cardigan (as loaded with it, not read again).
pub fn find_cardigan<'a>(
    exhibits: &'a Query<(&Exhibit, &ExhibitGarment)>,
    id: &str,
) -> Result<(&'a Exhibit, &'a TriMesh), String> {
    exhibits
        .iter()
        .find(|(x, _)| x.manifest.id == id)
        .map(|(x, g)| (x, &g.0))
        .ok_or_else(|| format!("“{id}” is not an exhibit in the hall"))
}

/// Exhibits that could not be shown, with the reason in words.
#[derive(Resource, Default, Debug)]
pub struct SkippedExhibits(pub Vec<(String, String)>);

pub use crate::hall::{EXHIBIT_RING, PLINTH_HEIGHT};

/// Where exhibit `slot` of `count` stands, facing the hall's centre.
pub fn exhibit_transform(slot: usize, count: usize) -> Transform {
    let (at, yaw) = crate::hall::exhibit_place(slot, count);
    Transform::from_translation(at).with_rotation(Quat::from_rotation_y(yaw))
}

fn linear(c: [f32; 4]) -> Color {
    Color::linear_rgba(c[0], c[1], c[2], c[3])
}

fn spawn_exhibits(
    mut commands: Commands,
    options: Res<MuseumOptions>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
    mut skipped: ResMut<SkippedExhibits>,
) {
    let collection = match load_collection(&options.collection) {
        Ok(c) => c,
        Err(e) => {
            skipped
                .0
                .push((options.collection.display().to_string(), e.to_string()));
            return;
        }
    };
    for note in &collection.notes {
        warn!("{note}");
    }
    for s in &collection.skipped {
        warn!("skipped exhibit {}: {}", s.path.display(), s.reason);
        skipped
            .0
            .push((s.path.display().to_string(), s.reason.clone()));
    }
    let shown: Vec<_> = collection
        .exhibits
        .iter()
        .filter(|e| !e.exhibit.hidden)
        .collect();
    let plinth = meshes.add(Cylinder::new(crate::hall::PLINTH_RADIUS, PLINTH_HEIGHT));
    let [r, g, b] = crate::hall::PLINTH_SRGB;
    let plinth_mat = materials.add(StandardMaterial {
        base_color: Color::srgb(r, g, b),
        perceptual_roughness: 0.6,
        ..default()
    });
    let plinth = (plinth, plinth_mat);
    let mut slot = 0;
    for ex in &shown {
        let mesh = match import(
            &ex.garment_glb,
            Format::Glb,
            &ImportOptions::default(),
            &|_| None,
        ) {
            Ok((m, _)) => m,
            Err(e) => {
                warn!("skipped exhibit {}: {e}", ex.exhibit.id);
                skipped.0.push((
                    ex.exhibit.id.clone(),
                    format!("its garment could not be read: {e}"),
                ));
                continue;
            }
        };
        let at = exhibit_transform(slot, shown.len());
        spawn_exhibit(
            &mut commands,
            &ex.exhibit,
            &mesh,
            slot,
            at,
            &plinth,
            &mut meshes,
            &mut materials,
        );
        slot += 1;
    }
    info!("{} exhibits in the hall, {} skipped", slot, skipped.0.len());
}

/// One exhibit on its plinth at `at`: its garment in its parts' colours (the mannequin apart).
fn spawn_exhibit(
    commands: &mut Commands,
    exhibit: &crate::collection::Exhibit,
    mesh: &crate::geom::TriMesh,
    slot: usize,
    at: Transform,
    plinth: &(Handle<Mesh>, Handle<StandardMaterial>),
    meshes: &mut Assets<Mesh>,
    materials: &mut Assets<StandardMaterial>,
) {
    let height = mesh.bounding_box().max.y;
    let parts = crate::collection::display::exhibit_parts(mesh, exhibit);
    let garment = without_mannequin(mesh);
    commands
        .spawn((
            Name::new(exhibit.id.clone()),
            Exhibit {
                manifest: exhibit.clone(),
                slot,
                height: height + PLINTH_HEIGHT,
            },
            ExhibitGarment(garment),
            at,
            Visibility::default(),
        ))
        .with_children(|c| {
            c.spawn((
                Mesh3d(plinth.0.clone()),
                MeshMaterial3d(plinth.1.clone()),
                Transform::from_xyz(0.0, PLINTH_HEIGHT * 0.5, 0.0),
            ));
            for (_, part, colour) in parts {
                let mat = materials.add(StandardMaterial {
                    base_color: linear(colour),
                    perceptual_roughness: 0.85,
                    double_sided: true,
                    cull_mode: None,
                    ..default()
                });
                c.spawn((
                    Mesh3d(meshes.add(to_bevy_mesh(&part))),
                    MeshMaterial3d(mat),
                    Transform::from_xyz(0.0, PLINTH_HEIGHT, 0.0),
                ));
            }
        });
}
