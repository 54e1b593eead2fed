//! Layers: a garment dressed over another (a cardigan over a shirt, `dress --under`). The garment
//! beneath, already dressed, becomes part of the body the outer one is dressed onto: each body
//! vertex is lifted along its normal to the highest point of the under-layer above it, so the
//! outer garment's penetration recovery (which needs a closed surface to tell inside from out)
//! keeps it clear of the shirt exactly as it keeps the shirt clear of the skin.
//!
//! The lift is a max-splat: every under-layer vertex finds its closest body point and raises the
//! corners of that triangle and their neighbours to its height. The lifted corners of the triangle
//! below any under-layer vertex stand at least as high as it, so between body vertices the lifted
//! surface runs over the cloth, not through it (to the curvature of the body across one triangle).

use super::params::RedressParams;
use super::redress::{Dressed, RedressError, RedressJob};
use super::transfer::{TransferError, transfer};
use crate::geom::bvh::Bvh;
use crate::geom::mesh::TriMesh;

/// Heights beyond this (m) are not the layer beneath but a part that hangs free (a loose hem, a
/// sleeve held away): the body is not lifted to them.
pub const MAX_LIFT: f32 = 0.06;

/// `body` lifted to enclose `under` (a garment already dressed on it). Same vertices and
/// triangles, so landmarks, segments and sizing read it as a body.
pub fn layered_body(body: &TriMesh, under: &TriMesh) -> TriMesh {
    let n = body.positions.len();
    let bvh = Bvh::new(body);
    let normals = body.compute_vertex_normals();
    let mut neighbours: Vec<Vec<u32>> = vec![Vec::new(); n];
    for t in &body.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            neighbours[a as usize].push(b);
            neighbours[b as usize].push(a);
        }
    }
    for l in neighbours.iter_mut() {
        l.sort_unstable();
        l.dedup();
    }
    let mut lift = vec![0.0f32; n];
    for &g in &under.positions {
        let Some((c, f, _)) = bvh.closest(g) else {
            continue;
        };
        let t = body.triangles[f as usize];
        for &v in &t {
            // The height along this vertex's normal, as the lift is applied.
            let h = (g - c).dot(normals[v as usize]).max(0.0);
            if h > MAX_LIFT {
                continue;
            }
            for &w in std::iter::once(&v).chain(&neighbours[v as usize]) {
                lift[w as usize] = lift[w as usize].max(h);
            }
        }
    }
    let mut out = body.clone();
    for ((p, n), h) in out.positions.iter_mut().zip(&normals).zip(&lift) {
        *p += *n * *h;
    }
    out.normals = None;
    out
}

/// Outer-garment vertices that lie under the layer beneath: on the line from the skin point
/// nearest an outer vertex out through the vertex, the under-layer is met only beyond the vertex
/// (within `MAX_LIFT` of it). Independent of how `layered_body` lifted the body: it casts
/// through the two garments themselves.
pub fn vertices_under_layer(body: &TriMesh, under: &TriMesh, outer: &TriMesh) -> usize {
    let body_bvh = Bvh::new(body);
    let under_bvh = Bvh::new(under);
    outer
        .positions
        .iter()
        .filter(|&&p| {
            let Some((c, _, d)) = body_bvh.closest(p) else {
                return false;
            };
            if d < 1e-6 {
                return false;
            }
            let dir = (p - c) / d;
            under_bvh.segment_crossings(c, p) == 0
                && under_bvh.segment_crossings(p, p + dir * MAX_LIFT) > 0
        })
        .count()
}

/// What `dress` asks for: `garment` on `body`, over a layer beneath already on it (`under`,
/// dressed first), or carried over from the body it was fitted on (`from`, of the same mesh).
pub struct Dressing<'a> {
    pub body: &'a TriMesh,
    pub garment: TriMesh,
    pub under: Option<TriMesh>,
    pub from: Option<&'a TriMesh>,
    pub params: RedressParams,
}

/// A dressing done: the garment, and the layer beneath with the count of the garment's vertices
/// that lie under it (0 when the layers are clear of each other).
pub struct Layered {
    pub garment: Dressed,
    pub under: Option<(Dressed, usize)>,
}

#[derive(Debug, thiserror::Error)]
pub enum LayeredError {
    #[error("the layer beneath: {0}")]
    Under(RedressError),
    #[error("carrying the garment over: {0}")]
    Transfer(#[from] TransferError),
    #[error("{0}")]
    Garment(RedressError),
}

/// Dresses as `d` asks: the layer beneath first, then the garment onto the body lifted over it
/// ([`layered_body`]); a carried garment keeps its placement. `run` runs each redress job (to
/// the end, behind a progress bar or in slices).
pub fn dress_layered(
    d: Dressing,
    mut run: impl FnMut(&mut RedressJob) -> Result<Dressed, RedressError>,
) -> Result<Layered, LayeredError> {
    let (obstacle, inner) = match d.under {
        Some(u) => {
            let mut job = RedressJob::new(d.body.clone(), u, d.params);
            let inner = run(&mut job).map_err(LayeredError::Under)?;
            (layered_body(d.body, &inner.mesh), Some(inner))
        }
        None => (d.body.clone(), None),
    };
    let (garment, params) = match d.from {
        Some(source) => (
            transfer(source, d.body, &d.garment)?,
            RedressParams {
                keep_placement: true,
                ..d.params
            },
        ),
        None => (d.garment, d.params),
    };
    let mut job = RedressJob::new(obstacle, garment, params);
    let dressed = run(&mut job).map_err(LayeredError::Garment)?;
    let under = inner.map(|inner| {
        let count = vertices_under_layer(d.body, &inner.mesh, &dressed.mesh);
        (inner, count)
    });
    Ok(Layered {
        garment: dressed,
        under,
    })
}
