//! Measuring an A-pose body from its slice loops (seed 000 §4.3 ring cutting, seed 001 "Human
//! body decomposition", seed 004 §5.1 feature points): the body is cut by 400 horizontal planes;
//! the torso loop at each level is the closed loop around the body's axis.
//!
//! Rules, from the feet up: the **crotch** is the lowest level where a loop encloses the axis (two
//! leg loops become one); the **armpit** is the highest level, coming down from 80 % of stature, where
//! separate arm loops (over 15 cm round) appear left and right of the torso; the **neck** is the smallest torso
//! girth between the shoulders and the head; the **chest** the largest torso girth in the 12 %
//! of stature below the armpit; the **hip** the largest torso girth in the 12 % of stature above
//! the crotch; the **waist** the smallest torso girth between hip and chest; **knees** and
//! **ankles** the smallest leg girths at 20–35 % and 3–12 % of stature; the **thigh** the largest
//! leg girth in the 6 % of stature below the crotch, the **calf** the largest at 12–25 %. The
//! **neck points** (front, back, sides) are the extremes of the neck loop; the **shoulder
//! points** the corners of the front outline between the neck sides and the arms (shoulder width
//! between them); the **bust point** the front-most point of the torso near the chest level, the
//! **under-bust** the sharpest turn of the front profile below it (none on a body without a fold
//! there, with a note saying so); the **back length** follows the back profile from the back neck
//! point to the waist level. Arm girths, the wrist and the arm length are taken across the arm's
//! own axis (`body::arm`). Girths are tape girths
//! (convex hull of the loop), raw loop perimeters beside, and only at levels where the torso loop
//! is centred on the axis and has no hand joined to it. Names follow ISO 8559-1.
//!
//! A body whose arms never hang free of a torso narrower than 35 % of stature (a T-pose, or arms
//! against the sides) is refused with a reason: no number is given that the rules could not find.

use crate::geom::mesh::TriMesh;
use crate::geom::slice::{Plane, SliceLoop, slice_horizontal};
use glam::{DVec2, Vec3};
use serde::Serialize;
use std::collections::BTreeMap;

/// Planes cut through the body's height.
pub const PLANES: usize = 400;
/// How far (m) a torso loop's centre may lie from the axis sideways; a leg's lies 8–12 cm out.
const TORSO_OFFSET_X: f64 = 0.05;
/// The smallest perimeter (m) of a loop that counts as an arm at the armpit: an upper arm is
/// 25–40 cm round; smaller loops there are the tips of the shoulders.
const MIN_ARM_LOOP: f64 = 0.15;
/// How sharply (m, second difference of the front profile over ±1 % of stature) the front of
/// the torso must turn under the bust for the fold there to be the under-bust level.
const MIN_FOLD: f32 = 0.003;

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum MeasureError {
    #[error("the body is {0:.2} m tall; measuring needs 1.0–2.5 m (check its unit)")]
    Height(f32),
    #[error("no loop encloses the body's axis at mid-height; is the body standing upright, Y up?")]
    NoTorso,
    #[error(
        "no torso loop was found in the band where the {0} should be; the body's proportions are outside what the rules expect"
    )]
    NoLevel(&'static str),
    #[error("the legs never join into one loop (no crotch found); is this a whole standing body?")]
    NoCrotch,
    #[error(
        "no arm hangs free of the torso on both sides (no armpit found); the body must be in A-pose, not T-pose or with arms against the sides"
    )]
    NoArmpits,
}

crate::keys::named_keys! {
    /// A body's landmarks (ISO 8559-1 names).
    pub enum Landmark {
        AnkleLeft = "ankle_left",
        AnkleRight = "ankle_right",
        ArmpitLeft = "armpit_left",
        ArmpitRight = "armpit_right",
        BustPoint = "bust_point",
        /// The centre of the chest girth's loop (as for the hip, neck, waist and under-bust).
        Chest = "chest",
        Crotch = "crotch",
        HeadTop = "head_top",
        Hip = "hip",
        KneeLeft = "knee_left",
        KneeRight = "knee_right",
        Neck = "neck",
        NeckBack = "neck_back",
        NeckFront = "neck_front",
        NeckLeft = "neck_left",
        NeckRight = "neck_right",
        ShoulderLeft = "shoulder_left",
        ShoulderRight = "shoulder_right",
        UnderBust = "under_bust",
        UpperArmLeft = "upper_arm_left",
        UpperArmRight = "upper_arm_right",
        Waist = "waist",
        WristLeft = "wrist_left",
        WristRight = "wrist_right",
    }
}

crate::keys::named_keys! {
    /// A body's measurements (m; girths are tape girths).
    pub enum Measure {
        AnkleGirth = "ankle_girth_m",
        ArmLength = "arm_length_m",
        BackLength = "back_length_m",
        CalfGirth = "calf_girth_m",
        ChestGirth = "chest_girth_m",
        CrotchHeight = "crotch_height_m",
        HipGirth = "hip_girth_m",
        KneeGirth = "knee_girth_m",
        NeckGirth = "neck_girth_m",
        ShoulderWidth = "shoulder_width_m",
        Stature = "stature_m",
        ThighGirth = "thigh_girth_m",
        UnderBustGirth = "under_bust_girth_m",
        UpperArmGirth = "upper_arm_girth_m",
        WaistGirth = "waist_girth_m",
        WristGirth = "wrist_girth_m",
    }
}

crate::keys::named_keys! {
    /// The loops whose raw perimeter is kept beside their tape girth.
    pub enum Girth {
        Chest = "chest",
        Hip = "hip",
        Neck = "neck",
        UnderBust = "under_bust",
        UpperArm = "upper_arm",
        Waist = "waist",
        Wrist = "wrist",
    }
}

/// Where a landmark is, and the rule that found it.
#[derive(Clone, Debug, Serialize)]
pub struct Mark {
    pub position: [f32; 3],
    /// The rule that found it.
    pub rule: &'static str,
}

impl Mark {
    pub fn at(&self) -> Vec3 {
        Vec3::from(self.position)
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct BodyMeasurement {
    pub landmarks: BTreeMap<Landmark, Mark>,
    /// Metres; girths are tape girths.
    pub measurements: BTreeMap<Measure, f64>,
    /// Raw loop perimeters beside each tape girth.
    pub loop_perimeters: BTreeMap<Girth, f64>,
    /// What could not be measured, and why, in words.
    pub notes: Vec<String>,
    /// Where the rules cut the body, for segmentation.
    pub frame: BodyFrame,
}

/// The levels and axis the measurement found (m, in the mesh's frame).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct BodyFrame {
    /// The torso's axis at mid-height (x, z).
    pub axis: [f64; 2],
    pub floor_y: f32,
    pub stature: f32,
    pub crotch_y: f32,
    pub armpit_y: f32,
    pub neck_y: f32,
    /// How far from the axis (in x) the arms part from the torso at the armpit level.
    pub armpit_offset_x: f32,
}

struct Level {
    y: f32,
    loops: Vec<SliceLoop>,
    torso: Option<usize>,
}

/// The body cut into its levels, with the torso loop followed through them and the axis it
/// stands on: what every rule reads.
struct Levels {
    levels: Vec<Level>,
    /// The torso's axis at mid-height (x, z).
    axis: DVec2,
    floor_y: f32,
    stature: f32,
}

/// The levels the rules find first, and the girths there.
struct KeyLevels {
    crotch: usize,
    armpit: usize,
    neck: (usize, f64),
    chest: (usize, f64),
    hip: (usize, f64),
    waist: (usize, f64),
}

/// What measuring finds, filled in rule by rule.
#[derive(Default)]
struct Found {
    marks: BTreeMap<Landmark, Mark>,
    m: BTreeMap<Measure, f64>,
    raw: BTreeMap<Girth, f64>,
    notes: Vec<String>,
}

impl Found {
    fn mark(&mut self, at: Landmark, position: Vec3, rule: &'static str) {
        self.marks.insert(
            at,
            Mark {
                position: position.to_array(),
                rule,
            },
        );
    }
    fn at(&self, l: Landmark) -> Vec3 {
        self.marks[&l].at()
    }
}

fn tape(l: &SliceLoop, y: f32) -> f64 {
    l.hull_perimeter(&Plane::horizontal(y))
}

pub fn measure_body(mesh: &TriMesh) -> Result<BodyMeasurement, MeasureError> {
    let lv = Levels::cut(mesh)?;
    let keys = lv.key_levels()?;
    let mut found = Found::default();
    found.m.insert(Measure::Stature, lv.stature as f64);
    found.m.insert(
        Measure::CrotchHeight,
        (lv.levels[keys.crotch].y - lv.floor_y) as f64,
    );
    lv.torso_girths(&keys, &mut found);
    lv.extremes(mesh, &keys, &mut found);
    lv.legs(&keys, &mut found);
    lv.neck_points(&keys, &mut found);
    lv.shoulder_points(mesh, &keys, &mut found)?;
    let armpit_offset_x = lv.arms(mesh, &keys, &mut found);
    lv.bust(&keys, &mut found)?;
    lv.back_length(&keys, &mut found);
    let frame = BodyFrame {
        axis: [lv.axis.x, lv.axis.y],
        floor_y: lv.floor_y,
        stature: lv.stature,
        crotch_y: lv.levels[keys.crotch].y,
        armpit_y: lv.levels[keys.armpit].y,
        neck_y: lv.levels[keys.neck.0].y,
        armpit_offset_x,
    };
    Ok(BodyMeasurement {
        landmarks: found.marks,
        measurements: found.m,
        loop_perimeters: found.raw,
        notes: found.notes,
        frame,
    })
}

/// The extreme point of a loop by `key`.
fn extreme(l: &SliceLoop, key: fn(Vec3) -> f32) -> Vec3 {
    l.positions()
        .max_by(|a, b| key(*a).total_cmp(&key(*b)))
        .expect("a loop has points")
}

impl Levels {
    /// Cuts the body into `PLANES` levels, finds its axis, and follows the torso loop up and
    /// down from mid-height.
    fn cut(mesh: &TriMesh) -> Result<Levels, MeasureError> {
        let bb = mesh.bounding_box();
        let stature = bb.size().y;
        if !(1.0..=2.5).contains(&stature) {
            return Err(MeasureError::Height(stature));
        }
        let (y0, s) = (bb.min.y, stature);
        let heights: Vec<f32> = (0..PLANES)
            .map(|k| y0 + (k as f32 + 0.5) * s / PLANES as f32)
            .collect();
        let sliced = slice_horizontal(&mesh.positions, &mesh.triangles, &heights);
        // The axis: the centre of the loop around the bounding box's middle at 60 % of stature.
        let mid = (0.6 * PLANES as f32) as usize;
        let centre = DVec2::new(bb.center().x as f64, bb.center().z as f64);
        // The largest closed loop centred near the middle of the bounding box (the box's own
        // centre can fall outside the torso: the feet reach forward).
        let axis_loop = sliced[mid]
            .iter()
            .filter(|l| l.closed && (l.centroid().x as f64 - centre.x).abs() < 0.1)
            .max_by(|a, b| a.perimeter().total_cmp(&b.perimeter()))
            .ok_or(MeasureError::NoTorso)?;
        let c = axis_loop.centroid();
        let axis = DVec2::new(c.x as f64, c.z as f64);
        let levels: Vec<Level> = sliced
            .into_iter()
            .zip(&heights)
            .map(|(loops, &y)| Level {
                y,
                loops: loops
                    .into_iter()
                    .filter(|l| l.closed && l.points.len() >= 3)
                    .collect(),
                torso: None,
            })
            .collect();
        let mut lv = Levels {
            levels,
            axis,
            floor_y: y0,
            stature: s,
        };
        lv.follow_torso(mid);
        Ok(lv)
    }

    /// Follows the torso up and down from level `mid`: at each level the loop enclosing the
    /// centre of the torso loop next to it (the body's axis bends: the neck sits forward of the
    /// waist).
    fn follow_torso(&mut self, mid: usize) {
        let axis = self.axis;
        for range in [
            (mid..PLANES).collect::<Vec<_>>(),
            (0..mid).rev().collect::<Vec<_>>(),
        ] {
            let mut centre_here = axis;
            for k in range {
                let plane = Plane::horizontal(self.levels[k].y);
                // The outermost loop around the centre (inner loops: mouth, nostrils, ear
                // canals).
                let found = self.levels[k]
                    .loops
                    .iter()
                    .enumerate()
                    // Centred on the axis: where the thighs nearly touch, a leg loop can cross
                    // the axis by a millimetre, and following it would track the leg down.
                    .filter(|(_, l)| {
                        (l.centroid().x as f64 - axis.x).abs() < TORSO_OFFSET_X
                            && l.contains_2d(&plane, centre_here)
                    })
                    .max_by(|a, b| a.1.perimeter().total_cmp(&b.1.perimeter()))
                    .map(|(i, _)| i);
                self.levels[k].torso = found;
                match found {
                    Some(i) => {
                        let c = self.levels[k].loops[i].centroid();
                        centre_here = DVec2::new(c.x as f64, c.z as f64);
                    }
                    None => centre_here = axis,
                }
            }
        }
    }

    /// The level at fraction `f` of stature.
    fn frac(&self, f: f32) -> usize {
        ((f * PLANES as f32) as usize).min(PLANES - 1)
    }

    /// Whether the torso loop at `k` is the torso alone: one reaching further than 14 % of
    /// stature from the axis has the hands joined to it.
    fn alone(&self, k: usize) -> bool {
        self.levels[k].torso.is_some_and(|i| {
            self.levels[k].loops[i]
                .positions()
                .all(|p| ((p.x as f64 - self.axis.x).abs() as f32) < 0.14 * self.stature)
        })
    }

    /// The torso's tape girth at `k`, where it is the torso alone.
    fn torso_girth(&self, k: usize) -> Option<f64> {
        self.levels[k]
            .torso
            .filter(|_| self.alone(k))
            .map(|i| tape(&self.levels[k].loops[i], self.levels[k].y))
    }

    /// The level in `range` of the largest (or smallest) torso girth, and the girth.
    fn arg(&self, range: std::ops::Range<usize>, want_max: bool) -> Option<(usize, f64)> {
        range
            .filter_map(|k| self.torso_girth(k).map(|g| (k, g)))
            .reduce(|a, b| {
                if (b.1 > a.1) == want_max && b.1 != a.1 {
                    b
                } else {
                    a
                }
            })
    }

    fn torso_loop(&self, k: usize) -> &SliceLoop {
        &self.levels[k].loops[self.levels[k].torso.expect("a torso level")]
    }

    /// A free arm loop at `k` on the `sign` side of the axis (over `MIN_ARM_LOOP` round).
    fn side_loop(&self, k: usize, sign: f64) -> Option<usize> {
        let lv = &self.levels[k];
        lv.loops.iter().enumerate().position(|(i, l)| {
            let cen = l.centroid();
            Some(i) != lv.torso
                && (cen.x as f64 - self.axis.x) * sign > 0.08
                && l.perimeter() > MIN_ARM_LOOP
        })
    }

    /// Whether the torso at `k` is narrower than 35 % of stature: a wider one still carries its
    /// arms (a T-pose: what hangs free at that level are the hands), so that level is no armpit.
    fn narrow_torso(&self, k: usize) -> bool {
        self.levels[k].torso.is_some_and(|i| {
            let xs = self.levels[k].loops[i].positions().map(|p| p.x);
            let (lo, hi) = xs.fold((f32::MAX, f32::MIN), |(a, b), x| (a.min(x), b.max(x)));
            hi - lo < 0.35 * self.stature
        })
    }

    /// The crotch (the lowest level, from 30 % of stature up, whose loop encloses the axis), the
    /// armpit (from the head down, the first level with a free arm loop on each side), and the
    /// neck, chest, hip and waist girths' levels.
    fn key_levels(&self) -> Result<KeyLevels, MeasureError> {
        let frac = |f| self.frac(f);
        let crotch = (frac(0.30)..frac(0.65))
            .find(|&k| self.levels[k].torso.is_some())
            .ok_or(MeasureError::NoCrotch)?;
        let armpit = (frac(0.55)..frac(0.80))
            .rev()
            .find(|&k| {
                self.narrow_torso(k)
                    && self.side_loop(k, 1.0).is_some()
                    && self.side_loop(k, -1.0).is_some()
            })
            .ok_or(MeasureError::NoArmpits)?;
        let neck = self
            .arg(armpit + frac(0.06)..frac(0.88), false)
            .ok_or(MeasureError::NoLevel("neck"))?;
        let chest = self
            .arg(armpit.saturating_sub(frac(0.12))..armpit, true)
            .ok_or(MeasureError::NoLevel("chest"))?;
        let hip = self
            .arg(crotch + 1..crotch + frac(0.12), true)
            .ok_or(MeasureError::NoLevel("hip"))?;
        let waist = self
            .arg(hip.0 + 1..chest.0, false)
            .ok_or(MeasureError::NoLevel("waist"))?;
        Ok(KeyLevels {
            crotch,
            armpit,
            neck,
            chest,
            hip,
            waist,
        })
    }

    /// The neck, chest, waist and hip girths, their raw perimeters and their loops' centres.
    fn torso_girths(&self, keys: &KeyLevels, found: &mut Found) {
        for (measure, girth, mark, (k, g), rule) in [
            (
                Measure::NeckGirth,
                Girth::Neck,
                Landmark::Neck,
                keys.neck,
                "smallest torso girth between shoulders and head",
            ),
            (
                Measure::ChestGirth,
                Girth::Chest,
                Landmark::Chest,
                keys.chest,
                "largest torso girth within 12 % of stature below the armpits",
            ),
            (
                Measure::WaistGirth,
                Girth::Waist,
                Landmark::Waist,
                keys.waist,
                "smallest torso girth between hip and chest",
            ),
            (
                Measure::HipGirth,
                Girth::Hip,
                Landmark::Hip,
                keys.hip,
                "largest torso girth within 12 % of stature above the crotch",
            ),
        ] {
            found.m.insert(measure, g);
            found.raw.insert(girth, self.torso_loop(k).perimeter());
            found.mark(mark, self.torso_loop(k).centroid(), rule);
        }
    }

    /// The head's top, the crotch on the axis, and the armpits where the arm loops part from
    /// the torso.
    fn extremes(&self, mesh: &TriMesh, keys: &KeyLevels, found: &mut Found) {
        let top = mesh
            .positions
            .iter()
            .copied()
            .fold(Vec3::splat(f32::MIN), |a, p| if p.y > a.y { p } else { a });
        found.mark(Landmark::HeadTop, top, "highest vertex");
        found.mark(
            Landmark::Crotch,
            Vec3::new(
                self.axis.x as f32,
                self.levels[keys.crotch].y,
                self.axis.y as f32,
            ),
            "lowest level where the two leg loops become one",
        );
        for (name, sign) in [(Landmark::ArmpitLeft, 1.0), (Landmark::ArmpitRight, -1.0)] {
            let lv = &self.levels[keys.armpit];
            let arm = &lv.loops[self.side_loop(keys.armpit, sign).expect("found above")];
            // The arm loop's point nearest the axis: where arm and torso part.
            let ax = self.axis.x;
            let p = arm
                .positions()
                .min_by(|a, b| ((a.x as f64 - ax).abs()).total_cmp(&(b.x as f64 - ax).abs()))
                .expect("a loop has points");
            found.mark(
                name,
                p,
                "highest level where the arm loop parts from the torso loop",
            );
        }
    }

    /// The largest leg loop at `k` on the `sign` side of the axis: its tape girth and centre.
    fn leg_girth(&self, k: usize, sign: f64) -> Option<(f64, Vec3)> {
        let lv = &self.levels[k];
        lv.loops
            .iter()
            .filter(|l| (l.centroid().x as f64 - self.axis.x) * sign > 0.0)
            .max_by(|a, b| a.perimeter().total_cmp(&b.perimeter()))
            .map(|l| (tape(l, lv.y), l.centroid()))
    }

    /// Knees and ankles (the smallest leg girths in their bands), the thigh (the largest just
    /// below the crotch) and the calf (the largest between ankle and knee); girths of the left
    /// leg.
    fn legs(&self, keys: &KeyLevels, found: &mut Found) {
        let frac = |f| self.frac(f);
        for (left, sign) in [(true, 1.0), (false, -1.0)] {
            for (knee, lo, hi) in [(true, 0.20, 0.35), (false, 0.03, 0.12)] {
                let best = (frac(lo)..frac(hi))
                    .filter_map(|k| self.leg_girth(k, sign))
                    .min_by(|a, b| a.0.total_cmp(&b.0));
                let Some((g, p)) = best else {
                    continue;
                };
                let key = match (knee, left) {
                    (true, true) => Landmark::KneeLeft,
                    (true, false) => Landmark::KneeRight,
                    (false, true) => Landmark::AnkleLeft,
                    (false, false) => Landmark::AnkleRight,
                };
                found.mark(key, p, "smallest leg girth in its band of stature");
                if left {
                    let girth = if knee {
                        Measure::KneeGirth
                    } else {
                        Measure::AnkleGirth
                    };
                    found.m.insert(girth, g);
                }
            }
        }
        let crotch_frac = (self.levels[keys.crotch].y - self.floor_y) / self.stature;
        for (key, lo, hi) in [
            (Measure::ThighGirth, crotch_frac - 0.06, crotch_frac - 0.005),
            (Measure::CalfGirth, 0.12, 0.25),
        ] {
            if let Some((g, _)) = (frac(lo.max(0.0))..frac(hi.max(0.0)))
                .filter_map(|k| self.leg_girth(k, 1.0))
                .max_by(|a, b| a.0.total_cmp(&b.0))
            {
                found.m.insert(key, g);
            }
        }
    }

    /// Neck points on the neck girth loop: front and back (largest and smallest z), sides.
    fn neck_points(&self, keys: &KeyLevels, found: &mut Found) {
        let neck_loop = self.torso_loop(keys.neck.0);
        for (name, key) in [
            (Landmark::NeckFront, (|p: Vec3| p.z) as fn(Vec3) -> f32),
            (Landmark::NeckBack, |p: Vec3| -p.z),
            (Landmark::NeckLeft, |p: Vec3| p.x),
            (Landmark::NeckRight, |p: Vec3| -p.x),
        ] {
            found.mark(
                name,
                extreme(neck_loop, key),
                "extreme point of the neck girth loop",
            );
        }
    }

    /// Shoulder points: on the upper outline of the front view, between the neck side and where
    /// the top of the arm comes down to the armpit level, the corner farthest above the chord
    /// joining the two (the shoulder slope turns down into the arm there); and the width
    /// between them.
    fn shoulder_points(
        &self,
        mesh: &TriMesh,
        keys: &KeyLevels,
        found: &mut Found,
    ) -> Result<(), MeasureError> {
        let ax = self.axis.x as f32;
        let (armpit_y, neck_y) = (self.levels[keys.armpit].y, self.levels[keys.neck.0].y);
        for (name, sign, neck_side) in [
            (Landmark::ShoulderLeft, 1.0f32, Landmark::NeckLeft),
            (Landmark::ShoulderRight, -1.0, Landmark::NeckRight),
        ] {
            let a = found.at(neck_side);
            let a_off = (a.x - ax) * sign;
            const BIN: f32 = 0.005;
            let mut top: Vec<Option<Vec3>> = Vec::new();
            for &p in &mesh.positions {
                let off = (p.x - ax) * sign;
                if off < a_off || p.y < armpit_y || p.y > neck_y {
                    continue;
                }
                let b = ((off - a_off) / BIN) as usize;
                if b >= top.len() {
                    top.resize(b + 1, None);
                }
                if top[b].is_none_or(|q| p.y > q.y) {
                    top[b] = Some(p);
                }
            }
            let outline: Vec<Vec3> = top.into_iter().flatten().collect();
            let Some(&b) = outline.last() else {
                return Err(MeasureError::NoLevel("shoulder"));
            };
            let a2 = DVec2::new(a_off as f64, a.y as f64);
            let b2 = DVec2::new(((b.x - ax) * sign) as f64, b.y as f64);
            let chord = (b2 - a2).normalize_or_zero();
            let above = |p: Vec3| {
                let q = DVec2::new(((p.x - ax) * sign) as f64, p.y as f64) - a2;
                chord.perp_dot(q)
            };
            let corner = outline
                .iter()
                .copied()
                .max_by(|p, q| above(*p).total_cmp(&above(*q)))
                .expect("not empty");
            found.mark(
                name,
                corner,
                "corner of the front outline between neck side and arm, farthest above their chord",
            );
        }
        let width = found
            .at(Landmark::ShoulderLeft)
            .distance(found.at(Landmark::ShoulderRight));
        found.m.insert(Measure::ShoulderWidth, width as f64);
        Ok(())
    }

    /// The chain of arm-loop centres from the armpit down, each the loop nearest the last.
    fn arm_chain(&self, armpit: usize, sign: f64) -> Vec<Vec3> {
        let Some(i0) = self.side_loop(armpit, sign) else {
            return Vec::new();
        };
        let mut prev = self.levels[armpit].loops[i0].centroid();
        let mut out = vec![prev];
        for k in (self.frac(0.2)..armpit).rev() {
            let lv = &self.levels[k];
            let flat = |c: Vec3| (c.x - prev.x).hypot(c.z - prev.z);
            let next = lv
                .loops
                .iter()
                .enumerate()
                .filter(|(i, l)| Some(*i) != lv.torso && l.perimeter() > 0.05)
                .map(|(_, l)| l.centroid())
                .filter(|&c| flat(c) < 0.04)
                .min_by(|a, b| flat(*a).total_cmp(&flat(*b)));
            match next {
                Some(c) => {
                    out.push(c);
                    prev = c;
                }
                None => break,
            }
        }
        out
    }

    /// Wrists and upper arms (across each arm's own axis, `body::arm`), the arm length and the
    /// left arm's girths; returns how far from the axis the arms part from the torso.
    fn arms(&self, mesh: &TriMesh, keys: &KeyLevels, found: &mut Found) -> f32 {
        let ax = self.axis.x;
        let armpit_offset_x = (found.at(Landmark::ArmpitLeft).x as f64 - ax)
            .abs()
            .min((found.at(Landmark::ArmpitRight).x as f64 - ax).abs())
            as f32;
        let shoulders = [
            found.at(Landmark::ShoulderLeft),
            found.at(Landmark::ShoulderRight),
        ];
        for sign in [1.0f32, -1.0] {
            let chain = self.arm_chain(keys.armpit, sign as f64);
            let Some(arm) = super::arm::measure_arm(
                mesh,
                &chain,
                shoulders[(sign < 0.0) as usize],
                ax as f32,
                armpit_offset_x,
                sign,
            ) else {
                continue;
            };
            let (wrist, upper) = if sign > 0.0 {
                (Landmark::WristLeft, Landmark::UpperArmLeft)
            } else {
                (Landmark::WristRight, Landmark::UpperArmRight)
            };
            found.mark(
                wrist,
                arm.wrist.centre,
                "smallest girth across the arm between 45 % and 90 % of shoulder to hand",
            );
            found.mark(
                upper,
                arm.upper_arm.centre,
                "across the arm at 28 % of the arm length from the shoulder point",
            );
            if sign > 0.0 {
                found.m.insert(Measure::ArmLength, arm.length);
                found.m.insert(Measure::WristGirth, arm.wrist.tape);
                found.m.insert(Measure::UpperArmGirth, arm.upper_arm.tape);
                found.raw.insert(Girth::Wrist, arm.wrist.raw);
                found.raw.insert(Girth::UpperArm, arm.upper_arm.raw);
            }
        }
        armpit_offset_x
    }

    /// The front (or back) profile of the torso at `k`: z of its front- (back-) most point.
    fn profile(&self, k: usize, front: bool) -> Option<f32> {
        self.levels[k].torso.map(|i| {
            let zs = self.levels[k].loops[i].positions().map(|p| p.z);
            if front {
                zs.fold(f32::MIN, f32::max)
            } else {
                zs.fold(f32::MAX, f32::min)
            }
        })
    }

    /// The profile smoothed over five levels.
    fn smoothed(&self, k: usize, front: bool) -> Option<f32> {
        let vals: Vec<f32> = (k.saturating_sub(2)..=(k + 2).min(PLANES - 1))
            .filter_map(|j| self.profile(j, front))
            .collect();
        (!vals.is_empty()).then(|| vals.iter().sum::<f32>() / vals.len() as f32)
    }

    /// Bust point: the front-most point of the torso between the chest level less 5 % of
    /// stature and the armpit; under-bust: below it (1.5–10 % of stature, above the waist), the
    /// level where the front profile turns most sharply from receding to upright (the fold
    /// under the breasts), or a note that there is none.
    fn bust(&self, keys: &KeyLevels, found: &mut Found) -> Result<(), MeasureError> {
        let frac = |f| self.frac(f);
        let bust_k = (keys.chest.0.saturating_sub(frac(0.05))..keys.armpit)
            .filter_map(|k| self.smoothed(k, true).map(|z| (k, z)))
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(k, _)| k)
            .ok_or(MeasureError::NoLevel("bust"))?;
        found.mark(
            Landmark::BustPoint,
            extreme(self.torso_loop(bust_k), |p| p.z),
            "front-most point of the torso around the chest level",
        );
        let d = frac(0.01).max(1);
        let under_range = (bust_k.saturating_sub(frac(0.06)).max(keys.waist.0 + d + 1))
            ..bust_k.saturating_sub(frac(0.015));
        let turn = |k: usize| -> Option<f32> {
            Some(
                self.smoothed(k + d, true)? + self.smoothed(k - d, true)?
                    - 2.0 * self.smoothed(k, true)?,
            )
        };
        let fold = under_range
            .filter_map(|k| Some((k, turn(k)?, self.torso_girth(k)?)))
            .max_by(|a, b| a.1.total_cmp(&b.1));
        match fold {
            Some((under_k, turn, g)) if turn >= MIN_FOLD => {
                found.m.insert(Measure::UnderBustGirth, g);
                found
                    .raw
                    .insert(Girth::UnderBust, self.torso_loop(under_k).perimeter());
                found.mark(
                    Landmark::UnderBust,
                    extreme(self.torso_loop(under_k), |p| p.z),
                    "where the front profile 1.5–6 % of stature below the bust point turns most sharply",
                );
            }
            _ => found.notes.push(format!(
                "no under-bust girth: the front of the torso has no fold under the bust (its profile turns less than {:.0} mm), as on a body without breasts",
                MIN_FOLD * 1000.0
            )),
        }
        Ok(())
    }

    /// Back length: along the back profile from the back neck point down to the waist level.
    fn back_length(&self, keys: &KeyLevels, found: &mut Found) {
        let mut back = 0.0f64;
        let mut last: Option<(f32, f32)> = None;
        for k in (keys.waist.0..=keys.neck.0).rev() {
            if let Some(z) = self.smoothed(k, false) {
                if let Some((y0, z0)) = last {
                    back += ((self.levels[k].y - y0) as f64).hypot((z - z0) as f64);
                }
                last = Some((self.levels[k].y, z));
            }
        }
        found.m.insert(Measure::BackLength, back);
    }
}
