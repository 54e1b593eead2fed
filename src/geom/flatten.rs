//! Flattening a patch to the plane: least-squares conformal maps (LSCM) for a start, then
//! as-rigid-as-possible (ARAP, local/global) iterations, which keep edge lengths; the quality is
//! the mean absolute relative edge-length change |L' − L| / L (seed 000 Table 4 reports 2–4 %).
//!
//! A patch must be one piece; a piece with several boundary loops (a sleeve is a tube) is first
//! cut open along the shortest path of edges between its loops, as a tailor cuts a sleeve along
//! its underarm. The linear systems are factored once by sparse Cholesky (faer) and solved for
//! every iteration's right-hand sides (conjugate gradients if a factorisation fails).

use super::mesh::{TriMesh, edge_key};
use super::sparse::{Csr, Spd, cg};
use glam::{DVec2, DVec3, Vec2};
use std::collections::{BinaryHeap, HashMap};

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
}

/// Mean of |L' − L| / L over the edges of `mesh`, `L'` measured in `uv`.
pub fn edge_deviation(mesh: &TriMesh, uv: &[Vec2]) -> f64 {
    let mut seen = HashMap::with_capacity(mesh.triangles.len() * 2);
    let mut sum = 0.0;
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if seen.insert(edge_key(a, b), ()).is_some() {
                continue;
            }
            let l = mesh.positions[a as usize].distance(mesh.positions[b as usize]) as f64;
            if l <= 1e-12 {
                continue;
            }
            let l2 = uv[a as usize].distance(uv[b as usize]) as f64;
            sum += (l2 - l).abs() / l;
        }
    }
    sum / seen.len().max(1) as f64
}

/// Local/global iterations after LSCM.
const ARAP_ITERATIONS: usize = 20;
/// Edge-length relaxation sweeps after ARAP, each step over-relaxed by `RELAX_OVER`: on the
/// bench's cardigan 20 ARAP iterations and 100 sweeps at 1.5 leave 0.857 % mean deviation,
/// against 0.836 % from 30 and 200 at 1.0, in three fifths of the time.
const RELAX_ITERATIONS: usize = 100;
const RELAX_OVER: f64 = 1.5;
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
/// to each other loop, so it becomes a disk. Returns the cut mesh and the vertex pairs the cut
/// made (original vertex, its copy).
fn cut_to_disk(mesh: &TriMesh) -> (TriMesh, Vec<(u32, u32)>) {
    let mut out = mesh.clone();
    let mut pairs = Vec::new();
    for _ in 0..8 {
        let loops = out.boundary_loops();
        if loops.len() <= 1 {
            break;
        }
        let path = shortest_path_between(&out, &loops[0], &loops[1..].concat());
        if path.len() < 2 {
            break;
        }
        pairs.extend(split_along_path(&mut out, &path));
    }
    (out, pairs)
}

/// Dijkstra over edges from any vertex of `from` to the nearest vertex of `to`.
fn shortest_path_between(mesh: &TriMesh, from: &[u32], to: &[u32]) -> Vec<u32> {
    let n = mesh.positions.len();
    let mut nbrs: Vec<Vec<u32>> = vec![Vec::new(); n];
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            nbrs[a as usize].push(b);
            nbrs[b as usize].push(a);
        }
    }
    let mut target = vec![false; n];
    for &v in to {
        target[v as usize] = true;
    }
    let mut dist = vec![f64::INFINITY; n];
    let mut prev = vec![u32::MAX; n];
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
    let mut heap = BinaryHeap::new();
    for &v in from {
        dist[v as usize] = 0.0;
        heap.push(Item(0.0, v));
    }
    // Paths may not run along a boundary (they would not open the piece): interior steps only,
    // except the first step off `from` and the last onto `to`.
    let mut on_boundary = vec![false; n];
    for l in mesh.boundary_loops() {
        for v in l {
            on_boundary[v as usize] = true;
        }
    }
    while let Some(Item(d, v)) = heap.pop() {
        if d > dist[v as usize] {
            continue;
        }
        if target[v as usize] {
            let mut path = vec![v];
            let mut c = v;
            while prev[c as usize] != u32::MAX {
                c = prev[c as usize];
                path.push(c);
            }
            path.reverse();
            return path;
        }
        if on_boundary[v as usize] && d > 0.0 {
            continue;
        }
        for &w in &nbrs[v as usize] {
            if on_boundary[w as usize] && !target[w as usize] {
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
    Vec::new()
}

/// Splits the mesh along an edge path whose two ends lie on boundaries: every path vertex gets a
/// copy used by the faces on one side of the path. Returns (vertex, copy) pairs.
fn split_along_path(mesh: &mut TriMesh, path: &[u32]) -> Vec<(u32, u32)> {
    let on_path: HashMap<(u32, u32), ()> = path
        .windows(2)
        .map(|w| (edge_key(w[0], w[1]), ()))
        .collect();
    // Faces round each path vertex, grouped into fans split by path edges and boundary edges;
    // the fan on the right of the path's direction takes the copy.
    let mut faces_of: Vec<Vec<u32>> = vec![Vec::new(); mesh.positions.len()];
    for (f, t) in mesh.triangles.iter().enumerate() {
        for &v in t {
            faces_of[v as usize].push(f as u32);
        }
    }
    // The faces on the right of the path: those having a directed path edge b→a (a→b on the
    // left), then grown round each vertex without crossing path edges.
    let mut right = vec![false; mesh.triangles.len()];
    let mut stack = Vec::new();
    for w in path.windows(2) {
        for &f in &faces_of[w[0] as usize] {
            let t = mesh.triangles[f as usize];
            for k in 0..3 {
                if t[k] == w[1] && t[(k + 1) % 3] == w[0] && !right[f as usize] {
                    right[f as usize] = true;
                    stack.push(f);
                }
            }
        }
    }
    let path_set: HashMap<u32, ()> = path.iter().map(|&v| (v, ())).collect();
    while let Some(f) = stack.pop() {
        let t = mesh.triangles[f as usize];
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if on_path.contains_key(&edge_key(a, b)) {
                continue;
            }
            // Only spread round path vertices: across an edge touching the path.
            if !path_set.contains_key(&a) && !path_set.contains_key(&b) {
                continue;
            }
            for &g in &faces_of[a as usize] {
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
    for &v in path {
        let copy = mesh.positions.len() as u32;
        mesh.positions.push(mesh.positions[v as usize]);
        if let Some(uv) = mesh.uvs.as_mut() {
            let u = uv[v as usize];
            uv.push(u);
        }
        let mut used = false;
        for &f in &faces_of[v as usize] {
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

/// LSCM with two boundary vertices pinned far apart (at their true distance). Unknowns
/// interleaved (u, v) per vertex; pinned ones become identity rows.
fn lscm(mesh: &TriMesh, frames: &[[DVec2; 3]], boundary: &[u32]) -> Vec<DVec2> {
    let n = mesh.positions.len();
    // The two boundary vertices farthest apart (approximately: from the first, the farthest,
    // then the farthest from that).
    let far = |from: u32| {
        *boundary
            .iter()
            .max_by(|&&a, &&b| {
                let p = mesh.positions[from as usize];
                mesh.positions[a as usize]
                    .distance(p)
                    .total_cmp(&mesh.positions[b as usize].distance(p))
            })
            .expect("a boundary")
    };
    let p0 = far(boundary[0]);
    let p1 = far(p0);
    let d = mesh.positions[p0 as usize].distance(mesh.positions[p1 as usize]) as f64;
    let mut value = vec![None; 2 * n];
    value[2 * p0 as usize] = Some(0.0);
    value[2 * p0 as usize + 1] = Some(0.0);
    value[2 * p1 as usize] = Some(d);
    value[2 * p1 as usize + 1] = Some(0.0);
    let m = 2 * n;
    let mut a = Csr::mesh_pattern(n, &mesh.triangles, 2);
    let mut rhs = vec![0.0; m];
    for (t, q) in mesh.triangles.iter().zip(frames) {
        let area = 0.5 * (q[1].perp_dot(q[2])).abs();
        if area < 1e-16 {
            continue;
        }
        let s = 1.0 / (2.0 * area).sqrt();
        // W_j = (q_{j+2} − q_{j+1}) / sqrt(2A), as (a_j, b_j); two residual rows over (u_j, v_j):
        // Σ a u − b v and Σ b u + a v.
        let w: [DVec2; 3] = std::array::from_fn(|j| (q[(j + 2) % 3] - q[(j + 1) % 3]) * s);
        let rows: [[(u32, f64); 6]; 2] = [
            std::array::from_fn(|k| {
                let j = k / 2;
                let v = 2 * t[j];
                if k % 2 == 0 {
                    (v, w[j].x)
                } else {
                    (v + 1, -w[j].y)
                }
            }),
            std::array::from_fn(|k| {
                let j = k / 2;
                let v = 2 * t[j];
                if k % 2 == 0 {
                    (v, w[j].y)
                } else {
                    (v + 1, w[j].x)
                }
            }),
        ];
        // Where each corner's unknowns sit in each corner's rows: rows 2i and 2i + 1 share
        // one pattern, unknowns (2j, 2j + 1) adjacent in it, so one search per pair of corners.
        let at: [[usize; 3]; 3] = std::array::from_fn(|p| {
            std::array::from_fn(|q| {
                let r = 2 * t[p] as usize;
                let row = &a.col[a.start[r]..a.start[r + 1]];
                row.binary_search(&(2 * t[q])).expect("in the pattern")
            })
        });
        for row in rows {
            for (ki, &(i, ci)) in row.iter().enumerate() {
                if value[i as usize].is_some() {
                    continue;
                }
                let base = a.start[i as usize];
                for (kj, &(j, cj)) in row.iter().enumerate() {
                    match value[j as usize] {
                        Some(x) => rhs[i as usize] -= ci * cj * x,
                        None => a.val[base + at[ki / 2][kj / 2] + kj % 2] += ci * cj,
                    }
                }
            }
        }
    }
    for (i, v) in value.iter().enumerate() {
        if let Some(x) = v {
            a.add(i as u32, i as u32, 1.0);
            rhs[i] = *x;
        }
    }
    // Start from the projection onto the best-fit plane: a good guess if CG is needed.
    let mut x = vec![0.0; m];
    let (u0, v0) = best_plane(mesh);
    let origin = mesh.positions[p0 as usize].as_dvec3();
    for v in 0..n {
        let dv = mesh.positions[v].as_dvec3() - origin;
        x[2 * v] = value[2 * v].unwrap_or(dv.dot(u0));
        x[2 * v + 1] = value[2 * v + 1].unwrap_or(dv.dot(v0));
    }
    match Spd::new(m, &a) {
        Some(f) => {
            x.copy_from_slice(&rhs);
            f.solve(&mut [&mut x]);
        }
        None => {
            cg(&a, &rhs, &mut x, 1e-9, 4 * m + 100);
        }
    }
    (0..n).map(|v| DVec2::new(x[2 * v], x[2 * v + 1])).collect()
}

/// Two axes of the plane best fitting the mesh (area-weighted normal's complement).
fn best_plane(mesh: &TriMesh) -> (DVec3, DVec3) {
    let mut n = DVec3::ZERO;
    for f in 0..mesh.triangles.len() {
        let [a, b, c] = mesh.corners(f).map(|p| p.as_dvec3());
        n += (b - a).cross(c - a);
    }
    let n = n.normalize_or(DVec3::Z);
    let u = if n.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
    let u = (u - n * u.dot(n)).normalize();
    (u, n.cross(u))
}

/// ARAP local/global iterations from `uv`.
fn arap(mesh: &TriMesh, frames: &[[DVec2; 3]], uv: &mut [DVec2], iterations: usize) {
    let n = mesh.positions.len();
    // Cotangent weights per triangle edge (opposite corner k: edge (k+1, k+2)).
    let cots: Vec<[f64; 3]> = frames
        .iter()
        .map(|q| {
            std::array::from_fn(|k| {
                let (a, b, c) = (q[k], q[(k + 1) % 3], q[(k + 2) % 3]);
                let (e1, e2) = (b - a, c - a);
                let cross = e1.perp_dot(e2).abs().max(1e-14);
                e1.dot(e2) / cross
            })
        })
        .collect();
    // The Laplacian with vertex 0 pinned (its row and column become the identity).
    let pin = 0u32;
    let mut l = Csr::mesh_pattern(n, &mesh.triangles, 1);
    for (t, c) in mesh.triangles.iter().zip(&cots) {
        for k in 0..3 {
            let (i, j) = (t[(k + 1) % 3], t[(k + 2) % 3]);
            let w = c[k];
            for (r, s, v) in [(i, i, w), (j, j, w), (i, j, -w), (j, i, -w)] {
                if r != pin && s != pin {
                    l.add(r, s, v);
                }
            }
        }
    }
    l.add(pin, pin, 1.0);
    let factored = Spd::new(n, &l);
    let mut xs = vec![0.0; n];
    let mut ys = vec![0.0; n];
    for _ in 0..iterations {
        // Local: the rotation closest to each triangle's map.
        let mut bx = vec![0.0; n];
        let mut by = vec![0.0; n];
        for ((t, q), c) in mesh.triangles.iter().zip(frames).zip(&cots) {
            let mut s = [[0.0f64; 2]; 2];
            for k in 0..3 {
                let (i, j) = ((k + 1) % 3, (k + 2) % 3);
                let du = uv[t[i] as usize] - uv[t[j] as usize];
                let dx = q[i] - q[j];
                let w = c[k];
                s[0][0] += w * du.x * dx.x;
                s[0][1] += w * du.x * dx.y;
                s[1][0] += w * du.y * dx.x;
                s[1][1] += w * du.y * dx.y;
            }
            // The rotation nearest to S: angle atan2(b, a), so its cosine and sine are a and b
            // over their length (no trigonometry needed).
            let (a, b) = (s[0][0] + s[1][1], s[1][0] - s[0][1]);
            let r = a.hypot(b);
            let (cs, sn) = if r > 0.0 { (a / r, b / r) } else { (1.0, 0.0) };
            let rot = |d: DVec2| DVec2::new(cs * d.x - sn * d.y, sn * d.x + cs * d.y);
            for k in 0..3 {
                let (i, j) = ((k + 1) % 3, (k + 2) % 3);
                let r = rot(q[i] - q[j]) * c[k];
                bx[t[i] as usize] += r.x;
                by[t[i] as usize] += r.y;
                bx[t[j] as usize] -= r.x;
                by[t[j] as usize] -= r.y;
            }
        }
        bx[pin as usize] = uv[pin as usize].x;
        by[pin as usize] = uv[pin as usize].y;
        for v in 0..n {
            xs[v] = uv[v].x;
            ys[v] = uv[v].y;
        }
        // The pinned vertex's neighbours see it as a known value.
        let pinned = uv[pin as usize];
        for (t, c) in mesh.triangles.iter().zip(&cots) {
            for k in 0..3 {
                let (i, j) = (t[(k + 1) % 3], t[(k + 2) % 3]);
                if i == pin && j != pin {
                    bx[j as usize] += c[k] * pinned.x;
                    by[j as usize] += c[k] * pinned.y;
                } else if j == pin && i != pin {
                    bx[i as usize] += c[k] * pinned.x;
                    by[i as usize] += c[k] * pinned.y;
                }
            }
        }
        match &factored {
            Some(f) => {
                xs.copy_from_slice(&bx);
                ys.copy_from_slice(&by);
                f.solve(&mut [&mut xs, &mut ys]);
            }
            None => {
                cg(&l, &bx, &mut xs, 1e-7, 2 * n + 50);
                cg(&l, &by, &mut ys, 1e-7, 2 * n + 50);
            }
        }
        for v in 0..n {
            uv[v] = DVec2::new(xs[v], ys[v]);
        }
    }
}

/// Spring relaxation in the plane: each sweep moves both ends of every edge halfway towards its
/// 3D length (averaged per vertex, the step stretched by `RELAX_OVER`), so what ARAP left of
/// the length error is spread thin.
fn relax_lengths(mesh: &TriMesh, uv: &mut [DVec2], iterations: usize) {
    let mut seen = std::collections::HashSet::with_capacity(mesh.triangles.len() * 2);
    let mut edges: Vec<(u32, u32, f64)> = Vec::with_capacity(mesh.triangles.len() * 3 / 2);
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if seen.insert(edge_key(a, b)) {
                let l = mesh.positions[a as usize].distance(mesh.positions[b as usize]) as f64;
                edges.push((a, b, l));
            }
        }
    }
    let n = uv.len();
    // Weighted by 1/L², so short edges count by their relative error, as the quality does.
    let mut weight = vec![0.0f64; n];
    for &(a, b, l) in &edges {
        let w = 1.0 / (l * l).max(1e-12);
        weight[a as usize] += w;
        weight[b as usize] += w;
    }
    let mut delta = vec![DVec2::ZERO; n];
    for _ in 0..iterations {
        delta.iter_mut().for_each(|d| *d = DVec2::ZERO);
        for &(a, b, l) in &edges {
            let d = uv[b as usize] - uv[a as usize];
            let len = d.length();
            if len < 1e-12 {
                continue;
            }
            let c = d * (0.5 * (len - l) / len / (l * l).max(1e-12));
            delta[a as usize] += c;
            delta[b as usize] -= c;
        }
        for v in 0..n {
            if weight[v] > 0.0 {
                uv[v] += delta[v] * (RELAX_OVER / weight[v]);
            }
        }
    }
}

/// Merges the ends of edges shorter than `min_len` (the slivers a cut leaves where it passes
/// close to a vertex): an interior end goes to a boundary end, so rims (and the seams on them)
/// stay exactly as they are; each vertex moves at most once. Faces left degenerate are dropped,
/// groups kept.
pub fn collapse_short_edges(mesh: &TriMesh, min_len: f32) -> TriMesh {
    let n = mesh.positions.len();
    let mut boundary = vec![false; n];
    for l in mesh.boundary_loops() {
        for v in l {
            boundary[v as usize] = true;
        }
    }
    let mut to: Vec<u32> = (0..n as u32).collect();
    let mut moved = vec![false; n];
    let mut pos = mesh.positions.clone();
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k] as usize, t[(k + 1) % 3] as usize);
            if moved[a] || moved[b] || to[a] != a as u32 || to[b] != b as u32 {
                continue;
            }
            if pos[a].distance(pos[b]) >= min_len {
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
    }
    if !moved.iter().any(|&m| m) {
        return mesh.clone();
    }
    let mut out = mesh.clone();
    out.positions = pos;
    out.normals = None;
    let mut keep_faces = Vec::with_capacity(mesh.triangles.len());
    for (f, t) in out.triangles.iter_mut().enumerate() {
        *t = t.map(|v| to[v as usize]);
        if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
            keep_faces.push(f as u32);
        }
    }
    crate::geom::clip::keep_faces(&out, &keep_faces)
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
    let cleaned = collapse_short_edges(piece, MIN_EDGE);
    let (mesh, cut_pairs) = cut_to_disk(&cleaned);
    let loops = mesh.boundary_loops();
    let Some(boundary) = loops.iter().max_by_key(|l| l.len()) else {
        return Err(FlattenError::Closed);
    };
    let frames = local_frames(&mesh);
    let mut uv = lscm(&mesh, &frames, boundary);
    arap(
        &mesh,
        &frames,
        &mut uv,
        std::env::var("ARAPN")
            .map(|s| s.parse().unwrap())
            .unwrap_or(ARAP_ITERATIONS),
    );
    relax_lengths(
        &mesh,
        &mut uv,
        std::env::var("RELAXN")
            .map(|s| s.parse().unwrap())
            .unwrap_or(RELAX_ITERATIONS),
    );
    let uv: Vec<Vec2> = uv.iter().map(|p| p.as_vec2()).collect();
    let dev = edge_deviation(&mesh, &uv);
    Ok(Flattened {
        mesh,
        uv,
        cut_pairs,
        mean_abs_edge_deviation: dev,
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

    #[test]
    fn a_closed_surface_is_refused() {
        let e = flatten(&crate::geom::primitives::cylinder(0.1, 0.2, 12, 2)).unwrap_err();
        assert_eq!(e, FlattenError::Closed);
    }
}
