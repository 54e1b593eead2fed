//! Redressing a garment onto a body, as a steppable job (seed 001 "Garment redressing" to
//! "Penetration recovery"): `Analysed → Sized → Positioned → Sewn → Recovered → Dressed`.
//!
//! As built: the body is measured (`body::measure`) and the garment decomposed
//! (`garment::decompose`); sizing compares shoulder width (5 %) and hip girth (3 %, the
//! garment's loop at the body's hip level, or the chest when the garment is shorter); the garment
//! is placed as one rigid piece — its shoulder points over the body's, then point-to-plane ICP of
//! its yoke onto the body's (one iteration a step; a correction over 4 cm or 8° is refused), then
//! let down until it rests on the shoulders — so the seams decomposition cut through one piece
//! stay closed by construction; sewing closes the seams between pieces that are separate in the
//! mesh (a collar band on its neckline: both sides to their midpoint, a ring neighbourhood
//! following by harmonic deformation); penetration recovery finds
//! every garment vertex nearer the skin than the offset (default 3 mm, as CLO uses) or inside
//! (BVH closest point, sign by ray parity), moves it out along the skin's normal to the offset,
//! and spreads the motion over a ring neighbourhood by harmonic (cotangent Laplacian)
//! deformation with the vertices outside it held still, so drape and wrinkles survive; rounds
//! repeat until nothing is nearer than the offset.

use super::icp::{Icp, IcpParams, Method};
use crate::body::measure::{BodyMeasurement, measure_body};
use crate::geom::bvh::SignedBvh;
use crate::geom::laplacian::Harmonic;
use crate::geom::mesh::TriMesh;
use crate::geom::slice::{Plane, slice};
use crate::job::{Budget, Job, Progress, Step};
use glam::{DVec2, Vec3};
use serde::Serialize;

#[derive(Clone, Copy, Debug)]
pub struct RedressParams {
    /// Clearance (m) every garment vertex keeps from the skin.
    pub skin_offset: f32,
    /// Rings of neighbours round the moved vertices that follow them.
    pub rings: usize,
    pub icp_iterations: usize,
    pub recovery_rounds: usize,
    /// The garment already lies where it belongs on this body (carried over by
    /// `fit::transfer`): no placement, ICP or settling, straight on to sewing and recovery.
    pub keep_placement: bool,
}

impl Default for RedressParams {
    fn default() -> Self {
        RedressParams {
            skin_offset: 0.003,
            rings: 3,
            icp_iterations: 10,
            recovery_rounds: 6,
            keep_placement: false,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    Fits,
    TooSmall,
    TooLarge,
}

#[derive(Clone, Debug, Serialize)]
pub struct Sizing {
    pub verdict: Verdict,
    pub shoulder_width_ratio: f64,
    pub hip_girth_ratio: f64,
    /// Which garment loop the hip ratio used: "hip" or "chest".
    pub girth_at: &'static str,
    /// The same in centimetres: garment minus body (the ease a tailor would name; a loose
    /// cardigan's is its style, which the ratio rule calls too large).
    pub shoulder_ease_cm: f64,
    pub girth_ease_cm: f64,
}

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

enum Stage {
    Analyse,
    Size,
    Position,
    Sew,
    Recover,
    Done,
}

pub struct RedressJob {
    body: TriMesh,
    garment: TriMesh,
    params: RedressParams,
    stage: Stage,
    measurement: Option<BodyMeasurement>,
    garment_marks: std::collections::BTreeMap<&'static str, Vec3>,
    sizing: Option<Sizing>,
    icp: Option<Icp>,
    icp_done: usize,
    /// Sewing pairs as garment vertices (the two sides of a seam between separate pieces).
    seam_pairs: Vec<(u32, u32)>,
    /// The body's closest-point tree and inside test, built once.
    near: Option<SignedBvh>,
    round: usize,
    /// The last recovery round's probe when that round moved nothing (the report's, then).
    final_probe: Option<Vec<(bool, Option<(Vec3, u32, f32)>)>>,
    before: (usize, usize),
    area_before: f64,
    times: StageTimes,
    result: Option<Dressed>,
}

impl RedressJob {
    pub fn new(body: TriMesh, garment: TriMesh, params: RedressParams) -> RedressJob {
        RedressJob {
            area_before: garment.area(),
            body,
            garment,
            params,
            stage: Stage::Analyse,
            measurement: None,
            garment_marks: Default::default(),
            sizing: None,
            icp: None,
            icp_done: 0,
            seam_pairs: Vec::new(),
            near: None,
            round: 0,
            final_probe: None,
            before: (0, 0),
            times: StageTimes::default(),
            result: None,
        }
    }

    /// The garment as it is now (it moves as the stages run).
    pub fn garment(&self) -> &TriMesh {
        &self.garment
    }

    /// What the job is doing now (its next units' work), one of [`STAGES_DOING`].
    pub fn stage_name(&self) -> &'static str {
        STAGES_DOING[match self.stage {
            Stage::Analyse => 0,
            Stage::Size => 1,
            Stage::Position => 2,
            Stage::Sew => 3,
            Stage::Recover => 4,
            Stage::Done => 5,
        }]
    }

    /// One unit of work; `Err` ends the job.
    fn advance(&mut self) -> Result<(), RedressError> {
        let t = std::time::Instant::now();
        match self.stage {
            Stage::Analyse => {
                if self.garment.triangles.is_empty() {
                    return Err(RedressError::Empty);
                }
                self.measurement = Some(measure_body(&self.body)?);
                self.near = Some(SignedBvh::new(&self.body));
                self.times.human += ms(t);
                let d = crate::garment::decompose::decompose_with(&self.garment, false)?;
                self.seam_pairs = sewing_pairs(&self.garment, &d);
                self.garment_marks = d.landmarks;
                self.times.seams += d.timings_ms.seams;
                self.times.decomposition += ms(t) - self.times.human - d.timings_ms.seams;
                self.stage = Stage::Size;
            }
            Stage::Size => {
                self.sizing = Some(self.size());
                self.times.sizing += ms(t);
                self.stage = Stage::Position;
            }
            Stage::Position if self.params.keep_placement => {
                self.before = counts(&self.probe(), self.params.skin_offset);
                self.times.position += ms(t);
                self.stage = Stage::Sew;
            }
            Stage::Position => {
                if self.icp.is_none() {
                    self.place_on_shoulders();
                    self.icp = self.torso_icp();
                }
                if let Some(icp) = self.icp.as_mut() {
                    if self.icp_done < self.params.icp_iterations {
                        icp.step(&mut Budget::units(1));
                        self.icp_done += 1;
                        self.times.position += ms(t);
                        return Ok(());
                    }
                    // ICP refines the landmark placement; a correction of more than a few
                    // centimetres or degrees means it paired cloth with the wrong skin, and the
                    // placement on the shoulders stands.
                    let tr = icp.transform();
                    if tr.translation.length() < 0.04 && tr.angle_deg() < 8.0 {
                        for p in self.garment.positions.iter_mut() {
                            *p = tr.apply(*p);
                        }
                    }
                }
                self.before = self.settle();
                self.times.position += ms(t);
                self.stage = Stage::Sew;
            }
            Stage::Sew => {
                self.sew();
                self.times.sewing += ms(t);
                self.stage = Stage::Recover;
            }
            Stage::Recover => {
                let moved = self.recover_round();
                self.round += 1;
                self.times.recover += ms(t);
                if moved == 0 || self.round >= self.params.recovery_rounds {
                    self.finish();
                    self.stage = Stage::Done;
                }
            }
            Stage::Done => {}
        }
        Ok(())
    }

    fn size(&self) -> Sizing {
        let m = self.measurement.as_ref().expect("analysed");
        let body_sw = m
            .measurements
            .get("shoulder_width_m")
            .copied()
            .unwrap_or(0.0);
        let garment_sw = match (
            self.garment_marks.get("shoulder_left"),
            self.garment_marks.get("shoulder_right"),
        ) {
            (Some(a), Some(b)) => a.distance(*b) as f64,
            _ => 0.0,
        };
        // The garment is still in its own frame: its level for a body level is as far below
        // its shoulder line as the body's level is below the body's.
        let body_sh = 0.5
            * (m.landmarks["shoulder_left"].position[1]
                + m.landmarks["shoulder_right"].position[1]);
        let garment_sh = match (
            self.garment_marks.get("shoulder_left"),
            self.garment_marks.get("shoulder_right"),
        ) {
            (Some(a), Some(b)) => 0.5 * (a.y + b.y),
            _ => self.garment.bounding_box().max.y,
        };
        let level = |k: &str| garment_sh - (body_sh - m.landmarks[k].position[1]);
        let (key, y) = if self.garment.bounding_box().min.y < level("hip") {
            ("hip", level("hip"))
        } else {
            ("chest", level("chest"))
        };
        let body_g = m.measurements[if key == "hip" {
            "hip_girth_m"
        } else {
            "chest_girth_m"
        }];
        let gb = self.garment.bounding_box();
        let axis = DVec2::new(gb.center().x as f64, gb.center().z as f64);
        let plane = Plane::horizontal(y);
        let garment_g = slice(&self.garment.positions, &self.garment.triangles, &plane)
            .iter()
            .filter(|l| l.points.len() >= 3)
            .filter(|l| {
                let xs = l.positions().map(|p| p.x as f64);
                let (lo, hi) = xs.fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x), b.max(x)));
                lo <= axis.x && axis.x <= hi
            })
            .map(|l| l.hull_perimeter(&plane))
            .fold(0.0, f64::max);
        let sw = if body_sw > 0.0 {
            garment_sw / body_sw
        } else {
            0.0
        };
        let hg = garment_g / body_g;
        let verdict = if sw < 0.95 || hg < 0.97 {
            Verdict::TooSmall
        } else if sw > 1.05 || hg > 1.03 {
            Verdict::TooLarge
        } else {
            Verdict::Fits
        };
        Sizing {
            verdict,
            shoulder_width_ratio: sw,
            hip_girth_ratio: hg,
            girth_at: key,
            shoulder_ease_cm: if body_sw > 0.0 {
                (garment_sw - body_sw) * 100.0
            } else {
                0.0
            },
            girth_ease_cm: (garment_g - body_g) * 100.0,
        }
    }

    /// Moves the garment so its shoulder points sit over the body's (midpoints matched across and
    /// front to back; the garment's shoulder line 1 cm above the body's).
    fn place_on_shoulders(&mut self) {
        let m = self.measurement.as_ref().expect("analysed");
        let mid = |a: &Vec3, b: &Vec3| (*a + *b) * 0.5;
        let body_mid = mid(
            &Vec3::from(m.landmarks["shoulder_left"].position),
            &Vec3::from(m.landmarks["shoulder_right"].position),
        );
        let (Some(a), Some(b)) = (
            self.garment_marks.get("shoulder_left"),
            self.garment_marks.get("shoulder_right"),
        ) else {
            return;
        };
        let g_mid = mid(a, b);
        let shift = Vec3::new(
            body_mid.x - g_mid.x,
            body_mid.y + 0.01 - g_mid.y,
            body_mid.z - g_mid.z,
        );
        for p in self.garment.positions.iter_mut() {
            *p += shift;
        }
    }

    /// ICP of the garment's yoke (from the armpits up, inside the armpits' span: where a jacket
    /// rests on the shoulders and the upper back) onto the body's, point to plane. Below the
    /// armpits a loose garment (an A-line Hakka jacket) does not touch the body, and pairing
    /// its hem with the hips only turns it.
    fn torso_icp(&self) -> Option<Icp> {
        let m = self.measurement.as_ref()?;
        let f = m.frame;
        let reach = f.armpit_offset_x + 0.02;
        let top = f.armpit_y + 0.5 * (m.landmarks["neck_back"].position[1] - f.armpit_y);
        let in_yoke = |p: &Vec3| {
            p.y > f.armpit_y - 0.05 && p.y < top && (p.x - f.axis[0] as f32).abs() < reach
        };
        let normals = self.body.compute_vertex_normals();
        let (target, tn): (Vec<Vec3>, Vec<Vec3>) = self
            .body
            .positions
            .iter()
            .zip(&normals)
            .filter(|(p, _)| in_yoke(p))
            .map(|(p, n)| (*p, *n))
            .unzip();
        let source: Vec<Vec3> = self
            .garment
            .positions
            .iter()
            .filter(|p| in_yoke(p))
            .step_by(2)
            .copied()
            .collect();
        Icp::new(
            &source,
            &target,
            &tn,
            IcpParams {
                method: Method::PointToPlane,
                max_distance: 0.04,
                iterations: self.params.icp_iterations,
            },
        )
        .ok()
    }

    /// Lets the garment down onto the shoulders: it is lowered by its smallest clearance above
    /// the skin offset until it rests (a vertical drop of d brings no point nearer the body than
    /// its clearance minus d, so nothing can sink in). Skipped where it already touches.
    /// Returns the penetration counts after it: (0, 0) when it settled (it stops at the offset).
    fn settle(&mut self) -> (usize, usize) {
        let probe = self.probe();
        if probe.iter().any(|p| p.0) {
            return counts(&probe, self.params.skin_offset);
        }
        let bvh = self.near.as_ref().expect("analysed").tree();
        let mut moved = false;
        for _ in 0..6 {
            // Each chunk's minimum bounds its later queries.
            let min = crate::par::map_chunks(&self.garment.positions, |c| {
                let mut m = f32::INFINITY;
                for &p in c {
                    if let Some(q) = bvh.closest_within(p, m) {
                        m = q.2;
                    }
                }
                vec![m]
            })
            .into_iter()
            .fold(f32::INFINITY, f32::min);
            let drop = min - self.params.skin_offset * 1.2;
            if !drop.is_finite() || drop < 0.0005 {
                break;
            }
            for p in self.garment.positions.iter_mut() {
                p.y -= drop;
            }
            moved = true;
        }
        // A drop leaves every vertex at least 1.2 offsets from the skin, none inside.
        if moved {
            (0, 0)
        } else {
            counts(&probe, self.params.skin_offset)
        }
    }

    /// Virtual sewing (seed 001, Fig. 21): the two sides of every seam meet at their midpoint,
    /// and a ring neighbourhood on each side follows by harmonic deformation, so the patches'
    /// shape away from the seam is kept.
    fn sew(&mut self) {
        let n = self.garment.positions.len();
        let mut target: Vec<Option<Vec3>> = vec![None; n];
        for &(a, b) in &self.seam_pairs {
            let (pa, pb) = (
                self.garment.positions[a as usize],
                self.garment.positions[b as usize],
            );
            if pa.distance(pb) < 1e-6 {
                continue;
            }
            let mid = (pa + pb) * 0.5;
            target[a as usize] = Some(mid - pa);
            target[b as usize] = Some(mid - pb);
        }
        if target.iter().all(Option::is_none) {
            return;
        }
        let moves = spread(&self.garment, &target, self.params.rings);
        for (p, d) in self.garment.positions.iter_mut().zip(moves) {
            *p += d;
        }
        // Exactly closed: every vertex sewn to others (one to many included) at their centre.
        let mut sets = crate::geom::mesh::UnionFind::new(n);
        for &(a, b) in &self.seam_pairs {
            sets.union(a as usize, b as usize);
        }
        // Ascending, so the centres (float sums) do not depend on any map's order.
        let mut members: Vec<u32> = self.seam_pairs.iter().flat_map(|&(a, b)| [a, b]).collect();
        members.sort_unstable();
        members.dedup();
        let mut groups: std::collections::BTreeMap<usize, Vec<u32>> = Default::default();
        for v in members {
            groups.entry(sets.find(v as usize)).or_default().push(v);
        }
        for g in groups.values() {
            let c = g
                .iter()
                .map(|&v| self.garment.positions[v as usize])
                .fold(Vec3::ZERO, |a, b| a + b)
                / g.len() as f32;
            for &v in g {
                self.garment.positions[v as usize] = c;
            }
        }
    }

    fn seam_gap_mm(&self) -> f64 {
        self.seam_pairs
            .iter()
            .map(|&(a, b)| {
                self.garment.positions[a as usize].distance(self.garment.positions[b as usize])
                    as f64
                    * 1000.0
            })
            .fold(0.0, f64::max)
    }

    /// For every garment vertex: inside the body?, and its closest point on the skin (point,
    /// face, distance), in parallel.
    fn probe(&self) -> Vec<(bool, Option<(Vec3, u32, f32)>)> {
        let sdf = self.near.as_ref().expect("analysed");
        crate::par::map_chunks(&self.garment.positions, |c| {
            c.iter()
                .map(|&p| match sdf.signed(p) {
                    Some((q, f, d)) => (d < 0.0, Some((q, f, d.abs()))),
                    None => (false, None),
                })
                .collect()
        })
    }

    /// How many garment edges the skin passes through (both ends may be outside), in parallel.
    fn edges_through_skin(&self) -> usize {
        let bvh = self.near.as_ref().expect("analysed").tree();
        let mut edges: Vec<crate::geom::mesh::EdgeKey> = self
            .garment
            .triangles
            .iter()
            .flat_map(|t| (0..3).map(move |k| crate::geom::mesh::edge_key(t[k], t[(k + 1) % 3])))
            .collect();
        edges.sort_unstable();
        edges.dedup();
        let pos = &self.garment.positions;
        crate::par::map_chunks(&edges, |chunk| {
            vec![
                chunk
                    .iter()
                    .filter(|&&(a, b)| bvh.segment_crossings(pos[a as usize], pos[b as usize]) > 0)
                    .count(),
            ]
        })
        .into_iter()
        .sum()
    }

    /// Pushes every vertex nearer than the offset out to it and lets its ring neighbourhood
    /// follow; returns how many vertices were pushed.
    fn recover_round(&mut self) -> usize {
        let probe = self.probe();
        let pushed = push_out(
            &self.body,
            &mut self.garment,
            &probe,
            &self.seam_pairs,
            self.params.skin_offset,
            self.params.rings,
        );
        if pushed == 0 {
            // Nothing moved: this probe is the finished garment's.
            self.final_probe = Some(probe);
        }
        pushed
    }

    fn finish(&mut self) {
        let t = &mut self.times;
        t.total =
            t.human + t.decomposition + t.seams + t.sizing + t.position + t.sewing + t.recover;
        let probe = self.final_probe.take().unwrap_or_else(|| self.probe());
        let gap: Vec<f32> = probe
            .iter()
            .map(|&(is_in, c)| {
                let d = c.map_or(f32::INFINITY, |c| c.2);
                if is_in { -d } else { d }
            })
            .collect();
        let mut sorted: Vec<f64> = gap.iter().map(|&d| d as f64 * 1000.0).collect();
        sorted.sort_by(f64::total_cmp);
        let pick = |q: f64| sorted[((sorted.len() - 1) as f64 * q) as usize];
        let after = counts(&probe, self.params.skin_offset);
        let mut mesh = self.garment.clone();
        mesh.normals = None;
        let mesh = mesh.with_vertex_normals();
        self.result = Some(Dressed {
            report: FitReport {
                fit: self.sizing.clone().expect("sized"),
                area_change_pct: 100.0 * (mesh.area() / self.area_before - 1.0),
                penetrating_vertices_before: self.before.0,
                penetrating_vertices_after: after.0,
                within_offset_before: self.before.1,
                within_offset_after: after.1,
                clearance_mm: Clearance {
                    min: pick(0.0),
                    p1: pick(0.01),
                    median: pick(0.5),
                },
                max_seam_gap_mm: self.seam_gap_mm(),
                sewing_pairs: self.seam_pairs.len(),
                recovery_rounds: self.round,
                edges_through_skin_after: self.edges_through_skin(),
                timings_ms: self.times.clone(),
            },
            mesh,
            gap,
        });
    }
}

/// (inside, nearer than `offset` or inside) counts of a probe.
fn counts(probe: &[(bool, Option<(Vec3, u32, f32)>)], offset: f32) -> (usize, usize) {
    let n_in = probe.iter().filter(|p| p.0).count();
    let n_near = probe
        .iter()
        .filter(|p| p.0 || p.1.map_or(f32::INFINITY, |c| c.2) < offset)
        .count();
    (n_in, n_near)
}

/// One round of penetration recovery: every vertex of `garment` inside `body` or nearer its
/// skin than `offset` (by `probe`, `RedressJob::probe`'s answer) pushed out along the skin's
/// normal to a little beyond the offset, a seam's two sides together, and a ring
/// neighbourhood of `rings` edges round them following; returns how many were pushed.
fn push_out(
    body: &TriMesh,
    garment: &mut TriMesh,
    probe: &[(bool, Option<(Vec3, u32, f32)>)],
    seam_pairs: &[(u32, u32)],
    offset: f32,
    rings: usize,
) -> usize {
    let mut push: Vec<Option<Vec3>> = vec![None; garment.positions.len()];
    for (v, &p) in garment.positions.iter().enumerate() {
        let (is_in, Some((q, f, d))) = probe[v] else {
            continue;
        };
        if is_in || d < offset {
            let n = body.face_normal(f as usize);
            // A little beyond the offset, so the smoothing does not pull it back under.
            push[v] = Some(q + n * (offset * 1.2) - p);
        }
    }
    // A seam's two sides move together, so recovery never opens what sewing closed.
    for &(a, b) in seam_pairs {
        let (da, db) = (push[a as usize], push[b as usize]);
        let d = match (da, db) {
            (Some(x), Some(y)) => Some(if x.length() > y.length() { x } else { y }),
            (Some(x), None) | (None, Some(x)) => Some(x),
            _ => None,
        };
        push[a as usize] = d;
        push[b as usize] = d;
    }
    let pushed = push.iter().filter(|p| p.is_some()).count();
    if pushed == 0 {
        return 0;
    }
    let moves = spread(garment, &push, rings);
    for (p, d) in garment.positions.iter_mut().zip(moves) {
        *p += d;
    }
    pushed
}

/// A garment moved with its body (a posed avatar's cardigan) brought clear of the skin again:
/// the dressing's recovery rounds (`push_out`), at most `rounds`, with the default offset and
/// rings. Returns how many vertices were inside or nearer than the offset before, and after.
pub fn clear_of_skin(body: &TriMesh, garment: &mut TriMesh, rounds: usize) -> (usize, usize) {
    let p = RedressParams::default();
    let sdf = SignedBvh::new(body);
    let probe = |g: &TriMesh| -> Vec<(bool, Option<(Vec3, u32, f32)>)> {
        crate::par::map_chunks(&g.positions, |c| {
            c.iter()
                .map(|&q| match sdf.signed(q) {
                    Some((c, f, d)) => (d < 0.0, Some((c, f, d.abs()))),
                    None => (false, None),
                })
                .collect()
        })
    };
    let close = |pr: &[(bool, Option<(Vec3, u32, f32)>)]| {
        pr.iter()
            .filter(|(inside, c)| *inside || c.is_some_and(|c| c.2 < p.skin_offset))
            .count()
    };
    let first = probe(garment);
    let before = close(&first);
    let mut pr = first;
    for _ in 0..rounds {
        if push_out(body, garment, &pr, &[], p.skin_offset, p.rings) == 0 {
            break;
        }
        pr = probe(garment);
    }
    (before, close(&pr))
}

/// Displacements for every vertex: the given ones as they are, a ring neighbourhood of
/// `rings` edges round them following by harmonic deformation, the rest still.
fn spread(g: &TriMesh, given: &[Option<Vec3>], rings: usize) -> Vec<Vec3> {
    let n = g.positions.len();
    let mut nbrs: Vec<Vec<u32>> = vec![Vec::new(); n];
    for t in &g.triangles {
        for k in 0..3 {
            nbrs[t[k] as usize].push(t[(k + 1) % 3]);
            nbrs[t[(k + 1) % 3] as usize].push(t[k]);
        }
    }
    let mut ring = vec![usize::MAX; n];
    let mut frontier: Vec<u32> = (0..n as u32)
        .filter(|&v| given[v as usize].is_some())
        .collect();
    for &v in &frontier {
        ring[v as usize] = 0;
    }
    for r in 1..=rings {
        let mut next = Vec::new();
        for &v in &frontier {
            for &w in &nbrs[v as usize] {
                if ring[w as usize] == usize::MAX {
                    ring[w as usize] = r;
                    next.push(w);
                }
            }
        }
        frontier = next;
    }
    let fixed: Vec<u32> = (0..n as u32)
        .filter(|&v| ring[v as usize] == 0 || ring[v as usize] == usize::MAX)
        .collect();
    match Harmonic::new(g, &fixed) {
        Ok(h) => h.solve(|v| given[v as usize].unwrap_or(Vec3::ZERO)),
        // A piece with no still vertex (a small trim wholly moved): move what was given.
        Err(_) => given.iter().map(|p| p.unwrap_or(Vec3::ZERO)).collect(),
    }
}

/// The decomposition's sewing pairs as pairs of distinct garment vertices: where a seam joins
/// pieces that are separate in the garment's mesh (a collar band on its neckline). Seams that
/// decomposition cut through one piece are closed by construction (both sides are one vertex
/// of the garment) and need no sewing.
fn sewing_pairs(g: &TriMesh, d: &crate::garment::decompose::Decomposition) -> Vec<(u32, u32)> {
    let tree = crate::geom::kdtree::KdTree::new(&g.positions);
    let find = |p: Vec3| tree.nearest(p, 1e-5).map(|(i, _)| i);
    let patch = |name: &str| d.patches.iter().find(|p| p.name == name);
    let mut out = Vec::new();
    for s in &d.seams {
        let (Some(pa), Some(pb)) = (patch(s.a), patch(s.b)) else {
            continue;
        };
        for &(i, j) in &s.pairs {
            let (Some(a), Some(b)) = (
                find(pa.mesh.positions[i as usize]),
                find(pb.mesh.positions[j as usize]),
            ) else {
                continue;
            };
            if a != b {
                out.push((a.min(b), a.max(b)));
            }
        }
    }
    out.sort_unstable();
    out.dedup();
    out
}

fn ms(t: std::time::Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

impl Job for RedressJob {
    type Output = Result<Dressed, RedressError>;
    fn step(&mut self, budget: &mut Budget) -> Step<Self::Output> {
        loop {
            if let Stage::Done = self.stage {
                return Step::Done(self.result.take().ok_or(RedressError::Empty));
            }
            if !budget.take() {
                return Step::Working(Progress {
                    done: match self.stage {
                        Stage::Analyse => 0,
                        Stage::Size => 1,
                        Stage::Position => 2 + self.icp_done as u64,
                        Stage::Sew => 2 + self.params.icp_iterations as u64,
                        Stage::Recover => 3 + self.params.icp_iterations as u64 + self.round as u64,
                        Stage::Done => 0,
                    },
                    total: 3 + (self.params.icp_iterations + self.params.recovery_rounds) as u64,
                    stage: self.stage_name(),
                });
            }
            if let Err(e) = self.advance() {
                self.stage = Stage::Done;
                return Step::Done(Err(e));
            }
        }
    }
}
