//! The drape as a steppable job (a frame a unit) and its report: stretch, contact, how far it fell and whether it settled.

use super::*;

#[derive(Clone, Debug, Default, Serialize)]
pub struct Spread {
    pub mean: f64,
    pub p95: f64,
    pub max: f64,
}

#[derive(Clone, Debug, Default, Serialize)]
pub struct FrameTimes {
    pub median: f64,
    pub p95: f64,
}

#[derive(Clone, Debug, Default, Serialize)]
pub struct BeforeAfter {
    pub before: f64,
    pub after: f64,
}

/// What a drape did.
#[derive(Clone, Debug, Serialize)]
pub struct DrapeReport {
    pub vertices: usize,
    pub frames: usize,
    pub ms_per_frame: FrameTimes,
    /// Garment vertices inside the body at the end (signed distance).
    pub vertices_inside_after: usize,
    /// The deepest any vertex was inside the body at any frame after the tenth (mm).
    pub deepest_inside_mm: f64,
    pub self_intersections_before: usize,
    pub self_intersections_after: usize,
    /// Vertices held off another layer of the cloth at the end (cloth against cloth).
    pub layer_contacts: usize,
    /// |length / rest length − 1| over the edges, in per cent.
    pub stretch_pct: Spread,
    /// Simulated seconds until no vertex moved faster than 1 cm/s on average over a tenth of a
    /// second (and none did again); `None` when it was still moving at the end.
    pub settled_after_s: Option<f64>,
    /// The fastest vertex at the end (mm/s), and the 99th percentile of the speeds.
    pub speed_at_end_mm_s: Spread,
    /// How far the garment's centroid came down (mm).
    pub centroid_drop_mm: f64,
    /// Mean signed distance of the garment's vertices from the skin (mm).
    pub mean_gap_mm: BeforeAfter,
    pub fabric: String,
    pub rest: RestShape,
    /// What was left out or mended to make the garment simulable.
    pub repairs: Vec<String>,
}

/// A draped garment: the mesh as it came to rest, and the report.
#[derive(Clone, Debug)]
pub struct Draped {
    pub mesh: TriMesh,
    pub report: DrapeReport,
    /// Each vertex's signed distance to the body's skin at the end (m; empty with no body).
    pub gap: Vec<f32>,
}

/// Settled: no vertex faster than this (m/s), on average over [`SETTLE_WINDOW`] frames (the
/// solver's own tremble about its rest, a few mm/s from substep to substep, averages out; a
/// garment still sliding or swinging does not).
pub const SETTLED_SPEED: f32 = 0.01;
pub const SETTLE_WINDOW: usize = 6;

/// A drape as a job: one frame a unit, `frames` in all.
pub struct DrapeJob {
    pub(super) garment: TriMesh,
    pub(super) cloth: Cloth,
    pub(super) body: Option<BodyContact>,
    pub(super) params: DrapeParams,
    pub(super) frames: usize,
    pub(super) frame: usize,
    pub(super) ms: Vec<f64>,
    pub(super) deepest_after_10: f32,
    pub(super) last_moving: Option<usize>,
    /// The last frame a settling window ended.
    pub(super) last_check: usize,
    /// The positions at the start of the current settling window.
    pub(super) window_start: Vec<Vec3>,
    pub(super) gap_before: f64,
    pub(super) centroid_before: Vec3,
    pub(super) intersections_before: usize,
    /// End as soon as the cloth is still ([`DrapeJob::until_still`]).
    pub(super) stop_when_still: bool,
}

/// Self-intersecting pairs are counted up to this many.
pub(super) const INTERSECTION_LIMIT: usize = 100_000;

impl DrapeJob {
    /// A drape of `garment` on `body` (none: in free fall, or hung from pins) for `seconds`.
    pub fn new(
        garment: TriMesh,
        body: Option<&TriMesh>,
        params: DrapeParams,
        seconds: f32,
    ) -> Result<DrapeJob, DrapeError> {
        if !(seconds.is_finite() && seconds > 0.0 && seconds <= 600.0) {
            return Err(DrapeError::Params(format!(
                "{seconds} s of simulation; give 0–600 s"
            )));
        }
        let cloth = Cloth::new(&garment, &params)?;
        let body = body.map(|b| BodyContact::new(b, garment.positions.len()));
        let gap_before = body
            .as_ref()
            .map_or(0.0, |b| mean_gap_mm(b.skin(), &garment.positions));
        let simulated = TriMesh::new(garment.positions.clone(), cloth.triangles.clone());
        Ok(DrapeJob {
            frames: (seconds * params.fps).round().max(1.0) as usize,
            centroid_before: centroid(&garment.positions),
            intersections_before: crate::geom::intersect::self_intersections(
                &simulated,
                INTERSECTION_LIMIT,
            )
            .len(),
            garment,
            cloth,
            body,
            params,
            frame: 0,
            ms: Vec::new(),
            deepest_after_10: 0.0,
            last_moving: None,
            window_start: Vec::new(),
            last_check: 0,
            gap_before,
            stop_when_still: false,
        })
    }

    /// The same drape, ended as soon as the cloth is still (two settling windows running with
    /// no vertex faster than [`SETTLED_SPEED`]), its seconds then the most it may take: a
    /// garment hung to be stored need not be simulated past its rest.
    pub fn until_still(mut self) -> DrapeJob {
        self.stop_when_still = true;
        self
    }

    /// Whether the last two settling windows were still.
    fn still(&self) -> bool {
        self.last_check >= 2 * SETTLE_WINDOW
            && self
                .last_moving
                .is_none_or(|m| m + 2 * SETTLE_WINDOW <= self.last_check)
    }

    /// The same drape started from `positions` instead of the garment's own (which stay its
    /// rest shape): the dressing skinned into a pose, relaxing on the posed body. The report's
    /// "before" figures are then the start's.
    pub fn starting_at(mut self, positions: &[Vec3]) -> Result<DrapeJob, DrapeError> {
        self.cloth.place(positions)?;
        let start = self.cloth.positions();
        self.centroid_before = centroid(&start);
        if let Some(b) = &self.body {
            self.gap_before = mean_gap_mm(b.skin(), &start);
        }
        let simulated = TriMesh::new(start, self.cloth.triangles.clone());
        self.intersections_before =
            crate::geom::intersect::self_intersections(&simulated, INTERSECTION_LIMIT).len();
        Ok(self)
    }

    /// The cloth, to pin vertices before the first step or to look at it while it moves.
    pub fn cloth_mut(&mut self) -> &mut Cloth {
        &mut self.cloth
    }

    pub fn cloth(&self) -> &Cloth {
        &self.cloth
    }

    /// The garment's vertices as they are now.
    pub fn positions(&self) -> Vec<Vec3> {
        self.cloth.positions()
    }

    pub(super) fn advance(&mut self) -> Result<(), DrapeError> {
        let t = crate::clock::Stopwatch::start();
        self.cloth
            .frame(self.body.as_mut(), &self.params, self.frame)?;
        self.ms.push(t.ms());
        if let Some(b) = &self.body {
            // The refresh saw the state the last frame left.
            if self.frame > 10 {
                self.deepest_after_10 = self.deepest_after_10.max(b.deepest_inside);
            }
        }
        if self.frame.is_multiple_of(SETTLE_WINDOW) {
            let now = self.cloth.positions();
            if !self.window_start.is_empty() {
                let seconds = SETTLE_WINDOW as f32 / self.params.fps;
                let fastest = now
                    .iter()
                    .zip(&self.window_start)
                    .map(|(a, b)| a.distance(*b))
                    .fold(0.0f32, f32::max)
                    / seconds;
                if fastest >= SETTLED_SPEED {
                    self.last_moving = Some(self.frame);
                }
                self.last_check = self.frame;
            }
            self.window_start = now;
        }
        self.frame += 1;
        Ok(())
    }

    pub(super) fn finish(&mut self) -> Draped {
        let x = self.cloth.positions().to_vec();
        let mut mesh = self.garment.clone();
        mesh.positions = x.clone();
        mesh.normals = None;
        let mesh = mesh.with_vertex_normals();
        let gap = self
            .body
            .as_ref()
            .map_or_else(Vec::new, |b| b.skin().distances(&x));
        let inside = gap.iter().filter(|&&d| d < 0.0).count();
        let deepest_now = gap.iter().fold(0.0f32, |m, &d| m.max(-d));
        let gap_after = if self.body.is_some() {
            mean_mm(&gap)
        } else {
            0.0
        };
        if self.frame > 10 {
            self.deepest_after_10 = self.deepest_after_10.max(deepest_now);
        }
        let mut strain: Vec<f64> = self
            .cloth
            .strains()
            .iter()
            .map(|s| s.abs() as f64 * 100.0)
            .collect();
        strain.sort_by(f64::total_cmp);
        let q = |v: &[f64], f: f64| {
            if v.is_empty() {
                0.0
            } else {
                v[((v.len() - 1) as f64 * f).round() as usize]
            }
        };
        let mut ms = self.ms.clone();
        ms.sort_by(f64::total_cmp);
        let dt = 1.0 / self.params.fps as f64;
        let simulated = TriMesh::new(x.clone(), self.cloth.triangles.clone());
        Draped {
            report: DrapeReport {
                vertices: x.len(),
                frames: self.frame,
                ms_per_frame: FrameTimes {
                    median: q(&ms, 0.5),
                    p95: q(&ms, 0.95),
                },
                vertices_inside_after: inside,
                deepest_inside_mm: self.deepest_after_10 as f64 * 1000.0,
                self_intersections_before: self.intersections_before,
                self_intersections_after: crate::geom::intersect::self_intersections(
                    &simulated,
                    INTERSECTION_LIMIT,
                )
                .len(),
                layer_contacts: self.cloth.layer_contacts(),
                stretch_pct: Spread {
                    mean: strain.iter().sum::<f64>() / strain.len().max(1) as f64,
                    p95: q(&strain, 0.95),
                    max: strain.last().copied().unwrap_or(0.0),
                },
                // Settled when a still window followed the last moving one: at the end of the
                // last moving window.
                settled_after_s: match self.last_moving {
                    None if self.last_check > 0 => Some(0.0),
                    None => None,
                    Some(f) if f < self.last_check => Some(f as f64 * dt),
                    Some(_) => None,
                },
                speed_at_end_mm_s: {
                    let mut v: Vec<f64> = self
                        .cloth
                        .velocities()
                        .iter()
                        .map(|v| v.length() as f64 * 1000.0)
                        .collect();
                    v.sort_by(f64::total_cmp);
                    Spread {
                        mean: v.iter().sum::<f64>() / v.len().max(1) as f64,
                        p95: q(&v, 0.99),
                        max: v.last().copied().unwrap_or(0.0),
                    }
                },
                centroid_drop_mm: (self.centroid_before.y - centroid(&x).y) as f64 * 1000.0,
                mean_gap_mm: BeforeAfter {
                    before: self.gap_before,
                    after: gap_after,
                },
                fabric: self.params.fabric.name.clone(),
                rest: self.params.rest,
                repairs: self.cloth.repairs.clone(),
            },
            mesh,
            gap,
        }
    }
}

pub(super) fn centroid(x: &[Vec3]) -> Vec3 {
    x.iter().fold(Vec3::ZERO, |a, &b| a + b) / x.len().max(1) as f32
}

/// Mean signed distance of `x` from the skin (mm).
pub(super) fn mean_gap_mm(skin: &SignedBvh, x: &[Vec3]) -> f64 {
    mean_mm(&skin.distances(x))
}

/// The mean of the finite distances `d` (m), in mm.
pub(super) fn mean_mm(d: &[f32]) -> f64 {
    d.iter()
        .filter(|d| d.is_finite())
        .map(|&d| d as f64)
        .sum::<f64>()
        / d.len().max(1) as f64
        * 1000.0
}

impl Job for DrapeJob {
    type Output = Result<Draped, DrapeError>;
    fn step(&mut self, budget: &mut Budget) -> Step<Self::Output> {
        while self.frame < self.frames {
            if !budget.take() {
                return Step::Working(Progress {
                    done: self.frame as u64,
                    total: self.frames as u64,
                    stage: "draping",
                });
            }
            if let Err(e) = self.advance() {
                self.frame = self.frames;
                return Step::Done(Err(e));
            }
            if self.stop_when_still && self.still() {
                self.frames = self.frame;
            }
        }
        Step::Done(Ok(self.finish()))
    }
}
