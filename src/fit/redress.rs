//! Redressing a garment onto a body, as a steppable job (seed 001 "Garment redressing" to
//! "Penetration recovery"): `Analysed → Sized → Positioned → Sewn → Recovered → Dressed`.
//!
//! This file keeps the state machine and the report; each stage's work is in its own file:
//! analysing is `body::measure` and `garment::decompose`, then [`super::size`] (the fit check),
//! [`super::place`] (on the shoulders, ICP of the yoke, settling), [`super::sew`] (the seam
//! pairs closed) and [`super::recover`] (penetration recovery to the skin offset). Each state
//! owns what the stages before it produced.

use super::recover::{SkinPoint, UnderSkin, edges_through_skin, probe, push_out};
use super::{place, sew};
use crate::body::measure::{BodyMeasurement, measure_body};
use crate::geom::bvh::SignedBvh;
use crate::geom::icp::Icp;
use crate::geom::mesh::TriMesh;
use crate::job::{Budget, Job, Progress, Step};
use glam::Vec3;
use serde::Serialize;

pub use super::params::RedressParams;
pub use super::size::{Sizing, Verdict};

#[derive(Clone, Debug, Default, Serialize)]
pub struct Clearance {
    pub min: f64,
    pub p1: f64,
    pub median: f64,
}

/// Milliseconds per stage, named as seed 001's timing table: human segmentation (measuring),
/// garment decomposition, seam generation, patch positioning, penetration correction; and the
/// sizing check.
#[derive(Clone, Debug, Default, Serialize)]
pub struct StageTimes {
    #[serde(rename = "HS")]
    pub human: f64,
    #[serde(rename = "GD")]
    pub decomposition: f64,
    #[serde(rename = "SG")]
    pub seams: f64,
    pub sizing: f64,
    #[serde(rename = "PP")]
    pub position: f64,
    #[serde(rename = "VS")]
    pub sewing: f64,
    #[serde(rename = "PC")]
    pub recover: f64,
    pub total: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct FitReport {
    pub fit: Sizing,
    pub area_change_pct: f64,
    pub penetrating_vertices_before: usize,
    pub penetrating_vertices_after: usize,
    /// Garment vertices nearer the skin than the offset, before and after.
    pub within_offset_before: usize,
    pub within_offset_after: usize,
    pub clearance_mm: Clearance,
    /// The widest gap left between the two sides of a seam (mm), and how many sewing pairs
    /// there were (pairs of distinct garment vertices: separate pieces such as a collar band).
    pub max_seam_gap_mm: f64,
    pub sewing_pairs: usize,
    pub recovery_rounds: usize,
    /// Garment edges the skin passes through at the end although both their ends are outside
    /// (a bony part poking between vertices, a chord across an elbow): what the vertex counts
    /// cannot see. Not yet repaired (seed 001's triangle subdivision is still to come).
    pub edges_through_skin_after: usize,
    pub timings_ms: StageTimes,
}

#[derive(Clone, Debug)]
pub struct Dressed {
    pub mesh: TriMesh,
    /// Clearance (m) of each garment vertex from the skin (negative inside).
    pub gap: Vec<f32>,
    pub report: FitReport,
}

#[derive(Debug, thiserror::Error)]
pub enum RedressError {
    #[error("the body could not be measured: {0}")]
    Body(#[from] crate::body::measure::MeasureError),
    #[error("the garment could not be decomposed: {0}")]
    Garment(#[from] crate::garment::decompose::DecomposeError),
    #[error("the garment has no faces")]
    Empty,
}

/// The work of each stage, as progress reports name it.
pub const STAGES_DOING: [&str; 6] = [
    "analysing",
    "sizing",
    "positioning",
    "sewing",
    "recovering",
    "dressed",
];
/// The stage reached when each is done: the states an entity passes through (as components in
/// the museum).
pub const STAGES_DONE: [&str; 6] = [
    "Analysed",
    "Sized",
    "Positioned",
    "Sewn",
    "Recovered",
    "Dressed",
];

/// What analysing produced: the body's measurement and closest-point tree, the garment's
/// landmarks and its sewing pairs.
struct Analysed {
    measurement: BodyMeasurement,
    skin: SignedBvh,
    marks: std::collections::BTreeMap<&'static str, Vec3>,
    /// Sewing pairs as garment vertices (the two sides of a seam between separate pieces).
    seam_pairs: Vec<(u32, u32)>,
}

struct Sized {
    analysed: Analysed,
    sizing: Sizing,
}

/// Placed on the body, with the counts under the skin before sewing and recovery.
struct Placed {
    sized: Sized,
    before: UnderSkin,
}

/// Where the job is; each state owns what the stages before it produced.
enum Stage {
    Analyse,
    Size(Analysed),
    /// `icp` is `None` until the first unit places the garment on the shoulders.
    Position {
        sized: Sized,
        icp: Option<Icp>,
        done: usize,
    },
    Sew(Placed),
    Recover {
        placed: Placed,
        round: usize,
    },
    Finished(Box<Dressed>),
    Done,
}

impl Stage {
    fn index(&self) -> usize {
        match self {
            Stage::Analyse => 0,
            Stage::Size(_) => 1,
            Stage::Position { .. } => 2,
            Stage::Sew(_) => 3,
            Stage::Recover { .. } => 4,
            Stage::Finished(_) | Stage::Done => 5,
        }
    }
}

pub struct RedressJob {
    body: TriMesh,
    garment: TriMesh,
    params: RedressParams,
    stage: Stage,
    area_before: f64,
    times: StageTimes,
}

impl RedressJob {
    pub fn new(body: TriMesh, garment: TriMesh, params: RedressParams) -> RedressJob {
        RedressJob {
            area_before: garment.area(),
            body,
            garment,
            params,
            stage: Stage::Analyse,
            times: StageTimes::default(),
        }
    }

    /// The garment as it is now (it moves as the stages run).
    pub fn garment(&self) -> &TriMesh {
        &self.garment
    }

    /// What the job is doing now (its next units' work), one of [`STAGES_DOING`].
    pub fn stage_name(&self) -> &'static str {
        STAGES_DOING[self.stage.index()]
    }

    /// One unit of work; `Err` ends the job.
    fn advance(&mut self) -> Result<(), RedressError> {
        let t = crate::clock::Stopwatch::start();
        let p = self.params;
        self.stage = match std::mem::replace(&mut self.stage, Stage::Done) {
            Stage::Analyse => {
                if self.garment.triangles.is_empty() {
                    return Err(RedressError::Empty);
                }
                let measurement = measure_body(&self.body)?;
                let skin = SignedBvh::new(&self.body);
                self.times.human += t.ms();
                let d = crate::garment::decompose::decompose_with(&self.garment, false)?;
                let seam_pairs = sew::sewing_pairs(&self.garment, &d);
                self.times.seams += d.timings_ms.seams;
                self.times.decomposition += t.ms() - self.times.human - d.timings_ms.seams;
                Stage::Size(Analysed {
                    measurement,
                    skin,
                    marks: d.landmarks,
                    seam_pairs,
                })
            }
            Stage::Size(analysed) => {
                let sizing =
                    super::size::size(&analysed.measurement, &self.garment, &analysed.marks);
                self.times.sizing += t.ms();
                Stage::Position {
                    sized: Sized { analysed, sizing },
                    icp: None,
                    done: 0,
                }
            }
            Stage::Position { sized, .. } if p.keep_placement => {
                let pr = probe(&sized.analysed.skin, &self.garment.positions);
                let before = UnderSkin::count(&pr, p.skin_offset);
                self.times.position += t.ms();
                Stage::Sew(Placed { sized, before })
            }
            Stage::Position {
                sized,
                mut icp,
                mut done,
            } => {
                let a = &sized.analysed;
                if icp.is_none() {
                    place::on_shoulders(&a.measurement, &a.marks, &mut self.garment);
                    icp = place::yoke_icp(&a.measurement, &self.body, &self.garment, &p);
                }
                let stepped = match icp.as_mut() {
                    Some(icp) if done < p.icp_iterations => {
                        icp.step(&mut Budget::units(1));
                        done += 1;
                        true
                    }
                    _ => false,
                };
                if stepped {
                    self.times.position += t.ms();
                    Stage::Position { sized, icp, done }
                } else {
                    if let Some(icp) = &icp {
                        place::accept_icp(icp, &mut self.garment, &p);
                    }
                    let before = place::settle(&a.skin, &mut self.garment, &p);
                    self.times.position += t.ms();
                    Stage::Sew(Placed { sized, before })
                }
            }
            Stage::Sew(placed) => {
                sew::sew(
                    &mut self.garment,
                    &placed.sized.analysed.seam_pairs,
                    p.rings,
                );
                self.times.sewing += t.ms();
                Stage::Recover { placed, round: 0 }
            }
            Stage::Recover { placed, round } => {
                let a = &placed.sized.analysed;
                let pr = probe(&a.skin, &self.garment.positions);
                let moved = push_out(&self.body, &mut self.garment, &pr, &a.seam_pairs, &p);
                let round = round + 1;
                self.times.recover += t.ms();
                if moved == 0 || round >= p.recovery_rounds {
                    // Nothing moved: this probe is the finished garment's.
                    let last = (moved == 0).then_some(pr);
                    Stage::Finished(Box::new(self.finish(placed, round, last)))
                } else {
                    Stage::Recover { placed, round }
                }
            }
            done @ (Stage::Finished(_) | Stage::Done) => done,
        };
        Ok(())
    }

    fn finish(&mut self, placed: Placed, rounds: usize, last: Option<Vec<SkinPoint>>) -> Dressed {
        let t = &mut self.times;
        t.total =
            t.human + t.decomposition + t.seams + t.sizing + t.position + t.sewing + t.recover;
        let a = &placed.sized.analysed;
        let pr = last.unwrap_or_else(|| probe(&a.skin, &self.garment.positions));
        let gap: Vec<f32> = pr.iter().map(SkinPoint::clearance).collect();
        let mut sorted: Vec<f64> = gap.iter().map(|&d| d as f64 * 1000.0).collect();
        sorted.sort_by(f64::total_cmp);
        let pick = |q: f64| sorted[((sorted.len() - 1) as f64 * q) as usize];
        let after = UnderSkin::count(&pr, self.params.skin_offset);
        let mut mesh = self.garment.clone();
        mesh.normals = None;
        let mesh = mesh.with_vertex_normals();
        Dressed {
            report: FitReport {
                area_change_pct: 100.0 * (mesh.area() / self.area_before - 1.0),
                penetrating_vertices_before: placed.before.inside,
                penetrating_vertices_after: after.inside,
                within_offset_before: placed.before.within_offset,
                within_offset_after: after.within_offset,
                clearance_mm: Clearance {
                    min: pick(0.0),
                    p1: pick(0.01),
                    median: pick(0.5),
                },
                max_seam_gap_mm: sew::max_seam_gap_mm(&self.garment, &a.seam_pairs),
                sewing_pairs: a.seam_pairs.len(),
                recovery_rounds: rounds,
                edges_through_skin_after: edges_through_skin(&a.skin, &self.garment),
                timings_ms: self.times.clone(),
                fit: placed.sized.sizing,
            },
            mesh,
            gap,
        }
    }

    fn progress(&self) -> Progress {
        let iterations = self.params.icp_iterations as u64;
        Progress {
            done: match &self.stage {
                Stage::Analyse => 0,
                Stage::Size(_) => 1,
                Stage::Position { done, .. } => 2 + *done as u64,
                Stage::Sew(_) => 2 + iterations,
                Stage::Recover { round, .. } => 3 + iterations + *round as u64,
                Stage::Finished(_) | Stage::Done => 0,
            },
            total: 3 + iterations + self.params.recovery_rounds as u64,
            stage: self.stage_name(),
        }
    }
}

impl Job for RedressJob {
    type Output = Result<Dressed, RedressError>;
    fn step(&mut self, budget: &mut Budget) -> Step<Self::Output> {
        loop {
            match std::mem::replace(&mut self.stage, Stage::Done) {
                Stage::Finished(d) => return Step::Done(Ok(*d)),
                Stage::Done => return Step::Done(Err(RedressError::Empty)),
                other => self.stage = other,
            }
            if !budget.take() {
                return Step::Working(self.progress());
            }
            if let Err(e) = self.advance() {
                self.stage = Stage::Done;
                return Step::Done(Err(e));
            }
        }
    }
}
