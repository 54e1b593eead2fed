//! The scanner desk: a turntable in the hall where a curator scans a garment — a collection
//! cardigan on the simulated rig (no hardware needed) or a recorded sequence — and watches the
//! coarse cloud grow frame by frame while the table turns (seed 000 Table 1's real-time mode),
//! then the fused mesh on the table (its offline mode), and sends it to the curator's desk to be
//! examined, described and published. The scan job (`scan::pipeline::ScanJob`) runs on its own
//! thread (`job::Background`), a frame a unit.

mod motor;
mod panel;

pub use motor::{MotorAction, MotorDesk, MotorState};

use super::convert::to_bevy_mesh;
use super::curator::CuratorAction;
use super::exhibits::{Exhibit, ExhibitGarment};
use crate::geom::io::Format;
use crate::job::{Background, Notice, Progress};
use crate::scan::pipeline::{DepthView, ScanError, ScanJob, ScanParams, ScanResult};
use crate::scan::sim::{SimParams, SimRig, stand_on_table};
use bevy::prelude::*;
use std::path::PathBuf;

pub(super) fn plugin(app: &mut App) {
    app.add_message::<ScannerAction>()
        .init_resource::<ScannerDesk>()
        .add_systems(Startup, spawn_turntable)
        .add_systems(
            Update,
            (apply_actions, follow_scan, motor::follow_motor)
                .chain()
                .in_set(super::MuseumSystems::Move),
        );
}

pub(super) fn panel_plugin(app: &mut App) {
    panel::plugin(app);
}

/// The table top's height (m).
const TABLE_TOP: f32 = 0.25;

#[derive(Message, Debug, Clone)]
pub enum ScannerAction {
    /// Scan a collection cardigan on the simulated turntable, in this many frames.
    ScanExhibit { id: String, frames: usize },
    /// Scan a collection cardigan with the live turntable on serial `port` turning it (the
    /// simulated camera following the angle the controller reports).
    ScanOnRig {
        id: String,
        frames: usize,
        port: String,
        /// Go on from the frames a scan of this exhibit that stopped left on disk.
        resume: bool,
    },
    /// Fuse a recording (Redwood layout: depth/*.png and trajectory.log).
    ScanRecording { dir: PathBuf },
    /// The point-cloud settings (filter, segmentation, fusion) the next scans use.
    Settings(ScanParams),
    /// Hand the last scan to the curator's desk.
    SendToDesk,
    /// The motor panel: connect, home, turn, stop the live turntable.
    Motor(MotorAction),
}

/// What the desk sees of a running scan after each frame: every fourth point of the coarse
/// cloud and the camera's depth display.
type Look = (Vec<Vec3>, Option<DepthView>);

#[derive(Resource, Default)]
pub struct ScannerDesk {
    job: Option<Background<Result<ScanResult, ScanError>, Look>>,
    pub progress: Option<Progress>,
    /// Points of the coarse cloud shown so far.
    pub cloud_points: usize,
    /// The depth camera's last frame as the live display shows it.
    pub depth: Option<DepthView>,
    /// The point-cloud settings scans use (seed 000's point-cloud optimisation panel).
    pub settings: ScanParams,
    pub result: Option<Result<ScanResult, String>>,
    pub notice: Option<String>,
    /// The live turntable under the motor panel's hand.
    pub motor: motor::MotorDesk,
    /// Where scans on the turntable keep their frames (a folder per exhibit): by default
    /// `$XDG_DATA_HOME/hakka-museum/scans`, else `~/.local/share/hakka-museum/scans`.
    pub scans_dir: Option<PathBuf>,
    /// The recording of the scan on the turntable now running or last stopped (`None` while
    /// another kind of scan runs).
    pub recording: Option<PathBuf>,
    /// A scan on the turntable that stopped and can go on: (exhibit, frames, port).
    pub resumable: Option<(String, usize, String)>,
}

impl ScannerDesk {
    /// The folder a scan of exhibit `id` on the turntable records into.
    pub fn frames_dir(&self, id: &str) -> PathBuf {
        let base = self.scans_dir.clone().unwrap_or_else(|| {
            std::env::var_os("XDG_DATA_HOME")
                .map(PathBuf::from)
                .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".local/share")))
                .unwrap_or_else(std::env::temp_dir)
                .join("hakka-museum/scans")
        });
        base.join(id)
    }
}

impl ScannerDesk {
    pub fn busy(&self) -> bool {
        self.job.is_some()
    }
}

/// The table, and the cloud and scan shown on it.
#[derive(Component)]
struct Turntable;
#[derive(Component)]
struct CloudView;
#[derive(Component)]
struct ScanView;

fn spawn_turntable(
    mut commands: Commands,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    commands
        .spawn((
            Name::new("scanner turntable"),
            Turntable,
            Transform::from_translation(crate::hall::TURNTABLE_AT),
            Visibility::default(),
        ))
        .with_child((
            Mesh3d(meshes.add(Cylinder::new(0.4, TABLE_TOP))),
            MeshMaterial3d(materials.add(StandardMaterial {
                base_color: Color::srgb(0.25, 0.25, 0.28),
                metallic: 0.4,
                perceptual_roughness: 0.4,
                ..default()
            })),
            Transform::from_xyz(0.0, TABLE_TOP * 0.5, 0.0),
        ));
}

fn apply_actions(
    mut commands: Commands,
    mut actions: MessageReader<ScannerAction>,
    exhibits: Query<(&Exhibit, &ExhibitGarment)>,
    mut desk: ResMut<ScannerDesk>,
    shown: Query<Entity, Or<(With<CloudView>, With<ScanView>)>>,
    mut curator: MessageWriter<CuratorAction>,
) {
    for a in actions.read() {
        if let Some((source, params, recorder)) = scan_source(a, &exhibits, &mut desk, &mut curator)
        {
            start_scan(
                &mut commands,
                &mut desk,
                &shown,
                a,
                source,
                params,
                recorder,
            );
        }
    }
}

/// A scan's frames, with the settings and (on the live turntable) the recorder that keeps them;
/// `None` for an action that starts no scan (done here) or a scan that cannot start (said on
/// the desk).
type ScanStart = (
    Box<dyn crate::scan::sources::FrameSource>,
    ScanParams,
    Option<crate::scan::recording::Recorder>,
);

fn scan_source(
    a: &ScannerAction,
    exhibits: &Query<(&Exhibit, &ExhibitGarment)>,
    desk: &mut ScannerDesk,
    curator: &mut MessageWriter<CuratorAction>,
) -> Option<ScanStart> {
    Some(match a {
        ScannerAction::SendToDesk => {
            send_to_desk(desk, curator);
            return None;
        }
        ScannerAction::Settings(p) => {
            desk.settings = *p;
            return None;
        }
        ScannerAction::Motor(m) => {
            // The table is the scan's while one runs on it.
            if desk.busy() && desk.recording.is_some() {
                desk.notice = Some("the turntable is scanning; wait for the scan to end".into());
            } else {
                desk.motor.apply(m);
            }
            return None;
        }
        ScannerAction::ScanExhibit { id, frames } => {
            match super::exhibits::find_cardigan(exhibits, id) {
                Ok((_, m)) => {
                    let m = stand_on_table(m);
                    let mut sp = SimParams::aimed_at(&m);
                    sp.frames = (*frames).clamp(4, 360);
                    (Box::new(SimRig::new(&m, sp)), desk.settings, None)
                }
                Err(why) => {
                    desk.result = Some(Err(why));
                    return None;
                }
            }
        }
        ScannerAction::ScanOnRig {
            id,
            frames,
            port,
            resume,
        } => {
            // The scan opens the port itself.
            desk.motor.disconnect();
            let dir = desk.frames_dir(id);
            match on_rig(exhibits, id, *frames, port, resume.then_some(dir.as_path())) {
                Ok((source, k)) => {
                    if !resume {
                        // A new scan of this exhibit, its table answering: the last one's
                        // frames give way (not before, so a scan that cannot start loses
                        // nothing).
                        let _ = std::fs::remove_dir_all(&dir);
                    }
                    match crate::scan::recording::Recorder::new(&dir, k) {
                        Ok(rec) => (source, desk.settings, Some(rec)),
                        Err(why) => {
                            desk.result = Some(Err(why));
                            return None;
                        }
                    }
                }
                Err(why) => {
                    desk.result = Some(Err(why));
                    return None;
                }
            }
        }
        ScannerAction::ScanRecording { dir } => match crate::scan::recording::open(dir, None) {
            Ok(s) => (Box::new(s), desk.settings, None),
            Err(why) => {
                desk.result = Some(Err(format!("{}: {why}", dir.display())));
                return None;
            }
        },
    })
}

/// Hands the last scan to the curator's desk, as a GLB it reads.
fn send_to_desk(desk: &mut ScannerDesk, curator: &mut MessageWriter<CuratorAction>) {
    match &desk.result {
        Some(Ok(r)) => {
            let path = std::env::temp_dir().join(format!("hakka-scan-{}.glb", std::process::id()));
            let glb = crate::geom::io::export(&r.mesh, Format::Glb, [0.75, 0.72, 0.66, 1.0]);
            desk.notice = Some(match std::fs::write(&path, glb) {
                Ok(()) => {
                    curator.write(CuratorAction::Read(path));
                    "sent to the curator's desk".into()
                }
                Err(e) => format!("the scan could not be handed over: {e}"),
            });
        }
        _ => desk.notice = Some("scan something first".into()),
    }
}

/// Starts the scan: what the last one showed cleared, the desk's state reset, the job on its
/// own thread (every frame recorded as it comes when a recorder is given).
fn start_scan(
    commands: &mut Commands,
    desk: &mut ScannerDesk,
    shown: &Query<Entity, Or<(With<CloudView>, With<ScanView>)>>,
    a: &ScannerAction,
    source: Box<dyn crate::scan::sources::FrameSource>,
    mut params: ScanParams,
    recorder: Option<crate::scan::recording::Recorder>,
) {
    if matches!(a, ScannerAction::ScanRecording { .. }) {
        // Recordings have no table to cut away.
        if let Some(s) = params.segment.as_mut() {
            s.above_table = None;
        }
    }
    for e in shown {
        commands.entity(e).despawn();
    }
    desk.result = None;
    desk.progress = None;
    desk.cloud_points = 0;
    desk.depth = None;
    desk.notice = None;
    desk.recording = None;
    if let ScannerAction::ScanOnRig {
        id, frames, port, ..
    } = a
    {
        // Kept for a resume should the table stop mid-scan.
        desk.recording = Some(desk.frames_dir(id));
        desk.resumable = Some((id.clone(), *frames, port.clone()));
    }
    let mut job = ScanJob::new(source, params).showing_depth();
    if let Some(mut rec) = recorder {
        // Every frame on disk as it comes: a table that stops costs none of them.
        job.on_frame = Some(Box::new(move |c| rec.keep(c)));
    }
    desk.job = Some(Background::start(job, |j: &ScanJob| {
        // Every fourth point of the coarse cloud is plenty to watch it grow.
        (
            j.cloud().iter().step_by(4).copied().collect::<Vec<Vec3>>(),
            j.depth_view().cloned(),
        )
    }));
}

/// A collection cardigan on the live turntable at `port`, going on from the frames whole in
/// `dir` when resuming (and how many those are).
#[cfg(feature = "rig")]
fn on_rig(
    exhibits: &Query<(&Exhibit, &ExhibitGarment)>,
    id: &str,
    frames: usize,
    port: &str,
    dir: Option<&std::path::Path>,
) -> Result<(Box<dyn crate::scan::sources::FrameSource>, usize), String> {
    let (_, m) = super::exhibits::find_cardigan(exhibits, id)?;
    let m = stand_on_table(m);
    let mut sp = SimParams::aimed_at(&m);
    let frames = frames.clamp(4, 360);
    sp.frames = frames;
    let camera = SimRig::new(&m, sp);
    crate::scan::turntable::open_resumed(port, camera, frames, dir)
}

#[cfg(not(feature = "rig"))]
fn on_rig(
    _: &Query<(&Exhibit, &ExhibitGarment)>,
    _: &str,
    _: usize,
    port: &str,
    _: Option<&std::path::Path>,
) -> Result<(Box<dyn crate::scan::sources::FrameSource>, usize), String> {
    Err(format!(
        "this build of the museum cannot drive a turntable (on {port}); build it with the rig feature"
    ))
}

fn follow_scan(
    mut commands: Commands,
    mut desk: ResMut<ScannerDesk>,
    table: Query<Entity, With<Turntable>>,
    clouds: Query<(Entity, &Mesh3d), With<CloudView>>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    let Some(job) = desk.job.as_ref() else {
        return;
    };
    let updates = job.poll();
    let Ok(table) = table.single() else {
        return;
    };
    for u in updates {
        match u {
            Notice::Working(p, (cloud, depth)) => {
                desk.progress = Some(p);
                desk.cloud_points = cloud.len();
                if depth.is_some() {
                    desk.depth = depth;
                }
                show_cloud(
                    &mut commands,
                    table,
                    &cloud,
                    &clouds,
                    &mut meshes,
                    &mut materials,
                );
            }
            Notice::Lost => {
                desk.progress = None;
                desk.result = Some(Err(
                    "the scan stopped unexpectedly (a fault in the scanner's work); the frames taken so far are kept if it was recording".into(),
                ));
                desk.job = None;
                return;
            }
            Notice::Done(r) => {
                desk.progress = None;
                match r {
                    Ok(res) => {
                        show_scan(
                            &mut commands,
                            table,
                            &res.mesh,
                            &clouds,
                            &mut meshes,
                            &mut materials,
                        );
                        desk.result = Some(Ok(res));
                        desk.resumable = None;
                    }
                    Err(e) => {
                        let why = match &desk.recording {
                            Some(dir) => format!(
                                "{e} The frames taken so far are kept in {}; resume goes on from there.",
                                dir.display()
                            ),
                            _ => e.to_string(),
                        };
                        desk.result = Some(Err(why));
                    }
                }
                desk.job = None;
                return;
            }
        }
    }
}

/// The live cloud (every fourth point) on the turntable, in its mesh or a new one.
fn show_cloud(
    commands: &mut Commands,
    table: Entity,
    cloud: &[Vec3],
    clouds: &Query<(Entity, &Mesh3d), With<CloudView>>,
    meshes: &mut Assets<Mesh>,
    materials: &mut Assets<StandardMaterial>,
) {
    let m = super::convert::point_cloud(cloud);
    match clouds.iter().next() {
        Some((_, h)) => {
            if let Some(mut old) = meshes.get_mut(&h.0) {
                *old = m;
            }
        }
        None => {
            let mesh = meshes.add(m);
            let mat = materials.add(StandardMaterial {
                base_color: Color::srgb(0.2, 0.9, 1.0),
                unlit: true,
                ..default()
            });
            commands.entity(table).with_child((
                CloudView,
                Mesh3d(mesh),
                MeshMaterial3d(mat),
                Transform::from_xyz(0.0, TABLE_TOP, 0.0),
            ));
        }
    }
}

/// The fused scan on the turntable, in place of the live cloud.
fn show_scan(
    commands: &mut Commands,
    table: Entity,
    mesh: &crate::geom::TriMesh,
    clouds: &Query<(Entity, &Mesh3d), With<CloudView>>,
    meshes: &mut Assets<Mesh>,
    materials: &mut Assets<StandardMaterial>,
) {
    for (e, _) in clouds {
        commands.entity(e).despawn();
    }
    let mat = materials.add(StandardMaterial {
        base_color: Color::srgb(0.78, 0.74, 0.68),
        double_sided: true,
        cull_mode: None,
        ..default()
    });
    commands.entity(table).with_child((
        ScanView,
        Mesh3d(meshes.add(to_bevy_mesh(mesh))),
        MeshMaterial3d(mat),
        Transform::from_xyz(0.0, TABLE_TOP, 0.0),
    ));
}
