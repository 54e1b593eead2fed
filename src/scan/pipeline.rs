//! From frames to a mesh, as a job (one frame per unit of work, so the scanner desk shows the
//! model growing while the table turns): each frame filtered (bilateral), the object segmented
//! (seed 002: a depth window of ±T around the depth at the centre of the view, grown from the
//! central ninth over neighbours of similar depth, and the table top cut away), back-projected
//! with normals, its pose from the table angle (optionally refined by point-to-plane ICP against
//! the model so far), and fused into the TSDF; at the end marching cubes and cleaning. The coarse cloud
//! (every few pixels of every frame, in the model's frame) is the real-time view of seed 000's
//! Table 1; the fused mesh is the offline result.

use super::depth::{DepthFrame, Intrinsics};
use super::filter::{Bilateral, bilateral};
use super::sources::{Captured, FrameSource, SourceError};
use super::tsdf::{DepthMetres, Tsdf, TsdfParams, clean};
use crate::geom::icp::{Icp, IcpParams, Method, Rigid};
use crate::geom::mesh::TriMesh;
use crate::job::{Budget, Job, Progress, Step};
use glam::{DMat4, DVec3, Vec3};
use serde::Serialize;

#[derive(Clone, Copy, Debug)]
pub struct Segmentation {
    /// The depth window around the centre's depth (m): seed 002's T.
    pub window: f32,
    /// Neighbours closer in depth than this (m) belong to the same region.
    pub step: f32,
    /// Points lower than this above the table top (m) are the table, not the object; `None`
    /// where the source has no table (recorded datasets).
    pub above_table: Option<f32>,
}

impl Default for Segmentation {
    fn default() -> Self {
        Segmentation {
            window: 0.6,
            step: 0.03,
            above_table: Some(0.004),
        }
    }
}

#[derive(Clone, Copy, Debug)]
pub struct ScanParams {
    /// `None` with `--raw`.
    pub filter: Option<Bilateral>,
    pub segment: Option<Segmentation>,
    pub tsdf: TsdfParams,
    /// Refine each frame's pose by ICP against the model so far. Off by default: with the
    /// table's angle known, ICP against a partial model of one side does more harm than the
    /// wobble it corrects (on the simulated rig: 1.6 mm mean error without, 5.4 mm with).
    pub register: bool,
    /// Every `cloud_stride`-th pixel of every row and column goes into the coarse cloud.
    pub cloud_stride: usize,
    /// Holes with at most this many rim edges are closed in the final mesh.
    pub max_hole_edges: usize,
    /// The cloud written is every pixel with a depth, back-projected (the raw scan a curator
    /// compares with another tool's), instead of the coarse cloud (every `cloud_stride`-th
    /// pixel with a surface normal).
    pub every_point: bool,
}

impl Default for ScanParams {
    fn default() -> Self {
        ScanParams {
            filter: Some(Bilateral::default()),
            segment: Some(Segmentation::default()),
            tsdf: TsdfParams::default(),
            register: false,
            cloud_stride: 4,
            max_hole_edges: 200,
            every_point: false,
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum ScanError {
    #[error(transparent)]
    Source(#[from] SourceError),
    #[error(
        "frame {0} has no camera pose and no table angle, so its place in the model is unknown; scan on the turntable, or give the recording its poses (trajectory.log beside Redwood frames, groundtruth.txt beside TUM ones)"
    )]
    NoPose(String),
    #[error(
        "no frame saw anything to scan (is the object on the table and within {0:.1} m of the camera?)"
    )]
    Empty(f32),
    /// The frame hook refused a frame (it could not be recorded), in its own words.
    #[error("{0}")]
    Kept(String),
}

/// What happened to one frame.
#[derive(Clone, Debug, Serialize)]
pub struct FrameReport {
    pub name: String,
    pub valid_pixels: usize,
    pub object_pixels: usize,
    /// How far ICP moved the frame from the pose it came with (m and degrees).
    pub icp_shift_m: f64,
    pub icp_turn_deg: f64,
    pub icp_fitness: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct ScanResult {
    #[serde(skip)]
    pub mesh: TriMesh,
    #[serde(skip)]
    pub cloud: Vec<Vec3>,
    pub frames: Vec<FrameReport>,
    pub blocks: usize,
    /// Points in the coarse cloud.
    pub points: usize,
    pub triangles: usize,
    pub vertices: usize,
    pub watertight: bool,
    pub timings_ms: Timings,
}

impl ScanResult {
    /// Whether the mesh closed, in words.
    pub fn surface_in_words(&self) -> &'static str {
        if self.watertight {
            "closed"
        } else {
            "open where the scan saw nothing"
        }
    }
}

/// What the depth camera sees, for the scanner desk's live depth display (seed 000 §4.1): every
/// `stride`-th pixel of the last frame as RGBA — the object (what segmentation kept) coloured by
/// its depth, near warm to far cool; what segmentation cut away (floor, wall, table) in grey; no
/// measurement black.
#[derive(Clone, Debug)]
pub struct DepthView {
    pub width: usize,
    pub height: usize,
    pub rgba: Vec<u8>,
    /// The frame's name and how many of its pixels were kept as the object.
    pub frame: String,
    pub object_pixels: usize,
    /// The object's nearest and farthest depth (m).
    pub near: f32,
    pub far: f32,
}

/// The colour of depth `t` (0 near … 1 far) on the display's ramp: red, yellow, green, blue.
pub fn depth_colour(t: f32) -> [u8; 3] {
    const RAMP: [[f32; 3]; 4] = [
        [0.90, 0.20, 0.10],
        [0.95, 0.80, 0.20],
        [0.25, 0.75, 0.35],
        [0.15, 0.35, 0.85],
    ];
    let x = t.clamp(0.0, 1.0) * 3.0;
    let i = (x.floor() as usize).min(2);
    let f = x - i as f32;
    std::array::from_fn(|c| ((RAMP[i][c] * (1.0 - f) + RAMP[i + 1][c] * f) * 255.0).round() as u8)
}

/// The depth display of `raw` given the depths segmentation `kept` (m, 0 where cut away).
pub fn depth_view(raw: &DepthFrame, kept: &[f32], stride: usize, name: &str) -> DepthView {
    let stride = stride.max(1);
    let (w, h) = (raw.width as usize, raw.height as usize);
    let (vw, vh) = (w.div_ceil(stride), h.div_ceil(stride));
    let object: Vec<f32> = kept.iter().copied().filter(|&d| d > 0.0).collect();
    let near = object.iter().copied().fold(f32::INFINITY, f32::min);
    let far = object.iter().copied().fold(0.0f32, f32::max);
    let span = (far - near).max(1e-3);
    let background_far = raw.depth.iter().copied().max().unwrap_or(1).max(1) as f32;
    let mut rgba = Vec::with_capacity(vw * vh * 4);
    for v in (0..h).step_by(stride) {
        for u in (0..w).step_by(stride) {
            let i = v * w + u;
            let rgb = if kept[i] > 0.0 {
                depth_colour((kept[i] - near) / span)
            } else if raw.depth[i] > 0 {
                let g = (150.0 - 90.0 * raw.depth[i] as f32 / background_far) as u8;
                [g, g, g]
            } else {
                [0, 0, 0]
            };
            rgba.extend_from_slice(&[rgb[0], rgb[1], rgb[2], 255]);
        }
    }
    DepthView {
        width: vw,
        height: vh,
        rgba,
        frame: name.to_string(),
        object_pixels: object.len(),
        near: if object.is_empty() { 0.0 } else { near },
        far,
    }
}

#[derive(Clone, Debug, Default, Serialize)]
pub struct Timings {
    pub filter: f64,
    pub segment: f64,
    pub register: f64,
    /// Fusion of every frame into the volume.
    pub fusion: f64,
    pub mesh: f64,
    /// The median frame's processing (filter, segment, back-project, register, fuse).
    pub per_frame_median: f64,
    pub total: f64,
}

/// Keeps only the object's pixels (others set to 0); returns how many are kept. Seed 002's
/// domain segmentation: the depth at the centre of the view, a window of ±T around it, and the
/// region connected to the central ninth through neighbours of similar depth (8-neighbourhood).
pub fn segment(metres: &mut [f32], k: &Intrinsics, s: &Segmentation) -> usize {
    let (w, h) = (k.width as usize, k.height as usize);
    let mut centre: Vec<f32> = (h / 3..2 * h / 3)
        .flat_map(|v| (w / 3..2 * w / 3).map(move |u| v * w + u))
        .map(|i| metres[i])
        .filter(|&d| d > 0.0)
        .collect();
    if centre.is_empty() {
        metres.iter_mut().for_each(|d| *d = 0.0);
        return 0;
    }
    let mid = centre.len() / 2;
    let bc = *centre.select_nth_unstable_by(mid, f32::total_cmp).1;
    let ok = |d: f32| d > 0.0 && d > bc - s.window && d < bc + s.window;
    let mut keep = vec![false; w * h];
    let mut stack: Vec<usize> = Vec::new();
    for v in h / 3..2 * h / 3 {
        for u in w / 3..2 * w / 3 {
            let i = v * w + u;
            if ok(metres[i]) && !keep[i] {
                keep[i] = true;
                stack.push(i);
            }
        }
    }
    while let Some(i) = stack.pop() {
        let (u, v) = ((i % w) as i64, (i / w) as i64);
        for dv in -1..=1i64 {
            for du in -1..=1i64 {
                let (a, b) = (u + du, v + dv);
                if a < 0 || b < 0 || a >= w as i64 || b >= h as i64 {
                    continue;
                }
                let j = b as usize * w + a as usize;
                if !keep[j] && ok(metres[j]) && (metres[j] - metres[i]).abs() < s.step {
                    keep[j] = true;
                    stack.push(j);
                }
            }
        }
    }
    let mut n = 0;
    for (d, k) in metres.iter_mut().zip(&keep) {
        if *k {
            n += 1;
        } else {
            *d = 0.0;
        }
    }
    n
}

/// Points and normals (towards the camera) of every `stride`-th measured pixel, in the frame of
/// `pose`; a normal needs the right and lower neighbours measured and near in depth.
/// Every pixel with a depth, back-projected through `k` and placed by `pose` (what Open3D's
/// `create_from_depth_image` gives with the same intrinsics).
pub fn back_project(metres: &[f32], k: &Intrinsics, pose: &DMat4) -> Vec<Vec3> {
    let w = k.width as usize;
    metres
        .iter()
        .enumerate()
        .filter(|(_, z)| **z > 0.0)
        .map(|(i, &z)| {
            let (u, v) = ((i % w) as f64, (i / w) as f64);
            let z = z as f64;
            let p = DVec3::new((u - k.cx) * z / k.fx, (v - k.cy) * z / k.fy, z);
            pose.transform_point3(p).as_vec3()
        })
        .collect()
}

pub fn points_and_normals(
    metres: &[f32],
    k: &Intrinsics,
    pose: &DMat4,
    stride: usize,
) -> (Vec<Vec3>, Vec<Vec3>) {
    let (w, h) = (k.width as usize, k.height as usize);
    let at = |u: usize, v: usize| -> Option<DVec3> {
        let z = metres[v * w + u] as f64;
        (z > 0.0).then(|| {
            DVec3::new(
                (u as f64 - k.cx) * z / k.fx,
                (v as f64 - k.cy) * z / k.fy,
                z,
            )
        })
    };
    let (mut pts, mut nrm) = (Vec::new(), Vec::new());
    let s = stride.max(1);
    for v in (0..h.saturating_sub(s)).step_by(s) {
        for u in (0..w.saturating_sub(s)).step_by(s) {
            let (Some(p), Some(a), Some(b)) = (at(u, v), at(u + s, v), at(u, v + s)) else {
                continue;
            };
            if (a.z - p.z).abs() > 0.02 * s as f64 || (b.z - p.z).abs() > 0.02 * s as f64 {
                continue;
            }
            let mut n = (a - p).cross(b - p).normalize_or_zero();
            if n.dot(p) > 0.0 {
                n = -n;
            }
            pts.push(pose.transform_point3(p).as_vec3());
            nrm.push(pose.transform_vector3(n).as_vec3());
        }
    }
    (pts, nrm)
}

pub struct ScanJob {
    source: Box<dyn FrameSource>,
    params: ScanParams,
    volume: Tsdf,
    model: (Vec<Vec3>, Vec<Vec3>),
    /// Every back-projected pixel, with `every_point`.
    every: Vec<Vec3>,
    reports: Vec<FrameReport>,
    timings: Timings,
    frame_ms: Vec<f64>,
    done: bool,
    /// Whether to make the depth display of each frame (the desk's; not the command line's).
    show_depth: bool,
    view: Option<DepthView>,
    /// Called with each frame as captured (e.g. to record it to disk); an error stops the scan.
    pub on_frame: Option<Box<dyn FnMut(&Captured) -> Result<(), String> + Send>>,
}

impl ScanJob {
    pub fn new(source: Box<dyn FrameSource>, params: ScanParams) -> ScanJob {
        ScanJob {
            source,
            volume: Tsdf::new(params.tsdf),
            params,
            model: (Vec::new(), Vec::new()),
            every: Vec::new(),
            reports: Vec::new(),
            timings: Timings::default(),
            frame_ms: Vec::new(),
            done: false,
            show_depth: false,
            view: None,
            on_frame: None,
        }
    }

    /// The coarse cloud so far (the live view while the table turns).
    pub fn cloud(&self) -> &[Vec3] {
        &self.model.0
    }

    /// Makes the depth display of each frame as it comes ([`ScanJob::depth_view`]).
    pub fn showing_depth(mut self) -> ScanJob {
        self.show_depth = true;
        self
    }

    /// The last frame as the depth display shows it (every fourth pixel), when the job was
    /// asked to show it.
    pub fn depth_view(&self) -> Option<&DepthView> {
        self.view.as_ref()
    }

    fn frame(&mut self, c: Captured) -> Result<(), ScanError> {
        let start = crate::clock::Stopwatch::start();
        let r = self.frame_inner(c);
        self.frame_ms.push(start.ms());
        r
    }

    fn frame_inner(&mut self, c: Captured) -> Result<(), ScanError> {
        let f: &DepthFrame = &c.frame;
        let k = f.intrinsics;
        // A source without poses (a single TUM frame) is fused where its first frame stands.
        let pose = match c.pose {
            Some(p) => p,
            None if self.reports.is_empty() => DMat4::IDENTITY,
            None => return Err(ScanError::NoPose(c.name.clone())),
        };
        let t = crate::clock::Stopwatch::start();
        let mut metres: Vec<f32> = match &self.params.filter {
            Some(b) => {
                let s = 1.0 / f.scale as f32;
                let scaled = Bilateral {
                    sigma_depth: b.sigma_depth * f.scale / 1000.0,
                    ..*b
                };
                bilateral(f, &scaled).into_iter().map(|d| d * s).collect()
            }
            None => {
                let s = 1.0 / f.scale as f32;
                f.depth.iter().map(|&d| d as f32 * s).collect()
            }
        };
        self.timings.filter += t.ms();
        let t = crate::clock::Stopwatch::start();
        let valid = metres.iter().filter(|&&d| d > 0.0).count();
        let mut object = valid;
        if let Some(s) = &self.params.segment {
            object = segment(&mut metres, &k, s);
            if let Some(above) = s.above_table {
                // The table top in the model's frame is y = 0.
                let w = k.width as usize;
                for (i, d) in metres.iter_mut().enumerate() {
                    if *d <= 0.0 {
                        continue;
                    }
                    let (u, v) = ((i % w) as f64, (i / w) as f64);
                    let z = *d as f64;
                    let p = pose.transform_point3(DVec3::new(
                        (u - k.cx) * z / k.fx,
                        (v - k.cy) * z / k.fy,
                        z,
                    ));
                    if p.y < above as f64 {
                        *d = 0.0;
                        object -= 1;
                    }
                }
            }
        }
        self.timings.segment += t.ms();
        let t = crate::clock::Stopwatch::start();
        let mut pose = pose;
        if self.show_depth {
            self.view = Some(depth_view(f, &metres, 4, &c.name));
        }
        let (pts, nrm) = points_and_normals(&metres, &k, &pose, self.params.cloud_stride);
        let mut report = FrameReport {
            name: c.name.clone(),
            valid_pixels: valid,
            object_pixels: object,
            icp_shift_m: 0.0,
            icp_turn_deg: 0.0,
            icp_fitness: 0.0,
        };
        if self.params.register && self.model.0.len() > 500 && pts.len() > 100 {
            let icp = Icp::new(
                &pts,
                &self.model.0,
                &self.model.1,
                IcpParams {
                    method: Method::PointToPlane,
                    max_distance: 0.02,
                    iterations: 15,
                },
            );
            if let Ok(mut icp) = icp {
                let r = icp.run();
                let shift = r.transform.translation.length();
                // The table's angle is exact to a stepper's step; ICP corrects what it does not
                // know (wobble, a nudged object) and no more: a correction beyond a few
                // millimetres or a degree, or poorly supported, is ICP sliding along a symmetry
                // of the object (a drum turns and slides on itself) and is refused.
                if r.fitness > 0.5 && shift < 0.005 && r.transform.angle_deg() < 1.0 {
                    let m = rigid_to_mat(&r.transform);
                    pose = m * pose;
                    report.icp_shift_m = shift;
                    report.icp_turn_deg = r.transform.angle_deg();
                }
                report.icp_fitness = r.fitness;
            }
        }
        let (pts, nrm) = if report.icp_shift_m > 0.0 {
            points_and_normals(&metres, &k, &pose, self.params.cloud_stride)
        } else {
            (pts, nrm)
        };
        if self.params.every_point {
            self.every.extend(back_project(&metres, &k, &pose));
        }
        self.model.0.extend(pts);
        self.model.1.extend(nrm);
        self.timings.register += t.ms();
        let t = crate::clock::Stopwatch::start();
        self.volume.integrate(
            &DepthMetres {
                intrinsics: k,
                metres: &metres,
            },
            &pose,
        );
        self.timings.fusion += t.ms();
        self.reports.push(report);
        Ok(())
    }

    fn finish(&mut self) -> Result<ScanResult, ScanError> {
        let t = crate::clock::Stopwatch::start();
        let raw = self.volume.extract(0.5);
        let mesh = clean(&raw, self.params.max_hole_edges);
        self.timings.mesh += t.ms();
        if mesh.triangles.is_empty() {
            return Err(ScanError::Empty(self.params.tsdf.depth_trunc));
        }
        let rep = crate::geom::validate::validate(&mesh);
        let cloud = if self.params.every_point {
            std::mem::take(&mut self.every)
        } else {
            std::mem::take(&mut self.model.0)
        };
        Ok(ScanResult {
            triangles: mesh.triangle_count(),
            vertices: mesh.vertex_count(),
            watertight: rep.watertight,
            mesh,
            points: cloud.len(),
            cloud,
            frames: std::mem::take(&mut self.reports),
            blocks: self.volume.block_count(),
            timings_ms: {
                let mut t = self.timings.clone();
                let mut f = self.frame_ms.clone();
                f.sort_by(f64::total_cmp);
                t.per_frame_median = f.get(f.len() / 2).copied().unwrap_or(0.0);
                t.total = self.frame_ms.iter().sum::<f64>() + t.mesh;
                t
            },
        })
    }
}

fn rigid_to_mat(r: &Rigid) -> DMat4 {
    DMat4::from_cols(
        r.rotation.x_axis.extend(0.0),
        r.rotation.y_axis.extend(0.0),
        r.rotation.z_axis.extend(0.0),
        r.translation.extend(1.0),
    )
}

impl Job for ScanJob {
    type Output = Result<ScanResult, ScanError>;
    fn step(&mut self, budget: &mut Budget) -> Step<Self::Output> {
        while !self.done {
            if !budget.take() {
                let done = self.reports.len() as u64;
                return Step::Working(Progress {
                    done,
                    total: done + self.source.remaining().unwrap_or(1) as u64,
                    stage: "capturing and fusing frames",
                });
            }
            match self.source.next_frame() {
                None => self.done = true,
                Some(Err(e)) => return Step::Done(Err(e.into())),
                Some(Ok(c)) => {
                    if let Some(f) = self.on_frame.as_mut()
                        && let Err(why) = f(&c)
                    {
                        return Step::Done(Err(ScanError::Kept(why)));
                    }
                    if let Err(e) = self.frame(c) {
                        return Step::Done(Err(e));
                    }
                }
            }
        }
        Step::Done(self.finish())
    }
}
