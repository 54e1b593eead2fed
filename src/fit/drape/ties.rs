//! What holds the cloth beyond its own edges: buttons carried and fastened across an opening, pieces sewn on along another's edge, a placket's slit held as it lies, and vertices merged where edges are too short to simulate.

use super::*;

/// A small closed piece carried by a cloth vertex: its vertices keep their offsets from it.
pub(super) struct Trim {
    pub(super) anchor: u32,
    pub(super) anchor_rest: Vec3,
    pub(super) vertices: Vec<u32>,
    pub(super) rest: Vec<Vec3>,
}

/// Buttons that fasten an opening: two trims (a button and its loop, the two discs of a 盘扣)
/// whose centres lie within [`FASTEN_REACH`] of each other but whose anchors are far apart
/// along the cloth (more than [`FASTEN_DETOUR`] times their straight distance: the two sides of
/// a placket's slit) hold their anchors together at the dressed distance. Without them the
/// 大襟's flap of a cardigan falls open and the garment slides off a shoulder.
pub(super) fn fastenings(
    x: &[Vec3],
    triangles: &[[u32; 3]],
    trims: &[Trim],
) -> Vec<([u32; 2], f64)> {
    if trims.len() < 2 {
        return Vec::new();
    }
    let next = edge_graph(x, triangles);
    let centre = |t: &Trim| t.rest.iter().sum::<Vec3>() / t.rest.len().max(1) as f32;
    let mut ties = Vec::new();
    let mut used = vec![false; trims.len()];
    for i in 0..trims.len() {
        if used[i] {
            continue;
        }
        // The nearest other trim is this one's partner.
        let ci = centre(&trims[i]);
        let Some((j, d)) = (0..trims.len())
            .filter(|&j| j != i && !used[j])
            .map(|j| (j, centre(&trims[j]).distance(ci)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
        else {
            continue;
        };
        let (a, b) = (trims[i].anchor, trims[j].anchor);
        if d > FASTEN_REACH || a == b {
            continue;
        }
        let straight = x[a as usize].distance(x[b as usize]);
        let along = along_cloth(&next, a, b, FASTEN_DETOUR * straight.max(0.005));
        if along.is_none() {
            used[i] = true;
            used[j] = true;
            ties.push(([a, b], straight as f64));
        }
    }
    ties
}

/// Separate pieces of cloth whose rims run alongside each other within [`SEW_REACH`] (a collar
/// grown 1 mm above its neckline, a sleeve set against its armhole) are sewn together there:
/// each rim vertex of the smaller piece paired with the nearest rim vertex of the larger (the
/// cloth simulates each pair as one vertex, so the seam bends as cloth). Without it a collar
/// slides off the neck on its own. Returns the pairs and how many pieces were sewn on.
pub(super) fn sewn_on(x: &[Vec3], triangles: &[[u32; 3]]) -> (Vec<[u32; 2]>, usize) {
    let mesh = TriMesh::new(x.to_vec(), triangles.to_vec());
    let mut parts = mesh.connected_components();
    if parts.len() < 2 {
        return (Vec::new(), 0);
    }
    let rim = mesh.boundary_vertices();
    let rim_of = |faces: &[u32]| {
        let mut v: Vec<u32> = faces
            .iter()
            .flat_map(|&f| triangles[f as usize])
            .filter(|&v| rim[v as usize])
            .collect();
        v.sort_unstable();
        v.dedup();
        v
    };
    parts.sort_by_key(|p| std::cmp::Reverse(p.len()));
    let rims: Vec<Vec<u32>> = parts.iter().map(|p| rim_of(p)).collect();
    let mut ties = Vec::new();
    let mut pieces = 0;
    for small in 1..rims.len() {
        let before = ties.len();
        for large in 0..small {
            if rims[large].is_empty() {
                continue;
            }
            let tree = crate::geom::kdtree::KdTree::new(
                &rims[large]
                    .iter()
                    .map(|&v| x[v as usize])
                    .collect::<Vec<_>>(),
            );
            for &v in &rims[small] {
                if let Some((i, _)) = tree.nearest(x[v as usize], SEW_REACH) {
                    ties.push([v, rims[large][i as usize]]);
                }
            }
        }
        if ties.len() > before {
            pieces += 1;
        }
    }
    (ties, pieces)
}

/// Rims of two pieces this close (m) are sewn together.
pub(super) const SEW_REACH: f32 = 0.003;

/// Each vertex's neighbours along the mesh's edges, with the edges' lengths.
pub(super) fn edge_graph(x: &[Vec3], triangles: &[[u32; 3]]) -> Vec<Vec<(u32, f32)>> {
    let mut next: Vec<Vec<(u32, f32)>> = vec![Vec::new(); x.len()];
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let l = x[a as usize].distance(x[b as usize]);
            next[a as usize].push((b, l));
            next[b as usize].push((a, l));
        }
    }
    next
}

/// An opening whose two edges lie within [`PLACKET_REACH`] of each other all along (the
/// 大襟's placket, cut as a narrow slit from the neck to the side) is held as it lies: each rim
/// vertex tied at its dressed distance to the nearest rim vertex across the opening (far
/// along the cloth, as [`fastenings`] tells the sides apart). On the garment the right front
/// overlaps the left there and the buttons hold it; without the ties the slit gapes open
/// between the buttons and shows the lining side.
pub(super) fn placket_closed(x: &[Vec3], triangles: &[[u32; 3]]) -> Vec<([u32; 2], f64)> {
    let rim = TriMesh::new(x.to_vec(), triangles.to_vec()).boundary_vertices();
    let rims: Vec<u32> = (0..x.len() as u32).filter(|&v| rim[v as usize]).collect();
    if rims.len() < 2 {
        return Vec::new();
    }
    let next = edge_graph(x, triangles);
    let tree =
        crate::geom::kdtree::KdTree::new(&rims.iter().map(|&v| x[v as usize]).collect::<Vec<_>>());
    let mut ties = Vec::new();
    let mut near = Vec::new();
    for &v in &rims {
        tree.nearest_k_within(x[v as usize], 8, PLACKET_REACH * PLACKET_REACH, &mut near);
        near.sort_by(|a, b| a.1.total_cmp(&b.1));
        for &(i, d2) in &near {
            let u = rims[i as usize];
            if u == v {
                continue;
            }
            let d = d2.sqrt();
            if along_cloth(&next, v, u, FASTEN_DETOUR * d.max(0.002)).is_none() {
                ties.push(([v.min(u), v.max(u)], d as f64));
                break;
            }
        }
    }
    ties.sort_unstable_by_key(|t| t.0);
    ties.dedup_by_key(|t| t.0);
    ties
}

/// The two edges of an opening this close (m) are a placket's.
pub(super) const PLACKET_REACH: f32 = 0.008;

/// Two trims this close (m, centre to centre) may be a button and its loop.
pub(super) const FASTEN_REACH: f32 = 0.03;
/// Anchors farther apart along the cloth than this many times their straight distance are on
/// two sides of an opening.
pub(super) const FASTEN_DETOUR: f32 = 3.0;

/// The distance along the mesh's edges from `a` to `b`, if it is under `limit`.
pub(super) fn along_cloth(next: &[Vec<(u32, f32)>], a: u32, b: u32, limit: f32) -> Option<f32> {
    use std::cmp::Reverse;
    use std::collections::{BinaryHeap, HashMap};
    let mut best: HashMap<u32, f32> = HashMap::from([(a, 0.0)]);
    let mut heap = BinaryHeap::from([(Reverse(0u32), a)]);
    while let Some((Reverse(d), v)) = heap.pop() {
        let d = f32::from_bits(d);
        if v == b {
            return Some(d);
        }
        if d > best.get(&v).copied().unwrap_or(f32::INFINITY) {
            continue;
        }
        for &(w, l) in &next[v as usize] {
            let e = d + l;
            if e < limit && e < best.get(&w).copied().unwrap_or(f32::INFINITY) {
                best.insert(w, e);
                // Non-negative floats order as their bits do.
                heap.push((Reverse(e.to_bits()), w));
            }
        }
    }
    None
}

/// The triangles of cloth, and the vertices of each small closed piece (a connected part with
/// no rim and under 2 % of the triangles: a button).
pub(super) fn split_trims(x: &[Vec3], triangles: Vec<[u32; 3]>) -> (Vec<[u32; 3]>, Vec<Vec<u32>>) {
    let mesh = TriMesh::new(x.to_vec(), triangles);
    let parts = mesh.connected_components();
    if parts.len() < 2 {
        return (mesh.triangles, Vec::new());
    }
    let total = mesh.triangles.len();
    let mut trim_face = vec![false; total];
    let mut trims = Vec::new();
    for faces in &parts {
        if faces.len() * 50 >= total {
            continue;
        }
        let piece = mesh.submesh(faces);
        if !piece.is_closed() {
            continue;
        }
        let mut vertices: Vec<u32> = faces
            .iter()
            .flat_map(|&f| mesh.triangles[f as usize])
            .collect();
        vertices.sort_unstable();
        vertices.dedup();
        for &f in faces {
            trim_face[f as usize] = true;
        }
        trims.push(vertices);
    }
    let cloth = mesh
        .triangles
        .iter()
        .zip(&trim_face)
        .filter(|(_, t)| !**t)
        .map(|(t, _)| *t)
        .collect();
    (cloth, trims)
}

/// (start, end) of edge {a, b} in the order triangle `t` winds it.
pub(super) fn oriented(t: &[u32; 3], a: u32, b: u32) -> (u32, u32) {
    for k in 0..3 {
        if t[k] == a && t[(k + 1) % 3] == b {
            return (a, b);
        }
    }
    (b, a)
}

/// No cloth vertex weighs less than this share of the mean vertex.
pub(super) const MIN_MASS_SHARE: f64 = 0.2;

/// Edges shorter than this (m) are closed up before simulating.
pub(super) const MERGE_EDGE: f32 = 0.0025;

/// For each vertex, the vertex it is simulated as: the lowest of those joined to it by edges
/// shorter than [`MERGE_EDGE`], lying at the same place (within 1 µm) or paired in `joined`.
pub(super) fn merged_vertices(x: &[Vec3], triangles: &[[u32; 3]], joined: &[[u32; 2]]) -> Vec<u32> {
    let n = x.len();
    let mut sets = crate::geom::mesh::UnionFind::new(n);
    for &[a, b] in joined {
        sets.union(a as usize, b as usize);
    }
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (t[k] as usize, t[(k + 1) % 3] as usize);
            if a != b && x[a].distance(x[b]) < MERGE_EDGE {
                sets.union(a, b);
            }
        }
    }
    let key = |p: Vec3| {
        let q = (p * 1e6).round();
        (q.x as i64, q.y as i64, q.z as i64)
    };
    let mut order: Vec<u32> = (0..n as u32).collect();
    order.sort_unstable_by_key(|&v| (key(x[v as usize]), v));
    for w in order.windows(2) {
        if key(x[w[0] as usize]) == key(x[w[1] as usize]) {
            sets.union(w[0] as usize, w[1] as usize);
        }
    }
    let mut lowest = vec![u32::MAX; n];
    for v in 0..n {
        let r = sets.find(v);
        lowest[r] = lowest[r].min(v as u32);
    }
    (0..n).map(|v| lowest[sets.find(v)]).collect()
}
