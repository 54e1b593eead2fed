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

/// How long the avatar takes to move from one pose to the next (s).
pub const POSE_SECONDS: f32 = 0.9;

/// Simulated seconds the cloth hangs on the posed avatar once it is there.
pub const POSE_DRAPE_SECONDS: f32 = 1.0;

/// A dressed booth's avatar and garment, ready to pose: their rest shapes, the rig (or why there
/// is none), and the move under way: from `from` to the pose named `to`, `t` of the way (0–1,
/// eased).
pub struct Posing {
    avatar: TriMesh,
    garment: Vec<Vec3>,
    pub posable: Result<Posable, String>,
    from: Pose,
    to: Pose,
    /// The pose moved to (or reached).
    pub to_name: PoseName,
    /// How far the move has gone (1: there).
    pub t: f32,
    /// Once there: the cloth being brought clear of the skin and let hang off the frame (the
    /// pose it is for, and where its positions come, one set a frame of the drape; the sender
    /// gone: done), and whether it has been.
    clearing: Option<(PoseName, Background<Hung, Vec<Vec3>>)>,
    pub cleared: bool,
    /// Once the cloth has hung in the pose: each vertex's signed distance to the posed skin
    /// (the gap map of the pose; `None` at rest and while moving: the dressed one is shown).
    pub posed_gap: Option<Vec<f32>>,
}

/// What the posing thread ends with: the cloth's positions and their gaps to the posed skin (it
/// sends the positions on the way).
type Hung = (Vec<Vec3>, Vec<f32>);

impl Posing {
    /// Whether the cloth is being brought clear of the skin on its own thread right now.
    pub fn clearing_in_flight(&self) -> bool {
        self.clearing.is_some()
    }

    /// The avatar and its rig taken over; the dressed cloth's rest positions copied (the
    /// dressed garment itself goes to the booth's result).
    fn new(avatar: TriMesh, garment: &TriMesh, posable: Result<Posable, String>) -> Posing {
        Posing {
            avatar,
            garment: garment.positions.clone(),
            posable,
            from: Pose::rest(),
            to: Pose::rest(),
            to_name: PoseName::APose,
            t: 1.0,
            clearing: None,
            cleared: true,
            posed_gap: None,
        }
    }

    /// The avatar at rest, as dressed.
    pub fn avatar(&self) -> &TriMesh {
        &self.avatar
    }

    /// The pose shown now.
    fn now(&self) -> Pose {
        let e = self.t * self.t * (3.0 - 2.0 * self.t);
        self.from.towards(&self.to, e)
    }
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

/// The job running for a booth, and the meshes it is shown through.
#[derive(Component)]
struct Dressing {
    job: Background<Result<TriedOn, TryOnError>, Snapshot>,
    avatar_shown: bool,
}

/// What the job sends after each unit: the avatar once made, the garment as it is.
struct Snapshot {
    avatar: Option<TriMesh>,
    garment: Option<Vec<Vec3>>,
}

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

/// Starts (or restarts) a booth's job for each request.
fn start_dressing(
    mut commands: Commands,
    mut requests: MessageReader<TryOnRequest>,
    mut booths: Query<(Entity, &mut Booth, &mut BoothState, Option<&Children>)>,
    shown: Query<(), Or<(With<AvatarMesh>, With<GarmentMesh>)>>,
    exhibits: Query<(&super::exhibits::Exhibit, &super::exhibits::ExhibitGarment)>,
    model: Option<Res<AvatarModel>>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
    mut spent: ResMut<PipelineFrameTime>,
) {
    let _spent = Spent(std::time::Instant::now(), &mut spent.0);
    for req in requests.read() {
        let Some((e, mut booth, mut state, children)) =
            booths.iter_mut().find(|b| b.1.index == req.booth)
        else {
            continue;
        };
        booth.avatar = req.avatar;
        booth.garment = Some(req.garment.clone());
        booth.pose = PoseName::APose;
        // A new visitor: the last avatar and garment go.
        empty_booth(&mut commands, e, &mut state, children, &shown);
        let (ex, garment) = match super::exhibits::find_cardigan(&exhibits, &req.garment) {
            Ok((ex, g)) => (ex, g.clone()),
            Err(why) => {
                state.result = Some(Err(why));
                continue;
            }
        };
        // The cardigan appears where it was made, and is seen moving onto the avatar.
        let cloth = super::exhibits::cloth_rgba(&ex.manifest);
        let mut shown_mesh = to_bevy_mesh(&garment);
        shown_mesh.insert_attribute(Mesh::ATTRIBUTE_COLOR, vec![cloth; garment.positions.len()]);
        commands.entity(e).with_child((
            GarmentMesh {
                triangles: garment.triangles.clone(),
                cloth,
            },
            Mesh3d(meshes.add(shown_mesh)),
            MeshMaterial3d(materials.add(StandardMaterial {
                base_color: Color::WHITE,
                perceptual_roughness: 0.85,
                double_sided: true,
                cull_mode: None,
                ..default()
            })),
            Transform::from_xyz(0.0, PLATFORM, 0.0),
        ));
        let mut job = TryOn::new(req.avatar, garment, RedressParams::default());
        if let Some(m) = model.as_ref().and_then(|m| m.0.clone()) {
            job = job.with_model(m);
        }
        let mut sent_avatar = false;
        let bg = Background::start(job, move |j: &TryOn| {
            let avatar = match (sent_avatar, j.avatar()) {
                (false, Some(a)) => {
                    sent_avatar = true;
                    Some(a.clone())
                }
                _ => None,
            };
            Snapshot {
                avatar,
                garment: j.garment_positions(),
            }
        });
        commands.entity(e).insert(Dressing {
            job: bg,
            avatar_shown: false,
        });
    }
}

fn mark_stage(commands: &mut Commands, e: Entity, stage: &'static str) {
    let mut ec = commands.entity(e);
    match stage {
        "Analysed" => ec.insert(Analysed),
        "Sized" => ec.insert(SizeChecked),
        "Positioned" => ec.insert(Positioned),
        "Sewn" => ec.insert(Sewn),
        "Recovered" => ec.insert(Recovered),
        "Dressed" => ec.insert(Dressed),
        "Draped" => ec.insert(Draped),
        _ => &mut ec,
    };
}

/// Takes what each booth's job has sent: shows the avatar, moves the garment, marks the stage.
fn follow_dressing(
    mut commands: Commands,
    mut booths: Query<(Entity, &Booth, &mut BoothState, &mut Dressing)>,
    garments: Query<(&ChildOf, &Mesh3d, &GarmentMesh)>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
    mut spent: ResMut<PipelineFrameTime>,
) {
    let _spent = Spent(std::time::Instant::now(), &mut spent.0);
    // Booths are few; each finds its garment among the garment meshes.
    for (e, booth, mut state, mut dressing) in &mut booths {
        for update in dressing.job.poll() {
            match update {
                Notice::Working(p, snap) => {
                    if let Some(avatar) = snap.avatar {
                        let skin = materials.add(StandardMaterial {
                            base_color: Color::linear_rgba(
                                MANNEQUIN_RGBA[0],
                                MANNEQUIN_RGBA[1],
                                MANNEQUIN_RGBA[2],
                                1.0,
                            ),
                            perceptual_roughness: 0.7,
                            ..default()
                        });
                        commands.entity(e).with_child((
                            AvatarMesh,
                            Mesh3d(meshes.add(to_bevy_mesh(&avatar))),
                            MeshMaterial3d(skin),
                            Transform::from_xyz(0.0, PLATFORM, 0.0),
                        ));
                        dressing.avatar_shown = true;
                    }
                    if let (Some(pos), Some((_, h, g))) =
                        (snap.garment, garments.iter().find(|g| g.0.parent() == e))
                    {
                        show_garment(&pos, None, false, h, g, &mut meshes);
                    }
                    // Working on stage k means stages before it are done; the drape and the
                    // rig come after the whole dressing.
                    let k = match p.stage {
                        DRAPING | RIGGING => Some(STAGES_DONE.len()),
                        s => STAGES_DOING.iter().position(|d| *d == s),
                    };
                    if let Some(k) = k {
                        for done in &STAGES_DONE[..k] {
                            if !state.stages.contains(done) {
                                state.stages.push(done);
                                mark_stage(&mut commands, e, done);
                            }
                        }
                    }
                    state.progress = Some(p);
                }
                Notice::Lost => {
                    state.result = Some(Err(
                        "the try-on stopped unexpectedly (a fault in the dressing's work)".into(),
                    ));
                    state.progress = None;
                    commands.entity(e).remove::<Dressing>();
                }
                Notice::Done(r) => {
                    match r {
                        Ok(tried) => {
                            let TriedOn {
                                avatar,
                                dressed,
                                posable,
                                draped,
                            } = tried;
                            if matches!(draped, Some(Ok(_))) {
                                state.stages.push("Draped");
                                mark_stage(&mut commands, e, "Draped");
                            }
                            state.drape = draped;
                            state.posing = Some(Posing::new(avatar, &dressed.mesh, posable));
                            if let Some((_, h, g)) = garments.iter().find(|g| g.0.parent() == e) {
                                show_garment(
                                    &dressed.mesh.positions,
                                    Some(&dressed.gap),
                                    booth.gap_map,
                                    h,
                                    g,
                                    &mut meshes,
                                );
                            }
                            for done in STAGES_DONE {
                                if !state.stages.contains(&done) {
                                    state.stages.push(done);
                                    mark_stage(&mut commands, e, done);
                                }
                            }
                            state.painted_gap_map = booth.gap_map;
                            state.result = Some(Ok(dressed));
                        }
                        Err(err) => state.result = Some(Err(err.to_string())),
                    }
                    state.progress = None;
                    commands.entity(e).remove::<Dressing>();
                }
            }
        }
    }
}

/// Moves each dressed avatar, and its garment with it, towards the pose its visitor chose: the
/// joints' rotations blended by QLERP over `POSE_SECONDS`, the skin and the cloth by dual
/// quaternions (`body::pose`), a frame at a time.
#[allow(clippy::type_complexity)]
fn pose_avatars(
    time: Res<Time>,
    mut booths: Query<(Entity, &Booth, &mut BoothState)>,
    garments: Query<(&ChildOf, &Mesh3d, &GarmentMesh)>,
    avatars: Query<(&ChildOf, &Mesh3d), With<AvatarMesh>>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut spent: ResMut<PipelineFrameTime>,
) {
    let _spent = Spent(std::time::Instant::now(), &mut spent.0);
    for (e, booth, mut state) in &mut booths {
        let gap_map = booth.gap_map;
        // The result and the posing are two fields of one state: borrowed apart, so the gap
        // map is read where it is, not copied every frame.
        let state = &mut *state;
        let gap = match &state.result {
            Some(Ok(d)) => Some(d.gap.as_slice()),
            _ => None,
        };
        let Some(posing) = state.posing.as_mut() else {
            continue;
        };
        if posing.posable.is_err() {
            continue;
        }
        if booth.pose != posing.to_name {
            let to = Pose::of(booth.pose);
            posing.from = posing.now();
            posing.to = to;
            posing.to_name = booth.pose;
            posing.t = 0.0;
            // A move under way: any clearing for the last pose is of no use now.
            posing.clearing = None;
            posing.cleared = false;
            posing.posed_gap = None;
        }
        if posing.t >= 1.0 {
            // There: the cloth brought clear of the skin, then hanging, as the thread sends it
            // (the latest positions shown; the thread gone: done).
            let Some((name, rx)) = posing.clearing.as_ref() else {
                continue;
            };
            let (mut latest, mut done) = (None, *name != posing.to_name);
            for notice in rx.poll() {
                match notice {
                    Notice::Working(_, cloth) => latest = Some(cloth),
                    Notice::Done((cloth, gaps)) => {
                        posing.posed_gap = Some(gaps);
                        latest = Some(cloth);
                        done = true;
                    }
                    Notice::Lost => done = true,
                }
            }
            if let Some(cloth) = latest
                && let Some((_, h, g)) = garments.iter().find(|g| g.0.parent() == e)
            {
                let gap = posing.posed_gap.as_deref().or(gap);
                show_garment(&cloth, gap, gap_map, h, g, &mut meshes);
            }
            if done {
                posing.clearing = None;
                posing.cleared = true;
            }
            continue;
        }
        posing.t = (posing.t + time.delta_secs() / POSE_SECONDS).min(1.0);
        let pose = posing.now();
        let Ok(p) = &posing.posable else {
            continue;
        };
        let body = p.rig.pose(
            &posing.avatar.positions,
            &p.rig.weights,
            &pose,
            Blend::DualQuaternion,
        );
        let cloth = p
            .rig
            .pose(&posing.garment, &p.garment, &pose, Blend::DualQuaternion);
        if let Some((_, h)) = avatars.iter().find(|a| a.0.parent() == e) {
            let normals = crate::geom::mesh::vertex_normals(&body, &posing.avatar.triangles);
            if let Some(mut mesh) = meshes.get_mut(&h.0) {
                mesh.insert_attribute(
                    Mesh::ATTRIBUTE_POSITION,
                    body.iter().map(|p| p.to_array()).collect::<Vec<_>>(),
                );
                mesh.insert_attribute(
                    Mesh::ATTRIBUTE_NORMAL,
                    normals.iter().map(|n| n.to_array()).collect::<Vec<_>>(),
                );
            }
        }
        if let Some((_, h, g)) = garments.iter().find(|g| g.0.parent() == e) {
            show_garment(&cloth, gap, gap_map, h, g, &mut meshes);
        }
        if posing.t >= 1.0 {
            if posing.to_name == PoseName::APose {
                // The dressed shape itself, already clear.
                posing.cleared = true;
            } else {
                // Skinning can press cloth into the skin (a lowered arm's sleeve into the side):
                // the dressing's recovery brings it out, then the cloth hangs from there on the
                // posed body, its rest shape the dressed one, all on its own thread.
                let body = TriMesh::new(body, posing.avatar.triangles.clone());
                let triangles = garment_triangles(&garments, e);
                let mut garment = TriMesh::new(cloth, triangles.clone());
                let rest = TriMesh::new(posing.garment.clone(), triangles);
                let hung =
                    Background::spawn_or_stop(move |out| hang_posed(body, &mut garment, rest, out));
                posing.clearing = Some((posing.to_name, hung));
            }
        }
    }
}

/// The cloth skinned into a pose, brought clear of the posed `body` and let hang on it, its
/// positions sent after the clearing and after each frame of the drape, until the booth stops
/// listening (the visitor chose another pose) or the drape is over. A cloth the drape cannot
/// take stays as cleared. The last positions are cleared again, so nothing ends under the skin;
/// they come back with their gaps to the posed skin (nothing when nobody listens any more).
fn hang_posed(
    body: TriMesh,
    garment: &mut TriMesh,
    rest: TriMesh,
    out: &crate::job::Outbox<Hung, Vec<Vec3>>,
) -> Option<Hung> {
    use crate::fit::drape::{DrapeJob, DrapeParams};
    use crate::job::{Budget, Job, Step};
    let params = crate::fit::redress::RedressParams::default();
    crate::fit::recover::clear_of_skin(&body, garment, &params);
    let cleared = Progress {
        done: 0,
        total: 1,
        stage: "clearing the cloth of the skin",
    };
    if !out.send(cleared, garment.positions.clone()) {
        return None;
    }
    let job = DrapeJob::new(
        rest,
        Some(&body),
        DrapeParams::default(),
        POSE_DRAPE_SECONDS,
    )
    .and_then(|j| j.starting_at(&garment.positions));
    if let Ok(mut job) = job {
        loop {
            match job.step(&mut Budget::units(1)) {
                Step::Working(p) => {
                    if !out.send(p, job.positions()) {
                        return None;
                    }
                }
                Step::Done(Ok(draped)) => {
                    garment.positions = draped.mesh.positions;
                    crate::fit::recover::clear_of_skin(&body, garment, &params);
                    break;
                }
                Step::Done(Err(_)) => break,
            }
        }
    }
    let gaps = crate::geom::bvh::SignedBvh::new(&body).distances(&garment.positions);
    Some((garment.positions.clone(), gaps))
}

/// The triangles of booth `e`'s garment mesh.
fn garment_triangles(
    garments: &Query<(&ChildOf, &Mesh3d, &GarmentMesh)>,
    e: Entity,
) -> Vec<[u32; 3]> {
    garments
        .iter()
        .find(|g| g.0.parent() == e)
        .map(|g| g.2.triangles.clone())
        .unwrap_or_default()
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
        mesh.insert_attribute(
            Mesh::ATTRIBUTE_POSITION,
            positions.iter().map(|p| p.to_array()).collect::<Vec<_>>(),
        );
        mesh.insert_attribute(
            Mesh::ATTRIBUTE_NORMAL,
            normals.iter().map(|n| n.to_array()).collect::<Vec<_>>(),
        );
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
        mesh.insert_attribute(Mesh::ATTRIBUTE_COLOR, colours);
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
