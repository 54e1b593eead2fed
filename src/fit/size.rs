//! Sizing (seed 001 "Garment redressing", its fit check): does this garment fit this body?
//! Shoulder width within [`SHOULDER_TOLERANCE`] and hip girth within [`GIRTH_TOLERANCE`] (the
//! garment's loop at the body's hip level, or at its chest when the garment is shorter), else a
//! clear "too small" or "too large" with the ratios and the ease in centimetres.

use crate::body::measure::BodyMeasurement;
use crate::body::measure::{Landmark, Measure};
use crate::geom::mesh::TriMesh;
use crate::geom::slice::{Plane, slice};
use glam::{DVec2, Vec3};
use serde::Serialize;
use std::collections::BTreeMap;

/// Shoulder width may differ from the body's by this fraction (seed 001: 5 %).
pub const SHOULDER_TOLERANCE: f64 = 0.05;
/// Hip (or chest) girth may differ from the body's by this fraction (seed 001: 3 %).
pub const GIRTH_TOLERANCE: f64 = 0.03;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    Fits,
    TooSmall,
    TooLarge,
}

impl Verdict {
    /// The verdict as a visitor reads it, in Chinese and in English.
    pub fn words(self) -> [&'static str; 2] {
        match self {
            Verdict::Fits => ["合身", "it fits"],
            Verdict::TooSmall => ["偏小", "too small for this body"],
            Verdict::TooLarge => ["偏大", "loose on this body"],
        }
    }

    /// Its name in reports, as it is serialised (`too_small`).
    pub fn key(self) -> &'static str {
        match self {
            Verdict::Fits => "fits",
            Verdict::TooSmall => "too_small",
            Verdict::TooLarge => "too_large",
        }
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct Sizing {
    pub verdict: Verdict,
    pub shoulder_width_ratio: f64,
    pub hip_girth_ratio: f64,
    /// Which garment loop the hip ratio used: "hip" or "chest".
    pub girth_at: &'static str,
    /// The same in centimetres: garment minus body (the ease a tailor would name; a loose
    /// cardigan's is its style, which the ratio rule calls too large).
    pub shoulder_ease_cm: f64,
    pub girth_ease_cm: f64,
}

/// Sizes `garment` (in its own frame, with the decomposition's landmarks `marks`) against the
/// measured body.
pub fn size(
    m: &BodyMeasurement,
    garment: &TriMesh,
    marks: &BTreeMap<&'static str, Vec3>,
) -> Sizing {
    let body_sw = m
        .measurements
        .get(&Measure::ShoulderWidth)
        .copied()
        .unwrap_or(0.0);
    let shoulders = match (marks.get("shoulder_left"), marks.get("shoulder_right")) {
        (Some(a), Some(b)) => Some((*a, *b)),
        _ => None,
    };
    let garment_sw = shoulders.map_or(0.0, |(a, b)| a.distance(b) as f64);
    // The garment is still in its own frame: its level for a body level is as far below
    // its shoulder line as the body's level is below the body's.
    let body_sh = 0.5
        * (m.landmarks[&Landmark::ShoulderLeft].position[1]
            + m.landmarks[&Landmark::ShoulderRight].position[1]);
    let garment_sh = shoulders.map_or(garment.bounding_box().max.y, |(a, b)| 0.5 * (a.y + b.y));
    let level = |k: Landmark| garment_sh - (body_sh - m.landmarks[&k].position[1]);
    let (key, y, girth) = if garment.bounding_box().min.y < level(Landmark::Hip) {
        ("hip", level(Landmark::Hip), Measure::HipGirth)
    } else {
        ("chest", level(Landmark::Chest), Measure::ChestGirth)
    };
    let body_g = m.measurements[&girth];
    let gb = garment.bounding_box();
    let axis = DVec2::new(gb.center().x as f64, gb.center().z as f64);
    let plane = Plane::horizontal(y);
    let garment_g = slice(&garment.positions, &garment.triangles, &plane)
        .iter()
        .filter(|l| l.points.len() >= 3)
        .filter(|l| {
            let xs = l.positions().map(|p| p.x as f64);
            let (lo, hi) = xs.fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x), b.max(x)));
            lo <= axis.x && axis.x <= hi
        })
        .map(|l| l.hull_perimeter(&plane))
        .fold(0.0, f64::max);
    let sw = if body_sw > 0.0 {
        garment_sw / body_sw
    } else {
        0.0
    };
    let hg = garment_g / body_g;
    let verdict = if sw < 1.0 - SHOULDER_TOLERANCE || hg < 1.0 - GIRTH_TOLERANCE {
        Verdict::TooSmall
    } else if sw > 1.0 + SHOULDER_TOLERANCE || hg > 1.0 + GIRTH_TOLERANCE {
        Verdict::TooLarge
    } else {
        Verdict::Fits
    };
    Sizing {
        verdict,
        shoulder_width_ratio: sw,
        hip_girth_ratio: hg,
        girth_at: key,
        shoulder_ease_cm: if body_sw > 0.0 {
            (garment_sw - body_sw) * 100.0
        } else {
            0.0
        },
        girth_ease_cm: (garment_g - body_g) * 100.0,
    }
}
