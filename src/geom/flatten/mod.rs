//! Flattening a patch to the plane: the faces unfolded one by one for a start, then
//! as-rigid-as-possible (ARAP, local/global) rounds and edge-length (spring) rounds, both sped up
//! by Anderson acceleration; the quality is the mean absolute relative edge-length change
//! |L' − L| / L (seed 000 Table 4 reports 2–4 %).
//!
//! A patch must be one piece; a piece with several boundary loops (a sleeve is a tube) is first
//! cut open along the shortest path of edges between its loops, as a tailor cuts a sleeve along
//! its underarm. A piece with one loop but far more area inside it than a flat piece could have
//! (a sleeve a scan closed at its cuff) is slit from its loop to its far end. Both kinds of round
//! share one linear system, factored once (faer's minimum degree ordering, our own L D Lᵀ:
//! `sparse::PairSolver`) and solved for every round's right-hand sides (conjugate gradients if
//! the factorisation fails).
//!
//! The ARAP rounds keep the piece from folding (springs alone fold ten times the area). The system
//! is factored once per patch by `sparse::PairSolver`: faer's minimum degree ordering, then our
//! own up-looking L D Lᵀ straight into compact columns (u32 rows), solving both coordinates in one
//! pass (conjugate gradients as a fallback); other systems use `sparse::Spd` (faer's Cholesky on
//! our compressed rows as its columns). The ordering (faer's AMD) is the largest single cost of a
//! decomposition, then the rounds. A supernodal factorisation was tried and is slower here: a
//! patch's supernodes average 1.5 columns, so dense blocks do not pay for their bookkeeping. So
//! was an envelope factorisation after a reverse Cuthill–McKee order (rows dense from their first
//! entry, 2.6 times the entries): in the perf profile the six patches factor in 3.9–4.4 ms against
//! 5.7, but a set of solves takes 0.28–0.30 ms against 0.17, so 13 solves a patch leave it even (a
//! loss in the dev profile); AVX2 kernels did not speed the solves, whose rows (26–42 entries) are
//! too short for the vector work to outweigh each row's fixed costs. A piece's half-edges are
//! bucketed once for its neighbours and rims (`TriMesh::face_neighbours_and_rims`), and the rims
//! go on to the seam search.

use super::mesh::{Buckets, TriMesh};
use super::sparse::{Csr, PairSolver, cg};
use glam::{DVec2, DVec3, Vec2};
use std::collections::BinaryHeap;

mod anderson;
mod arap;
mod collapse;
mod cut;
mod unfold;
use anderson::*;
use arap::*;
pub use collapse::collapse_short_edges;
use collapse::*;
use cut::*;
use unfold::*;

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum FlattenError {
    #[error("the patch has {0} triangles; flattening needs at least one")]
    Empty(usize),
    #[error("the patch is in {0} pieces; flatten each piece on its own")]
    Pieces(usize),
    #[error(
        "the patch is closed (no boundary); a closed surface cannot be laid flat without a cut"
    )]
    Closed,
}

/// A flattened patch: the (possibly cut open) mesh and its plane coordinates (m) per vertex.
#[derive(Clone, Debug)]
pub struct Flattened {
    pub mesh: TriMesh,
    pub uv: Vec<Vec2>,
    /// Vertices of `mesh` that were one vertex before the cut to a disk: (a, b) pairs.
    pub cut_pairs: Vec<(u32, u32)>,
    pub mean_abs_edge_deviation: f64,
    /// Edges counted in `mean_abs_edge_deviation`.
    pub edges: usize,
    /// `mesh.boundary_loops()` (found on the way).
    pub rims: Vec<Vec<u32>>,
}

/// Mean of |L' − L| / L over the edges of `mesh`, `L'` measured in `uv` (an edge of more than
/// two faces counted once per face).
pub fn edge_deviation(mesh: &TriMesh, uv: &[Vec2]) -> f64 {
    edge_deviation_and_count(mesh, uv).0
}

/// `edge_deviation` and the number of edges it was taken over.
pub fn edge_deviation_and_count(mesh: &TriMesh, uv: &[Vec2]) -> (f64, usize) {
    let (sum, count) = edge_deviation_sum(mesh, &mesh.face_neighbours(), uv);
    (sum / count.max(1) as f64, count)
}

/// Σ |L' − L| / L over the edges (each once: from the lower-numbered of its two faces) and the
/// number of edges; edges shorter than 1e-12 m count but add nothing.
fn edge_deviation_sum(mesh: &TriMesh, neighbours: &[[u32; 3]], uv: &[Vec2]) -> (f64, usize) {
    let (mut sum, mut count) = (0.0, 0usize);
    for (f, (t, nb)) in mesh.triangles.iter().zip(neighbours).enumerate() {
        for k in 0..3 {
            if nb[k] != u32::MAX && (nb[k] as usize) < f {
                continue;
            }
            count += 1;
            let (a, b) = (t[k] as usize, t[(k + 1) % 3] as usize);
            let l = mesh.positions[a].distance(mesh.positions[b]) as f64;
            if l <= 1e-12 {
                continue;
            }
            let l2 = uv[a].distance(uv[b]) as f64;
            sum += (l2 - l).abs() / l;
        }
    }
    (sum, count)
}

/// Most ARAP rounds, then spring rounds (each stops early once converged).
const ARAP_ITERATIONS: usize = 6;
const SPRING_ITERATIONS: usize = 6;
/// Edges shorter than this (m) are merged away before flattening.
const MIN_EDGE: f32 = 0.002;

/// Flattens one piece (cutting it to a disk first if it has several boundary loops).
pub fn flatten(piece: &TriMesh) -> Result<Flattened, FlattenError> {
    if piece.triangles.is_empty() {
        return Err(FlattenError::Empty(0));
    }
    let pieces = piece.connected_components().len();
    if pieces != 1 {
        return Err(FlattenError::Pieces(pieces));
    }
    flatten_connected(piece)
}

/// As [`flatten`], for a piece already known to be one connected piece (one of
/// `TriMesh::connected_components`, as `keep_faces` makes it).
pub fn flatten_connected(piece: &TriMesh) -> Result<Flattened, FlattenError> {
    if piece.triangles.is_empty() {
        return Err(FlattenError::Empty(0));
    }
    let cleaned = collapsed(piece, MIN_EDGE).unwrap_or_else(|| piece.clone());
    let (mesh, cut_pairs, loops, neighbours) = cut_to_disk(cleaned);
    if loops.is_empty() {
        return Err(FlattenError::Closed);
    }
    let frames = local_frames(&mesh);
    let rot = unfold_rotations(&mesh, &frames, &neighbours);
    let plane = Plane::new(&mesh, &frames, &neighbours);
    let uv = plane.solve(rot, ARAP_ITERATIONS, SPRING_ITERATIONS);
    let uv: Vec<Vec2> = uv.iter().map(|p| p.as_vec2()).collect();
    let (sum, edges) = edge_deviation_sum(&mesh, &neighbours, &uv);
    Ok(Flattened {
        mesh,
        uv,
        cut_pairs,
        mean_abs_edge_deviation: sum / edges.max(1) as f64,
        edges,
        rims: loops,
    })
}

#[cfg(test)]
mod tests;
