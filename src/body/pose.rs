//! Posing a body (seed 002 §3): a skeleton of 15 joints placed from the body's landmarks, skin
//! weights from its segmentation spread smoothly over the surface, and three ways to blend the
//! bones' motions at a vertex:
//!
//! - **linear blend skinning** (LBS, the seed's Eq. 10): v' = Σ wⱼ Mⱼ v. Cheap, but a blend of
//!   rotation matrices is no rotation: the skin shrinks where bones meet at an angle (the dent of
//!   a bent elbow, the "candy wrapper" of a twisted wrist);
//! - **dual-quaternion skinning** (DQS, Eqs. 6–9): each bone's rigid motion as a unit dual
//!   quaternion Q = T R, the weighted sum (each turned to the same side as the heaviest bone's)
//!   normalised and applied as Q v Q̄*: every vertex moves rigidly, so nothing shrinks;
//! - **QLERP** (the seed's "improved linear skinning", Eq. 11): the bones' rotations blended into
//!   one, qlerp = normalize(Σ wⱼ qⱼ), about a centre of rotation computed from the bones' motions
//!   (the point they move most alike: least squares of Mₐ r = M_b r over every pair of the
//!   vertex's bones, held near the vertex where the pairs leave it free), the centre carried by
//!   the linear blend: v' = R (v − r) + Σ wⱼ Mⱼ r.
//!
//! A pose is one rotation per joint about the joint's rest position, in the rest frame's axes
//! (x to the body's left, y up, z forward), applied down the chain: a joint's motion is its
//! parent's after its own turn. Poses in between are QLERP of each joint's rotation (Eq. 11
//! again), so an avatar moves smoothly from one to the next.
//!
//! Choices the seed leaves open, made here: the joints are placed from `measure_body`'s landmarks
//! (shoulder joint the upper arm's radius below the shoulder point and half that inside it, elbow
//! twice as far from the shoulder point as the upper-arm girth's centre, which is at 28 % of the
//! arm's length, then centred in the arm there, wrist likewise centred in the arm; hip
//! joint 4 % of stature above the crotch over the thigh's centre, the root halfway from the hip
//! joints to the waist); each vertex first follows one
//! bone, by its segment and its place along the limb, and the weights are then averaged with the
//! surface neighbours' until they blend over about ±`BLEND` m round every joint (over the
//! surface, so an arm hanging close to the hip never takes the hip's motion). At most four bones
//! per vertex.

use super::measure::BodyMeasurement;
use super::segment::BodyPart;
use crate::geom::mesh::TriMesh;
use glam::{DMat3, DVec3, Mat3, Quat, Vec3};

/// The joints, root first; each one's parent is earlier in the list.
pub const JOINTS: [&str; 15] = [
    "pelvis",
    "waist",
    "neck",
    "shoulder_left",
    "elbow_left",
    "wrist_left",
    "shoulder_right",
    "elbow_right",
    "wrist_right",
    "hip_left",
    "knee_left",
    "ankle_left",
    "hip_right",
    "knee_right",
    "ankle_right",
];

/// Each joint's parent (`NONE` for the root).
pub const PARENT: [usize; 15] = [NONE, 0, 1, 1, 3, 4, 1, 6, 7, 0, 9, 10, 0, 12, 13];
const NONE: usize = usize::MAX;
pub const JOINT_COUNT: usize = JOINTS.len();

/// How far (m) the weights blend on each side of a joint, over the surface.
pub const BLEND: f32 = 0.04;

/// The index of the joint named `name`.
pub fn joint(name: &str) -> Option<usize> {
    JOINTS.iter().position(|&j| j == name)
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum PoseError {
    #[error("the body has no {0} landmark, so its skeleton cannot be placed: {1}")]
    Landmark(&'static str, String),
    #[error("the body's segmentation has {0} labels for {1} faces")]
    Parts(usize, usize),
    #[error("no pose is called \"{0}\"; the poses are {1}")]
    Unknown(String, String),
    #[error("the body could not be measured for its skeleton: {0}")]
    Measure(String),
}

/// A body ready to pose: its skeleton, its skin's weights and its faces' parts.
#[derive(Clone, Debug)]
pub struct Rig {
    pub skeleton: Skeleton,
    pub weights: SkinWeights,
    pub parts: Vec<BodyPart>,
}

impl Rig {
    /// Measures and segments an A-pose body, places its skeleton and weights its skin.
    pub fn of_body(mesh: &TriMesh) -> Result<Rig, PoseError> {
        let m =
            super::measure::measure_body(mesh).map_err(|e| PoseError::Measure(e.to_string()))?;
        let parts = super::segment::segment_body(mesh, &m);
        let skeleton = Skeleton::fit(mesh, &m, &parts)?;
        let weights = skeleton.weights(mesh, &parts);
        Ok(Rig {
            skeleton,
            weights,
            parts,
        })
    }

    /// The rest positions of `body` (the mesh the rig was made for) and of anything whose
    /// weights came from it, moved into `pose`.
    pub fn pose(
        &self,
        positions: &[Vec3],
        weights: &SkinWeights,
        pose: &Pose,
        blend: Blend,
    ) -> Vec<Vec3> {
        skin(positions, weights, &pose.motions(&self.skeleton), blend)
    }
}

/// A rigid motion p ↦ R p + t.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion {
    pub rotation: Quat,
    pub translation: Vec3,
}

impl Motion {
    pub const IDENTITY: Motion = Motion {
        rotation: Quat::IDENTITY,
        translation: Vec3::ZERO,
    };

    /// A turn by `rotation` about the point `centre`.
    pub fn about(centre: Vec3, rotation: Quat) -> Motion {
        Motion {
            rotation,
            translation: centre - rotation * centre,
        }
    }

    pub fn apply(&self, p: Vec3) -> Vec3 {
        self.rotation * p + self.translation
    }

    /// `self` after `first`: p ↦ self(first(p)).
    pub fn after(&self, first: &Motion) -> Motion {
        Motion {
            rotation: (self.rotation * first.rotation).normalize(),
            translation: self.rotation * first.translation + self.translation,
        }
    }
}

/// A unit dual quaternion: a rotation `real` and, in `dual`, half the translation times it
/// (Q = T R with T = 1 + ε t / 2, the seed's Eqs. 6–8).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DualQuat {
    pub real: Quat,
    pub dual: Quat,
}

impl DualQuat {
    pub fn from_motion(m: &Motion) -> DualQuat {
        let t = Quat::from_xyzw(m.translation.x, m.translation.y, m.translation.z, 0.0);
        DualQuat {
            real: m.rotation,
            dual: (t * m.rotation) * 0.5,
        }
    }

    /// The rigid motion of a unit dual quaternion (normalised first, as a blend must be).
    pub fn to_motion(&self) -> Motion {
        let n = self.real.length();
        if n <= f32::EPSILON {
            return Motion::IDENTITY;
        }
        let (r, d) = (self.real / n, self.dual / n);
        // t = 2 d r*, the vector part.
        let t = (d * r.conjugate()) * 2.0;
        Motion {
            rotation: r,
            translation: Vec3::new(t.x, t.y, t.z),
        }
    }

    /// Q p Q̄* (Eq. 9) for a unit Q.
    pub fn apply(&self, p: Vec3) -> Vec3 {
        self.to_motion().apply(p)
    }
}

/// QLERP (Eq. 11): normalize((1 − w) p + w q), taking q on p's side of the sphere (q and −q are
/// one rotation), so the blend turns the short way.
pub fn qlerp(p: Quat, q: Quat, w: f32) -> Quat {
    let q = if p.dot(q) < 0.0 { -q } else { q };
    let b = p * (1.0 - w) + q * w;
    let n = b.length();
    if n <= f32::EPSILON { p } else { b / n }
}

/// How a vertex's bones' motions are blended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Blend {
    Linear,
    #[default]
    DualQuaternion,
    Qlerp,
}

impl Blend {
    pub const ALL: [Blend; 3] = [Blend::Linear, Blend::DualQuaternion, Blend::Qlerp];
    pub fn name(self) -> &'static str {
        match self {
            Blend::Linear => "linear",
            Blend::DualQuaternion => "dual-quaternion",
            Blend::Qlerp => "qlerp",
        }
    }
    pub fn parse(s: &str) -> Option<Blend> {
        match s {
            "linear" | "lbs" => Some(Blend::Linear),
            "dual-quaternion" | "dqs" => Some(Blend::DualQuaternion),
            "qlerp" => Some(Blend::Qlerp),
            _ => None,
        }
    }
}

/// Up to four bones per vertex and their weights (summing to 1; unused slots weigh 0).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SkinWeights {
    pub joints: Vec<[u8; 4]>,
    pub weights: Vec<[f32; 4]>,
}

impl SkinWeights {
    pub fn len(&self) -> usize {
        self.joints.len()
    }
    pub fn is_empty(&self) -> bool {
        self.joints.is_empty()
    }

    /// From dense weights (one row of `JOINT_COUNT` per vertex): the four heaviest, renormalised.
    fn from_dense(dense: &[[f32; JOINT_COUNT]]) -> SkinWeights {
        let mut out = SkinWeights {
            joints: Vec::with_capacity(dense.len()),
            weights: Vec::with_capacity(dense.len()),
        };
        for row in dense {
            let mut order: [usize; JOINT_COUNT] = std::array::from_fn(|j| j);
            order.sort_by(|&a, &b| row[b].total_cmp(&row[a]).then(a.cmp(&b)));
            let top: [usize; 4] = std::array::from_fn(|k| order[k]);
            let sum: f32 = top.iter().map(|&j| row[j].max(0.0)).sum();
            let (j, w) = if sum > 0.0 {
                (top.map(|j| j as u8), top.map(|j| row[j].max(0.0) / sum))
            } else {
                ([0; 4], [1.0, 0.0, 0.0, 0.0])
            };
            out.joints.push(j);
            out.weights.push(w);
        }
        out
    }

    fn to_dense(&self) -> Vec<[f32; JOINT_COUNT]> {
        self.joints
            .iter()
            .zip(&self.weights)
            .map(|(j, w)| {
                let mut row = [0.0; JOINT_COUNT];
                for k in 0..4 {
                    row[j[k] as usize] += w[k];
                }
                row
            })
            .collect()
    }

    /// Weights for another surface lying over this one (a garment on its body): each point takes
    /// the weights of the closest point of `body` (blended over that face's corners), then they
    /// are smoothed over `mesh`'s own surface as the body's were, so the cloth bends as one.
    pub fn transfer(&self, body: &TriMesh, mesh: &TriMesh) -> SkinWeights {
        let bvh = crate::geom::bvh::Bvh::new(body);
        let dense = self.to_dense();
        let rows: Vec<[f32; JOINT_COUNT]> = mesh
            .positions
            .iter()
            .map(|&p| {
                bvh.closest(p).map_or(ROOT_ONLY, |(q, f, _)| {
                    weights_at(&dense, body, q, f as usize)
                })
            })
            .collect();
        SkinWeights::from_dense(&smooth_weights(mesh, rows))
    }
}

/// All on the root: where no skin is found to take weights from.
const ROOT_ONLY: [f32; JOINT_COUNT] = {
    let mut row = [0.0; JOINT_COUNT];
    row[0] = 1.0;
    row
};

/// The dense weights at the point `q` of `body`'s face `f`, blended from its corners.
fn weights_at(
    dense: &[[f32; JOINT_COUNT]],
    body: &TriMesh,
    q: Vec3,
    f: usize,
) -> [f32; JOINT_COUNT] {
    let t = body.triangles[f];
    let b = barycentric(q, t.map(|v| body.positions[v as usize]));
    let mut row = [0.0; JOINT_COUNT];
    for k in 0..3 {
        for (r, d) in row.iter_mut().zip(&dense[t[k] as usize]) {
            *r += b[k] * d;
        }
    }
    row
}

/// Barycentric coordinates of `p` (on the triangle's plane) in `t`, clamped to the triangle.
fn barycentric(p: Vec3, t: [Vec3; 3]) -> [f32; 3] {
    let (e0, e1, d) = (t[1] - t[0], t[2] - t[0], p - t[0]);
    let (d00, d01, d11) = (e0.dot(e0), e0.dot(e1), e1.dot(e1));
    let (d20, d21) = (d.dot(e0), d.dot(e1));
    let den = d00 * d11 - d01 * d01;
    if den.abs() <= f32::EPSILON * d00 * d11 {
        return [1.0, 0.0, 0.0];
    }
    let v = ((d11 * d20 - d01 * d21) / den).clamp(0.0, 1.0);
    let w = ((d00 * d21 - d01 * d20) / den).clamp(0.0, 1.0 - v);
    [1.0 - v - w, v, w]
}

/// Averages each vertex's weights with its surface neighbours' until they spread about `BLEND`
/// m (a random walk of k steps of length h spreads √k h): k = (BLEND / mean edge)², at least 2.
fn smooth_weights(mesh: &TriMesh, mut rows: Vec<[f32; JOINT_COUNT]>) -> Vec<[f32; JOINT_COUNT]> {
    let n = mesh.positions.len();
    let (mut sum, mut count) = (0.0f64, 0usize);
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k] as usize, t[(k + 1) % 3] as usize);
            sum += mesh.positions[a].distance(mesh.positions[b]) as f64;
            count += 1;
        }
    }
    let mean = if count > 0 { sum / count as f64 } else { 0.0 };
    if mean <= 1e-9 {
        return rows;
    }
    let steps = ((BLEND as f64 / mean).powi(2).round() as usize).clamp(2, 400);
    let around = crate::geom::mesh::vertex_neighbours(n, &mesh.triangles);
    let mut next = rows.clone();
    for _ in 0..steps {
        for v in 0..n {
            let nb = around.of(v);
            let mut acc = rows[v];
            for &u in nb {
                for (a, b) in acc.iter_mut().zip(&rows[u as usize]) {
                    *a += b;
                }
            }
            let k = 1.0 / (1 + nb.len()) as f32;
            next[v] = acc.map(|a| a * k);
        }
        std::mem::swap(&mut rows, &mut next);
    }
    rows
}

/// The joints' rest positions (m, in the body's frame).
#[derive(Clone, Debug, PartialEq)]
pub struct Skeleton {
    pub joints: [Vec3; JOINT_COUNT],
}

/// A pose: each joint's rotation about its rest position, in the rest frame's axes.
#[derive(Clone, Debug, PartialEq)]
pub struct Pose {
    pub rotations: [Quat; JOINT_COUNT],
}

/// The poses a visitor can choose: name, the booth's short label (Chinese and English), and what
/// each does.
pub const POSES: [(&str, &str, &str); 5] = [
    (
        "a-pose",
        "A字 A-pose",
        "arms held out and down, as the avatar is measured and dressed",
    ),
    (
        "arms-down",
        "垂手 arms down",
        "arms lowered to hang beside the body",
    ),
    (
        "arms-forward",
        "前伸 arms forward",
        "upper arms down, forearms held out forward, as if carrying a tray",
    ),
    ("wave", "挥手 wave", "the right arm raised and waving"),
    (
        "stride",
        "迈步 stride",
        "mid-stride: the left leg forward, arms swinging",
    ),
];

impl Pose {
    pub fn rest() -> Pose {
        Pose {
            rotations: [Quat::IDENTITY; JOINT_COUNT],
        }
    }

    fn with(mut self, name: &str, axis: Vec3, degrees: f32) -> Pose {
        if let Some(j) = joint(name) {
            self.rotations[j] =
                (Quat::from_axis_angle(axis, degrees.to_radians()) * self.rotations[j]).normalize();
        }
        self
    }

    /// One of `POSES` by name.
    pub fn named(name: &str) -> Result<Pose, PoseError> {
        let rest = Pose::rest();
        Ok(match name {
            "a-pose" => rest,
            "arms-down" => rest
                .with("shoulder_left", Vec3::Z, -32.0)
                .with("shoulder_right", Vec3::Z, 32.0)
                .with("elbow_left", Vec3::X, -8.0)
                .with("elbow_right", Vec3::X, -8.0),
            "arms-forward" => rest
                .with("shoulder_left", Vec3::Z, -32.0)
                .with("shoulder_right", Vec3::Z, 32.0)
                .with("shoulder_left", Vec3::X, -15.0)
                .with("shoulder_right", Vec3::X, -15.0)
                .with("elbow_left", Vec3::X, -38.0)
                .with("elbow_right", Vec3::X, -38.0)
                .with("elbow_left", Vec3::Y, -20.0)
                .with("elbow_right", Vec3::Y, 20.0),
            "wave" => rest
                .with("shoulder_right", Vec3::Z, -75.0)
                .with("elbow_right", Vec3::Z, -70.0)
                .with("shoulder_left", Vec3::Z, -25.0)
                .with("neck", Vec3::Y, -12.0),
            "stride" => rest
                .with("hip_left", Vec3::X, -22.0)
                .with("knee_left", Vec3::X, 12.0)
                .with("hip_right", Vec3::X, 14.0)
                .with("knee_right", Vec3::X, 22.0)
                .with("ankle_right", Vec3::X, -14.0)
                .with("shoulder_left", Vec3::Z, -25.0)
                .with("shoulder_right", Vec3::Z, 25.0)
                .with("shoulder_left", Vec3::X, 20.0)
                .with("shoulder_right", Vec3::X, -20.0)
                .with("waist", Vec3::Y, 6.0),
            _ => {
                let names: Vec<&str> = POSES.iter().map(|p| p.0).collect();
                return Err(PoseError::Unknown(name.to_string(), names.join(", ")));
            }
        })
    }

    /// The pose a fraction `t` of the way from `self` to `to`: each joint's rotation by QLERP.
    pub fn towards(&self, to: &Pose, t: f32) -> Pose {
        Pose {
            rotations: std::array::from_fn(|j| qlerp(self.rotations[j], to.rotations[j], t)),
        }
    }

    /// Each joint's motion from the rest pose (forward kinematics): the parent's motion after a
    /// turn about the joint's rest position.
    pub fn motions(&self, skeleton: &Skeleton) -> [Motion; JOINT_COUNT] {
        let mut out = [Motion::IDENTITY; JOINT_COUNT];
        for j in 0..JOINT_COUNT {
            let own = Motion::about(skeleton.joints[j], self.rotations[j]);
            out[j] = match PARENT[j] {
                NONE => own,
                p => out[p].after(&own),
            };
        }
        out
    }
}

/// Moves `positions` by the bones' `motions`, blended at each vertex by `weights` as `blend`
/// says; a vertex past the end of `weights` (weights made for another mesh) follows the root.
pub fn skin(
    positions: &[Vec3],
    weights: &SkinWeights,
    motions: &[Motion; JOINT_COUNT],
    blend: Blend,
) -> Vec<Vec3> {
    let dq: [DualQuat; JOINT_COUNT] = std::array::from_fn(|j| DualQuat::from_motion(&motions[j]));
    let rot: [Mat3; JOINT_COUNT] = std::array::from_fn(|j| Mat3::from_quat(motions[j].rotation));
    const ROOT: ([u8; 4], [f32; 4]) = ([0; 4], [1.0, 0.0, 0.0, 0.0]);
    positions
        .iter()
        .enumerate()
        .map(|(i, &v)| {
            let (js, ws) = match (weights.joints.get(i), weights.weights.get(i)) {
                (Some(j), Some(w)) => (j, w),
                _ => (&ROOT.0, &ROOT.1),
            };
            (v, (js, ws))
        })
        .map(|(v, (js, ws))| match blend {
            Blend::Linear => {
                let mut p = Vec3::ZERO;
                for k in 0..4 {
                    if ws[k] != 0.0 {
                        let m = &motions[js[k] as usize];
                        p += ws[k] * (rot[js[k] as usize] * v + m.translation);
                    }
                }
                p
            }
            Blend::DualQuaternion => {
                let first = dq[js[0] as usize].real;
                let (mut r, mut d) = (ZERO_Q, ZERO_Q);
                for k in 0..4 {
                    if ws[k] == 0.0 {
                        continue;
                    }
                    let q = &dq[js[k] as usize];
                    let w = if first.dot(q.real) < 0.0 {
                        -ws[k]
                    } else {
                        ws[k]
                    };
                    r += q.real * w;
                    d += q.dual * w;
                }
                DualQuat { real: r, dual: d }.apply(v)
            }
            Blend::Qlerp => qlerp_point(v, js, ws, motions, &rot),
        })
        .collect()
}

/// The zero quaternion a weighted sum starts from.
const ZERO_Q: Quat = Quat::from_xyzw(0.0, 0.0, 0.0, 0.0);

/// The seed's improved linear skinning at one vertex (see the module's doc).
fn qlerp_point(
    v: Vec3,
    js: &[u8; 4],
    ws: &[f32; 4],
    motions: &[Motion; JOINT_COUNT],
    rot: &[Mat3; JOINT_COUNT],
) -> Vec3 {
    let used: Vec<usize> = (0..4).filter(|&k| ws[k] != 0.0).collect();
    if used.len() == 1 {
        return motions[js[used[0]] as usize].apply(v);
    }
    // The blended rotation.
    let first = motions[js[used[0]] as usize].rotation;
    let mut q = ZERO_Q;
    for &k in &used {
        let r = motions[js[k] as usize].rotation;
        let r = if first.dot(r) < 0.0 { -r } else { r };
        q += r * ws[k];
    }
    let q = if q.length() > f32::EPSILON {
        q.normalize()
    } else {
        first
    };
    // The centre of rotation: min Σ wₐ w_b |(Rₐ − R_b) r + (tₐ − t_b)|² + ε |r − v|², in f64 (ε
    // only settles r along an axis the pairs leave free: any point of it serves).
    let (mut a, mut b) = (DMat3::ZERO, DVec3::ZERO);
    for (i, &ka) in used.iter().enumerate() {
        for &kb in &used[i + 1..] {
            let (ja, jb) = (js[ka] as usize, js[kb] as usize);
            let w = (ws[ka] * ws[kb]) as f64;
            let d = (rot[ja] - rot[jb]).as_dmat3();
            let e = (motions[ja].translation - motions[jb].translation).as_dvec3();
            a += d.transpose() * d * w;
            b -= d.transpose() * e * w;
        }
    }
    let eps = 1e-9 * ws.iter().map(|&w| (w * w) as f64).sum::<f64>();
    a += DMat3::IDENTITY * eps;
    b += v.as_dvec3() * eps;
    let centre = if a.determinant().abs() > 0.0 {
        (a.inverse() * b).as_vec3()
    } else {
        v
    };
    let mut moved_centre = Vec3::ZERO;
    for &k in &used {
        moved_centre += ws[k] * motions[js[k] as usize].apply(centre);
    }
    q * (v - centre) + moved_centre
}

impl Skeleton {
    /// Places the joints from a body's measurement (`measure_body`) and segmentation
    /// (`segment_body`, one part per face).
    pub fn fit(
        mesh: &TriMesh,
        m: &BodyMeasurement,
        parts: &[BodyPart],
    ) -> Result<Skeleton, PoseError> {
        if parts.len() != mesh.triangles.len() {
            return Err(PoseError::Parts(parts.len(), mesh.triangles.len()));
        }
        let landmark = |name: &'static str| -> Result<Vec3, PoseError> {
            m.landmarks
                .get(name)
                .map(|l| Vec3::from_array(l.position))
                .ok_or_else(|| {
                    let why = m
                        .notes
                        .iter()
                        .find(|n| n.contains(name.split('_').next().unwrap_or(name)))
                        .cloned()
                        .unwrap_or_else(|| "the measurement did not find it".into());
                    PoseError::Landmark(name, why)
                })
        };
        let f = m.frame;
        let axis = |y: f32| Vec3::new(f.axis[0] as f32, y, f.axis[1] as f32);
        let mut joints = [Vec3::ZERO; JOINT_COUNT];
        joints[1] = axis(landmark("waist")?.y);
        joints[2] = landmark("neck")?;
        let upper_arm_r = m
            .measurements
            .get("upper_arm_girth_m")
            .map_or(0.04, |g| *g as f32 / std::f32::consts::TAU);
        let arms = [
            (
                ["shoulder_left", "upper_arm_left", "wrist_left"],
                1.0f32,
                3,
                BodyPart::ArmLeft,
            ),
            (
                ["shoulder_right", "upper_arm_right", "wrist_right"],
                -1.0,
                6,
                BodyPart::ArmRight,
            ),
        ];
        for ([shoulder_name, upper_arm_name, wrist_name], sign, first, part) in arms {
            let acromion = landmark(shoulder_name)?;
            let upper_arm = landmark(upper_arm_name)?;
            let wrist = landmark(wrist_name)?;
            let shoulder = acromion - Vec3::Y * upper_arm_r - Vec3::X * (sign * 0.5 * upper_arm_r);
            // The upper-arm girth is taken 28 % of the arm's length from the shoulder point, the
            // elbow is at 56 %: twice as far along, then centred in the arm there (the mean of
            // the arm's vertices in a slab across it), twice.
            let mut elbow = acromion + 2.0 * (upper_arm - acromion);
            for _ in 0..2 {
                let dir = (elbow - upper_arm).normalize_or(Vec3::NEG_Y);
                elbow = slab_centre(mesh, parts, part, elbow, dir).unwrap_or(elbow);
            }
            let wrist = slab_centre(
                mesh,
                parts,
                part,
                wrist,
                (wrist - elbow).normalize_or(Vec3::NEG_Y),
            )
            .unwrap_or(wrist);
            joints[first] = shoulder;
            joints[first + 1] = elbow;
            joints[first + 2] = wrist;
        }
        let crotch = landmark("crotch")?;
        let legs = [
            ("knee_left", "ankle_left", BodyPart::LegLeft, 9),
            ("knee_right", "ankle_right", BodyPart::LegRight, 12),
        ];
        for (knee_name, ankle_name, part, first) in legs {
            let (knee, ankle) = (landmark(knee_name)?, landmark(ankle_name)?);
            // The thigh's centre a little below the crotch: the mean of the leg's vertices there.
            let level = crotch.y - 0.03;
            let (mut c, mut n) = (Vec3::ZERO, 0usize);
            for (t, &p) in mesh.triangles.iter().zip(parts) {
                if p != part {
                    continue;
                }
                for &v in t {
                    let q = mesh.positions[v as usize];
                    if (q.y - level).abs() < 0.01 {
                        c += q;
                        n += 1;
                    }
                }
            }
            let thigh = if n > 0 {
                c / n as f32
            } else {
                Vec3::new(knee.x, level, knee.z)
            };
            joints[first] = Vec3::new(thigh.x, crotch.y + 0.04 * f.stature, thigh.z);
            joints[first + 1] = knee;
            joints[first + 2] = ankle;
        }
        // The root between the hip joints and the waist (the hip girth's level can lie just over
        // the crotch).
        joints[0] = axis(0.5 * (0.5 * (joints[9].y + joints[12].y) + joints[1].y));
        Ok(Skeleton { joints })
    }

    /// The skin weights of the body it was fitted to: each vertex first follows one bone, by its
    /// face's part and its place along the limb, then the weights blend over the surface.
    pub fn weights(&self, mesh: &TriMesh, parts: &[BodyPart]) -> SkinWeights {
        let n = mesh.positions.len();
        let mut part_of: Vec<Option<BodyPart>> = vec![None; n];
        for (t, &p) in mesh.triangles.iter().zip(parts) {
            for &v in t {
                part_of[v as usize].get_or_insert(p);
            }
        }
        let j = &self.joints;
        let limb = |p: Vec3, first: usize| -> usize {
            // Nearest of the upper and lower segments; past the lower one's end, the end bone.
            let (a, b, c) = (j[first], j[first + 1], j[first + 2]);
            let on = |p: Vec3, a: Vec3, b: Vec3| {
                let d = b - a;
                let t = (p - a).dot(d) / d.length_squared().max(1e-12);
                (p.distance(a + d * t.clamp(0.0, 1.0)), t)
            };
            let (du, _) = on(p, a, b);
            let (dl, tl) = on(p, b, c);
            if du < dl {
                first
            } else if tl > 1.0 {
                first + 2
            } else {
                first + 1
            }
        };
        let rows: Vec<[f32; JOINT_COUNT]> = (0..n)
            .map(|v| {
                let p = mesh.positions[v];
                let bone = match part_of[v] {
                    Some(BodyPart::HeadNeck) => {
                        if p.y >= j[2].y {
                            2
                        } else {
                            1
                        }
                    }
                    Some(BodyPart::ArmLeft) => limb(p, 3),
                    Some(BodyPart::ArmRight) => limb(p, 6),
                    Some(BodyPart::LegLeft) => leg(p, j, 9),
                    Some(BodyPart::LegRight) => leg(p, j, 12),
                    Some(BodyPart::Torso) | None => {
                        if p.y >= j[1].y {
                            1
                        } else {
                            0
                        }
                    }
                };
                let mut row = [0.0; JOINT_COUNT];
                row[bone] = 1.0;
                row
            })
            .collect();
        SkinWeights::from_dense(&smooth_weights(mesh, rows))
    }
}

/// The mean of the vertices of `part`'s faces within 1 cm of the plane through `c` across `d`
/// and 12 cm of `c`: a limb's centre there.
fn slab_centre(
    mesh: &TriMesh,
    parts: &[BodyPart],
    part: BodyPart,
    c: Vec3,
    d: Vec3,
) -> Option<Vec3> {
    let mut seen = vec![false; mesh.positions.len()];
    let (mut sum, mut n) = (Vec3::ZERO, 0usize);
    for (t, &p) in mesh.triangles.iter().zip(parts) {
        if p != part {
            continue;
        }
        for &v in t {
            let q = mesh.positions[v as usize];
            if !seen[v as usize] && (q - c).dot(d).abs() < 0.01 && q.distance(c) < 0.12 {
                seen[v as usize] = true;
                sum += q;
                n += 1;
            }
        }
    }
    (n >= 6).then(|| sum / n as f32)
}

/// A leg vertex's bone by height: thigh above the knee, shin above the ankle, foot below.
fn leg(p: Vec3, j: &[Vec3; JOINT_COUNT], first: usize) -> usize {
    if p.y >= j[first + 1].y {
        first
    } else if p.y >= j[first + 2].y {
        first + 1
    } else {
        first + 2
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_dual_quaternion_moves_a_point_as_its_motion_does() {
        let m = Motion {
            rotation: Quat::from_axis_angle(Vec3::new(1.0, 2.0, -0.5).normalize(), 1.1),
            translation: Vec3::new(0.3, -0.2, 0.7),
        };
        let dq = DualQuat::from_motion(&m);
        for p in [Vec3::ZERO, Vec3::X, Vec3::new(-0.4, 0.9, 0.25)] {
            assert!(dq.apply(p).distance(m.apply(p)) < 1e-5);
        }
        let back = dq.to_motion();
        assert!(back.translation.distance(m.translation) < 1e-5);
        assert!(back.rotation.dot(m.rotation).abs() > 1.0 - 1e-6);
    }

    #[test]
    fn qlerp_halfway_is_slerp_and_takes_the_short_way() {
        let p = Quat::from_axis_angle(Vec3::Y, 0.2);
        let q = Quat::from_axis_angle(Vec3::Y, 1.4);
        let h = qlerp(p, q, 0.5);
        assert!(h.dot(p.slerp(q, 0.5)).abs() > 1.0 - 1e-6);
        // −q is the same rotation: the blend still lands halfway between, not the long way round.
        let h2 = qlerp(p, -q, 0.5);
        assert!(h2.dot(h).abs() > 1.0 - 1e-6);
        // Elsewhere it is close to slerp: for a 1.2 rad arc, within 0.02 rad.
        for k in 0..=10 {
            let t = k as f32 / 10.0;
            let a = qlerp(p, q, t).angle_between(p.slerp(q, t));
            assert!(a < 0.02, "{t}: {a}");
        }
    }

    #[test]
    fn a_child_joint_follows_its_parent_and_keeps_its_bone_length() {
        let skeleton = Skeleton {
            joints: std::array::from_fn(|j| Vec3::new(0.0, j as f32 * 0.1, 0.0)),
        };
        let pose = Pose::rest()
            .with("waist", Vec3::Z, 90.0)
            .with("shoulder_left", Vec3::X, 30.0);
        let m = pose.motions(&skeleton);
        // The waist turns 90° about its own place, so the shoulder joint above it (1 dm up) goes
        // to −x of the waist; the shoulder's own turn leaves its own place where the waist put it.
        let (waist, shoulder) = (skeleton.joints[1], skeleton.joints[3]);
        assert!(m[1].apply(waist).distance(waist) < 1e-6);
        let expect = waist + Vec3::new(-(shoulder.y - waist.y), 0.0, 0.0);
        assert!(m[3].apply(shoulder).distance(expect) < 1e-5);
        let elbow = skeleton.joints[4];
        assert!(
            (m[3].apply(elbow).distance(m[3].apply(shoulder)) - elbow.distance(shoulder)).abs()
                < 1e-6
        );
    }

    /// A tube of radius `r` along x, from −`half` to `half`, and two bones meeting at the origin:
    /// bone 0 still, bone 1 moved by `m`, the weight passing from one to the other linearly
    /// over x ∈ [−`band`, `band`].
    fn two_bone_tube(r: f32, half: f32, band: f32) -> (Vec<Vec3>, SkinWeights) {
        let mut pos = Vec::new();
        let mut w = SkinWeights::default();
        for i in 0..=40 {
            let x = -half + 2.0 * half * i as f32 / 40.0;
            for k in 0..24 {
                let a = std::f32::consts::TAU * k as f32 / 24.0;
                pos.push(Vec3::new(x, r * a.cos(), r * a.sin()));
                let t = ((x + band) / (2.0 * band)).clamp(0.0, 1.0);
                w.joints.push([3, 4, 0, 0]);
                w.weights.push([1.0 - t, t, 0.0, 0.0]);
            }
        }
        (pos, w)
    }

    fn motions_with(m: Motion) -> [Motion; JOINT_COUNT] {
        let mut all = [Motion::IDENTITY; JOINT_COUNT];
        all[4] = m;
        all
    }

    /// The candy wrapper: twisting the far half of a tube by θ about its axis, the linear blend
    /// shrinks the ring where the weights are half and half to r |cos θ/2| (the mean of two
    /// points θ apart on the circle); dual quaternions and QLERP turn it by θ/2 and keep r.
    #[test]
    fn a_twist_shrinks_the_tube_under_linear_blending_only() {
        let (r, theta) = (0.05f32, 120f32.to_radians());
        let (pos, w) = two_bone_tube(r, 0.2, 0.05);
        let motions = motions_with(Motion::about(Vec3::ZERO, Quat::from_rotation_x(theta)));
        let middle: Vec<usize> = (0..pos.len()).filter(|&i| pos[i].x.abs() < 1e-6).collect();
        assert_eq!(middle.len(), 24);
        for blend in Blend::ALL {
            let out = skin(&pos, &w, &motions, blend);
            for &i in &middle {
                let radius = Vec3::new(0.0, out[i].y, out[i].z).length();
                let want = if blend == Blend::Linear {
                    r * (theta / 2.0).cos()
                } else {
                    r
                };
                assert!(
                    (radius - want).abs() < 1e-4 * r.max(want),
                    "{blend:?}: {radius} vs {want}"
                );
                assert!(out[i].x.abs() < 1e-6);
            }
            // Where one bone holds the vertex, every blend moves it rigidly with that bone.
            for (i, p) in pos.iter().enumerate() {
                if p.x > 0.051 {
                    assert!(out[i].distance(motions[4].apply(*p)) < 1e-5);
                } else if p.x < -0.051 {
                    assert!(out[i].distance(*p) < 1e-6);
                }
            }
        }
    }

    /// Weights for fewer vertices than the mesh has: the rest follow the root, none is lost.
    #[test]
    fn vertices_without_weights_follow_the_root() {
        let (pos, mut w) = two_bone_tube(0.05, 0.2, 0.05);
        w.joints.truncate(10);
        w.weights.truncate(10);
        let mut motions = motions_with(Motion::about(Vec3::ZERO, Quat::from_rotation_x(1.0)));
        motions[0] = Motion {
            rotation: Quat::IDENTITY,
            translation: Vec3::new(0.0, 0.5, 0.0),
        };
        for blend in Blend::ALL {
            let out = skin(&pos, &w, &motions, blend);
            assert_eq!(out.len(), pos.len());
            assert!(
                out[10..]
                    .iter()
                    .zip(&pos[10..])
                    .all(|(a, b)| a.distance(*b + Vec3::new(0.0, 0.5, 0.0)) < 1e-6)
            );
        }
    }

    /// A bent elbow: the far half turned 90° about the joint (z through the origin). Linear
    /// blending pulls the half-and-half ring in to cos 45° of its distance from the joint's axis;
    /// dual quaternions and QLERP turn it 45° and keep it.
    #[test]
    fn a_bend_dents_the_joint_under_linear_blending_only() {
        let (pos, w) = two_bone_tube(0.05, 0.2, 0.05);
        let motions = motions_with(Motion::about(
            Vec3::ZERO,
            Quat::from_rotation_z(std::f32::consts::FRAC_PI_2),
        ));
        for blend in Blend::ALL {
            let out = skin(&pos, &w, &motions, blend);
            for i in (0..pos.len()).filter(|&i| pos[i].x.abs() < 1e-6) {
                let (before, after) = (pos[i].truncate().length(), out[i].truncate().length());
                let want = if blend == Blend::Linear {
                    before * std::f32::consts::FRAC_1_SQRT_2
                } else {
                    before
                };
                assert!((after - want).abs() < 1e-5, "{blend:?}: {after} vs {want}");
                assert!((out[i].z - pos[i].z).abs() < 1e-6);
            }
        }
    }
}
