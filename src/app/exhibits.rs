//! Loading the collection into the world: one `Exhibit` entity per readable exhibit, each with
//! its mannequin and cardigan meshes as children; unreadable ones listed in `SkippedExhibits`.

use super::MuseumOptions;
use super::convert::to_bevy_mesh;
use crate::collection::builtin::MANNEQUIN_RGBA;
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

/// The collection on disk has changed (the curator's desk published, hid or removed an
/// exhibit): the hall is filled again from it.
#[derive(Message, Debug, Clone, Copy)]
pub struct CollectionChanged;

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

/// An exhibit GLB's cardigan: every face group but the mannequin's (all of it if it has no groups).
pub fn without_mannequin(mesh: &TriMesh) -> TriMesh {
    let faces: Vec<u32> = mesh
        .groups
        .iter()
        .filter(|g| !matches!(g.name.as_str(), "body" | "mannequin"))
        .flat_map(|g| g.faces.iter().copied())
        .collect();
    if faces.is_empty() {
        mesh.clone()
    } else {
        mesh.submesh(&faces)
    }
}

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

/// The colour of an exhibit's cloth (linear RGBA): its style's, else its file's, else Hakka
/// blue.
pub fn cloth_rgba(manifest: &Manifest) -> [f32; 4] {
    match (manifest.style, manifest.colour) {
        (Some(s), _) => s.colour.rgba(),
        (None, Some(c)) => c,
        (None, None) => [0.035, 0.085, 0.24, 1.0],
    }
}

/// Exhibits that could not be shown, with the reason in words.
#[derive(Resource, Default, Debug)]
pub struct SkippedExhibits(pub Vec<(String, String)>);

/// Plinth height (m).
pub const PLINTH_HEIGHT: f32 = 0.35;
/// Radius of the ring of plinths (m).
pub const EXHIBIT_RING: f32 = 6.0;

/// Where exhibit `slot` of `count` stands, facing the hall's centre.
pub fn exhibit_transform(slot: usize, count: usize) -> Transform {
    let a = std::f32::consts::TAU * slot as f32 / count.max(1) as f32;
    let pos = Vec3::new(EXHIBIT_RING * a.sin(), 0.0, EXHIBIT_RING * a.cos());
    // The body faces +Z; turn it to face the centre.
    Transform::from_translation(pos).with_rotation(Quat::from_rotation_y(a + std::f32::consts::PI))
}

fn linear(c: [f32; 4]) -> Color {
    Color::linear_rgba(c[0], c[1], c[2], c[3])
}

/// Splits an exhibit GLB into (mannequin, cloth, trim) meshes by face group.
fn split_exhibit(mesh: &TriMesh, manifest: &Manifest) -> Vec<(TriMesh, Color)> {
    let style = manifest.style;
    let cloth = cloth_rgba(manifest);
    let trim = style.map_or(cloth, |s| {
        if s.edging {
            s.colour.edging_rgba()
        } else {
            cloth
        }
    });
    let mut classes: [(Vec<u32>, [f32; 4]); 3] = [
        (Vec::new(), MANNEQUIN_RGBA),
        (Vec::new(), cloth),
        (Vec::new(), trim),
    ];
    for g in &mesh.groups {
        let class = match g.name.as_str() {
            "body" | "mannequin" => 0,
            "collar" | "buttons" => 2,
            _ => 1,
        };
        classes[class].0.extend_from_slice(&g.faces);
    }
    classes
        .into_iter()
        .filter(|(f, _)| !f.is_empty())
        .map(|(f, c)| (mesh.submesh(&f), linear(c)))
        .collect()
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
    let plinth = meshes.add(Cylinder::new(0.55, PLINTH_HEIGHT));
    let plinth_mat = materials.add(StandardMaterial {
        base_color: Color::srgb(0.36, 0.2, 0.13),
        perceptual_roughness: 0.6,
        ..default()
    });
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
        let height = mesh.bounding_box().max.y;
        let parts = split_exhibit(&mesh, &ex.exhibit);
        let garment = without_mannequin(&mesh);
        commands
            .spawn((
                Name::new(ex.exhibit.id.clone()),
                Exhibit {
                    manifest: ex.exhibit.clone(),
                    slot,
                    height: height + PLINTH_HEIGHT,
                },
                ExhibitGarment(garment),
                exhibit_transform(slot, shown.len()),
                Visibility::default(),
            ))
            .with_children(|c| {
                c.spawn((
                    Mesh3d(plinth.clone()),
                    MeshMaterial3d(plinth_mat.clone()),
                    Transform::from_xyz(0.0, PLINTH_HEIGHT * 0.5, 0.0),
                ));
                for (part, colour) in parts {
                    let mat = materials.add(StandardMaterial {
                        base_color: colour,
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
        slot += 1;
    }
    info!("{} exhibits in the hall, {} skipped", slot, skipped.0.len());
}
