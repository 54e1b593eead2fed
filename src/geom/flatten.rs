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

use super::mesh::{Buckets, TriMesh};
use super::sparse::{Csr, PairSolver, cg};
use glam::{DVec2, DVec3, Vec2};
use std::collections::BinaryHeap;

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

/// Each triangle in its own plane: 2D corner coordinates (first corner at the origin).
fn local_frames(mesh: &TriMesh) -> Vec<[DVec2; 3]> {
    mesh.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| mesh.positions[v as usize].as_dvec3());
            let e1 = (b - a).normalize_or_zero();
            let n = (b - a).cross(c - a);
            let e2 = n.cross(b - a).normalize_or_zero();
            let q = |p: DVec3| DVec2::new((p - a).dot(e1), (p - a).dot(e2));
            [DVec2::ZERO, q(b), q(c)]
        })
        .collect()
}

/// Cuts a piece with several boundary loops open along shortest edge paths from its first loop
/// to each other loop, so it becomes a disk. Returns the cut mesh, the vertex pairs the cut
/// made (original vertex, its copy), the cut mesh's boundary loops and its faces' neighbours.
fn cut_to_disk(mut out: TriMesh) -> (TriMesh, Vec<(u32, u32)>, Vec<Vec<u32>>, Vec<[u32; 3]>) {
    let mut pairs = Vec::new();
    let (mut neighbours, mut loops) = out.face_neighbours_and_rims();
    for _ in 0..8 {
        if loops.len() <= 1 {
            break;
        }
        let path = shortest_path_between(&out, &loops);
        if path.len() < 2 {
            break;
        }
        pairs.extend(split_along_path(&mut out, &path, false));
        (neighbours, loops) = out.face_neighbours_and_rims();
    }
    // A cup (a sleeve a scan closed at its cuff): one rim, but far more cloth inside it than a
    // flat piece can hold (a plane region of perimeter P has at most P² / 4π). It is slit from
    // its rim to the point farthest in, so it can open out.
    if loops.len() == 1 {
        let rim = &loops[0];
        let perimeter: f64 = (0..rim.len())
            .map(|i| {
                let (a, b) = (rim[i] as usize, rim[(i + 1) % rim.len()] as usize);
                out.positions[a].distance(out.positions[b]) as f64
            })
            .sum();
        let area = out.area();
        if area > CUP_AREA * perimeter * perimeter / (4.0 * std::f64::consts::PI) {
            let path = farthest_from_rim(&out, rim);
            if path.len() >= 3 {
                pairs.extend(split_along_path(&mut out, &path, true));
                (neighbours, loops) = out.face_neighbours_and_rims();
            }
        }
    }
    (out, pairs, loops, neighbours)
}

/// How many times the most area a flat piece can have inside its rim a piece must have to be
/// slit open as a cup (a sphere's cap of 40° has 1.1, a 5 cm sleeve 40 cm long closed at its
/// end 17).
const CUP_AREA: f64 = 3.0;

/// The shortest edge path from the boundary loop `rim` to the vertex farthest from it along
/// such paths (interior steps only), starting on the rim.
fn farthest_from_rim(mesh: &TriMesh, rim: &[u32]) -> Vec<u32> {
    let mut on_rim = vec![false; mesh.positions.len()];
    for &v in rim {
        on_rim[v as usize] = true;
    }
    let (dist, prev, _) = edge_dijkstra(mesh, rim, |_, _| true, |w| !on_rim[w as usize], |_| false);
    // The farthest reached (the first of equals).
    let far = (0..dist.len())
        .filter(|&v| dist[v].is_finite())
        .max_by(|&a, &b| dist[a].total_cmp(&dist[b]).then(b.cmp(&a)));
    far.map_or_else(Vec::new, |v| path_back(&prev, v as u32))
}

/// A heap entry of the edge Dijkstra: (distance, vertex), nearest first.
#[derive(PartialEq)]
struct Item(f64, u32);
impl Eq for Item {}
impl PartialOrd for Item {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Item {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        o.0.total_cmp(&self.0)
    }
}

/// Dijkstra over the mesh's edges (3D lengths) from the vertices `from`: each vertex's distance
/// and the vertex it was reached from. The search goes on from a vertex `v` reached at distance
/// `d` only if `expand(v, d)`, steps onto `w` only if `enter(w)`, and ends at the first vertex
/// `stop` takes (returned).
fn edge_dijkstra(
    mesh: &TriMesh,
    from: &[u32],
    expand: impl Fn(u32, f64) -> bool,
    enter: impl Fn(u32) -> bool,
    stop: impl Fn(u32) -> bool,
) -> (Vec<f64>, Vec<u32>, Option<u32>) {
    let n = mesh.positions.len();
    let adjacent = super::mesh::vertex_neighbours(n, &mesh.triangles);
    let mut dist = vec![f64::INFINITY; n];
    let mut prev = vec![u32::MAX; n];
    let mut heap = BinaryHeap::new();
    for &v in from {
        dist[v as usize] = 0.0;
        heap.push(Item(0.0, v));
    }
    while let Some(Item(d, v)) = heap.pop() {
        if d > dist[v as usize] {
            continue;
        }
        if stop(v) {
            return (dist, prev, Some(v));
        }
        if !expand(v, d) {
            continue;
        }
        for &w in adjacent.of(v as usize) {
            if !enter(w) {
                continue;
            }
            let nd = d + mesh.positions[v as usize].distance(mesh.positions[w as usize]) as f64;
            if nd < dist[w as usize] {
                dist[w as usize] = nd;
                prev[w as usize] = v;
                heap.push(Item(nd, w));
            }
        }
    }
    (dist, prev, None)
}

/// The path `edge_dijkstra` found to `v`, from where it started.
fn path_back(prev: &[u32], v: u32) -> Vec<u32> {
    let mut path = vec![v];
    let mut c = v;
    while prev[c as usize] != u32::MAX {
        c = prev[c as usize];
        path.push(c);
    }
    path.reverse();
    path
}

/// Dijkstra over edges from any vertex of the first of the boundary `loops` to the nearest
/// vertex of the others.
fn shortest_path_between(mesh: &TriMesh, loops: &[Vec<u32>]) -> Vec<u32> {
    let (from, to) = (&loops[0], loops[1..].concat());
    let n = mesh.positions.len();
    let mut target = vec![false; n];
    for &v in &to {
        target[v as usize] = true;
    }
    // Paths may not run along a boundary (they would not open the piece): interior steps only,
    // except the first step off `from` and the last onto `to`.
    let mut on_boundary = vec![false; n];
    for &v in loops.iter().flatten() {
        on_boundary[v as usize] = true;
    }
    let (_, prev, end) = edge_dijkstra(
        mesh,
        from,
        |v, d| !(on_boundary[v as usize] && d > 0.0),
        |w| !on_boundary[w as usize] || target[w as usize],
        |v| target[v as usize],
    );
    end.map_or_else(Vec::new, |v| path_back(&prev, v))
}

/// Splits the mesh along an edge path that starts on a boundary and ends on one, or (`tip`)
/// inside the piece, a slit: every path vertex but a tip gets a copy used by the faces on one
/// side of the path. Returns (vertex, copy) pairs.
fn split_along_path(mesh: &mut TriMesh, path: &[u32], tip: bool) -> Vec<(u32, u32)> {
    let n = mesh.positions.len();
    // Each path vertex's place on the path (a shortest path passes a vertex once): an edge is a
    // path edge when its ends are next to each other there.
    let mut place = vec![u32::MAX; n];
    for (i, &v) in path.iter().enumerate() {
        place[v as usize] = i as u32;
    }
    let on_path = |a: u32, b: u32| {
        let (i, j) = (place[a as usize], place[b as usize]);
        i != u32::MAX && j != u32::MAX && i.abs_diff(j) == 1
    };
    let last = path.len() as u32 - 1;
    let split = |v: u32| {
        let i = place[v as usize];
        i != u32::MAX && !(tip && i == last)
    };
    // Faces round each path vertex, grouped into fans split by path edges and boundary edges;
    // the fan on the right of the path's direction takes the copy.
    let around = Buckets::new(n, |sink| {
        for (f, t) in mesh.triangles.iter().enumerate() {
            for &v in t {
                sink.put(v, f as u32);
            }
        }
    });
    let faces_of = |v: u32| around.of(v as usize);
    // The faces on the right of the path: those having a directed path edge b→a (a→b on the
    // left), then grown round each vertex without crossing path edges.
    let mut right = vec![false; mesh.triangles.len()];
    let mut stack = Vec::new();
    for w in path.windows(2) {
        for &f in faces_of(w[0]) {
            let t = mesh.triangles[f as usize];
            for k in 0..3 {
                if t[k] == w[1] && t[(k + 1) % 3] == w[0] && !right[f as usize] {
                    right[f as usize] = true;
                    stack.push(f);
                }
            }
        }
    }
    while let Some(f) = stack.pop() {
        let t = mesh.triangles[f as usize];
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if on_path(a, b) {
                continue;
            }
            // Only spread round path vertices that are split: across an edge touching one (not
            // round a tip, which both sides keep).
            if !split(a) && !split(b) {
                continue;
            }
            for &g in faces_of(a) {
                let u = mesh.triangles[g as usize];
                if right[g as usize] || !u.contains(&b) {
                    continue;
                }
                right[g as usize] = true;
                stack.push(g);
            }
        }
    }
    let mut pairs = Vec::new();
    for &v in &path[..path.len() - usize::from(tip)] {
        let copy = mesh.positions.len() as u32;
        mesh.positions.push(mesh.positions[v as usize]);
        if let Some(uv) = mesh.uvs.as_mut() {
            let u = uv[v as usize];
            uv.push(u);
        }
        let mut used = false;
        for &f in faces_of(v) {
            if right[f as usize] {
                for c in mesh.triangles[f as usize].iter_mut() {
                    if *c == v {
                        *c = copy;
                        used = true;
                    }
                }
            }
        }
        if used {
            pairs.push((v, copy));
        } else {
            mesh.positions.pop();
            if let Some(uv) = mesh.uvs.as_mut() {
                uv.pop();
            }
        }
    }
    mesh.normals = None;
    pairs
}

/// A rotation per face (as cos, sin) that lays each face's own frame consistently beside its
/// neighbours: faces unfolded one by one across their edges, breadth first from a middle face,
/// each turned so the edge it shares with the face it was reached from points the same way in
/// both. Exact for a developable patch; on a curved one the mismatch where the unfolding meets
/// itself is the curvature enclosed, which the global step spreads and ARAP removes.
fn unfold_rotations(mesh: &TriMesh, frames: &[[DVec2; 3]], nb: &[[u32; 3]]) -> Vec<DVec2> {
    let nf = mesh.triangles.len();
    // Start from the face farthest from the boundary (by face steps), so the unfolding's paths
    // are short.
    let mut depth = vec![u32::MAX; nf];
    let mut queue: Vec<u32> = Vec::with_capacity(nf);
    queue.extend((0..nf as u32).filter(|&f| nb[f as usize].contains(&u32::MAX)));
    for &f in &queue {
        depth[f as usize] = 0;
    }
    let mut head = 0;
    while head < queue.len() {
        let f = queue[head] as usize;
        head += 1;
        for &g in &nb[f] {
            if g != u32::MAX && depth[g as usize] == u32::MAX {
                depth[g as usize] = depth[f] + 1;
                queue.push(g);
            }
        }
    }
    let seed = queue.last().copied().unwrap_or(0);
    let mut rot = vec![DVec2::ZERO; nf];
    let mut order = Vec::with_capacity(nf);
    // Unreached faces (other pieces, faces behind non-manifold edges) keep no rotation: each
    // becomes a seed of its own.
    for start in std::iter::once(seed).chain(0..nf as u32) {
        if rot[start as usize] != DVec2::ZERO {
            continue;
        }
        rot[start as usize] = DVec2::X;
        order.clear();
        order.push(start);
        let mut head = 0;
        while head < order.len() {
            let f = order[head] as usize;
            head += 1;
            let t = mesh.triangles[f];
            for k in 0..3 {
                let g = nb[f][k];
                if g == u32::MAX || rot[g as usize] != DVec2::ZERO {
                    continue;
                }
                let (a, b) = (t[k], t[(k + 1) % 3]);
                let ef = frames[f][(k + 1) % 3] - frames[f][k];
                let u = mesh.triangles[g as usize];
                let (Some(ia), Some(ib)) = (
                    u.iter().position(|&v| v == a),
                    u.iter().position(|&v| v == b),
                ) else {
                    continue;
                };
                let eg = frames[g as usize][ib] - frames[g as usize][ia];
                if ef.length_squared() < 1e-24 || eg.length_squared() < 1e-24 {
                    continue;
                }
                // rot_g = rot_f · (ef / |ef|) · conj(eg / |eg|), as complex numbers: the
                // product unnormalised, then made a unit.
                let r = rot[f].rotate(ef).rotate(DVec2::new(eg.x, -eg.y));
                rot[g as usize] = r.normalize_or(DVec2::X);
                order.push(g);
            }
        }
    }
    rot
}

/// The plane solver of one disk-shaped patch: every edge weighted by 1 / L² (so each counts by
/// its relative error, as the quality measure does), the weighted graph Laplacian with vertex 0
/// pinned at the origin factored once, and two local/global iterations sharing it:
///
/// - ARAP: each face's rotation nearest its current map (local), then the positions that best
///   follow the rotated faces (global);
/// - springs: each edge's direction kept and its length set to the 3D one (local), then the
///   positions that best take those edge vectors (global), which lowers Σ (L' − L)² / L² at
///   every step.
///
/// Both are fixed-point maps x ↦ G(x) and both are sped up by Anderson acceleration with a
/// guard: an accelerated point whose energy is not lower is replaced by the plain step.
struct Plane<'a> {
    mesh: &'a TriMesh,
    /// Per face, what the ARAP steps read of it, in one record.
    faces: Vec<ArapFace>,
    /// Unique edges (a, b, 3D length, weight: 1 / L² per face using the edge).
    edges: Vec<(u32, u32, f64, f64)>,
    laplacian: Csr,
    factored: Option<PairSolver>,
    /// Where each vertex's plane position is held during the rounds (`faces` and `edges` name
    /// vertices by it): the factorisation's elimination order, so a global step solves in place
    /// with no reordering; the identity without a factorisation.
    slot: Vec<u32>,
}

/// One face as the ARAP steps read it: its corners, its edge opposite each corner in its own
/// frame (corner k + 1 less corner k + 2) times that edge's weight, the weights, and the weighted
/// sum of its edges' squared lengths (the energy's constant part).
struct ArapFace {
    t: [u32; 3],
    edge: [DVec2; 3],
    w: [f64; 3],
    rest: f64,
}

impl<'a> Plane<'a> {
    fn new(mesh: &'a TriMesh, frames: &'a [[DVec2; 3]], neighbours: &[[u32; 3]]) -> Plane<'a> {
        let n = mesh.positions.len();
        let weights: Vec<[f64; 3]> = frames
            .iter()
            .map(|q| {
                std::array::from_fn(|k| {
                    1.0 / (q[(k + 2) % 3] - q[(k + 1) % 3])
                        .length_squared()
                        .max(1e-12)
                })
            })
            .collect();
        let mut edges = Vec::with_capacity(mesh.triangles.len() * 3 / 2 + 16);
        for (f, (t, nb)) in mesh.triangles.iter().zip(neighbours).enumerate() {
            for k in 0..3 {
                let g = nb[k];
                if g != u32::MAX && (g as usize) < f {
                    continue;
                }
                let faces = if g == u32::MAX { 1.0 } else { 2.0 };
                // Edge (k, k + 1) is opposite corner k + 2.
                let w = weights[f][(k + 2) % 3];
                let l = (frames[f][(k + 1) % 3] - frames[f][k]).length();
                edges.push((t[k], t[(k + 1) % 3], l, faces * w));
            }
        }
        let laplacian = edge_laplacian(n, &edges, 0);
        let factored = PairSolver::new(n, &laplacian);
        let mut slot: Vec<u32> = (0..n as u32).collect();
        if let Some(f) = &factored {
            for (k, &v) in f.order().iter().enumerate() {
                slot[v as usize] = k as u32;
            }
        }
        for e in edges.iter_mut() {
            (e.0, e.1) = (slot[e.0 as usize], slot[e.1 as usize]);
        }
        let faces = mesh
            .triangles
            .iter()
            .zip(frames)
            .zip(&weights)
            .map(|((&t, q), w)| {
                // Edge k is q[k + 1] − q[k + 2], opposite corner k.
                let edge = std::array::from_fn(|k| (q[(k + 1) % 3] - q[(k + 2) % 3]) * w[k]);
                let rest = (0..3)
                    .map(|k| w[k] * (q[(k + 1) % 3] - q[(k + 2) % 3]).length_squared())
                    .sum();
                ArapFace {
                    t: t.map(|v| slot[v as usize]),
                    edge,
                    w: *w,
                    rest,
                }
            })
            .collect();

        Plane {
            mesh,
            faces,
            edges,
            laplacian,
            factored,
            slot,
        }
    }

    /// The positions (in `slot` order) best following right-hand sides held as the coordinates
    /// of `xy`, solved in place; vertex 0 is pinned at the origin.
    fn global_xy(&self, xy: &mut [DVec2]) {
        xy[self.slot[0] as usize] = DVec2::ZERO;
        match &self.factored {
            Some(f) => f.solve_xy_in_order(xy),
            None => {
                // No factorisation: `slot` is the identity.
                let n = xy.len();
                let (bx, by): (Vec<f64>, Vec<f64>) = xy.iter().map(|p| (p.x, p.y)).unzip();
                let (mut xs, mut ys) = (vec![0.0; n], vec![0.0; n]);
                cg(&self.laplacian, &bx, &mut xs, 1e-9, 2 * n + 50);
                cg(&self.laplacian, &by, &mut ys, 1e-9, 2 * n + 50);
                for (p, (x, y)) in xy.iter_mut().zip(xs.into_iter().zip(ys)) {
                    *p = DVec2::new(x, y);
                }
            }
        }
    }

    /// ARAP's global step from the faces' rotations (cos, sin), into `out`.
    fn arap_global(&self, rot: &[DVec2], out: &mut [DVec2]) {
        out.fill(DVec2::ZERO);
        for (f, r) in self.faces.iter().zip(rot) {
            for k in 0..3 {
                let e = r.rotate(f.edge[k]);
                out[f.t[(k + 1) % 3] as usize] += e;
                out[f.t[(k + 2) % 3] as usize] -= e;
            }
        }
        self.global_xy(out);
    }

    /// ARAP's local step: each face's rotation nearest its map in `uv`; returns the energy.
    fn arap_local(&self, uv: &[DVec2], rot: &mut [DVec2]) -> f64 {
        let mut energy = 0.0;
        for (f, r) in self.faces.iter().zip(rot) {
            let (mut a, mut b, mut sq) = (0.0, 0.0, f.rest);
            for k in 0..3 {
                let du = uv[f.t[(k + 1) % 3] as usize] - uv[f.t[(k + 2) % 3] as usize];
                // S = Σ w du dxᵀ; the nearest rotation has angle atan2(S10 − S01, S00 + S11).
                a += du.dot(f.edge[k]);
                b += f.edge[k].perp_dot(du);
                sq += f.w[k] * du.length_squared();
            }
            // Weighted sums of lengths in metres: far from overflow, so no `hypot`.
            let len = (a * a + b * b).sqrt();
            *r = if len > 0.0 {
                DVec2::new(a, b) / len
            } else {
                DVec2::X
            };
            energy += sq - 2.0 * len;
        }
        energy
    }

    /// The springs' local step: each edge at its 3D length along its plane direction, as the
    /// global step's right-hand sides in `rhs`; returns the energy Σ w (L' − L)².
    fn spring_local(&self, uv: &[DVec2], rhs: &mut [DVec2]) -> f64 {
        rhs.fill(DVec2::ZERO);
        let mut energy = 0.0;
        for &(i, j, l, w) in &self.edges {
            let d = uv[i as usize] - uv[j as usize];
            let len = d.length();
            energy += w * (len - l) * (len - l);
            let e = if len > 1e-15 {
                d * (w * l / len)
            } else {
                DVec2::ZERO
            };
            rhs[i as usize] += e;
            rhs[j as usize] -= e;
        }
        energy
    }

    /// ARAP from the faces' rotations `rot`, then the springs: at most `arap` and `springs`
    /// rounds, each stopping early once its energy falls by less than a millionth.
    fn solve(&self, mut rot: Vec<DVec2>, arap: usize, springs: usize) -> Vec<DVec2> {
        let n = self.mesh.positions.len();
        let mut uv = vec![DVec2::ZERO; n];
        self.arap_global(&rot, &mut uv);
        let uv = accelerated(
            uv,
            arap,
            &mut rot,
            |rot, uv| self.arap_local(uv, rot),
            |rot, out| self.arap_global(rot, out),
        );
        let held = accelerated(
            uv,
            springs,
            &mut vec![DVec2::ZERO; n],
            |rhs, uv| self.spring_local(uv, rhs),
            |rhs, out| {
                out.copy_from_slice(rhs);
                self.global_xy(out);
            },
        );
        self.slot.iter().map(|&k| held[k as usize]).collect()
    }
}

/// The graph Laplacian of weighted `edges` (a, b, _, weight) over `n` vertices with vertex `pin`
/// held (its row and column the identity's), assembled straight from the edges: each row its
/// diagonal first, then one entry per neighbour (the weights of an edge listed twice, as a
/// non-manifold one is, summed).
fn edge_laplacian(n: usize, edges: &[(u32, u32, f64, f64)], pin: u32) -> Csr {
    let pin = pin as usize;
    let mut count = vec![1usize; n];
    for &(i, j, _, _) in edges {
        let (i, j) = (i as usize, j as usize);
        if i != j && i != pin && j != pin {
            count[i] += 1;
            count[j] += 1;
        }
    }
    let mut start = Vec::with_capacity(n + 1);
    let mut total = 0;
    for c in &count {
        start.push(total);
        total += c;
    }
    start.push(total);
    let mut col = vec![0u32; total];
    let mut val = vec![0.0f64; total];
    let mut fill: Vec<usize> = start[..n].iter().map(|&s| s + 1).collect();
    for r in 0..n {
        col[start[r]] = r as u32;
    }
    for &(i, j, _, w) in edges {
        let (i, j) = (i as usize, j as usize);
        if i == j {
            continue;
        }
        for (r, c) in [(i, j), (j, i)] {
            if r == pin {
                continue;
            }
            val[start[r]] += w;
            if c != pin {
                col[fill[r]] = c as u32;
                val[fill[r]] = -w;
                fill[r] += 1;
            }
        }
    }
    val[start[pin]] = 1.0;
    // Repeated neighbours merged, each row compacted in place.
    let mut at = vec![usize::MAX; n];
    let mut out_start = Vec::with_capacity(n + 1);
    let mut k = 0;
    for r in 0..n {
        out_start.push(k);
        let row_begin = k;
        for e in start[r]..start[r + 1] {
            let c = col[e] as usize;
            if at[c] != usize::MAX && at[c] >= row_begin {
                val[at[c]] += val[e];
            } else {
                at[c] = k;
                col[k] = col[e];
                val[k] = val[e];
                k += 1;
            }
        }
    }
    out_start.push(k);
    col.truncate(k);
    val.truncate(k);
    Csr {
        start: out_start,
        col,
        val,
    }
}

/// A local/global iteration sped up by Anderson acceleration, with a guard: `local` takes a
/// point, readies the global step in `state` and returns the point's energy; `global` writes
/// the plain step's image. An accelerated point whose energy is not below the last one's is
/// replaced by the plain step it came from (local/global steps never raise the energy). Stops
/// after `rounds` or once the energy falls by less than a millionth; returns the last point
/// whose energy was checked.
fn accelerated<S>(
    mut x: Vec<DVec2>,
    rounds: usize,
    state: &mut S,
    local: impl Fn(&mut S, &[DVec2]) -> f64,
    global: impl Fn(&S, &mut [DVec2]),
) -> Vec<DVec2> {
    let mut acc = Anderson::new(ANDERSON_DEPTH, x.len());
    let mut plain = x.clone();
    let mut last = f64::INFINITY;
    for round in 0..=rounds {
        let mut e = local(state, &x);
        if e > last {
            x.copy_from_slice(&plain);
            acc.reset();
            e = local(state, &x);
        }
        if round == rounds || (last.is_finite() && last - e <= 1e-6 * last) {
            break;
        }
        last = e;
        global(state, &mut plain);
        acc.step(&mut x, &plain);
    }
    x
}

/// Depth of the Anderson acceleration's history (at most `MAX_DEPTH`).
const ANDERSON_DEPTH: usize = 5;
const MAX_DEPTH: usize = 8;

/// Anderson acceleration of a fixed-point iteration x ↦ G(x): the next point is G(x) corrected
/// by the combination of the last few steps that best cancels the residual G(x) − x.
struct Anderson {
    depth: usize,
    /// The last residual and image (valid once `started`).
    f: Vec<DVec2>,
    g: Vec<DVec2>,
    started: bool,
    /// Differences of successive residuals and of successive images, oldest first, with the
    /// residual differences' dot products (`depth` × `depth`, row-major, first `df.len()`).
    df: Vec<Vec<DVec2>>,
    dg: Vec<Vec<DVec2>>,
    gram: Vec<f64>,
    /// Buffers of dropped differences, kept for reuse.
    spare: Vec<Vec<DVec2>>,
}

impl Anderson {
    fn new(depth: usize, n: usize) -> Anderson {
        let depth = depth.clamp(1, MAX_DEPTH);
        Anderson {
            depth,
            f: vec![DVec2::ZERO; n],
            g: vec![DVec2::ZERO; n],
            started: false,
            df: Vec::with_capacity(depth),
            dg: Vec::with_capacity(depth),
            gram: vec![0.0; depth * depth],
            spare: Vec::new(),
        }
    }

    fn reset(&mut self) {
        self.started = false;
        self.spare.append(&mut self.df);
        self.spare.append(&mut self.dg);
    }

    fn buffer(&mut self) -> Vec<DVec2> {
        self.spare
            .pop()
            .unwrap_or_else(|| vec![DVec2::ZERO; self.f.len()])
    }

    /// Replaces the current point `x` by the next one, from its image `g`.
    fn step(&mut self, x: &mut [DVec2], g: &[DVec2]) {
        let d = self.depth;
        let n = x.len();
        if self.started {
            if self.df.len() == d {
                let old_f = self.df.remove(0);
                let old_g = self.dg.remove(0);
                self.spare.push(old_f);
                self.spare.push(old_g);
                for i in 1..d {
                    for j in 1..d {
                        self.gram[(i - 1) * d + j - 1] = self.gram[i * d + j];
                    }
                }
            }
            // The new differences, the residual and image kept, in one pass.
            let (mut df, mut dg) = (self.buffer(), self.buffer());
            for k in 0..n {
                let f = g[k] - x[k];
                df[k] = f - self.f[k];
                dg[k] = g[k] - self.g[k];
                self.f[k] = f;
                self.g[k] = g[k];
            }
            self.df.push(df);
            self.dg.push(dg);
        } else {
            for k in 0..n {
                self.f[k] = g[k] - x[k];
            }
            self.g.copy_from_slice(g);
        }
        self.started = true;
        let m = self.df.len();
        x.copy_from_slice(g);
        if m == 0 {
            return;
        }
        // The newest difference's dot products with every difference, and every difference's
        // with the residual, in one pass.
        let mut rhs = [0.0f64; MAX_DEPTH];
        let mut row = [0.0f64; MAX_DEPTH];
        let last = &self.df[m - 1];
        for (k, (&new, &f)) in last.iter().zip(&self.f).enumerate() {
            for ((r, b), df) in row.iter_mut().zip(rhs.iter_mut()).zip(&self.df) {
                let di = df[k];
                *r += new.dot(di);
                *b += di.dot(f);
            }
        }
        for (i, &r) in row[..m].iter().enumerate() {
            self.gram[(m - 1) * d + i] = r;
            self.gram[i * d + m - 1] = r;
        }
        // Normal equations of min |f − ΔF γ|, with a little Tikhonov for nearly dependent steps.
        let mut a = vec![0.0; m * m];
        for i in 0..m {
            for j in 0..m {
                a[i * m + j] = self.gram[i * d + j];
            }
        }
        let mut rhs = rhs[..m].to_vec();
        let trace: f64 = (0..m).map(|i| a[i * m + i]).sum();
        for i in 0..m {
            a[i * m + i] += 1e-10 * trace.max(1e-300);
        }
        let Some(gamma) = solve_small(&mut a, &mut rhs, m) else {
            self.reset();
            return;
        };
        for (gj, dgj) in gamma.iter().zip(&self.dg) {
            for (o, d) in x.iter_mut().zip(dgj) {
                *o -= *d * *gj;
            }
        }
    }
}

/// Gaussian elimination with partial pivoting of a small dense system (row-major `a`, m × m).
fn solve_small(a: &mut [f64], b: &mut [f64], m: usize) -> Option<Vec<f64>> {
    for c in 0..m {
        let p = (c..m).max_by(|&i, &j| a[i * m + c].abs().total_cmp(&a[j * m + c].abs()))?;
        let pivot = a[p * m + c];
        if pivot == 0.0 || !pivot.is_finite() {
            return None;
        }
        if p != c {
            for k in 0..m {
                a.swap(p * m + k, c * m + k);
            }
            b.swap(p, c);
        }
        for r in c + 1..m {
            let f = a[r * m + c] / a[c * m + c];
            for k in c..m {
                a[r * m + k] -= f * a[c * m + k];
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = vec![0.0; m];
    for c in (0..m).rev() {
        let s: f64 = (c + 1..m).map(|k| a[c * m + k] * x[k]).sum();
        x[c] = (b[c] - s) / a[c * m + c];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// Merges the ends of edges shorter than `min_len` (the slivers a cut leaves where it passes
/// close to a vertex): an interior end goes to a boundary end, so rims (and the seams on them)
/// stay exactly as they are; each vertex moves at most once. Faces left degenerate are dropped,
/// groups kept.
pub fn collapse_short_edges(mesh: &TriMesh, min_len: f32) -> TriMesh {
    collapsed(mesh, min_len).unwrap_or_else(|| mesh.clone())
}

/// `collapse_short_edges`, or `None` when no edge is that short (nothing to copy).
fn collapsed(mesh: &TriMesh, min_len: f32) -> Option<TriMesh> {
    let short = short_edges(mesh, min_len);
    if short.is_empty() {
        return None;
    }
    let n = mesh.positions.len();
    let boundary = rim_ends(mesh, &short);
    let mut to: Vec<u32> = (0..n as u32).collect();
    let mut moved = vec![false; n];
    let mut pos = mesh.positions.clone();
    // In face order; an edge whose ends have not moved is as short as it was.
    for &(a, b) in &short {
        let (a, b) = (a as usize, b as usize);
        if moved[a] || moved[b] || to[a] != a as u32 || to[b] != b as u32 {
            continue;
        }
        let (keep, go) = match (boundary[a], boundary[b]) {
            (true, true) => continue,
            (true, false) => (a, b),
            (false, true) => (b, a),
            (false, false) => {
                pos[a] = 0.5 * (pos[a] + pos[b]);
                (a, b)
            }
        };
        to[go] = keep as u32;
        moved[go] = true;
        moved[keep] = true;
    }
    if !moved.iter().any(|&m| m) {
        return None;
    }
    let mut out = TriMesh {
        positions: pos,
        triangles: mesh.triangles.clone(),
        uvs: mesh.uvs.clone(),
        normals: None,
        groups: mesh.groups.clone(),
    };
    let mut keep_faces = Vec::with_capacity(mesh.triangles.len());
    for (f, t) in out.triangles.iter_mut().enumerate() {
        *t = t.map(|v| to[v as usize]);
        if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
            keep_faces.push(f as u32);
        }
    }
    // Only faces round a merged vertex can have come to lie on another.
    drop_folded_pairs(&out.triangles, &mut keep_faces, |t| {
        t.iter().any(|&v| moved[v as usize])
    });
    Some(crate::geom::clip::keep_faces(&out, &keep_faces))
}

/// Drops from `faces` (indices into `triangles`, increasing) the faces a merge laid onto each
/// other: where an edge's ends shared a neighbour that was not a corner of the edge's own faces,
/// the faces between them come out as a pair on the same three corners, facing opposite ways (a
/// fin of no area, its two edges each of three faces). Both go; of faces on the same corners
/// facing the same way, one stays. Only the faces `touched` takes are looked at.
fn drop_folded_pairs(
    triangles: &[[u32; 3]],
    faces: &mut Vec<u32>,
    touched: impl Fn(&[u32; 3]) -> bool,
) {
    let mut keyed: Vec<([u32; 3], bool, u32)> = faces
        .iter()
        .filter(|&&f| touched(&triangles[f as usize]))
        .map(|&f| {
            let t = triangles[f as usize];
            let mut k = t;
            k.sort_unstable();
            // Whether the corners run in the sorted order's cyclic direction.
            let i = t.iter().position(|&v| v == k[0]).unwrap_or(0);
            (k, t[(i + 1) % 3] == k[1], f)
        })
        .collect();
    keyed.sort_unstable();
    if keyed.windows(2).all(|w| w[0].0 != w[1].0) {
        return;
    }
    let mut gone: Vec<u32> = Vec::new();
    for run in keyed.chunk_by(|x, y| x.0 == y.0) {
        if run.len() < 2 {
            continue;
        }
        let (up, down): (Vec<u32>, Vec<u32>) = (
            run.iter().filter(|e| e.1).map(|e| e.2).collect(),
            run.iter().filter(|e| !e.1).map(|e| e.2).collect(),
        );
        let pairs = up.len().min(down.len());
        gone.extend(&up[..pairs]);
        gone.extend(&down[..pairs]);
        // What is left faces one way: one stays.
        let rest = if up.len() > pairs {
            &up[pairs..]
        } else {
            &down[pairs..]
        };
        gone.extend(rest.iter().skip(1));
    }
    gone.sort_unstable();
    faces.retain(|f| gone.binary_search(f).is_err());
}

/// The face edges (a, b) shorter than `min_len`, in face order (an edge of two faces twice).
fn short_edges(mesh: &TriMesh, min_len: f32) -> Vec<(u32, u32)> {
    let mut out = Vec::new();
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if mesh.positions[a as usize].distance(mesh.positions[b as usize]) < min_len {
                out.push((a, b));
            }
        }
    }
    out
}

/// Per vertex, whether it lies on a boundary edge (an edge of exactly one face), answered for
/// the ends of the `short` edges (the only ones `collapsed` asks about; others may read false):
/// from the edges at those vertices alone, not the whole mesh's.
fn rim_ends(mesh: &TriMesh, short: &[(u32, u32)]) -> Vec<bool> {
    let n = mesh.positions.len();
    let mut asked = vec![false; n];
    for &(a, b) in short {
        asked[a as usize] = true;
        asked[b as usize] = true;
    }
    let mut edges: Vec<(u32, u32)> = Vec::new();
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if a != b && (asked[a as usize] || asked[b as usize]) {
                edges.push(crate::geom::mesh::edge_key(a, b));
            }
        }
    }
    edges.sort_unstable();
    let mut on = vec![false; n];
    for run in edges.chunk_by(|x, y| x == y) {
        if run.len() == 1 {
            let (a, b) = run[0];
            on[a as usize] = true;
            on[b as usize] = true;
        }
    }
    on
}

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
mod tests {
    use super::*;
    use glam::Vec3;

    /// A strip of a cylinder (developable): it unrolls to a rectangle π r/2 wide, edges kept.
    #[test]
    fn a_cylinder_strip_unrolls_to_its_rectangle() {
        let (r, h) = (0.12f32, 0.3f32);
        let (nu, nv) = (24, 12);
        let mut pos = Vec::new();
        for j in 0..=nv {
            for i in 0..=nu {
                let th = std::f32::consts::FRAC_PI_2 * i as f32 / nu as f32;
                pos.push(Vec3::new(
                    r * th.cos(),
                    h * j as f32 / nv as f32,
                    r * th.sin(),
                ));
            }
        }
        let id = |i: usize, j: usize| (j * (nu + 1) + i) as u32;
        let mut tris = Vec::new();
        for j in 0..nv {
            for i in 0..nu {
                tris.push([id(i, j), id(i + 1, j + 1), id(i + 1, j)]);
                tris.push([id(i, j), id(i, j + 1), id(i + 1, j + 1)]);
            }
        }
        let m = TriMesh::new(pos, tris);
        let f = flatten(&m).unwrap();
        assert!(
            f.mean_abs_edge_deviation < 1e-3,
            "{}",
            f.mean_abs_edge_deviation
        );
        // The unrolled width is the polygon's length round the quarter circle.
        let width = f.uv[id(0, 0) as usize].distance(f.uv[id(nu, 0) as usize]);
        let chord = 2.0 * r * (std::f32::consts::FRAC_PI_4 / nu as f32).sin() * nu as f32;
        assert!((width - chord).abs() / chord < 2e-3, "{width} vs {chord}");
        let height = f.uv[id(0, 0) as usize].distance(f.uv[id(0, nv) as usize]);
        assert!((height - h).abs() / h < 2e-3, "{height}");
    }

    /// The start alone (faces unfolded, one global step, no rounds) already lays a developable
    /// strip flat with its lengths; on a curved piece (a cap of a sphere) it cannot, and the
    /// rounds lower the deviation.
    #[test]
    fn unfolding_is_exact_on_a_developable_strip_and_the_rounds_improve_a_curved_cap() {
        let strip = |bend: f32| {
            let (nu, nv) = (20, 10);
            let mut pos = Vec::new();
            for j in 0..=nv {
                for i in 0..=nu {
                    let (u, v) = (i as f32 / nu as f32 - 0.5, j as f32 / nv as f32 - 0.5);
                    // bend 0: a cylinder (developable); otherwise a sphere's cap.
                    let th = 1.2 * u;
                    let ph = 1.2 * v * bend;
                    let r = 0.2;
                    pos.push(if bend == 0.0 {
                        Vec3::new(r * th.sin(), 0.3 * v, r * th.cos())
                    } else {
                        Vec3::new(
                            r * th.sin() * ph.cos(),
                            r * ph.sin(),
                            r * th.cos() * ph.cos(),
                        )
                    });
                }
            }
            let id = |i: usize, j: usize| (j * (nu + 1) + i) as u32;
            let mut tris = Vec::new();
            for j in 0..nv {
                for i in 0..nu {
                    tris.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                    tris.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
                }
            }
            TriMesh::new(pos, tris)
        };
        let deviation = |mesh: &TriMesh, rounds: usize| {
            let frames = local_frames(mesh);
            let nb = mesh.face_neighbours();
            let rot = unfold_rotations(mesh, &frames, &nb);
            let uv = Plane::new(mesh, &frames, &nb).solve(rot, rounds, rounds);
            let uv: Vec<Vec2> = uv.iter().map(|p| p.as_vec2()).collect();
            edge_deviation(mesh, &uv)
        };
        let flat = strip(0.0);
        assert!(deviation(&flat, 0) < 1e-5, "{}", deviation(&flat, 0));
        let cap = strip(1.0);
        let (start, rounds) = (deviation(&cap, 0), deviation(&cap, 6));
        assert!(start > 1e-3, "{start}");
        assert!(rounds < 0.6 * start, "{start} -> {rounds}");
    }

    /// The Laplacian assembled from edges is the one the mesh's own pattern gets entry by entry,
    /// an edge listed twice counting twice and the pinned vertex's row and column the identity's.
    #[test]
    fn the_edge_laplacian_matches_entry_by_entry_assembly() {
        let m = crate::geom::primitives::cylinder(0.1, 0.2, 7, 3);
        let n = m.positions.len();
        let mut edges = Vec::new();
        for t in &m.triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                if a < b {
                    edges.push((a, b, 0.0, 1.0 + (a * 3 + b) as f64 * 0.01));
                }
            }
        }
        edges.push(edges[5]);
        let pin = 2u32;
        let fast = edge_laplacian(n, &edges, pin);
        let mut slow = Csr::mesh_pattern(n, &m.triangles, 1);
        for &(i, j, _, w) in &edges {
            for (r, c, v) in [(i, i, w), (j, j, w), (i, j, -w), (j, i, -w)] {
                if r != pin && c != pin {
                    slow.add(r, c, v);
                }
            }
        }
        slow.add(pin, pin, 1.0);
        let dense = |a: &Csr| {
            let mut d = vec![0.0; n * n];
            for r in 0..n {
                for k in a.start[r]..a.start[r + 1] {
                    d[r * n + a.col[k] as usize] += a.val[k];
                }
            }
            d
        };
        let (f, s) = (dense(&fast), dense(&slow));
        for k in 0..n * n {
            assert!(
                (f[k] - s[k]).abs() < 1e-12,
                "entry {k}: {} vs {}",
                f[k],
                s[k]
            );
        }
        // At most one entry per row and column, as the factorisation needs.
        for r in 0..n {
            let mut cols: Vec<u32> = fast.col[fast.start[r]..fast.start[r + 1]].to_vec();
            cols.sort_unstable();
            cols.dedup();
            assert_eq!(cols.len(), fast.start[r + 1] - fast.start[r]);
        }
    }

    /// A whole open tube (a sleeve) is cut along a line between its two rims, then unrolled.
    #[test]
    fn a_tube_is_cut_open_and_unrolled() {
        let c = crate::geom::primitives::cylinder(0.1, 0.4, 32, 10);
        // Drop the caps: the faces touching a cap centre (the last two vertices).
        let n = c.positions.len() as u32;
        let keep: Vec<u32> = (0..c.triangles.len() as u32)
            .filter(|&f| c.triangles[f as usize].iter().all(|&v| v < n - 2))
            .collect();
        let tube = crate::geom::clip::keep_faces(&c, &keep);
        assert_eq!(tube.boundary_loops().len(), 2);
        let f = flatten(&tube).unwrap();
        assert_eq!(f.mesh.boundary_loops().len(), 1, "cut to a disk");
        assert!(f.cut_pairs.len() >= 11);
        assert!(
            f.mean_abs_edge_deviation < 2e-3,
            "{}",
            f.mean_abs_edge_deviation
        );
    }

    /// A sleeve closed at its cuff, as a scan can leave it (a tube of radius 5 cm and length 40
    /// cm with its bottom capped): one rim 31 cm round, but 0.133 m² inside it, 17 times what a
    /// flat piece could hold. It is slit from its rim to the cap's centre (which both sides
    /// keep) and lies far flatter than laid out whole; a cap of a sphere (1.1 times) is not.
    #[test]
    fn a_cup_is_slit_from_its_rim_to_its_far_end() {
        let c = crate::geom::primitives::cylinder(0.05, 0.4, 24, 16);
        let top = c.positions.len() as u32 - 1;
        let keep: Vec<u32> = (0..c.triangles.len() as u32)
            .filter(|&f| !c.triangles[f as usize].contains(&top))
            .collect();
        let cup = crate::geom::clip::keep_faces(&c, &keep);
        assert_eq!(cup.boundary_loops().len(), 1);
        let centre = (0..cup.positions.len())
            .find(|&v| cup.positions[v].length() < 1e-9)
            .expect("the cap's centre") as u32;
        let f = flatten(&cup).unwrap();
        assert_eq!(f.rims.len(), 1);
        assert!(f.cut_pairs.len() >= 17, "{} pairs", f.cut_pairs.len());
        assert!(f.cut_pairs.iter().all(|&(a, b)| a != centre && b != centre));
        // Laid out whole (no slit), for comparison.
        let frames = local_frames(&cup);
        let nb = cup.face_neighbours();
        let rot = unfold_rotations(&cup, &frames, &nb);
        let whole = Plane::new(&cup, &frames, &nb).solve(rot, ARAP_ITERATIONS, SPRING_ITERATIONS);
        let whole: Vec<Vec2> = whole.iter().map(|p| p.as_vec2()).collect();
        let (slit, uncut) = (f.mean_abs_edge_deviation, edge_deviation(&cup, &whole));
        println!("slit {slit:.4}, whole {uncut:.4}");
        assert!(slit < 0.5 * uncut, "slit {slit} vs whole {uncut}");
        // A cap of a sphere (40° round its pole) stays as it is.
        let mut cap = TriMesh::default();
        let (nr, ns) = (6usize, 24usize);
        cap.positions.push(Vec3::Y * 0.2);
        for r in 1..=nr {
            let th = 40f32.to_radians() * r as f32 / nr as f32;
            for s in 0..ns {
                let ph = std::f32::consts::TAU * s as f32 / ns as f32;
                cap.positions
                    .push(Vec3::new(th.sin() * ph.cos(), th.cos(), -th.sin() * ph.sin()) * 0.2);
            }
        }
        let id = |r: usize, s: usize| {
            if r == 0 {
                0
            } else {
                (1 + (r - 1) * ns + s % ns) as u32
            }
        };
        for s in 0..ns {
            cap.triangles.push([0, id(1, s), id(1, s + 1)]);
        }
        for r in 1..nr {
            for s in 0..ns {
                cap.triangles
                    .push([id(r, s), id(r + 1, s), id(r + 1, s + 1)]);
                cap.triangles
                    .push([id(r, s), id(r + 1, s + 1), id(r, s + 1)]);
            }
        }
        assert_eq!(cap.boundary_loops().len(), 1);
        assert!(flatten(&cap).unwrap().cut_pairs.is_empty());
    }

    /// A 1 cm grid with an interior vertex pulled within 1 mm of another and a vertex beside the
    /// rim pulled within 1 mm of a rim vertex: both short edges go, the interior pair to its
    /// middle, the other onto the rim, and the rim is exactly as it was. The rim test of the short
    /// edges' ends agrees with the whole mesh's.
    #[test]
    fn short_edges_merge_inwards_and_leave_the_rim_as_it_was() {
        let n = 7u32;
        let mut m = crate::testing::grid_cm(0, n - 1, n - 1, 0.0);
        let id = |x: u32, y: u32| (y * n + x) as usize;
        m.positions[id(3, 3)] = m.positions[id(3, 4)] - Vec3::new(0.0, 0.001, 0.0);
        m.positions[id(2, 1)] = m.positions[id(2, 0)] + Vec3::new(0.0, 0.001, 0.0);
        use crate::testing::rim_points;
        let c = collapse_short_edges(&m, MIN_EDGE);
        assert_eq!(
            c.triangles.len(),
            m.triangles.len() - 4,
            "two edges, two faces each"
        );
        assert_eq!(rim_points(&c), rim_points(&m));
        for t in &c.triangles {
            for k in 0..3 {
                let (a, b) = (t[k] as usize, t[(k + 1) % 3] as usize);
                assert!(c.positions[a].distance(c.positions[b]) >= MIN_EDGE);
            }
        }
        let middle = (m.positions[id(3, 3)] + m.positions[id(3, 4)]) * 0.5;
        assert!(c.positions.iter().any(|p| p.distance(middle) < 1e-7));
        let asked = rim_ends(&m, &short_edges(&m, MIN_EDGE));
        let whole = m.boundary_vertices();
        for v in [id(3, 3), id(3, 4), id(2, 1), id(2, 0)] {
            assert_eq!(asked[v], whole[v], "vertex {v}");
        }
        assert!(asked[id(2, 0)] && !asked[id(2, 1)]);
    }

    /// A short edge whose ends share a neighbour that is not a far corner of its faces (the
    /// triangle it makes with that neighbour encloses a vertex): merging its ends lays the two
    /// faces between them onto each other, a fin of no area; the fin goes, so no face comes
    /// out twice and no edge has three faces, and the edge is merged all the same.
    #[test]
    fn a_fin_a_merge_folds_together_is_dropped() {
        let mm = |x: f32, y: f32| Vec3::new(x, y, 0.0) * 0.001;
        // a, b (1 mm apart), x, p inside the triangle a b x, and q, r, t, s round it.
        let (a, b, x, p, q, r, t, s) = (0, 1, 2, 3, 4, 5, 6, 7);
        let m = TriMesh::new(
            vec![
                mm(0.0, 0.0),
                mm(1.0, 0.0),
                mm(0.5, 20.0),
                mm(0.5, 5.0),
                mm(0.5, -20.0),
                mm(20.0, 10.0),
                mm(0.5, 30.0),
                mm(-20.0, 10.0),
            ],
            vec![
                [a, b, p],
                [b, x, p],
                [x, a, p],
                [b, a, q],
                [b, q, r],
                [b, r, x],
                [a, x, s],
                [a, s, q],
                [x, r, t],
                [x, t, s],
            ],
        );
        let c = collapse_short_edges(&m, MIN_EDGE);
        let mut sets: Vec<[u32; 3]> = c
            .triangles
            .iter()
            .map(|t| {
                let mut k = *t;
                k.sort_unstable();
                k
            })
            .collect();
        sets.sort_unstable();
        let before = sets.len();
        sets.dedup();
        assert_eq!(sets.len(), before, "a face twice: {:?}", c.triangles);
        // Two faces on the edge, the fin's two: eight left, none touching p.
        assert_eq!(
            c.triangles.len(),
            m.triangles.len() - 4,
            "{:?}",
            c.triangles
        );
        let at = |q: Vec3| c.positions.iter().position(|&v| v.distance(q) < 1e-9);
        assert!(at(m.positions[p as usize]).is_none(), "p is left");
        assert!(
            at(mm(0.5, 0.0)).is_some(),
            "a and b not merged at their middle"
        );
        let mut edges: Vec<(u32, u32)> = c
            .triangles
            .iter()
            .flat_map(|f| (0..3).map(move |k| crate::geom::mesh::edge_key(f[k], f[(k + 1) % 3])))
            .collect();
        edges.sort_unstable();
        assert!(
            edges.chunk_by(|x, y| x == y).all(|run| run.len() <= 2),
            "an edge of three faces"
        );
        // Faces on the same corners facing the same way: one stays.
        let mut keep: Vec<u32> = vec![0, 1, 2, 3];
        drop_folded_pairs(
            &[[0, 1, 2], [1, 2, 0], [3, 4, 5], [5, 4, 3]],
            &mut keep,
            |_| true,
        );
        assert_eq!(keep, [0]);
    }

    #[test]
    fn a_closed_surface_is_refused() {
        let e = flatten(&crate::geom::primitives::cylinder(0.1, 0.2, 12, 2)).unwrap_err();
        assert_eq!(e, FlattenError::Closed);
    }
}
