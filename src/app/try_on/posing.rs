//! A dressed booth's avatar moved into the pose its visitor chose, a frame at a time, its cardigan skinned with it; once there the cloth is brought clear of the skin and hung on the posed body off the frame.

use super::*;

/// How long the avatar takes to move from one pose to the next (s).
pub const POSE_SECONDS: f32 = 0.9;

pub use crate::fit::try_on::POSE_DRAPE_SECONDS;

/// A dressed booth's avatar and garment, ready to pose: their rest shapes, the rig (or why there
/// is none), and the move under way: from `from` to the pose named `to`, `t` of the way (0–1,
/// eased).
pub struct Posing {
    pub(super) avatar: TriMesh,
    pub(super) garment: Vec<Vec3>,
    pub posable: Result<Posable, String>,
    pub(super) from: Pose,
    pub(super) to: Pose,
    /// The pose moved to (or reached).
    pub to_name: PoseName,
    /// How far the move has gone (1: there).
    pub t: f32,
    /// Once there: the cloth being brought clear of the skin and let hang off the frame (the
    /// pose it is for, and where its positions come, one set a frame of the drape; the sender
    /// gone: done), and whether it has been.
    pub(super) clearing: Option<(PoseName, Background<Hung, Vec<Vec3>>)>,
    pub cleared: bool,
    /// The cloth it hangs in, in a pose: the piece's own, as it was draped when dressed.
    pub(super) cloth: crate::fit::drape::DrapeParams,
    /// Once the cloth has hung in the pose: each vertex's signed distance to the posed skin
    /// (the gap map of the pose; `None` at rest and while moving: the dressed one is shown).
    pub posed_gap: Option<Vec<f32>>,
}

/// What the posing thread ends with (it sends the positions on the way).
pub(super) use crate::fit::try_on::Hung;

impl Posing {
    /// Whether the cloth is being brought clear of the skin on its own thread right now.
    pub fn clearing_in_flight(&self) -> bool {
        self.clearing.is_some()
    }

    /// The avatar and its rig taken over; the dressed cloth's rest positions copied (the
    /// dressed garment itself goes to the booth's result).
    pub(super) fn new(
        avatar: TriMesh,
        garment: &TriMesh,
        posable: Result<Posable, String>,
        cloth: crate::fit::drape::DrapeParams,
    ) -> Posing {
        Posing {
            cloth,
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
    pub(super) fn now(&self) -> Pose {
        let e = self.t * self.t * (3.0 - 2.0 * self.t);
        self.from.towards(&self.to, e)
    }
}

/// Moves each dressed avatar, and its garment with it, towards the pose its visitor chose: the
/// joints' rotations blended by QLERP over `POSE_SECONDS`, the skin and the cloth by dual
/// quaternions (`body::pose`), a frame at a time.
#[allow(clippy::type_complexity)]
pub(super) fn pose_avatars(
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
            posing.start_move(booth.pose);
        }
        let garment = garments
            .iter()
            .find(|g| g.0.parent() == e)
            .map(|(_, h, g)| (h, g));
        if posing.t >= 1.0 {
            // There: the cloth brought clear of the skin, then hanging, as the thread sends it
            // (the latest positions shown; the thread gone: done).
            if let Some(cloth) = posing.follow_hang()
                && let Some((h, g)) = garment
            {
                let gap = posing.posed_gap.as_deref().or(gap);
                show_garment(&cloth, gap, gap_map, h, g, &mut meshes);
            }
            continue;
        }
        posing.t = (posing.t + time.delta_secs() / POSE_SECONDS).min(1.0);
        let Some((body, cloth)) = posing.skinned() else {
            continue;
        };
        if let Some((_, h)) = avatars.iter().find(|a| a.0.parent() == e) {
            show_posed_avatar(&body, &posing.avatar.triangles, h, &mut meshes);
        }
        if let Some((h, g)) = garment {
            show_garment(&cloth, gap, gap_map, h, g, &mut meshes);
        }
        if posing.t >= 1.0 {
            let triangles = garment
                .map(|(_, g)| g.triangles.clone())
                .unwrap_or_default();
            posing.arrive(body, cloth, triangles);
        }
    }
}

impl Posing {
    /// Starts a move from the pose shown now to `to`: any clearing for the last pose is of no
    /// use now.
    fn start_move(&mut self, to: PoseName) {
        self.from = self.now();
        self.to = Pose::of(to);
        self.to_name = to;
        self.t = 0.0;
        self.clearing = None;
        self.cleared = false;
        self.posed_gap = None;
    }

    /// The hanging thread's latest positions of the cloth, if it sent any; once it is done,
    /// the gaps to the posed skin are kept and the clearing is over.
    fn follow_hang(&mut self) -> Option<Vec<Vec3>> {
        let (name, rx) = self.clearing.as_ref()?;
        let (mut latest, mut done) = (None, *name != self.to_name);
        for notice in rx.poll() {
            match notice {
                Notice::Working(_, cloth) => latest = Some(cloth),
                Notice::Done((cloth, gaps)) => {
                    self.posed_gap = Some(gaps);
                    latest = Some(cloth);
                    done = true;
                }
                Notice::Lost => done = true,
            }
        }
        if done {
            self.clearing = None;
            self.cleared = true;
        }
        latest
    }

    /// The avatar's and the cloth's positions in the pose shown now, by dual quaternions.
    fn skinned(&self) -> Option<(Vec<Vec3>, Vec<Vec3>)> {
        let pose = self.now();
        let p = self.posable.as_ref().ok()?;
        let body = p.rig.pose(
            &self.avatar.positions,
            &p.rig.weights,
            &pose,
            Blend::DualQuaternion,
        );
        let cloth = p
            .rig
            .pose(&self.garment, &p.garment, &pose, Blend::DualQuaternion);
        Some((body, cloth))
    }

    /// The pose reached. In the A-pose the dressed shape itself is shown, already clear.
    /// Elsewhere skinning can press cloth into the skin (a lowered arm's sleeve into the side):
    /// the dressing's recovery brings it out, then the cloth hangs from there on the posed body,
    /// its rest shape the dressed one, all on its own thread.
    fn arrive(&mut self, body: Vec<Vec3>, cloth: Vec<Vec3>, triangles: Vec<[u32; 3]>) {
        if self.to_name == PoseName::APose {
            self.cleared = true;
            return;
        }
        let body = TriMesh::new(body, self.avatar.triangles.clone());
        let garment = TriMesh::new(cloth, triangles.clone());
        let rest = TriMesh::new(self.garment.clone(), triangles);
        let cloth = self.cloth.clone();
        let hung =
            Background::spawn_or_stop(move |out| hang_posed(body, garment, rest, cloth, out));
        self.clearing = Some((self.to_name, hung));
    }
}

/// The posed avatar's positions and normals into its mesh.
fn show_posed_avatar(body: &[Vec3], triangles: &[[u32; 3]], h: &Mesh3d, meshes: &mut Assets<Mesh>) {
    let normals = crate::geom::mesh::vertex_normals(body, triangles);
    if let Some(mut mesh) = meshes.get_mut(&h.0) {
        crate::app::convert::set_positions(&mut mesh, body, &normals);
    }
}

/// The cloth skinned into a pose hung on the posed `body` (`fit::try_on::PosedHang`), its
/// positions sent after the clearing and after each frame of the drape, until the booth stops
/// listening (the visitor chose another pose) or the hang is over; the positions come back with
/// their gaps to the posed skin (nothing when nobody listens any more). In `cloth`.
pub(super) fn hang_posed(
    body: TriMesh,
    garment: TriMesh,
    rest: TriMesh,
    cloth: crate::fit::drape::DrapeParams,
    out: &crate::job::Outbox<Hung, Vec<Vec3>>,
) -> Option<Hung> {
    use crate::job::{Budget, Job, Step};
    let mut job = crate::fit::try_on::PosedHang::new(body, garment, rest, cloth);
    loop {
        match job.step(&mut Budget::units(1)) {
            Step::Working(p) => {
                if !out.send(p, job.positions()) {
                    return None;
                }
            }
            Step::Done(hung) => return Some(hung),
        }
    }
}
