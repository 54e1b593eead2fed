//! The simulated rig: a mesh standing on a virtual turntable, seen by a depth camera like a
//! PrimeSense (640×480, f = 525 px) from the side, so every part of the scanner runs on any
//! machine. Depth is rendered exactly (a z-buffer over the mesh's triangles, perspective-correct
//! camera z per pixel centre), then spoiled as a real camera spoils it: noise that grows with
//! the square of the distance (σ = 1.2 mm + 1.9 mm·(z − 0.4 m)², Nguyen et al. for the Kinect),
//! millimetre quantisation, no return at grazing angles (surface turned more than 80° from the
//! ray), half the pixels on silhouette edges lost, and a little table wobble (a tilt of up to
//! 0.3° that the pose from the table angle does not know). A table disc is drawn under the mesh.
//!
//! The camera follows the peer harness's layout: it looks horizontally at the table's axis (+Y)
//! from `distance` at `height`, rolled 90° (portrait: image +u is world −Y) so a standing body
//! fits the wide axis of the field of view.

use super::depth::{DepthFrame, Intrinsics};
use super::sources::{Captured, FrameSource, SourceError};
use crate::geom::mesh::TriMesh;
use glam::{DMat3, DMat4, DVec3, Vec3};

#[derive(Clone, Copy, Debug)]
pub struct SimParams {
    pub intrinsics: Intrinsics,
    /// Camera distance from the table's axis (m).
    pub distance: f64,
    /// Camera height above the table top (m).
    pub height: f64,
    /// Frames in one revolution.
    pub frames: usize,
    /// Noise, quantisation, dropouts and wobble on (off: the exact depth, for tests).
    pub realistic: bool,
    /// Table radius (m); 0 for no table.
    pub table_radius: f32,
    pub seed: u64,
}

impl Default for SimParams {
    fn default() -> Self {
        SimParams {
            intrinsics: Intrinsics::PRIMESENSE,
            distance: 1.5,
            height: 0.88,
            frames: 36,
            realistic: true,
            table_radius: 0.35,
            seed: 1,
        }
    }
}

impl SimParams {
    /// The camera aimed at the middle of `mesh` (already standing on the table) from as near as
    /// lets all of it fit the frame's long side with a margin, but no nearer than 0.8 m (a
    /// PrimeSense sees nothing closer than about 0.5 m).
    pub fn aimed_at(mesh: &TriMesh) -> SimParams {
        let d = SimParams::default();
        let b = mesh.bounding_box();
        let half_tan = (d.intrinsics.width as f64 / 2.0) / d.intrinsics.fx;
        let reach = b.size().x.max(b.size().z) as f64 / 2.0;
        let fit = 1.15 * b.size().y as f64 / 2.0 / half_tan + reach;
        SimParams {
            height: b.center().y as f64,
            distance: fit.max(0.8),
            ..d
        }
    }
}

/// A mesh on the virtual turntable, giving one frame per step of the table.
pub struct SimRig {
    mesh: TriMesh,
    pub params: SimParams,
    next: usize,
    rng: u64,
}

impl SimRig {
    /// The mesh as it is placed (see [`stand_on_table`]), the table's axis being +Y through the
    /// origin and its top at y = 0.
    pub fn new(mesh: &TriMesh, params: SimParams) -> SimRig {
        let mut m = mesh.clone();
        if params.table_radius > 0.0 {
            m.append(&table(params.table_radius));
        }
        SimRig {
            mesh: m,
            params,
            next: 0,
            rng: params.seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1,
        }
    }

    /// Starts the revolution at frame `k` (a resumed scan: frames before it were taken).
    pub fn starting_at(mut self, k: usize) -> SimRig {
        self.next = k.min(self.params.frames);
        self
    }

    /// The camera's pose in the table's frame (camera to table) when the table has turned by
    /// `angle_deg`: turning the table one way is the camera orbiting the other way.
    pub fn camera_pose(&self, angle_deg: f64) -> DMat4 {
        let p = &self.params;
        // Camera axes in the world: x (image u) = −Y, y (image v) = −X, z (forward) = −Z.
        let fixed = DMat4::from_cols(
            DVec3::NEG_Y.extend(0.0),
            DVec3::NEG_X.extend(0.0),
            DVec3::NEG_Z.extend(0.0),
            DVec3::new(0.0, p.height, p.distance).extend(1.0),
        );
        DMat4::from_rotation_y(angle_deg.to_radians()) * fixed
    }

    /// The table's tilt at an angle (wobble), as a rotation of the object.
    fn wobble(&self, angle_deg: f64) -> DMat3 {
        if !self.params.realistic {
            return DMat3::IDENTITY;
        }
        let a = angle_deg.to_radians();
        let tilt = 0.3f64.to_radians();
        DMat3::from_rotation_x(tilt * a.sin()) * DMat3::from_rotation_z(tilt * (2.0 * a).cos())
    }

    /// One frame with the table at `angle_deg`: the depth and the pose the table angle implies.
    pub fn capture(&mut self, angle_deg: f64) -> Captured {
        let pose = self.camera_pose(angle_deg);
        // The object as the camera sees it: tilted by the wobble, which the pose leaves out.
        let w = self.wobble(angle_deg);
        let to_camera = pose.inverse();
        let cam: Vec<Vec3> = self
            .mesh
            .positions
            .iter()
            .map(|p| to_camera.transform_point3(w * p.as_dvec3()).as_vec3())
            .collect();
        let k = self.params.intrinsics;
        let (z, tri) = render(&cam, &self.mesh.triangles, &k);
        let mut depth = vec![0u16; z.len()];
        let (wd, ht) = (k.width as usize, k.height as usize);
        for i in 0..z.len() {
            let d = z[i];
            if !d.is_finite() {
                continue;
            }
            let mut d = d as f64;
            if self.params.realistic {
                let (u, v) = (i % wd, i / wd);
                // The ray through the pixel against the surface normal.
                let t = self.mesh.triangles[tri[i] as usize];
                let n = (cam[t[1] as usize] - cam[t[0] as usize])
                    .cross(cam[t[2] as usize] - cam[t[0] as usize])
                    .normalize_or_zero();
                let ray = Vec3::new(
                    ((u as f64 - k.cx) / k.fx) as f32,
                    ((v as f64 - k.cy) / k.fy) as f32,
                    1.0,
                )
                .normalize();
                if n.dot(ray).abs() < 0.17 {
                    continue;
                }
                // Silhouette edges: a neighbour far behind or empty.
                let edge = [(1i64, 0i64), (-1, 0), (0, 1), (0, -1)]
                    .iter()
                    .any(|&(du, dv)| {
                        let (a, b) = (u as i64 + du, v as i64 + dv);
                        if a < 0 || b < 0 || a >= wd as i64 || b >= ht as i64 {
                            return true;
                        }
                        let o = z[b as usize * wd + a as usize];
                        !o.is_finite() || (o as f64 - d) > 0.03
                    });
                if edge && self.uniform() < 0.5 {
                    continue;
                }
                if self.uniform() < 0.01 {
                    continue;
                }
                let sigma = 0.0012 + 0.0019 * (d - 0.4).powi(2);
                d += sigma * self.gaussian();
            }
            let mm = (d * 1000.0).round();
            if (1.0..65535.0).contains(&mm) {
                depth[i] = mm as u16;
            }
        }
        let frame = DepthFrame {
            width: k.width,
            height: k.height,
            depth,
            scale: 1000.0,
            intrinsics: k,
            timestamp: self.next as f64 / 30.0,
            table_angle_deg: Some(angle_deg),
        };
        Captured {
            frame,
            pose: Some(pose),
            name: format!("sim {angle_deg:.1}°"),
        }
    }

    fn uniform(&mut self) -> f64 {
        self.rng ^= self.rng << 13;
        self.rng ^= self.rng >> 7;
        self.rng ^= self.rng << 17;
        (self.rng >> 11) as f64 / (1u64 << 53) as f64
    }

    fn gaussian(&mut self) -> f64 {
        let (a, b) = (self.uniform().max(1e-300), self.uniform());
        (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
    }
}

impl FrameSource for SimRig {
    fn next_frame(&mut self) -> Option<Result<Captured, SourceError>> {
        if self.next >= self.params.frames {
            return None;
        }
        let angle = 360.0 * self.next as f64 / self.params.frames as f64;
        self.next += 1;
        Some(Ok(self.capture(angle)))
    }
    fn remaining(&self) -> Option<usize> {
        Some(self.params.frames - self.next)
    }
}

/// How far `stand_on_table` moves `mesh` (m).
pub fn table_shift(mesh: &TriMesh) -> Vec3 {
    let b = mesh.bounding_box();
    Vec3::new(-b.center().x, -b.min.y, -b.center().z)
}

/// The mesh moved so that its lowest point is on the table top (y = 0) and its footprint is
/// centred on the table's axis.
pub fn stand_on_table(mesh: &TriMesh) -> TriMesh {
    let mut m = mesh.clone();
    let shift = table_shift(mesh);
    for p in m.positions.iter_mut() {
        *p += shift;
    }
    m
}

/// The turntable's top: a disc at y = 0 facing up, 2 cm thick.
fn table(radius: f32) -> TriMesh {
    let sides = 48;
    let mut pos = vec![Vec3::ZERO, Vec3::new(0.0, -0.02, 0.0)];
    for s in 0..sides {
        let a = std::f32::consts::TAU * s as f32 / sides as f32;
        let (x, z) = (radius * a.cos(), radius * a.sin());
        pos.push(Vec3::new(x, 0.0, z));
        pos.push(Vec3::new(x, -0.02, z));
    }
    let top = |s: usize| (2 + 2 * (s % sides)) as u32;
    let bot = |s: usize| (3 + 2 * (s % sides)) as u32;
    let mut tris = Vec::new();
    for s in 0..sides {
        tris.push([0, top(s + 1), top(s)]);
        tris.push([1, bot(s), bot(s + 1)]);
        tris.push([top(s), top(s + 1), bot(s + 1)]);
        tris.push([top(s), bot(s + 1), bot(s)]);
    }
    TriMesh::new(pos, tris)
}

/// Camera z at every pixel centre (infinite where nothing is hit) and the triangle seen there,
/// from points already in camera coordinates.
pub fn render(cam: &[Vec3], triangles: &[[u32; 3]], k: &Intrinsics) -> (Vec<f32>, Vec<u32>) {
    let (w, h) = (k.width as usize, k.height as usize);
    let mut z = vec![f32::INFINITY; w * h];
    let mut id = vec![u32::MAX; w * h];
    let (fx, fy, cx, cy) = (k.fx as f32, k.fy as f32, k.cx as f32, k.cy as f32);
    let near = 0.05;
    for (f, t) in triangles.iter().enumerate() {
        let p = t.map(|v| cam[v as usize]);
        if p.iter().any(|q| q.z < near) {
            continue;
        }
        let s = p.map(|q| (fx * q.x / q.z + cx, fy * q.y / q.z + cy));
        let area = (s[1].0 - s[0].0) * (s[2].1 - s[0].1) - (s[2].0 - s[0].0) * (s[1].1 - s[0].1);
        if area.abs() < 1e-12 {
            continue;
        }
        let u0 = s
            .iter()
            .map(|q| q.0)
            .fold(f32::MAX, f32::min)
            .ceil()
            .max(0.0) as usize;
        let u1 = s.iter().map(|q| q.0).fold(f32::MIN, f32::max).floor();
        let v0 = s
            .iter()
            .map(|q| q.1)
            .fold(f32::MAX, f32::min)
            .ceil()
            .max(0.0) as usize;
        let v1 = s.iter().map(|q| q.1).fold(f32::MIN, f32::max).floor();
        if u1 < 0.0 || v1 < 0.0 {
            continue;
        }
        let (u1, v1) = ((u1 as usize).min(w - 1), (v1 as usize).min(h - 1));
        let inv = [1.0 / p[0].z, 1.0 / p[1].z, 1.0 / p[2].z];
        for v in v0..=v1 {
            for u in u0..=u1 {
                let (x, y) = (u as f32, v as f32);
                // Barycentric weights in the image (edges shared by two triangles count once,
                // by the sign of the area).
                let e = |a: usize, b: usize| {
                    ((s[b].0 - s[a].0) * (y - s[a].1) - (x - s[a].0) * (s[b].1 - s[a].1)) / area
                };
                let (l0, l1, l2) = (e(1, 2), e(2, 0), e(0, 1));
                if l0 < 0.0 || l1 < 0.0 || l2 < 0.0 {
                    continue;
                }
                // Perspective-correct depth: 1/z is linear in the image.
                let d = 1.0 / (l0 * inv[0] + l1 * inv[1] + l2 * inv[2]);
                let i = v * w + u;
                if d < z[i] {
                    z[i] = d;
                    id[i] = f as u32;
                }
            }
        }
    }
    (z, id)
}
