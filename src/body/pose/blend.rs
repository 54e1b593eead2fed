//! Blending the bones at a vertex: dual quaternions (DQS), linear (LBS) or QLERP, and skinning a mesh with them.

use super::*;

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
pub(super) const ZERO_Q: Quat = Quat::from_xyzw(0.0, 0.0, 0.0, 0.0);

/// The seed's improved linear skinning at one vertex (see the module's doc).
pub(super) fn qlerp_point(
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
