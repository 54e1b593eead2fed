//! A visitor's try-on: an avatar made to the visitor's size (a size of the ANSUR II table, or
//! their own height, chest, waist and hip on top of it) — MakeHuman's body morphed to it when the
//! macro model is given, else the parametric mannequin —
//! then the garment redressed onto it, then the cloth let settle on it under its own weight
//! (`fit::drape`) —
//! one job, so the museum runs all of it off its frame and shows each stage as it lands.

use super::drape::{DrapeJob, DrapeParams, DrapeReport};
use super::redress::{Dressed, RedressError, RedressJob, RedressParams};
use crate::body::morph::MacroModel;
use crate::body::pose::{Rig, SkinWeights};
use crate::body::{BodyParams, Sex, Size, generate_body};
use crate::geom::mesh::TriMesh;
use crate::job::{Budget, Job, Progress, Step};
use glam::Vec3;

/// Who the avatar is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AvatarSpec {
    pub sex: Sex,
    pub size: Size,
    /// The visitor's own measurements (m), each replacing the size's where given.
    pub stature: Option<f32>,
    pub chest: Option<f32>,
    pub waist: Option<f32>,
    pub hip: Option<f32>,
}

impl AvatarSpec {
    pub fn of_size(sex: Sex, size: Size) -> AvatarSpec {
        AvatarSpec {
            sex,
            size,
            stature: None,
            chest: None,
            waist: None,
            hip: None,
        }
    }

    pub fn params(&self) -> BodyParams {
        let mut p = BodyParams::size(self.sex, self.size);
        if let Some(s) = self.stature {
            // Lengths follow the stature in proportion, as a taller person of the same build.
            let k = s / p.stature;
            p.stature = s;
            p.arm_length *= k;
            p.crotch_height *= k;
            p.shoulder_width *= k.sqrt();
        }
        p.chest_girth = self.chest.unwrap_or(p.chest_girth);
        p.waist_girth = self.waist.unwrap_or(p.waist_girth);
        p.hip_girth = self.hip.unwrap_or(p.hip_girth);
        p
    }
}

#[derive(Debug, thiserror::Error)]
pub enum TryOnError {
    #[error("no avatar can be made to these measurements: {0}")]
    Avatar(String),
    #[error(transparent)]
    Redress(#[from] RedressError),
}

pub struct TryOn {
    spec: AvatarSpec,
    /// MakeHuman's macro model, morphed to the visitor; `None` for the parametric mannequin.
    model: Option<std::sync::Arc<MacroModel>>,
    garment: Option<TriMesh>,
    params: RedressParams,
    avatar: Option<TriMesh>,
    redress: Option<RedressJob>,
    /// The dressed garment, while the cloth settles and the rig is made.
    dressed: Option<Dressed>,
    /// How the cloth moves (its fabric), in the drape and in a pose's hang.
    cloth: DrapeParams,
    /// How long the cloth settles after the dressing (`None`: it is not simulated).
    drape_s: Option<f32>,
    drape: Option<DrapeJob>,
    draped: Option<Result<DrapeReport, String>>,
}

/// What moving a dressed avatar into a pose needs (`body::pose`): the avatar's rig and the
/// weights the garment took from its skin.
#[derive(Clone, Debug)]
pub struct Posable {
    pub rig: Rig,
    pub garment: SkinWeights,
}

/// A finished try-on: the avatar, the garment dressed on it, and what posing them needs (or why
/// the avatar cannot be posed, in words; the dressing stands either way).
#[derive(Debug)]
pub struct TriedOn {
    pub avatar: TriMesh,
    pub dressed: Dressed,
    pub posable: Result<Posable, String>,
    /// What the drape did (`dressed` is then the cloth as it came to rest), or why the cloth
    /// could not be simulated (`dressed` is the geometric dressing); `None` with no drape asked.
    pub draped: Option<Result<DrapeReport, String>>,
    /// The cloth it was draped in (its fabric), which a hang in a pose takes too.
    pub cloth: DrapeParams,
}

/// The stage of a try-on's units while the cloth settles.
pub const DRAPING: &str = "draping";

/// The most simulated seconds a booth's cloth settles for: the drape ends once the cloth is
/// still (`DrapeJob::until_still`). The solver's tests settle MakeHuman's T-shirt within 1.2 s;
/// a loose cardigan on a smaller avatar swings at its hem for 2.5–3.5 s, and stopped at 1.5 s
/// it stood frozen in mid-swing.
pub const DRAPE_SECONDS: f32 = 3.5;

/// The stage the last unit of a try-on reports: after the dressing, the avatar rigged for posing.
pub const RIGGING: &str = "readying the poses";

impl TryOn {
    pub fn new(spec: AvatarSpec, garment: TriMesh, params: RedressParams) -> TryOn {
        TryOn {
            spec,
            model: None,
            garment: Some(garment),
            params,
            avatar: None,
            redress: None,
            dressed: None,
            cloth: DrapeParams::default(),
            drape_s: Some(DRAPE_SECONDS),
            drape: None,
            draped: None,
        }
    }

    /// How long the cloth settles after the dressing: `None` leaves the geometric dressing as
    /// it is.
    pub fn with_drape(mut self, seconds: Option<f32>) -> TryOn {
        self.drape_s = seconds;
        self
    }

    /// The cloth (its fabric) the garment drapes in, and hangs in when posed; cotton unless given.
    pub fn with_cloth(mut self, cloth: DrapeParams) -> TryOn {
        self.cloth = cloth;
        self
    }

    /// The avatar morphed from MakeHuman's base body by its macro and measure targets, solved to
    /// the visitor's measurements (`body::morph`).
    pub fn with_model(mut self, model: std::sync::Arc<MacroModel>) -> TryOn {
        self.model = Some(model);
        self
    }

    /// The avatar, once made (the first unit of work).
    pub fn avatar(&self) -> Option<&TriMesh> {
        self.avatar.as_ref()
    }

    /// The garment's vertices as they are now (before dressing starts: as given; while the
    /// cloth settles: as it moves).
    pub fn garment_positions(&self) -> Option<Vec<Vec3>> {
        if let Some(d) = &self.drape {
            return Some(d.positions());
        }
        self.redress
            .as_ref()
            .map(|r| r.garment())
            .or(self.garment.as_ref())
            .map(|g| g.positions.clone())
    }
}

impl Job for TryOn {
    type Output = Result<TriedOn, TryOnError>;
    fn step(&mut self, budget: &mut Budget) -> Step<Self::Output> {
        if self.avatar.is_none() {
            if !budget.take() {
                return Step::Working(Progress {
                    done: 0,
                    total: 1,
                    stage: "making the avatar",
                });
            }
            let p = self.spec.params();
            let t = crate::body::resize::Targets {
                stature: Some(p.stature as f64),
                chest: Some(p.chest_girth as f64),
                waist: Some(p.waist_girth as f64),
                hip: Some(p.hip_girth as f64),
            };
            let made = match self.model.take() {
                Some(model) => model
                    .fit(self.spec.sex, &t)
                    .map(|f| f.mesh)
                    .map_err(|e| e.to_string()),
                None => generate_body(p).map(|b| b.mesh).map_err(|e| e.to_string()),
            };
            match made {
                Ok(m) => self.avatar = Some(m),
                Err(e) => return Step::Done(Err(TryOnError::Avatar(e))),
            }
            let garment = self.garment.take().unwrap_or_default();
            let body = self.avatar.clone().unwrap_or_default();
            self.redress = Some(RedressJob::new(body, garment, self.params));
        }
        if self.dressed.is_none() {
            let job = self.redress.as_mut().expect("made with the avatar");
            match job.step(budget) {
                Step::Working(p) => return Step::Working(p),
                Step::Done(Err(e)) => return Step::Done(Err(TryOnError::from(e))),
                Step::Done(Ok(d)) => {
                    if let Some(seconds) = self.drape_s.take() {
                        let body = self.avatar.as_ref().expect("made first");
                        let cloth = self.cloth.clone();
                        match DrapeJob::new(d.mesh.clone(), Some(body), cloth, seconds) {
                            Ok(job) => self.drape = Some(job.until_still()),
                            Err(e) => self.draped = Some(Err(e.to_string())),
                        }
                    }
                    self.dressed = Some(d);
                }
            }
        }
        if let Some(job) = self.drape.as_mut() {
            match job.step(budget) {
                Step::Working(p) => {
                    return Step::Working(Progress {
                        stage: DRAPING,
                        ..p
                    });
                }
                Step::Done(r) => {
                    self.drape = None;
                    match r {
                        Ok(draped) => {
                            let dressed = self.dressed.as_mut().expect("dressed above");
                            dressed.gap = draped.gap;
                            dressed.mesh = draped.mesh;
                            self.draped = Some(Ok(draped.report));
                        }
                        // The geometric dressing stands; the words say why there is no drape.
                        Err(e) => self.draped = Some(Err(e.to_string())),
                    }
                }
            }
        }
        if !budget.take() {
            return Step::Working(Progress {
                done: 0,
                total: 1,
                stage: RIGGING,
            });
        }
        let avatar = self.avatar.take().unwrap_or_default();
        let dressed = self.dressed.take().expect("dressed above");
        let posable = Rig::of_body(&avatar)
            .map(|rig| Posable {
                garment: rig.weights.transfer(&avatar, &dressed.mesh),
                rig,
            })
            .map_err(|e| e.to_string());
        Step::Done(Ok(TriedOn {
            avatar,
            dressed,
            posable,
            draped: self.draped.take(),
            cloth: self.cloth.clone(),
        }))
    }
}

/// Simulated seconds the cloth hangs on a posed avatar once it is there.
pub const POSE_DRAPE_SECONDS: f32 = 1.0;

/// The stage of a posed hang's units.
pub const HANGING: &str = "hanging in the pose";

/// A dressed garment skinned into a pose, brought clear of the posed body and let hang on it,
/// its rest shape the dressed one: skinning can press cloth into the skin (a lowered arm's
/// sleeve into the side) or stretch it (a raised arm's), and the dressing's recovery then the
/// drape make it cloth again. The first unit clears it, each after is a frame of the drape; a
/// cloth the drape cannot take stays as cleared. It ends cleared again, so nothing ends under the
/// skin, with each vertex's signed distance to the posed skin.
pub struct PosedHang {
    params: DrapeParams,
    body: TriMesh,
    garment: TriMesh,
    rest: Option<TriMesh>,
    drape: Option<DrapeJob>,
}

/// What a posed hang ends with: the cloth's positions and their gaps to the posed skin.
pub type Hung = (Vec<Vec3>, Vec<f32>);

impl PosedHang {
    /// `body` and `garment` in the pose; `rest` the garment as dressed (same triangles); the
    /// cloth as `params` has it (its fabric).
    pub fn new(body: TriMesh, garment: TriMesh, rest: TriMesh, params: DrapeParams) -> PosedHang {
        PosedHang {
            params,
            body,
            garment,
            rest: Some(rest),
            drape: None,
        }
    }

    /// The cloth's positions now.
    pub fn positions(&self) -> Vec<Vec3> {
        match &self.drape {
            Some(d) => d.positions(),
            None => self.garment.positions.clone(),
        }
    }
}

impl Job for PosedHang {
    type Output = Hung;
    fn step(&mut self, budget: &mut Budget) -> Step<Hung> {
        let params = RedressParams::default();
        if let Some(rest) = self.rest.take() {
            if !budget.take() {
                self.rest = Some(rest);
                return Step::Working(Progress {
                    done: 0,
                    total: 1,
                    stage: HANGING,
                });
            }
            crate::fit::recover::clear_of_skin(&self.body, &mut self.garment, &params);
            self.drape = DrapeJob::new(
                rest,
                Some(&self.body),
                self.params.clone(),
                POSE_DRAPE_SECONDS,
            )
            .and_then(|j| j.starting_at(&self.garment.positions))
            .ok();
        }
        if let Some(job) = self.drape.as_mut() {
            match job.step(budget) {
                Step::Working(p) => {
                    return Step::Working(Progress {
                        stage: HANGING,
                        ..p
                    });
                }
                Step::Done(r) => {
                    if let Ok(draped) = r {
                        self.garment.positions = draped.mesh.positions;
                    }
                    self.drape = None;
                    crate::fit::recover::clear_of_skin(&self.body, &mut self.garment, &params);
                }
            }
        }
        let gaps = crate::geom::bvh::SignedBvh::new(&self.body).distances(&self.garment.positions);
        Step::Done((std::mem::take(&mut self.garment.positions), gaps))
    }
}
