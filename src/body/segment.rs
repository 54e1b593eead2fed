//! Body segmentation (seed 001 "Human body decomposition", Figs. 14–17): every face labelled head
//! and neck, torso, left or right arm, left or right leg, from the levels `measure` found.
//!
//! Rules, by each face's centre: above the neck level less 2 % of stature, head and neck; below
//! the crotch, a leg by its side of the axis; between, below the armpit a face belongs to the slice
//! loop nearest to it at its level (the torso loop, or an arm loop by side), above the armpit the
//! vertical planes through the armpits divide arms from torso. Islands (a part's smaller connected
//! pieces) then join the part most of their neighbours have, so each limb is one piece.

use super::measure::BodyMeasurement;
use crate::body::measure::Landmark;
use crate::geom::mesh::{TriMesh, edge_key};
use crate::geom::slice::{SliceLoop, slice_horizontal};
use glam::{Vec2, Vec3};
use serde::Serialize;
use std::collections::HashMap;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BodyPart {
    HeadNeck,
    Torso,
    ArmLeft,
    ArmRight,
    LegLeft,
    LegRight,
}

impl BodyPart {
    pub const ALL: [BodyPart; 6] = [
        BodyPart::HeadNeck,
        BodyPart::Torso,
        BodyPart::ArmLeft,
        BodyPart::ArmRight,
        BodyPart::LegLeft,
        BodyPart::LegRight,
    ];
    pub fn name(self) -> &'static str {
        match self {
            BodyPart::HeadNeck => "head_neck",
            BodyPart::Torso => "torso",
            BodyPart::ArmLeft => "arm_left",
            BodyPart::ArmRight => "arm_right",
            BodyPart::LegLeft => "leg_left",
            BodyPart::LegRight => "leg_right",
        }
    }
}

const LEVELS: usize = 200;

/// A label for every face of `mesh`, measured as `m`.
pub fn segment_body(mesh: &TriMesh, m: &BodyMeasurement) -> Vec<BodyPart> {
    let f = m.frame;
    let axis = Vec2::new(f.axis[0] as f32, f.axis[1] as f32);
    let heights: Vec<f32> = (0..LEVELS)
        .map(|k| f.floor_y + (k as f32 + 0.5) * f.stature / LEVELS as f32)
        .collect();
    let loops: Vec<Vec<SliceLoop>> = slice_horizontal(&mesh.positions, &mesh.triangles, &heights)
        .into_iter()
        .map(|ls| ls.into_iter().filter(|l| l.closed).collect())
        .collect();
    let side = |x: f32, left: BodyPart, right: BodyPart| if x >= axis.x { left } else { right };
    let mut labels: Vec<BodyPart> = (0..mesh.triangles.len())
        .map(|face| {
            let [a, b, c] = mesh.corners(face);
            let p = (a + b + c) / 3.0;
            if p.y > f.neck_y - 0.02 * f.stature {
                BodyPart::HeadNeck
            } else if p.y < f.crotch_y {
                side(p.x, BodyPart::LegLeft, BodyPart::LegRight)
            } else if p.y >= f.armpit_y {
                if (p.x - axis.x).abs() > f.armpit_offset_x {
                    side(p.x, BodyPart::ArmLeft, BodyPart::ArmRight)
                } else {
                    BodyPart::Torso
                }
            } else {
                let k = (((p.y - f.floor_y) / f.stature * LEVELS as f32) as usize).min(LEVELS - 1);
                nearest_loop_part(&loops[k], p, axis, side)
            }
        })
        .collect();
    let adjacency = face_neighbours(mesh);
    for _ in 0..3 {
        if !merge_islands(&adjacency, &mut labels) {
            break;
        }
    }
    labels
}

/// For each face, the faces across its three edges (`u32::MAX` on a boundary or non-manifold
/// edge beyond the second face).
fn face_neighbours(mesh: &TriMesh) -> Vec<[u32; 3]> {
    let mut by_edge: HashMap<(u32, u32), (u32, u32)> =
        HashMap::with_capacity(mesh.triangles.len() * 3 / 2);
    for (f, t) in mesh.triangles.iter().enumerate() {
        for k in 0..3 {
            let e = by_edge
                .entry(edge_key(t[k], t[(k + 1) % 3]))
                .or_insert((u32::MAX, u32::MAX));
            if e.0 == u32::MAX {
                e.0 = f as u32
            } else {
                e.1 = f as u32
            }
        }
    }
    mesh.triangles
        .iter()
        .enumerate()
        .map(|(f, t)| {
            let mut out = [u32::MAX; 3];
            for k in 0..3 {
                let (a, b) = by_edge[&edge_key(t[k], t[(k + 1) % 3])];
                out[k] = if a == f as u32 { b } else { a };
            }
            out
        })
        .collect()
}

fn nearest_loop_part(
    loops: &[SliceLoop],
    p: Vec3,
    axis: Vec2,
    side: impl Fn(f32, BodyPart, BodyPart) -> BodyPart,
) -> BodyPart {
    let q = Vec2::new(p.x, p.z);
    let mut best = (f32::INFINITY, None);
    for l in loops {
        let d = l
            .positions()
            .map(|v| Vec2::new(v.x, v.z).distance_squared(q))
            .fold(f32::INFINITY, f32::min);
        if d < best.0 {
            best = (d, Some(l));
        }
    }
    match best.1 {
        Some(l) => {
            let plane = crate::geom::slice::Plane::horizontal(p.y);
            if l.contains_2d(&plane, glam::DVec2::new(axis.x as f64, axis.y as f64)) {
                BodyPart::Torso
            } else {
                side(l.centroid().x, BodyPart::ArmLeft, BodyPart::ArmRight)
            }
        }
        None => BodyPart::Torso,
    }
}

/// Relabels every non-largest connected piece of each part with its neighbours' majority label.
/// Returns whether anything changed.
fn merge_islands(adjacency: &[[u32; 3]], labels: &mut [BodyPart]) -> bool {
    let n = adjacency.len();
    let neighbours = |f: usize| adjacency[f].into_iter().filter(|&g| g != u32::MAX);
    // Components of equal labels across shared edges.
    let mut comp = vec![usize::MAX; n];
    let mut comps: Vec<(BodyPart, Vec<u32>)> = Vec::new();
    for start in 0..n {
        if comp[start] != usize::MAX {
            continue;
        }
        let id = comps.len();
        let mut stack = vec![start as u32];
        let mut members = Vec::new();
        comp[start] = id;
        while let Some(f) = stack.pop() {
            members.push(f);
            for g in neighbours(f as usize) {
                if comp[g as usize] == usize::MAX && labels[g as usize] == labels[start] {
                    comp[g as usize] = id;
                    stack.push(g);
                }
            }
        }
        comps.push((labels[start], members));
    }
    let mut largest: HashMap<BodyPart, usize> = HashMap::new();
    for (i, (part, members)) in comps.iter().enumerate() {
        let e = largest.entry(*part).or_insert(i);
        if comps[*e].1.len() < members.len() {
            *e = i;
        }
    }
    let mut changed = false;
    for (i, (part, members)) in comps.iter().enumerate() {
        if largest[part] == i {
            continue;
        }
        let mut votes: HashMap<BodyPart, usize> = HashMap::new();
        for &f in members {
            for g in neighbours(f as usize) {
                if comp[g as usize] != i {
                    *votes.entry(labels[g as usize]).or_default() += 1;
                }
            }
        }
        if let Some((&winner, _)) = votes.iter().max_by_key(|(p, c)| (**c, p.name())) {
            for &f in members {
                labels[f as usize] = winner;
            }
            changed = true;
        }
    }
    changed
}

/// The four parts of the body below the belly that trousers cover (seed 001, Fig. 17c): cut at
/// the waist level, then by the vertical planes through the crotch point across (left/right)
/// and along (front/back) the body.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TrouserPart {
    FrontLeft,
    FrontRight,
    BackLeft,
    BackRight,
}

impl TrouserPart {
    pub const ALL: [TrouserPart; 4] = [
        TrouserPart::FrontLeft,
        TrouserPart::FrontRight,
        TrouserPart::BackLeft,
        TrouserPart::BackRight,
    ];
    pub fn name(self) -> &'static str {
        match self {
            TrouserPart::FrontLeft => "front_left",
            TrouserPart::FrontRight => "front_right",
            TrouserPart::BackLeft => "back_left",
            TrouserPart::BackRight => "back_right",
        }
    }
}

/// Splits the body below the waist (arms and hands left out, by `labels`) into the four trouser
/// parts, each a mesh; the cuts are exact planes, so neighbouring parts share their rim vertices.
pub fn trouser_parts(
    mesh: &TriMesh,
    m: &BodyMeasurement,
    labels: &[BodyPart],
) -> Vec<(TrouserPart, TriMesh)> {
    use crate::geom::clip::keep_faces;
    use crate::geom::cut::split_by_plane;
    use crate::geom::slice::Plane;
    let lower_body: Vec<u32> = (0..mesh.triangles.len() as u32)
        .filter(|&f| {
            matches!(
                labels[f as usize],
                BodyPart::Torso | BodyPart::LegLeft | BodyPart::LegRight
            )
        })
        .collect();
    let body = keep_faces(mesh, &lower_body);
    let waist_y = m
        .landmarks
        .get(&Landmark::Waist)
        .map_or(m.frame.crotch_y + 0.1 * m.frame.stature, |l| l.position[1]);
    let crotch = glam::Vec3::from(m.landmarks[&Landmark::Crotch].position);
    let (below, _) = split_by_plane(&body, &Plane::horizontal(waist_y));
    let (right, left) = split_by_plane(
        &below,
        &Plane {
            origin: crotch,
            normal: glam::Vec3::X,
        },
    );
    let mut out = Vec::with_capacity(4);
    for (half, is_left) in [(left, true), (right, false)] {
        let (back, front) = split_by_plane(
            &half,
            &Plane {
                origin: crotch,
                normal: glam::Vec3::Z,
            },
        );
        let (f, b) = if is_left {
            (TrouserPart::FrontLeft, TrouserPart::BackLeft)
        } else {
            (TrouserPart::FrontRight, TrouserPart::BackRight)
        };
        out.push((f, front));
        out.push((b, back));
    }
    out.sort_by_key(|(p, _)| TrouserPart::ALL.iter().position(|q| q == p));
    out
}

/// `mesh` with one face group per body part (head_neck, torso, arms, legs), as `measure
/// --segments` writes it.
pub fn segmented_mesh(mesh: &TriMesh, labels: &[BodyPart]) -> TriMesh {
    let mut seg = mesh.clone();
    seg.groups = BodyPart::ALL
        .iter()
        .map(|&p| crate::geom::FaceGroup {
            name: p.name().to_string(),
            faces: (0..labels.len() as u32)
                .filter(|&f| labels[f as usize] == p)
                .collect(),
        })
        .collect();
    seg
}

/// The four trouser parts of [`trouser_parts`] in one mesh, a face group each.
pub fn trousers_mesh(mesh: &TriMesh, m: &BodyMeasurement, labels: &[BodyPart]) -> TriMesh {
    let mut all = TriMesh::default();
    for (part, mut piece) in trouser_parts(mesh, m, labels) {
        piece.groups = vec![crate::geom::FaceGroup {
            name: part.name().to_string(),
            faces: (0..piece.triangles.len() as u32).collect(),
        }];
        all.append(&piece);
    }
    all
}
