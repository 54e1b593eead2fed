//! A booth's dressing: the job started on its own thread for a visitor's request, and what it sends taken each frame (the avatar shown, the garment moved, the stages marked, the result kept).

use super::*;

/// The job running for a booth, and the meshes it is shown through.
#[derive(Component)]
pub(super) struct Dressing {
    pub(super) job: Background<Result<TriedOn, TryOnError>, Snapshot>,
    pub(super) avatar_shown: bool,
}

/// What the job sends after each unit: the avatar once made, the garment as it is.
pub(super) struct Snapshot {
    pub(super) avatar: Option<TriMesh>,
    pub(super) garment: Option<Vec<Vec3>>,
}

/// Starts (or restarts) a booth's job for each request.
pub(super) fn start_dressing(
    mut commands: Commands,
    mut requests: MessageReader<TryOnRequest>,
    mut booths: Query<(Entity, &mut Booth, &mut BoothState, Option<&Children>)>,
    shown: Query<(), Or<(With<AvatarMesh>, With<GarmentMesh>)>>,
    exhibits: Query<(
        &super::super::exhibits::Exhibit,
        &super::super::exhibits::ExhibitGarment,
    )>,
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
        let (ex, garment) = match super::super::exhibits::find_cardigan(&exhibits, &req.garment) {
            Ok((ex, g)) => (ex, g.clone()),
            Err(why) => {
                state.result = Some(Err(why));
                continue;
            }
        };
        // The cardigan appears where it was made, and is seen moving onto the avatar.
        let cloth = super::super::exhibits::cloth_rgba(&ex.manifest);
        let mut shown_mesh = to_bevy_mesh(&garment);
        crate::app::convert::set_colours(&mut shown_mesh, vec![cloth; garment.positions.len()]);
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
        let model = model.as_ref().and_then(|m| m.0.clone());
        let job = booth_job(req.avatar, garment, ex.manifest.fabric.as_deref(), model);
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

/// A booth's try-on: the visitor's avatar (MakeHuman's when its model is loaded), the cardigan
/// draped in its own cloth where its curator named one (cotton otherwise).
fn booth_job(
    avatar: crate::fit::try_on::AvatarSpec,
    garment: TriMesh,
    fabric: Option<&str>,
    model: Option<std::sync::Arc<crate::body::morph::MacroModel>>,
) -> TryOn {
    let mut job = TryOn::new(avatar, garment, RedressParams::default());
    if let Some(fabric) = fabric.and_then(|n| crate::fit::fabric::Fabric::named(n).ok()) {
        job = job.with_cloth(crate::fit::drape::DrapeParams::default().with_fabric(fabric));
    }
    if let Some(m) = model {
        job = job.with_model(m);
    }
    job
}

pub(super) fn mark_stage(commands: &mut Commands, e: Entity, stage: &'static str) {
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
pub(super) fn follow_dressing(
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
        let garment = garments
            .iter()
            .find(|g| g.0.parent() == e)
            .map(|(_, h, g)| (h, g));
        for notice in dressing.job.poll() {
            match notice {
                Notice::Working(p, snap) => {
                    if let Some(avatar) = snap.avatar {
                        show_avatar(&mut commands, e, &avatar, &mut meshes, &mut materials);
                        dressing.avatar_shown = true;
                    }
                    if let (Some(pos), Some((h, g))) = (snap.garment, garment) {
                        show_garment(&pos, None, false, h, g, &mut meshes);
                    }
                    mark_stages_before(&mut commands, e, &mut state, p.stage);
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
                            take_tried_on(&mut commands, e, booth, &mut state, tried);
                            if let (Some(Ok(d)), Some((h, g))) = (&state.result, garment) {
                                let gap = Some(d.gap.as_slice());
                                show_garment(
                                    &d.mesh.positions,
                                    gap,
                                    booth.gap_map,
                                    h,
                                    g,
                                    &mut meshes,
                                );
                            }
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

/// The avatar, once made, stands on booth `e`'s platform.
fn show_avatar(
    commands: &mut Commands,
    e: Entity,
    avatar: &TriMesh,
    meshes: &mut Assets<Mesh>,
    materials: &mut Assets<StandardMaterial>,
) {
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
        Mesh3d(meshes.add(to_bevy_mesh(avatar))),
        MeshMaterial3d(skin),
        Transform::from_xyz(0.0, PLATFORM, 0.0),
    ));
}

/// Working on stage `stage` means the stages before it are done (marked once each); the drape
/// and the rig come after the whole dressing.
fn mark_stages_before(
    commands: &mut Commands,
    e: Entity,
    state: &mut BoothState,
    stage: &'static str,
) {
    let k = match stage {
        DRAPING | RIGGING => Some(STAGES_DONE.len()),
        s => STAGES_DOING.iter().position(|d| *d == s),
    };
    if let Some(k) = k {
        for done in &STAGES_DONE[..k] {
            if !state.stages.contains(done) {
                state.stages.push(done);
                mark_stage(commands, e, done);
            }
        }
    }
}

/// The try-on done: its drape and the posing kept, every stage marked, the dressing the
/// booth's result.
fn take_tried_on(
    commands: &mut Commands,
    e: Entity,
    booth: &Booth,
    state: &mut BoothState,
    tried: TriedOn,
) {
    let TriedOn {
        avatar,
        dressed,
        posable,
        draped,
        cloth,
    } = tried;
    if matches!(draped, Some(Ok(_))) {
        state.stages.push("Draped");
        mark_stage(commands, e, "Draped");
    }
    state.drape = draped;
    state.posing = Some(Posing::new(avatar, &dressed.mesh, posable, cloth));
    for done in STAGES_DONE {
        if !state.stages.contains(&done) {
            state.stages.push(done);
            mark_stage(commands, e, done);
        }
    }
    state.painted_gap_map = booth.gap_map;
    state.result = Some(Ok(dressed));
}
