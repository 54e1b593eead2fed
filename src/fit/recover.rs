//! Penetration recovery (seed 001 "Penetration recovery"): every garment vertex inside the body
//! or nearer its skin than the skin offset (default 3 mm, as CLO uses) is found by the body's
//! closest-point tree (sign by the closest feature's pseudonormal), moved out along the skin's
//! normal to a little beyond the offset, and its ring neighbourhood follows by harmonic
//! (cotangent Laplacian) deformation with the vertices outside it held still, so drape and
//! wrinkles survive. Rounds repeat until nothing is nearer than the offset.
//!
//! This file owns the one definition of "under the skin" that the dressing, the posing path
//! and the CLI all count with: [`SkinPoint::inside`] (the vertex is in the body) and
//! [`SkinPoint::within`] (inside, or nearer the skin than the offset).

use super::params::RedressParams;
use super::sew::spread;
use crate::geom::bvh::SignedBvh;
use crate::geom::mesh::TriMesh;
use glam::Vec3;

/// Where one garment vertex stands against the skin.
#[derive(Clone, Copy, Debug)]
pub struct SkinPoint {
    /// The vertex lies inside the body.
    pub inside: bool,
    /// The closest point on the skin, its face and the (unsigned) distance to it (m); `None`
    /// only for an empty body.
    pub nearest: Option<(Vec3, u32, f32)>,
}

impl SkinPoint {
    /// Inside the body, or nearer its skin than `offset` (m).
    pub fn within(&self, offset: f32) -> bool {
        self.inside || self.nearest.map_or(f32::INFINITY, |c| c.2) < offset
    }

    /// Signed clearance (m): negative inside, infinite with no skin.
    pub fn clearance(&self) -> f32 {
        let d = self.nearest.map_or(f32::INFINITY, |c| c.2);
        if self.inside { -d } else { d }
    }
}

/// Every vertex's [`SkinPoint`] against `skin`, the vertices shared among the cores.
pub fn probe(skin: &SignedBvh, positions: &[Vec3]) -> Vec<SkinPoint> {
    crate::par::map_chunks(positions, |c| {
        c.iter()
            .map(|&p| match skin.signed(p) {
                Some((q, f, d)) => SkinPoint {
                    inside: d < 0.0,
                    nearest: Some((q, f, d.abs())),
                },
                None => SkinPoint {
                    inside: false,
                    nearest: None,
                },
            })
            .collect()
    })
}

/// How many vertices of a probe are under the skin, in the two senses of [`SkinPoint`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct UnderSkin {
    pub inside: usize,
    /// Inside or nearer than the offset (so never fewer than `inside`).
    pub within_offset: usize,
}

/// The share of `points` deeper than `depth` (m) inside the body `skin` is the skin of: how the
/// command line's `pose` reports what skinning pressed in (a vertex a millimetre in is the
/// skinning's rounding; one more than `depth` in is a sleeve pressed into the side).
pub fn share_deeper_than(skin: &SignedBvh, points: &[Vec3], depth: f32) -> f64 {
    let deep = probe(skin, points)
        .iter()
        .filter(|p| -p.clearance() > depth)
        .count();
    deep as f64 / points.len().max(1) as f64
}

impl UnderSkin {
    pub fn count(probe: &[SkinPoint], offset: f32) -> UnderSkin {
        UnderSkin {
            inside: probe.iter().filter(|p| p.inside).count(),
            within_offset: probe.iter().filter(|p| p.within(offset)).count(),
        }
    }
}

/// One round of penetration recovery: every vertex of `garment` inside `body` or nearer its
/// skin than `params.skin_offset` (by `probe`) pushed out along the skin's normal to
/// `params.push_beyond` offsets, a seam's two sides together, and a ring neighbourhood of
/// `params.rings` edges round them following; returns how many were pushed.
pub fn push_out(
    body: &TriMesh,
    garment: &mut TriMesh,
    probe: &[SkinPoint],
    seam_pairs: &[(u32, u32)],
    params: &RedressParams,
) -> usize {
    let offset = params.skin_offset;
    let mut push: Vec<Option<Vec3>> = vec![None; garment.positions.len()];
    for (v, &p) in garment.positions.iter().enumerate() {
        let SkinPoint {
            inside,
            nearest: Some((q, f, d)),
        } = probe[v]
        else {
            continue;
        };
        if inside || d < offset {
            let n = body.face_normal(f as usize);
            push[v] = Some(q + n * (offset * params.push_beyond) - p);
        }
    }
    // A seam's two sides move together, so recovery never opens what sewing closed.
    for &(a, b) in seam_pairs {
        let (da, db) = (push[a as usize], push[b as usize]);
        let d = match (da, db) {
            (Some(x), Some(y)) => Some(if x.length() > y.length() { x } else { y }),
            (Some(x), None) | (None, Some(x)) => Some(x),
            _ => None,
        };
        push[a as usize] = d;
        push[b as usize] = d;
    }
    let pushed = push.iter().filter(|p| p.is_some()).count();
    if pushed == 0 {
        return 0;
    }
    let moves = spread(garment, &push, params.rings);
    for (p, d) in garment.positions.iter_mut().zip(moves) {
        *p += d;
    }
    pushed
}

/// A garment moved with its body (a posed avatar's cardigan) brought clear of the skin again:
/// the dressing's recovery rounds ([`push_out`]), at most `params.recovery_rounds`, with the
/// caller's offset and rings. Returns how many vertices were within the offset (or inside)
/// before, and after.
pub fn clear_of_skin(
    body: &TriMesh,
    garment: &mut TriMesh,
    params: &RedressParams,
) -> (usize, usize) {
    let skin = SignedBvh::new(body);
    let close = |pr: &[SkinPoint]| UnderSkin::count(pr, params.skin_offset).within_offset;
    let mut pr = probe(&skin, &garment.positions);
    let before = close(&pr);
    for _ in 0..params.recovery_rounds {
        if push_out(body, garment, &pr, &[], params) == 0 {
            break;
        }
        pr = probe(&skin, &garment.positions);
    }
    (before, close(&pr))
}

/// How many garment edges the skin passes through (both ends may be outside: a bony part
/// poking between vertices, a chord across an elbow), in parallel.
pub fn edges_through_skin(skin: &SignedBvh, garment: &TriMesh) -> usize {
    let bvh = skin.tree();
    let mut edges: Vec<crate::geom::mesh::EdgeKey> = garment
        .triangles
        .iter()
        .flat_map(|t| (0..3).map(move |k| crate::geom::mesh::edge_key(t[k], t[(k + 1) % 3])))
        .collect();
    edges.sort_unstable();
    edges.dedup();
    let pos = &garment.positions;
    crate::par::map_chunks(&edges, |chunk| {
        vec![
            chunk
                .iter()
                .filter(|&&(a, b)| bvh.segment_crossings(pos[a as usize], pos[b as usize]) > 0)
                .count(),
        ]
    })
    .into_iter()
    .sum()
}
