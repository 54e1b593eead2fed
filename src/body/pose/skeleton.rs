//! The skeleton placed from the body's landmarks: each joint at the centre of the body's slab round it.

use super::*;
use crate::body::measure::{Landmark, Measure};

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
        let landmark = |name: Landmark| -> Result<Vec3, PoseError> {
            m.landmarks
                .get(&name)
                .map(|l| Vec3::from_array(l.position))
                .ok_or_else(|| {
                    let why = m
                        .notes
                        .iter()
                        .find(|n| {
                            let name = name.name();
                            n.contains(name.split('_').next().unwrap_or(name))
                        })
                        .cloned()
                        .unwrap_or_else(|| "the measurement did not find it".into());
                    PoseError::Landmark(name.name(), why)
                })
        };
        let f = m.frame;
        let axis = |y: f32| Vec3::new(f.axis[0] as f32, y, f.axis[1] as f32);
        let mut joints = [Vec3::ZERO; JOINT_COUNT];
        joints[1] = axis(landmark(Landmark::Waist)?.y);
        joints[2] = landmark(Landmark::Neck)?;
        let upper_arm_r = m
            .measurements
            .get(&Measure::UpperArmGirth)
            .map_or(0.04, |g| *g as f32 / std::f32::consts::TAU);
        let arms = [
            (
                [
                    Landmark::ShoulderLeft,
                    Landmark::UpperArmLeft,
                    Landmark::WristLeft,
                ],
                1.0f32,
                3,
                BodyPart::ArmLeft,
            ),
            (
                [
                    Landmark::ShoulderRight,
                    Landmark::UpperArmRight,
                    Landmark::WristRight,
                ],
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
        let crotch = landmark(Landmark::Crotch)?;
        let legs = [
            (
                Landmark::KneeLeft,
                Landmark::AnkleLeft,
                BodyPart::LegLeft,
                9,
            ),
            (
                Landmark::KneeRight,
                Landmark::AnkleRight,
                BodyPart::LegRight,
                12,
            ),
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
pub(super) fn slab_centre(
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
pub(super) fn leg(p: Vec3, j: &[Vec3; JOINT_COUNT], first: usize) -> usize {
    if p.y >= j[first + 1].y {
        first
    } else if p.y >= j[first + 2].y {
        first + 1
    } else {
        first + 2
    }
}
