//! Placing a garment on a body (seed 001 "Patch positioning"), as one rigid piece so the seams
//! decomposition cut through one piece stay closed by construction: its shoulder points over
//! the body's ([`on_shoulders`]), then point-to-plane ICP of its yoke onto the body's
//! ([`yoke_icp`], one iteration a unit; [`accept_icp`] refuses a correction beyond
//! `RedressParams::max_icp_shift` or `max_icp_turn_deg`), then let down until it rests on the
//! shoulders ([`settle`]).

use super::params::RedressParams;
use super::recover::{UnderSkin, probe};
use crate::body::measure::BodyMeasurement;
use crate::body::measure::Landmark;
use crate::geom::bvh::SignedBvh;
use crate::geom::icp::{Icp, IcpParams, Method};
use crate::geom::mesh::TriMesh;
use glam::Vec3;
use std::collections::BTreeMap;

/// The garment's shoulder line starts this far (m) above the body's: cloth over the shoulder
/// seam, before settling lets it down.
pub const SHOULDER_LIFT: f32 = 0.01;
/// The yoke band reaches this far (m) below the armpits and this far beyond them sideways.
const YOKE_BELOW_ARMPIT: f32 = 0.05;
const YOKE_BEYOND_ARMPIT: f32 = 0.02;
/// ICP pairs farther than this (m) are rejected: the yoke sits within a few centimetres of the
/// skin once on the shoulders.
const YOKE_PAIR_DISTANCE: f32 = 0.04;
/// A drop smaller than this (m) ends settling.
const SETTLE_MIN_DROP: f32 = 0.0005;

/// Moves the garment so its shoulder points sit over the body's (midpoints matched across and
/// front to back; the garment's shoulder line [`SHOULDER_LIFT`] above the body's). Nothing moves
/// when the garment has no shoulder landmarks.
pub fn on_shoulders(
    m: &BodyMeasurement,
    marks: &BTreeMap<&'static str, Vec3>,
    garment: &mut TriMesh,
) {
    let mid = |a: &Vec3, b: &Vec3| (*a + *b) * 0.5;
    let body_mid = mid(
        &Vec3::from(m.landmarks[&Landmark::ShoulderLeft].position),
        &Vec3::from(m.landmarks[&Landmark::ShoulderRight].position),
    );
    let (Some(a), Some(b)) = (marks.get("shoulder_left"), marks.get("shoulder_right")) else {
        return;
    };
    let g_mid = mid(a, b);
    let shift = Vec3::new(
        body_mid.x - g_mid.x,
        body_mid.y + SHOULDER_LIFT - g_mid.y,
        body_mid.z - g_mid.z,
    );
    for p in garment.positions.iter_mut() {
        *p += shift;
    }
}

/// ICP of the garment's yoke (from the armpits up, inside the armpits' span: where a jacket
/// rests on the shoulders and the upper back) onto the body's, point to plane. Below the
/// armpits a loose garment (an A-line Hakka jacket) does not touch the body, and pairing
/// its hem with the hips only turns it.
pub fn yoke_icp(
    m: &BodyMeasurement,
    body: &TriMesh,
    garment: &TriMesh,
    params: &RedressParams,
) -> Option<Icp> {
    let f = m.frame;
    let reach = f.armpit_offset_x + YOKE_BEYOND_ARMPIT;
    let top = f.armpit_y + 0.5 * (m.landmarks[&Landmark::NeckBack].position[1] - f.armpit_y);
    let in_yoke = |p: &Vec3| {
        p.y > f.armpit_y - YOKE_BELOW_ARMPIT && p.y < top && (p.x - f.axis[0] as f32).abs() < reach
    };
    let normals = body.compute_vertex_normals();
    let (target, tn): (Vec<Vec3>, Vec<Vec3>) = body
        .positions
        .iter()
        .zip(&normals)
        .filter(|(p, _)| in_yoke(p))
        .map(|(p, n)| (*p, *n))
        .unzip();
    let source: Vec<Vec3> = garment
        .positions
        .iter()
        .filter(|p| in_yoke(p))
        .step_by(2)
        .copied()
        .collect();
    Icp::new(
        &source,
        &target,
        &tn,
        IcpParams {
            method: Method::PointToPlane,
            max_distance: YOKE_PAIR_DISTANCE,
            iterations: params.icp_iterations,
        },
    )
    .ok()
}

/// Applies ICP's correction to the garment, unless it is larger than the parameters allow:
/// ICP refines the landmark placement, and a correction of more than a few centimetres or
/// degrees means it paired cloth with the wrong skin, so the placement on the shoulders
/// stands. Returns whether it was applied.
pub fn accept_icp(icp: &Icp, garment: &mut TriMesh, params: &RedressParams) -> bool {
    let tr = icp.transform();
    if tr.translation.length() < params.max_icp_shift && tr.angle_deg() < params.max_icp_turn_deg {
        for p in garment.positions.iter_mut() {
            *p = tr.apply(*p);
        }
        return true;
    }
    false
}

/// Lets the garment down onto the shoulders: it is lowered by its smallest clearance above
/// `params.push_beyond` skin offsets until it rests (a vertical drop of d brings no point
/// nearer the body than its clearance minus d, so nothing can sink in), at most
/// `params.settle_rounds` times. Skipped where it already touches. Returns the counts under
/// the skin after it: none when it settled (it stops short of the offset).
pub fn settle(skin: &SignedBvh, garment: &mut TriMesh, params: &RedressParams) -> UnderSkin {
    let first = probe(skin, &garment.positions);
    if first.iter().any(|p| p.inside) {
        return UnderSkin::count(&first, params.skin_offset);
    }
    let bvh = skin.tree();
    let mut moved = false;
    for _ in 0..params.settle_rounds {
        // Each chunk's minimum bounds its later queries.
        let min = crate::par::map_chunks(&garment.positions, |c| {
            let mut m = f32::INFINITY;
            for &p in c {
                if let Some(q) = bvh.closest_within(p, m) {
                    m = q.2;
                }
            }
            vec![m]
        })
        .into_iter()
        .fold(f32::INFINITY, f32::min);
        let drop = min - params.skin_offset * params.push_beyond;
        if !drop.is_finite() || drop < SETTLE_MIN_DROP {
            break;
        }
        for p in garment.positions.iter_mut() {
            p.y -= drop;
        }
        moved = true;
    }
    // A drop leaves every vertex at least `push_beyond` offsets from the skin, none inside.
    if moved {
        UnderSkin::default()
    } else {
        UnderSkin::count(&first, params.skin_offset)
    }
}
