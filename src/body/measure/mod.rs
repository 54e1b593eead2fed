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

mod levels;
mod rules;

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
