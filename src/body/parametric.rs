//! The parametric mannequin: a watertight, single-component A-pose body (feet on y = 0, facing
//! +Z, Y up, arms 45° below horizontal) from a handful of tape measurements.
//!
//! Construction: the torso and neck are a loft of superelliptic horizontal sections whose
//! half-width and half-depth follow monotone splines through knots at the anatomical levels
//! (crotch, hip, waist, chest, armpit, shoulder, neck); at the chest, waist, hip and neck levels
//! the section's perimeter is the requested girth (depth/breadth ratios from ANSUR II means). Head,
//! arms, hands, legs and feet are ellipsoids and round cones joined by smooth unions that leave the
//! measured levels untouched. The implicit body is polygonised by marching cubes, vertices are
//! projected onto the exact surface and relaxed tangentially, and a last pass scales the torso
//! rings around each measured level so the loop there has exactly the requested tape girth (the
//! polygon of a sampled curve is a little shorter than the curve).

use super::girth::torso_girth_at;
use super::sizes::{Sex, Size, ansur, normal_quantile};
use crate::geom::marching::{Grid, marching_cubes};
use crate::geom::mesh::TriMesh;
use crate::geom::sdf::{
    Ellipsoid, Loft, Pchip, RoundCone, project_to_surface, smin, superellipse_perimeter,
};
use glam::{Vec2, Vec3};
use serde::{Deserialize, Serialize};

/// Tape measurements of a body, all in metres.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BodyParams {
    pub sex: Sex,
    pub stature: f32,
    pub neck_girth: f32,
    pub chest_girth: f32,
    pub waist_girth: f32,
    pub hip_girth: f32,
    /// Biacromial breadth (acromion to acromion).
    pub shoulder_width: f32,
    /// Acromion to wrist (stylion).
    pub arm_length: f32,
    pub crotch_height: f32,
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum BodyError {
    #[error(
        "{name} = {value} m is outside the range a body can have ({min}–{max} m); check the unit (metres)"
    )]
    OutOfRange {
        name: &'static str,
        value: f32,
        min: f32,
        max: f32,
    },
    #[error(
        "the waist girth {waist} m is larger than both chest ({chest} m) and hip ({hip} m) by more than 30 %; the mannequin cannot take that shape"
    )]
    Proportions { waist: f32, chest: f32, hip: f32 },
}

impl BodyParams {
    /// Every measurement at percentile `p` (0–100) of the ANSUR II population for `sex`.
    pub fn percentile(sex: Sex, p: f64) -> BodyParams {
        let z = normal_quantile(p / 100.0);
        let s = ansur(sex);
        let v = |(m, sd): (f64, f64)| (m + z * sd) as f32;
        BodyParams {
            sex,
            stature: v(s.stature),
            neck_girth: v(s.neck_girth),
            chest_girth: v(s.chest_girth),
            waist_girth: v(s.waist_girth),
            hip_girth: v(s.hip_girth),
            shoulder_width: v(s.shoulder_width),
            arm_length: v(s.arm_length),
            crotch_height: v(s.crotch_height),
        }
    }

    pub fn size(sex: Sex, size: Size) -> BodyParams {
        BodyParams::percentile(sex, size.percentile())
    }

    pub fn check(&self) -> Result<(), BodyError> {
        let ranges: [(&'static str, f32, f32, f32); 8] = [
            ("stature", self.stature, 1.2, 2.3),
            ("neck girth", self.neck_girth, 0.22, 0.6),
            ("chest girth", self.chest_girth, 0.6, 1.6),
            ("waist girth", self.waist_girth, 0.5, 1.6),
            ("hip girth", self.hip_girth, 0.7, 1.7),
            ("shoulder width", self.shoulder_width, 0.25, 0.55),
            ("arm length", self.arm_length, 0.35, 0.85),
            (
                "crotch height",
                self.crotch_height,
                0.38 * self.stature,
                0.56 * self.stature,
            ),
        ];
        for (name, value, min, max) in ranges {
            if !(value >= min && value <= max) {
                return Err(BodyError::OutOfRange {
                    name,
                    value,
                    min,
                    max,
                });
            }
        }
        if self.waist_girth > 1.3 * self.chest_girth.max(self.hip_girth) {
            return Err(BodyError::Proportions {
                waist: self.waist_girth,
                chest: self.chest_girth,
                hip: self.hip_girth,
            });
        }
        Ok(())
    }
}

/// Heights of the measured levels and other landmarks the generator placed (m).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct BodyLevels {
    pub neck: f32,
    pub shoulder: f32,
    pub armpit: f32,
    pub chest: f32,
    pub waist: f32,
    pub hip: f32,
    pub crotch: f32,
    pub knee: f32,
}

/// The implicit body: its parts, to be evaluated or polygonised.
#[derive(Clone, Debug)]
pub struct BodyShape {
    pub params: BodyParams,
    pub levels: BodyLevels,
    pub torso: Loft,
    pub head: Ellipsoid,
    /// Upper arm and forearm, left (+X) then right.
    pub arms: [[RoundCone; 2]; 2],
    /// Hands as oriented ellipsoids: centre, axes (length, thickness, width), radii.
    pub hands: [(Vec3, [Vec3; 3], Vec3); 2],
    /// Thigh, knee-to-calf, calf-to-ankle and foot, left then right.
    pub legs: [[RoundCone; 4]; 2],
}

/// Which part of the body dominates at a point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    Torso,
    Head,
    Arm(usize),
    Leg(usize),
}

/// Blend widths (m) of the smooth unions.
const HEAD_BLEND: f32 = 0.02;
const ARM_BLEND: f32 = 0.035;
const LEG_BLEND: f32 = 0.02;
const LIMB_BLEND: f32 = 0.025;
/// The loft's superellipse exponent: 2 is an ellipse; a little more squares the torso.
const TORSO_EXPONENT: f32 = 2.3;

/// Fractions of stature at which ANSUR II places the levels (means of 1,986 women and 4,082
/// men: chestheight, waistheightomphalion, buttockheight, axillaheight, acromialheight,
/// cervicaleheight, kneeheightmidpatella over stature).
struct Proportions {
    chest: f32,
    waist: f32,
    hip: f32,
    armpit: f32,
    acromion: f32,
    cervicale: f32,
    knee: f32,
    /// depth / breadth of the chest, waist and hip sections.
    chest_ratio: f32,
    waist_ratio: f32,
    hip_ratio: f32,
}

fn proportions(sex: Sex) -> Proportions {
    match sex {
        Sex::Female => Proportions {
            chest: 0.7194,
            waist: 0.6018,
            hip: 0.5119,
            armpit: 0.7608,
            acromion: 0.8198,
            cervicale: 0.8570,
            knee: 0.2757,
            chest_ratio: 0.919,
            waist_ratio: 0.710,
            hip_ratio: 0.658,
        },
        Sex::Male => Proportions {
            chest: 0.7352,
            waist: 0.6016,
            hip: 0.5056,
            armpit: 0.7568,
            acromion: 0.8203,
            cervicale: 0.8640,
            knee: 0.2781,
            chest_ratio: 0.877,
            waist_ratio: 0.729,
            hip_ratio: 0.711,
        },
    }
}

/// Half-width of a torso section of girth `g` and depth/breadth ratio `r`.
fn half_width_for_girth(g: f32, r: f32) -> f32 {
    (g as f64 / superellipse_perimeter(1.0, r as f64, TORSO_EXPONENT as f64)) as f32
}

/// A hand: its centre, its axes (along the forearm, its thickness, its width) and its radii.
type Hand = (Vec3, [Vec3; 3], Vec3);

/// Each arm (left, right) as upper arm and forearm, hanging in the A-pose from a shoulder joint
/// under the acromion, and each hand beyond its wrist.
fn arms_and_hands(
    arm_length: f32,
    sw2: f32,
    acromion_y: f32,
    chest_k: f32,
    stature_k: f32,
) -> ([[RoundCone; 2]; 2], [Hand; 2]) {
    let upper_len = 0.563 * arm_length;
    let fore_len = 0.437 * arm_length;
    let mut arms = [[RoundCone::NONE; 2]; 2];
    let mut hands = [(Vec3::ZERO, [Vec3::ZERO; 3], Vec3::ZERO); 2];
    for (i, side) in [1.0f32, -1.0].into_iter().enumerate() {
        let joint = Vec3::new(side * (sw2 - 0.035), acromion_y - 0.045, -0.005);
        let d_upper = Vec3::new(side * 0.70, -0.70, 0.06).normalize();
        let elbow = joint + d_upper * upper_len;
        let d_fore = Vec3::new(side * 0.62, -0.78, 0.10).normalize();
        let wrist = elbow + d_fore * fore_len;
        arms[i] = [
            RoundCone {
                a: joint,
                b: elbow,
                ra: 0.050 * chest_k,
                rb: 0.036 * chest_k,
            },
            RoundCone {
                a: elbow,
                b: wrist,
                ra: 0.037 * chest_k,
                rb: 0.0255 * chest_k,
            },
        ];
        let thickness = (d_fore.cross(Vec3::Z)).normalize() * side;
        let width = d_fore.cross(thickness).normalize();
        hands[i] = (
            wrist + d_fore * 0.085 * stature_k,
            [d_fore, thickness, width],
            Vec3::new(0.095 * stature_k, 0.024, 0.046 * stature_k),
        );
    }
    (arms, hands)
}

/// Each leg (left, right) as thigh, knee to calf, calf to ankle, and foot.
fn legs_of(
    ha: f32,
    crotch: f32,
    knee_y: f32,
    s: f32,
    stature_k: f32,
    hip_k: f32,
) -> [[RoundCone; 4]; 2] {
    let foot_len = 0.151 * s;
    let mut legs = [[RoundCone::NONE; 4]; 2];
    for (i, side) in [1.0f32, -1.0].into_iter().enumerate() {
        let hip_joint = Vec3::new(side * 0.42 * ha, crotch + 0.035, -0.012);
        let knee = Vec3::new(side * 0.50 * ha, knee_y, 0.0);
        let calf = Vec3::new(side * 0.48 * ha, knee_y - 0.06 * s, -0.012);
        let ankle = Vec3::new(side * 0.44 * ha, 0.07 * stature_k, -0.01);
        let heel = Vec3::new(ankle.x, 0.035, ankle.z - 0.03);
        let toe_r = 0.024;
        let toe = Vec3::new(ankle.x * 1.12, toe_r, heel.z - 0.035 + foot_len - toe_r);
        legs[i] = [
            RoundCone {
                a: hip_joint,
                b: knee,
                ra: 0.085 * hip_k,
                rb: 0.052 * hip_k,
            },
            RoundCone {
                a: knee,
                b: calf,
                ra: 0.050 * hip_k,
                rb: 0.057 * hip_k,
            },
            RoundCone {
                a: calf,
                b: ankle,
                ra: 0.057 * hip_k,
                rb: 0.033 * hip_k,
            },
            RoundCone {
                a: heel,
                b: toe,
                ra: 0.035,
                rb: toe_r,
            },
        ];
    }
    legs
}

impl BodyShape {
    pub fn new(p: BodyParams) -> Result<BodyShape, BodyError> {
        p.check()?;
        let pr = proportions(p.sex);
        let s = p.stature;
        let mean = ansur(p.sex);
        let chest_k = p.chest_girth / mean.chest_girth.0 as f32;
        let hip_k = p.hip_girth / mean.hip_girth.0 as f32;
        let crotch = p.crotch_height;
        let hip_y = (pr.hip * s).max(crotch + 0.04);
        let waist_y = (pr.waist * s).max(hip_y + 0.08);
        let chest_y = (pr.chest * s).max(waist_y + 0.1);
        let armpit_y = (pr.armpit * s).max(chest_y + 0.04);
        let acromion_y = (pr.acromion * s).max(armpit_y + 0.06);
        let neck_base_y = pr.cervicale * s - 0.005;
        let neck_y = neck_base_y + 0.013 * s;
        let (ca, wa, ha) = (
            half_width_for_girth(p.chest_girth, pr.chest_ratio),
            half_width_for_girth(p.waist_girth, pr.waist_ratio),
            half_width_for_girth(p.hip_girth, pr.hip_ratio),
        );
        let (cb, wb, hb) = (ca * pr.chest_ratio, wa * pr.waist_ratio, ha * pr.hip_ratio);
        // The neck section is nearly round (depth/breadth 0.9).
        let na = half_width_for_girth(p.neck_girth, 0.9);
        let nb = na * 0.9;
        let sw2 = p.shoulder_width * 0.5;
        let knots: Vec<(f32, f32, f32, f32)> = vec![
            (crotch, ha * 0.80, hb * 0.85, -0.012),
            (hip_y, ha, hb, -0.015),
            (waist_y, wa, wb, 0.0),
            (chest_y, ca, cb, 0.012),
            (armpit_y, ca * 0.97, cb * 0.93, 0.002),
            (
                acromion_y - 0.025,
                (sw2 * 0.80).min(ca * 0.97),
                cb * 0.80,
                -0.008,
            ),
            (acromion_y + 0.008, sw2 * 0.60, cb * 0.62, -0.015),
            (neck_base_y, na * 1.35, nb * 1.30, -0.012),
            (neck_y, na, nb, 0.0),
            (neck_y + 0.05, na * 0.95, nb * 0.95, 0.006),
        ];
        let spline = |f: fn(&(f32, f32, f32, f32)) -> f32| {
            Pchip::new(&knots.iter().map(|k| (k.0, f(k))).collect::<Vec<_>>())
        };
        let torso = Loft {
            half_width: spline(|k| k.1),
            half_depth: spline(|k| k.2),
            centre_z: spline(|k| k.3),
            exponent: TORSO_EXPONENT,
            y0: crotch,
            y1: neck_y + 0.05,
        };
        let stature_k = s / mean.stature.0 as f32;
        let head_h = 0.13 * s;
        let head = Ellipsoid {
            centre: Vec3::new(0.0, s - head_h * 0.5, 0.012),
            radii: Vec3::new(0.075 * stature_k, head_h * 0.5, 0.097 * stature_k),
        };
        let (arms, hands) = arms_and_hands(p.arm_length, sw2, acromion_y, chest_k, stature_k);
        let knee_y = pr.knee * s;
        let legs = legs_of(ha, crotch, knee_y, s, stature_k, hip_k);
        let levels = BodyLevels {
            neck: neck_y,
            shoulder: acromion_y,
            armpit: armpit_y,
            chest: chest_y,
            waist: waist_y,
            hip: hip_y,
            crotch,
            knee: knee_y,
        };
        Ok(BodyShape {
            params: p,
            levels,
            torso,
            head,
            arms,
            hands,
            legs,
        })
    }

    pub fn arm_distance(&self, i: usize, p: Vec3) -> f32 {
        let [u, f] = &self.arms[i];
        let (c, axes, r) = &self.hands[i];
        let q = p - *c;
        let local = Vec3::new(q.dot(axes[0]), q.dot(axes[1]), q.dot(axes[2]));
        let hand = Ellipsoid {
            centre: Vec3::ZERO,
            radii: *r,
        }
        .distance(local);
        smin(smin(u.distance(p), f.distance(p), LIMB_BLEND), hand, 0.015)
    }

    pub fn leg_distance(&self, i: usize, p: Vec3) -> f32 {
        let [t, k, c, f] = &self.legs[i];
        smin(
            smin(
                smin(t.distance(p), k.distance(p), LIMB_BLEND),
                c.distance(p),
                LIMB_BLEND,
            ),
            f.distance(p),
            0.03,
        )
    }

    /// Signed value of the implicit body at `p` (negative inside; near the surface roughly metres).
    pub fn value(&self, p: Vec3) -> f32 {
        let mut v = smin(self.torso.distance(p), self.head.distance(p), HEAD_BLEND);
        for i in 0..2 {
            v = smin(v, self.arm_distance(i, p), ARM_BLEND);
        }
        for i in 0..2 {
            v = smin(v, self.leg_distance(i, p), LEG_BLEND);
        }
        v
    }

    /// The part whose own value is smallest at `p`.
    pub fn dominant_part(&self, p: Vec3) -> Part {
        let mut best = (self.torso.distance(p), Part::Torso);
        let mut consider = |v: f32, part: Part| {
            if v < best.0 {
                best = (v, part);
            }
        };
        consider(self.head.distance(p), Part::Head);
        for i in 0..2 {
            consider(self.arm_distance(i, p), Part::Arm(i));
            consider(self.leg_distance(i, p), Part::Leg(i));
        }
        best.1
    }

    /// A box that holds the whole body.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let mut min = Vec3::new(
            -self.torso.half_width.eval(self.levels.hip) - 0.05,
            -0.01,
            -0.3,
        );
        let mut max = Vec3::new(-min.x, self.params.stature + 0.01, 0.3);
        for (c, _, r) in &self.hands {
            min = min.min(*c - Vec3::splat(r.max_element() + 0.02));
            max = max.max(*c + Vec3::splat(r.max_element() + 0.02));
        }
        for leg in &self.legs {
            max.z = max.z.max(leg[3].b.z + leg[3].rb + 0.02);
        }
        (min, max)
    }
}

/// Grid spacing (m) of the polygonisation: about 20k triangles for an average body.
pub const BODY_GRID_STEP: f32 = 0.0125;

/// The grid step for a body: `BODY_GRID_STEP` for an average woman, growing with size so every
/// body lands near 22k triangles.
fn grid_step(p: &BodyParams) -> f32 {
    BODY_GRID_STEP * ((p.stature / 1.63) * (p.hip_girth.max(p.chest_girth) / 1.0)).sqrt() * 1.07
}

/// A generated body mesh with what it was made from.
pub struct GeneratedBody {
    pub mesh: TriMesh,
    pub shape: BodyShape,
}

/// Makes the mannequin mesh for `params` (deterministic).
pub fn generate_body(params: BodyParams) -> Result<GeneratedBody, BodyError> {
    let shape = BodyShape::new(params)?;
    let mesh = mesh_of_shape(&shape);
    Ok(GeneratedBody { mesh, shape })
}

/// Polygonises a (possibly edited) body shape into the mannequin mesh.
pub fn mesh_of_shape(shape: &BodyShape) -> TriMesh {
    let params = shape.params;
    let f = |p: Vec3| shape.value(p);
    let (min, max) = shape.bounds();
    let grid = Grid::sample(min, max, grid_step(&params), f);
    let mut mesh = marching_cubes(&grid, |p| project_to_surface(&f, p, 4));
    relax_on_surface(&mut mesh, &f, 3);
    let ground = mesh.bounding_box().min.y;
    for p in &mut mesh.positions {
        p.y -= ground;
    }
    correct_girths(&mut mesh, shape);
    mesh.groups = vec![crate::geom::mesh::FaceGroup {
        name: "body".into(),
        faces: (0..mesh.triangles.len() as u32).collect(),
    }];
    mesh.with_vertex_normals()
}

/// Tangential relaxation: each vertex moves halfway to its neighbours' centroid, then back onto
/// the surface, evening out the slivers marching cubes leaves.
pub fn relax_on_surface(mesh: &mut TriMesh, f: &impl Fn(Vec3) -> f32, iterations: usize) {
    let n = mesh.positions.len();
    let mut neighbours: Vec<Vec<u32>> = vec![Vec::new(); n];
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            neighbours[a as usize].push(b);
            neighbours[b as usize].push(a);
        }
    }
    for list in &mut neighbours {
        list.sort_unstable();
        list.dedup();
    }
    for _ in 0..iterations {
        let old = mesh.positions.clone();
        for (v, list) in neighbours.iter().enumerate() {
            if list.is_empty() {
                continue;
            }
            let c = list.iter().map(|&u| old[u as usize]).sum::<Vec3>() / list.len() as f32;
            mesh.positions[v] = project_to_surface(f, old[v].lerp(c, 0.5), 4);
        }
    }
}

/// Scales torso rings about each measured level so its tape girth is exactly the parameter.
fn correct_girths(mesh: &mut TriMesh, shape: &BodyShape) {
    let p = &shape.params;
    let l = &shape.levels;
    let targets = [
        (l.neck, p.neck_girth),
        (l.chest, p.chest_girth),
        (l.waist, p.waist_girth),
        (l.hip, p.hip_girth),
    ];
    let torso_vertex: Vec<bool> = mesh
        .positions
        .iter()
        .map(|&v| shape.dominant_part(v) == Part::Torso)
        .collect();
    for _pass in 0..3 {
        for &(y, target) in &targets {
            let zc = shape.torso.centre_z.eval(y);
            let Some(g) = torso_girth_at(mesh, y, Vec2::new(0.0, zc)) else {
                continue;
            };
            let s = target as f64 / g.tape;
            if (s - 1.0).abs() < 1e-6 {
                continue;
            }
            for (v, pos) in mesh.positions.iter_mut().enumerate() {
                let dy = (pos.y - y).abs();
                if !torso_vertex[v] || dy > 0.07 {
                    continue;
                }
                // Full scale within 2.5 cm (every edge the level crosses), fading out by 7 cm.
                let w = if dy <= 0.025 {
                    1.0
                } else {
                    let t = (0.07 - dy) / 0.045;
                    t * t * (3.0 - 2.0 * t)
                };
                let k = 1.0 + (s as f32 - 1.0) * w;
                pos.x *= k;
                pos.z = zc + (pos.z - zc) * k;
            }
        }
    }
}
