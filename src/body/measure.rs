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

#[derive(Clone, Debug, Serialize)]
pub struct Landmark {
    pub position: [f32; 3],
    /// The rule that found it.
    pub rule: &'static str,
}

#[derive(Clone, Debug, Serialize)]
pub struct BodyMeasurement {
    pub landmarks: BTreeMap<&'static str, Landmark>,
    /// Metres; girths are tape girths.
    pub measurements: BTreeMap<&'static str, f64>,
    /// Raw loop perimeters beside each tape girth.
    pub loop_perimeters: BTreeMap<&'static str, f64>,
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

fn tape(l: &SliceLoop, y: f32) -> f64 {
    l.hull_perimeter(&Plane::horizontal(y))
}

pub fn measure_body(mesh: &TriMesh) -> Result<BodyMeasurement, MeasureError> {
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
    // The largest closed loop centred near the middle of the bounding box (the box's own centre
    // can fall outside the torso: the feet reach forward).
    let axis_loop = sliced[mid]
        .iter()
        .filter(|l| l.closed && (l.centroid().x as f64 - centre.x).abs() < 0.1)
        .max_by(|a, b| a.perimeter().total_cmp(&b.perimeter()))
        .ok_or(MeasureError::NoTorso)?;
    let c = axis_loop.centroid();
    let axis = DVec2::new(c.x as f64, c.z as f64);
    let mut levels: Vec<Level> = sliced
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
    // Follow the torso up and down from mid-height: at each level the loop enclosing the centre of
    // the torso loop next to it (the body's axis bends: the neck sits forward of the waist).
    for range in [
        (mid..PLANES).collect::<Vec<_>>(),
        (0..mid).rev().collect::<Vec<_>>(),
    ] {
        let mut centre_here = axis;
        for k in range {
            let plane = Plane::horizontal(levels[k].y);
            // The outermost loop around the centre (inner loops: mouth, nostrils, ear canals).
            let found = levels[k]
                .loops
                .iter()
                .enumerate()
                // Centred on the axis: where the thighs nearly touch, a leg loop can cross the
                // axis by a millimetre, and following it would track the leg down.
                .filter(|(_, l)| {
                    (l.centroid().x as f64 - axis.x).abs() < TORSO_OFFSET_X
                        && l.contains_2d(&plane, centre_here)
                })
                .max_by(|a, b| a.1.perimeter().total_cmp(&b.1.perimeter()))
                .map(|(i, _)| i);
            levels[k].torso = found;
            match found {
                Some(i) => {
                    let c = levels[k].loops[i].centroid();
                    centre_here = DVec2::new(c.x as f64, c.z as f64);
                }
                None => centre_here = axis,
            }
        }
    }
    let frac = |f: f32| ((f * PLANES as f32) as usize).min(PLANES - 1);
    // Girths only where the torso loop is the torso alone: one reaching further than 14 % of
    // stature from the axis has the hands joined to it.
    let alone = |k: usize| {
        levels[k].torso.is_some_and(|i| {
            levels[k].loops[i]
                .positions()
                .all(|p| ((p.x as f64 - axis.x).abs() as f32) < 0.14 * s)
        })
    };
    let torso_girth = |k: usize| {
        levels[k]
            .torso
            .filter(|_| alone(k))
            .map(|i| tape(&levels[k].loops[i], levels[k].y))
    };
    let arg = |range: std::ops::Range<usize>, want_max: bool| -> Option<(usize, f64)> {
        range
            .filter_map(|k| torso_girth(k).map(|g| (k, g)))
            .reduce(|a, b| {
                if (b.1 > a.1) == want_max && b.1 != a.1 {
                    b
                } else {
                    a
                }
            })
    };
    // Crotch: lowest level, from 30 % of stature up, whose loop encloses the axis.
    let crotch_k = (frac(0.30)..frac(0.65))
        .find(|&k| levels[k].torso.is_some())
        .ok_or(MeasureError::NoCrotch)?;
    // Armpit: from the head down, the first level with a free arm loop on each side.
    let side_loop = |k: usize, sign: f64| -> Option<usize> {
        let lv = &levels[k];
        lv.loops.iter().enumerate().position(|(i, l)| {
            let cen = l.centroid();
            Some(i) != lv.torso
                && (cen.x as f64 - axis.x) * sign > 0.08
                && l.perimeter() > MIN_ARM_LOOP
        })
    };
    // A torso wider than 35 % of stature there still carries its arms (a T-pose: what hangs free
    // at that level are the hands), so that level is no armpit.
    let narrow_torso = |k: usize| {
        levels[k].torso.is_some_and(|i| {
            let xs = levels[k].loops[i].positions().map(|p| p.x);
            let (lo, hi) = xs.fold((f32::MAX, f32::MIN), |(a, b), x| (a.min(x), b.max(x)));
            hi - lo < 0.35 * s
        })
    };
    let armpit_k = (frac(0.55)..frac(0.80))
        .rev()
        .find(|&k| narrow_torso(k) && side_loop(k, 1.0).is_some() && side_loop(k, -1.0).is_some())
        .ok_or(MeasureError::NoArmpits)?;
    let top_k = frac(0.88);
    let (neck_k, neck) =
        arg(armpit_k + frac(0.06)..top_k, false).ok_or(MeasureError::NoLevel("neck"))?;
    let (chest_k, chest) = arg(armpit_k.saturating_sub(frac(0.12))..armpit_k, true)
        .ok_or(MeasureError::NoLevel("chest"))?;
    let (hip_k, hip) =
        arg(crotch_k + 1..crotch_k + frac(0.12), true).ok_or(MeasureError::NoLevel("hip"))?;
    let (waist_k, waist) = arg(hip_k + 1..chest_k, false).ok_or(MeasureError::NoLevel("waist"))?;
    let mut m = BTreeMap::new();
    let mut raw = BTreeMap::new();
    let mut marks = BTreeMap::new();
    let mut notes = Vec::new();
    let torso_loop = |k: usize| &levels[k].loops[levels[k].torso.expect("a torso level")];
    m.insert("stature_m", s as f64);
    m.insert("crotch_height_m", (levels[crotch_k].y - y0) as f64);
    for (name, raw_name, k, g, rule) in [
        (
            "neck_girth_m",
            "neck",
            neck_k,
            neck,
            "smallest torso girth between shoulders and head",
        ),
        (
            "chest_girth_m",
            "chest",
            chest_k,
            chest,
            "largest torso girth within 12 % of stature below the armpits",
        ),
        (
            "waist_girth_m",
            "waist",
            waist_k,
            waist,
            "smallest torso girth between hip and chest",
        ),
        (
            "hip_girth_m",
            "hip",
            hip_k,
            hip,
            "largest torso girth within 12 % of stature above the crotch",
        ),
    ] {
        m.insert(name, g);
        raw.insert(raw_name, torso_loop(k).perimeter());
        let cen = torso_loop(k).centroid();
        marks.insert(
            raw_name,
            Landmark {
                position: cen.to_array(),
                rule,
            },
        );
    }
    let top = mesh
        .positions
        .iter()
        .copied()
        .fold(Vec3::splat(f32::MIN), |a, p| if p.y > a.y { p } else { a });
    marks.insert(
        "head_top",
        Landmark {
            position: top.to_array(),
            rule: "highest vertex",
        },
    );
    marks.insert(
        "crotch",
        Landmark {
            position: [axis.x as f32, levels[crotch_k].y, axis.y as f32],
            rule: "lowest level where the two leg loops become one",
        },
    );
    for (name, sign) in [("armpit_left", 1.0), ("armpit_right", -1.0)] {
        let lv = &levels[armpit_k];
        let arm = &lv.loops[side_loop(armpit_k, sign).expect("found above")];
        // The arm loop's point nearest the axis: where arm and torso part.
        let p = arm
            .positions()
            .min_by(|a, b| ((a.x as f64 - axis.x).abs()).total_cmp(&(b.x as f64 - axis.x).abs()))
            .expect("a loop has points");
        marks.insert(
            name,
            Landmark {
                position: p.to_array(),
                rule: "highest level where the arm loop parts from the torso loop",
            },
        );
    }
    // Legs: the loops left and right of the axis below the crotch.
    let leg_girth = |k: usize, sign: f64| -> Option<(f64, Vec3)> {
        let lv = &levels[k];
        lv.loops
            .iter()
            .filter(|l| (l.centroid().x as f64 - axis.x) * sign > 0.0)
            .max_by(|a, b| a.perimeter().total_cmp(&b.perimeter()))
            .map(|l| (tape(l, lv.y), l.centroid()))
    };
    for (side, sign) in [("left", 1.0), ("right", -1.0)] {
        for (what, lo, hi) in [("knee", 0.20, 0.35), ("ankle", 0.03, 0.12)] {
            let best = (frac(lo)..frac(hi))
                .filter_map(|k| leg_girth(k, sign))
                .min_by(|a, b| a.0.total_cmp(&b.0));
            if let Some((g, p)) = best {
                let key: &'static str = match (what, side) {
                    ("knee", "left") => "knee_left",
                    ("knee", _) => "knee_right",
                    (_, "left") => "ankle_left",
                    _ => "ankle_right",
                };
                marks.insert(
                    key,
                    Landmark {
                        position: p.to_array(),
                        rule: "smallest leg girth in its band of stature",
                    },
                );
                if side == "left" {
                    m.insert(
                        if what == "knee" {
                            "knee_girth_m"
                        } else {
                            "ankle_girth_m"
                        },
                        g,
                    );
                }
            }
        }
    }
    // Thigh: the largest leg girth just below the crotch; calf: the largest between ankle and knee.
    let crotch_frac = (levels[crotch_k].y - y0) / s;
    for (key, lo, hi) in [
        ("thigh_girth_m", crotch_frac - 0.06, crotch_frac - 0.005),
        ("calf_girth_m", 0.12, 0.25),
    ] {
        if let Some((g, _)) = (frac(lo.max(0.0))..frac(hi.max(0.0)))
            .filter_map(|k| leg_girth(k, 1.0))
            .max_by(|a, b| a.0.total_cmp(&b.0))
        {
            m.insert(key, g);
        }
    }
    // Neck points on the neck girth loop: front and back (largest and smallest z), sides.
    let neck_loop = torso_loop(neck_k);
    let extreme = |l: &SliceLoop, key: fn(Vec3) -> f32| {
        l.positions()
            .max_by(|a, b| key(*a).total_cmp(&key(*b)))
            .expect("a loop has points")
    };
    for (name, key) in [
        ("neck_front", (|p: Vec3| p.z) as fn(Vec3) -> f32),
        ("neck_back", |p: Vec3| -p.z),
        ("neck_left", |p: Vec3| p.x),
        ("neck_right", |p: Vec3| -p.x),
    ] {
        marks.insert(
            name,
            Landmark {
                position: extreme(neck_loop, key).to_array(),
                rule: "extreme point of the neck girth loop",
            },
        );
    }
    // Shoulder points: on the upper outline of the front view, between the neck side and where
    // the top of the arm comes down to the armpit level, the corner farthest above the chord
    // joining the two (the shoulder slope turns down into the arm there).
    let ax = axis.x as f32;
    let (armpit_y, neck_y) = (levels[armpit_k].y, levels[neck_k].y);
    for (name, sign, neck_side) in [
        ("shoulder_left", 1.0f32, "neck_left"),
        ("shoulder_right", -1.0, "neck_right"),
    ] {
        let a = Vec3::from(marks[neck_side].position);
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
        let (a2, b2) = (DVec2::new(a_off as f64, a.y as f64), b);
        let b2 = DVec2::new(((b2.x - ax) * sign) as f64, b2.y as f64);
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
        marks.insert(
            name,
            Landmark {
                position: corner.to_array(),
                rule: "corner of the front outline between neck side and arm, farthest above their chord",
            },
        );
    }
    let shoulders = [
        Vec3::from(marks["shoulder_left"].position),
        Vec3::from(marks["shoulder_right"].position),
    ];
    m.insert(
        "shoulder_width_m",
        shoulders[0].distance(shoulders[1]) as f64,
    );
    // Arms: the chain of arm-loop centres from the armpit down, each the loop nearest the last.
    let arm_chain = |sign: f64| -> Vec<Vec3> {
        let Some(i0) = side_loop(armpit_k, sign) else {
            return Vec::new();
        };
        let mut prev = levels[armpit_k].loops[i0].centroid();
        let mut out = vec![prev];
        for k in (frac(0.2)..armpit_k).rev() {
            let lv = &levels[k];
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
    };
    let armpit_offset_x = (marks["armpit_left"].position[0] as f64 - axis.x)
        .abs()
        .min((marks["armpit_right"].position[0] as f64 - axis.x).abs())
        as f32;
    for (side, sign) in [("left", 1.0f32), ("right", -1.0)] {
        let chain = arm_chain(sign as f64);
        let Some(arm) = super::arm::measure_arm(
            mesh,
            &chain,
            shoulders[(sign < 0.0) as usize],
            ax,
            armpit_offset_x,
            sign,
        ) else {
            continue;
        };
        let (wrist_name, upper_name) = if sign > 0.0 {
            ("wrist_left", "upper_arm_left")
        } else {
            ("wrist_right", "upper_arm_right")
        };
        marks.insert(
            wrist_name,
            Landmark {
                position: arm.wrist.centre.to_array(),
                rule: "smallest girth across the arm between 45 % and 90 % of shoulder to hand",
            },
        );
        marks.insert(
            upper_name,
            Landmark {
                position: arm.upper_arm.centre.to_array(),
                rule: "across the arm at 28 % of the arm length from the shoulder point",
            },
        );
        if side == "left" {
            m.insert("arm_length_m", arm.length);
            m.insert("wrist_girth_m", arm.wrist.tape);
            m.insert("upper_arm_girth_m", arm.upper_arm.tape);
            raw.insert("wrist", arm.wrist.raw);
            raw.insert("upper_arm", arm.upper_arm.raw);
        }
    }
    // The front and back profiles of the torso, level by level (z of its front- and back-most
    // points), smoothed over five levels.
    let profile = |k: usize, front: bool| -> Option<f32> {
        levels[k].torso.map(|i| {
            let zs = levels[k].loops[i].positions().map(|p| p.z);
            if front {
                zs.fold(f32::MIN, f32::max)
            } else {
                zs.fold(f32::MAX, f32::min)
            }
        })
    };
    let smoothed = |k: usize, front: bool| -> Option<f32> {
        let vals: Vec<f32> = (k.saturating_sub(2)..=(k + 2).min(PLANES - 1))
            .filter_map(|j| profile(j, front))
            .collect();
        (!vals.is_empty()).then(|| vals.iter().sum::<f32>() / vals.len() as f32)
    };
    // Bust point: the front-most point of the torso between the chest level less 5 % of stature
    // and the armpit; under-bust: below it (1.5–10 % of stature, above the waist), the level where
    // the front profile turns most sharply from receding to upright (the fold under the breasts).
    let bust_k = (chest_k.saturating_sub(frac(0.05))..armpit_k)
        .filter_map(|k| smoothed(k, true).map(|z| (k, z)))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(k, _)| k)
        .ok_or(MeasureError::NoLevel("bust"))?;
    let bust_point = extreme(torso_loop(bust_k), |p| p.z);
    marks.insert(
        "bust_point",
        Landmark {
            position: bust_point.to_array(),
            rule: "front-most point of the torso around the chest level",
        },
    );
    let d = frac(0.01).max(1);
    let under_range = (bust_k.saturating_sub(frac(0.06)).max(waist_k + d + 1))
        ..bust_k.saturating_sub(frac(0.015));
    let turn = |k: usize| -> Option<f32> {
        Some(smoothed(k + d, true)? + smoothed(k - d, true)? - 2.0 * smoothed(k, true)?)
    };
    let fold = under_range
        .filter_map(|k| Some((k, turn(k)?, torso_girth(k)?)))
        .max_by(|a, b| a.1.total_cmp(&b.1));
    match fold {
        Some((under_k, turn, g)) if turn >= MIN_FOLD => {
            m.insert("under_bust_girth_m", g);
            raw.insert("under_bust", torso_loop(under_k).perimeter());
            marks.insert(
                "under_bust",
                Landmark {
                    position: extreme(torso_loop(under_k), |p| p.z).to_array(),
                    rule: "where the front profile 1.5–6 % of stature below the bust point turns most sharply",
                },
            );
        }
        _ => notes.push(format!(
            "no under-bust girth: the front of the torso has no fold under the bust (its profile turns less than {:.0} mm), as on a body without breasts",
            MIN_FOLD * 1000.0
        )),
    }
    // Back length: along the back profile from the back neck point down to the waist level.
    let mut back = 0.0f64;
    let mut last: Option<(f32, f32)> = None;
    for k in (waist_k..=neck_k).rev() {
        if let Some(z) = smoothed(k, false) {
            if let Some((y0, z0)) = last {
                back += ((levels[k].y - y0) as f64).hypot((z - z0) as f64);
            }
            last = Some((levels[k].y, z));
        }
    }
    m.insert("back_length_m", back);
    let frame = BodyFrame {
        axis: [axis.x, axis.y],
        floor_y: y0,
        stature: s,
        crotch_y: levels[crotch_k].y,
        armpit_y: levels[armpit_k].y,
        neck_y: levels[neck_k].y,
        armpit_offset_x,
    };
    Ok(BodyMeasurement {
        landmarks: marks,
        measurements: m,
        loop_perimeters: raw,
        notes,
        frame,
    })
}
