//! The try-on booths at the hall's centre: a visitor picks an avatar (a size from ANSUR II, or
//! their own height, chest, waist and hip: MakeHuman's body morphed to it by its macro and
//! measure targets, `body::morph`) and a cardigan of the collection, and watches it
//! dressed: the avatar appears, the cardigan moves onto its shoulders, the seams close, the
//! cloth comes clear of the skin and hangs under its own weight (`fit::drape`), then the fit
//! verdict and the gap map (tight red to loose blue). The work is `fit::try_on::TryOn`, stepped a unit at a time on its own thread
//! (`job::Background`), so the hall never waits for it; each booth entity carries the stage it
//! has reached as a component (`Analysed → Sized → Positioned → Sewn → Recovered → Dressed →
//! Draped`; `Sized` is `SizeChecked` in code, the word being Rust's own). Posed, the cloth
//! skinned with the avatar is cleared of the skin and then let hang on the posed body for
//! `POSE_DRAPE_SECONDS`, off the frame, the booth showing it move.
//! Several booths work at once, each with its own visitor.

mod panel;

use super::MuseumOptions;
use super::convert::to_bevy_mesh;
use crate::body::pose::{Blend, Pose, PoseName};
use crate::collection::builtin::MANNEQUIN_RGBA;
use crate::fit::drape::DrapeReport;
use crate::fit::redress::{Dressed as DressedGarment, RedressParams, STAGES_DOING, STAGES_DONE};
use crate::fit::try_on::{AvatarSpec, DRAPING, Posable, RIGGING, TriedOn, TryOn, TryOnError};
use crate::geom::TriMesh;
use crate::job::{Background, Notice, Progress};
use bevy::prelude::*;

mod dressing;
mod posing;
use dressing::*;
use posing::*;
pub use posing::{POSE_DRAPE_SECONDS, POSE_SECONDS, Posing};

pub(super) fn plugin(app: &mut App) {
    app.add_message::<TryOnRequest>()
        .init_resource::<PipelineFrameTime>()
        .add_systems(First, reset_pipeline_time)
        .add_systems(Startup, (load_avatars, spawn_booths, start_demo).chain())
        .add_systems(
            Update,
            (
                clear_booths,
                start_dressing,
                follow_dressing,
                demo_pose,
                pose_avatars,
                turn_avatars,
            )
                .chain()
                .in_set(super::MuseumSystems::Move),
        );
}

/// The egui panel, for the windowed museum (headless tests drive booths by messages).
pub(super) fn panel_plugin(app: &mut App) {
    panel::plugin(app);
}

/// How many booths stand at the centre unless `MuseumOptions::booths` says otherwise.
pub const BOOTHS: usize = 2;

/// Time spent this frame in the try-on systems on the main thread (the dressing itself runs on
/// background threads): what a frame pays for the booths, measured by the systems themselves.
#[derive(Resource, Default, Debug, Clone, Copy)]
pub struct PipelineFrameTime(pub std::time::Duration);

fn reset_pipeline_time(mut t: ResMut<PipelineFrameTime>) {
    t.0 = std::time::Duration::ZERO;
}

/// Adds the time from its making to its drop to the frame's pipeline time.
struct Spent<'a>(std::time::Instant, &'a mut std::time::Duration);

impl Drop for Spent<'_> {
    fn drop(&mut self) {
        *self.1 += self.0.elapsed();
    }
}

/// The booth platform's height (m).
const PLATFORM: f32 = 0.12;

/// A booth: its number, what its visitor chose, and the turn they gave the avatar.
#[derive(Component, Debug, Clone)]
pub struct Booth {
    pub index: usize,
    pub avatar: AvatarSpec,
    pub garment: Option<String>,
    /// Turn of the avatar about its axis (radians), from the panel.
    pub turn: f32,
    pub gap_map: bool,
    /// The pose the visitor chose for the dressed avatar (one of `body::pose::POSES`).
    pub pose: PoseName,
}

/// A visitor asks booth `booth` to dress `garment` (an exhibit id) on `avatar`.
#[derive(Message, Debug, Clone)]
pub struct TryOnRequest {
    pub booth: usize,
    pub avatar: AvatarSpec,
    pub garment: String,
}

/// What the booth shows while the job runs and after.
#[derive(Component, Default)]
pub struct BoothState {
    pub progress: Option<Progress>,
    pub result: Option<Result<DressedGarment, String>>,
    /// Stages reached so far, in order (the marker components, as names).
    pub stages: Vec<&'static str>,
    /// Whether the garment shows the gap map now.
    painted_gap_map: bool,
    /// Once dressed: the avatar and garment as they can be posed.
    pub posing: Option<Posing>,
    /// Once the cloth has settled: what the drape did, or why it could not be simulated (the
    /// geometric dressing is shown then).
    pub drape: Option<Result<DrapeReport, String>>,
}

/// The stage markers of the redress, as components on the booth.
#[derive(Component)]
pub struct Analysed;
/// "Sized" in the design's words (the name is Rust's own).
#[derive(Component)]
pub struct SizeChecked;
#[derive(Component)]
pub struct Positioned;
#[derive(Component)]
pub struct Sewn;
#[derive(Component)]
pub struct Recovered;
#[derive(Component)]
pub struct Dressed;
/// The cloth has settled on the avatar under its own weight (`fit::drape`).
#[derive(Component)]
pub struct Draped;

/// The avatar and garment mesh entities under a booth.
#[derive(Component)]
pub struct AvatarMesh;
#[derive(Component)]
pub struct GarmentMesh {
    triangles: Vec<[u32; 3]>,
    /// The cloth's colour (linear RGBA), carried by the vertex colours over a white material,
    /// so the gap map can replace it vertex by vertex.
    cloth: [f32; 4],
}

/// The colour of a clearance (m) on the gap map (`fit::gap`'s bands).
pub fn gap_colour(gap: f32) -> [f32; 4] {
    crate::fit::gap::GAP_BANDS[crate::fit::gap::band_of(gap)].colour
}

/// MakeHuman's macro model the avatars are morphed from (CC0, in `assets/avatars/`), if present;
/// without it the parametric mannequin stands in.
#[derive(Resource, Default)]
pub struct AvatarModel(pub Option<std::sync::Arc<crate::body::morph::MacroModel>>);

fn load_avatars(mut commands: Commands, options: Res<MuseumOptions>) {
    use crate::body::morph::MacroModel;
    let dirs = [
        options.collection.parent().map(|p| p.join("avatars")),
        Some(std::path::PathBuf::from("assets/avatars")),
        Some(MacroModel::default_dir()),
    ];
    let mut why = None;
    let model = dirs
        .iter()
        .flatten()
        .filter(|d| d.join("hm08_base_body.obj").exists())
        .find_map(|d| match MacroModel::load(d) {
            Ok(m) => Some(std::sync::Arc::new(m)),
            Err(e) => {
                why = Some(e.to_string());
                None
            }
        });
    if model.is_none() {
        warn!(
            "{}; the booths use the mannequin",
            why.unwrap_or_else(|| "the MakeHuman avatars are missing from assets/avatars".into())
        );
    }
    commands.insert_resource(AvatarModel(model));
}

/// Whether the sight line from `eye` to `target` passes through a booth's occupant (the avatar
/// and its garment: a vertical cylinder of 0.45 m radius, 2.1 m tall, on each platform at
/// `booths`), so that what lies beyond (an exhibit's label) is hidden from the visitor.
pub fn booth_hides(eye: Vec3, target: Vec3, mut booths: impl Iterator<Item = Vec3>) -> bool {
    const RADIUS: f32 = 0.45;
    const TOP: f32 = 2.1;
    booths.any(|c| {
        // The segment in the ground plane against the circle, then the heights there.
        let (a, b) = (eye.xz() - c.xz(), target.xz() - c.xz());
        let d = b - a;
        let (qa, qb, qc) = (d.dot(d), 2.0 * a.dot(d), a.dot(a) - RADIUS * RADIUS);
        let disc = qb * qb - 4.0 * qa * qc;
        if qa < 1e-12 || disc < 0.0 {
            return false;
        }
        let sq = disc.sqrt();
        let (t0, t1) = ((-qb - sq) / (2.0 * qa), (-qb + sq) / (2.0 * qa));
        let (t0, t1) = (t0.max(0.0), t1.min(1.0));
        if t0 > t1 {
            return false;
        }
        // Within the cylinder's span of the segment, any height between floor and top.
        let (y0, y1) = (
            eye.y + (target.y - eye.y) * t0,
            eye.y + (target.y - eye.y) * t1,
        );
        y0.min(y1) <= TOP && y0.max(y1) >= 0.0
    })
}

/// Booth `i` of `n`'s place at the hall's centre (the hall's plan).
pub fn booth_transform(i: usize, n: usize) -> Transform {
    Transform::from_translation(crate::hall::booth_at(i, n))
}

fn spawn_booths(
    mut commands: Commands,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
    options: Res<MuseumOptions>,
) {
    let platform = meshes.add(Cylinder::new(0.6, PLATFORM));
    let wood = materials.add(StandardMaterial {
        base_color: Color::srgb(0.45, 0.18, 0.12),
        perceptual_roughness: 0.5,
        ..default()
    });
    for i in 0..options.booths {
        commands
            .spawn((
                Name::new(format!("try-on booth {}", i + 1)),
                Booth {
                    index: i,
                    avatar: AvatarSpec::of_size(crate::body::Sex::Female, crate::body::Size::M),
                    garment: None,
                    turn: 0.0,
                    gap_map: false,
                    pose: PoseName::APose,
                },
                BoothState::default(),
                booth_transform(i, options.booths),
                Visibility::default(),
            ))
            .with_child((
                Mesh3d(platform.clone()),
                MeshMaterial3d(wood.clone()),
                Transform::from_xyz(0.0, PLATFORM * 0.5, 0.0),
            ));
    }
}

/// With `MuseumOptions::start_try_on`, booth 1 dresses that exhibit on a size M avatar, gap map
/// on, and the visitor stands before it.
fn start_demo(
    options: Res<MuseumOptions>,
    mut requests: MessageWriter<TryOnRequest>,
    mut mode: Option<ResMut<super::camera::CameraMode>>,
    mut booths: Query<&mut Booth>,
) {
    let Some(id) = &options.start_try_on else {
        return;
    };
    requests.write(TryOnRequest {
        booth: 0,
        avatar: AvatarSpec::of_size(crate::body::Sex::Female, crate::body::Size::M),
        garment: id.clone(),
    });
    for mut b in &mut booths {
        b.gap_map = true;
    }
    if let Some(mode) = mode.as_mut() {
        let at = booth_transform(0, options.booths).translation;
        **mode = super::camera::CameraMode::Walk {
            position: at + Vec3::new(0.0, 1.25, 2.1),
            yaw: 0.0,
            pitch: -0.12,
        };
    }
}

/// With `MuseumOptions::start_pose`, booth 1's avatar takes that pose once it is dressed.
fn demo_pose(
    options: Res<MuseumOptions>,
    mut done: Local<bool>,
    mut booths: Query<(&mut Booth, &BoothState)>,
) {
    let Some(pose) = options.start_pose else {
        return;
    };
    if *done {
        return;
    }
    for (mut b, s) in &mut booths {
        if b.index == 0 && s.posing.is_some() {
            b.pose = pose;
            *done = true;
        }
    }
}

/// When the visitors have gone (the kiosk's attract loop), every booth is emptied.
fn clear_booths(
    mut commands: Commands,
    mut reset: MessageReader<super::kiosk::ResetVisitors>,
    mut booths: Query<(Entity, &mut BoothState, Option<&Children>)>,
    shown: Query<(), Or<(With<AvatarMesh>, With<GarmentMesh>)>>,
    mut spent: ResMut<PipelineFrameTime>,
) {
    let _spent = Spent(std::time::Instant::now(), &mut spent.0);
    if reset.read().count() == 0 {
        return;
    }
    for (e, mut state, children) in &mut booths {
        empty_booth(&mut commands, e, &mut state, children, &shown);
    }
}

/// A booth as no visitor has used it: its avatar and garment gone, its job dropped (which
/// stops it), its stages and result cleared.
fn empty_booth(
    commands: &mut Commands,
    e: Entity,
    state: &mut BoothState,
    children: Option<&Children>,
    shown: &Query<(), Or<(With<AvatarMesh>, With<GarmentMesh>)>>,
) {
    for c in children.into_iter().flatten() {
        if shown.contains(*c) {
            commands.entity(*c).despawn();
        }
    }
    commands.entity(e).remove::<(
        Dressing,
        Analysed,
        SizeChecked,
        Positioned,
        Sewn,
        Recovered,
        Dressed,
        Draped,
    )>();
    *state = BoothState::default();
}

/// Puts the garment's positions into its mesh, coloured by the gap map when the dressing is
/// done and the visitor asked for it, else in the cloth's colour.
fn show_garment(
    positions: &[Vec3],
    gap: Option<&[f32]>,
    gap_map: bool,
    handle: &Mesh3d,
    g: &GarmentMesh,
    meshes: &mut Assets<Mesh>,
) {
    let normals = crate::geom::mesh::vertex_normals(positions, &g.triangles);
    if let Some(mut mesh) = meshes.get_mut(&handle.0) {
        super::convert::set_positions(&mut mesh, positions, &normals);
    }
    paint_garment(gap, gap_map, positions.len(), handle, g, meshes);
}

/// The garment's vertex colours: the gap map's bands, or the cloth's colour.
fn paint_garment(
    gap: Option<&[f32]>,
    gap_map: bool,
    vertices: usize,
    handle: &Mesh3d,
    g: &GarmentMesh,
    meshes: &mut Assets<Mesh>,
) {
    let colours: Vec<[f32; 4]> = match (gap, gap_map) {
        (Some(gap), true) => gap.iter().map(|&d| gap_colour(d)).collect(),
        _ => vec![g.cloth; vertices],
    };
    if let Some(mut mesh) = meshes.get_mut(&handle.0) {
        super::convert::set_colours(&mut mesh, colours);
    }
}

/// The panel's turn and gap-map switch, applied.
fn turn_avatars(
    mut booths: Query<(Entity, &Booth, &mut BoothState, &mut Transform), Changed<Booth>>,
    garments: Query<(&ChildOf, &Mesh3d, &GarmentMesh)>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut spent: ResMut<PipelineFrameTime>,
) {
    let _spent = Spent(std::time::Instant::now(), &mut spent.0);
    for (e, b, mut state, mut t) in &mut booths {
        t.rotation = Quat::from_rotation_y(b.turn);
        // Turning leaves the colours be; only the switch repaints.
        if state.painted_gap_map == b.gap_map {
            continue;
        }
        if let (Some(Ok(d)), Some((_, h, g))) =
            (&state.result, garments.iter().find(|g| g.0.parent() == e))
        {
            // Posed and hung: the pose's gaps; else the dressing's.
            let posed = state.posing.as_ref().and_then(|p| p.posed_gap.as_deref());
            let gap = posed.unwrap_or(&d.gap);
            paint_garment(Some(gap), b.gap_map, gap.len(), h, g, &mut meshes);
            state.painted_gap_map = b.gap_map;
        }
    }
}
