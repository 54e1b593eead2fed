//! Measuring an arm across its own axis. Horizontal slices cut an A-pose arm obliquely, so the
//! arm's girths are taken on planes perpendicular to its centre line: the chain of the arm
//! loops' centres, level by level from the armpit down, with the shoulder point on top.
//!
//! Rules (ISO 8559-1 names; proportions from the ANSUR II means, where the upper arm,
//! acromion to radiale, is 56 % of acromion to stylion): the **wrist** is the smallest
//! perpendicular girth between 45 % and 90 % of the way from the shoulder point to the end of the
//! chain (the hand); the **arm length** is the length of the centre line from the shoulder point
//! to the wrist; the **upper-arm girth** is taken at the middle of the upper arm, 28 % of the arm
//! length from the shoulder point.

use crate::geom::mesh::TriMesh;
use crate::geom::slice::{Plane, slice};
use glam::{DVec2, Vec3};

/// A girth across the arm: the section's centre, the tape girth and the raw loop perimeter.
#[derive(Clone, Copy, Debug)]
pub struct Section {
    pub centre: Vec3,
    pub tape: f64,
    pub raw: f64,
}

#[derive(Clone, Copy, Debug)]
pub struct ArmMeasurement {
    pub wrist: Section,
    pub upper_arm: Section,
    /// Shoulder point to wrist along the centre line (m).
    pub length: f64,
}

/// A polyline with its cumulative arc length.
struct Chain {
    points: Vec<Vec3>,
    at: Vec<f32>,
}

impl Chain {
    fn new(points: Vec<Vec3>) -> Chain {
        let mut at = vec![0.0];
        for w in points.windows(2) {
            at.push(at.last().unwrap() + w[0].distance(w[1]));
        }
        Chain { points, at }
    }
    fn length(&self) -> f32 {
        *self.at.last().unwrap_or(&0.0)
    }
    /// The point at arc length `s` (clamped).
    fn point(&self, s: f32) -> Vec3 {
        let s = s.clamp(0.0, self.length());
        let i = self
            .at
            .partition_point(|&a| a <= s)
            .clamp(1, self.points.len() - 1);
        let (a, b) = (self.at[i - 1], self.at[i]);
        let t = if b > a { (s - a) / (b - a) } else { 0.0 };
        self.points[i - 1].lerp(self.points[i], t)
    }
    /// The direction of the chain at `s`, over a window of ± `half` metres.
    fn direction(&self, s: f32, half: f32) -> Vec3 {
        (self.point(s + half) - self.point(s - half)).normalize_or_zero()
    }
}

/// The girth of the arm on the plane through `c` perpendicular to `d`: the innermost closed loop
/// around `c`.
fn section(mesh: &TriMesh, c: Vec3, d: Vec3) -> Option<Section> {
    let plane = Plane {
        origin: c,
        normal: d,
    };
    slice(&mesh.positions, &mesh.triangles, &plane)
        .into_iter()
        .filter(|l| l.closed && l.points.len() >= 3 && l.contains_2d(&plane, DVec2::ZERO))
        .min_by(|a, b| a.perimeter().total_cmp(&b.perimeter()))
        .map(|l| Section {
            centre: l.centroid(),
            tape: l.hull_perimeter(&plane),
            raw: l.perimeter(),
        })
}

/// Measures one arm. `centres` are the arm loops' centres from the armpit level down;
/// `shoulder` the shoulder point; `inner_x` how far from the axis (`axis_x`) the arm parts
/// from the torso, `sign` the side (+1 left, −1 right).
pub fn measure_arm(
    mesh: &TriMesh,
    centres: &[Vec3],
    shoulder: Vec3,
    axis_x: f32,
    inner_x: f32,
    sign: f32,
) -> Option<ArmMeasurement> {
    if centres.len() < 8 {
        return None;
    }
    // Smooth the centres (a loop's centre wobbles with the mesh's sampling).
    let smooth: Vec<Vec3> = (0..centres.len())
        .map(|i| {
            let lo = i.saturating_sub(3);
            let hi = (i + 4).min(centres.len());
            centres[lo..hi].iter().copied().sum::<Vec3>() / (hi - lo) as f32
        })
        .collect();
    let mut points = vec![shoulder];
    points.extend(smooth);
    let chain = Chain::new(points);
    let total = chain.length();
    // Only this arm's side, below the shoulder, takes part in the sections: a compact copy, so
    // each section touches only the arm's vertices.
    let inside = |p: Vec3| (p.x - axis_x) * sign > 0.5 * inner_x && p.y < shoulder.y + 0.05;
    let mut index = vec![u32::MAX; mesh.positions.len()];
    let mut arm = TriMesh::default();
    for t in &mesh.triangles {
        if !t.iter().all(|&v| inside(mesh.positions[v as usize])) {
            continue;
        }
        arm.triangles.push(t.map(|v| {
            if index[v as usize] == u32::MAX {
                index[v as usize] = arm.positions.len() as u32;
                arm.positions.push(mesh.positions[v as usize]);
            }
            index[v as usize]
        }));
    }
    let at = |s: f32| section(&arm, chain.point(s), chain.direction(s, 0.03));
    // The wrist: coarse steps of 2.25 % over the window, then 0.5 % steps around the thinnest.
    let thinnest = |range: &mut dyn Iterator<Item = f32>| {
        range
            .filter_map(|s| at(s).map(|sec| (s, sec)))
            .min_by(|a, b| a.1.tape.total_cmp(&b.1.tape))
    };
    let coarse = thinnest(&mut (0..=20).map(|i| total * (0.45 + 0.0225 * i as f32)))?;
    let wrist = thinnest(
        &mut (-4..=4)
            .map(|i| coarse.0 + total * 0.005 * i as f32)
            .filter(|&s| s >= 0.45 * total && s <= 0.9 * total),
    )?;
    let length = wrist.0 as f64;
    let upper_arm = at(0.28 * wrist.0)?;
    Some(ArmMeasurement {
        wrist: wrist.1,
        upper_arm,
        length,
    })
}
