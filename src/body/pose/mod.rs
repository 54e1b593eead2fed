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

mod blend;
mod skeleton;
mod weights;
pub use blend::{Blend, DualQuat, qlerp, skin};
pub use weights::SkinWeights;
use weights::*;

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

crate::keys::named_keys! {
    /// The poses a visitor can choose.
    pub enum PoseName {
        APose = "a-pose",
        ArmsDown = "arms-down",
        ArmsForward = "arms-forward",
        Stride = "stride",
        Wave = "wave",
    }
}

/// The poses a visitor can choose, in the order the booth lists them: name, the booth's short
/// label (Chinese and English), and what each does.
pub const POSES: [(PoseName, &str, &str); 5] = [
    (
        PoseName::APose,
        "A字 A-pose",
        "arms held out and down, as the avatar is measured and dressed",
    ),
    (
        PoseName::ArmsDown,
        "垂手 arms down",
        "arms lowered to hang beside the body",
    ),
    (
        PoseName::ArmsForward,
        "前伸 arms forward",
        "upper arms down, forearms held out forward, as if carrying a tray",
    ),
    (
        PoseName::Wave,
        "挥手 wave",
        "the right arm raised and waving",
    ),
    (
        PoseName::Stride,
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
        let known: PoseName = name.parse().map_err(|_| {
            let names: Vec<&str> = POSES.iter().map(|p| p.0.name()).collect();
            PoseError::Unknown(name.to_string(), names.join(", "))
        })?;
        Ok(Pose::of(known))
    }

    /// The pose `name` stands for.
    pub fn of(name: PoseName) -> Pose {
        let rest = Pose::rest();
        match name {
            PoseName::APose => rest,
            PoseName::ArmsDown => rest
                .with("shoulder_left", Vec3::Z, -32.0)
                .with("shoulder_right", Vec3::Z, 32.0)
                .with("elbow_left", Vec3::X, -8.0)
                .with("elbow_right", Vec3::X, -8.0),
            PoseName::ArmsForward => rest
                .with("shoulder_left", Vec3::Z, -32.0)
                .with("shoulder_right", Vec3::Z, 32.0)
                .with("shoulder_left", Vec3::X, -15.0)
                .with("shoulder_right", Vec3::X, -15.0)
                .with("elbow_left", Vec3::X, -38.0)
                .with("elbow_right", Vec3::X, -38.0)
                .with("elbow_left", Vec3::Y, -20.0)
                .with("elbow_right", Vec3::Y, 20.0),
            PoseName::Wave => rest
                .with("shoulder_right", Vec3::Z, -75.0)
                .with("elbow_right", Vec3::Z, -70.0)
                .with("shoulder_left", Vec3::Z, -25.0)
                .with("neck", Vec3::Y, -12.0),
            PoseName::Stride => rest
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
        }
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

#[cfg(test)]
mod tests;
