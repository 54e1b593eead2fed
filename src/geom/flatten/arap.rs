//! The rounds: as-rigid-as-possible (local/global) and edge-length springs, on one linear system factored once.

use super::*;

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
pub(super) struct Plane<'a> {
    pub(super) mesh: &'a TriMesh,
    /// Per face, what the ARAP steps read of it, in one record.
    pub(super) faces: Vec<ArapFace>,
    /// Unique edges (a, b, 3D length, weight: 1 / L² per face using the edge).
    pub(super) edges: Vec<(u32, u32, f64, f64)>,
    pub(super) laplacian: Csr,
    pub(super) factored: Option<PairSolver>,
    /// Where each vertex's plane position is held during the rounds (`faces` and `edges` name
    /// vertices by it): the factorisation's elimination order, so a global step solves in place
    /// with no reordering; the identity without a factorisation.
    pub(super) slot: Vec<u32>,
}

/// One face as the ARAP steps read it: its corners, its edge opposite each corner in its own
/// frame (corner k + 1 less corner k + 2) times that edge's weight, the weights, and the weighted
/// sum of its edges' squared lengths (the energy's constant part).
pub(super) struct ArapFace {
    pub(super) t: [u32; 3],
    pub(super) edge: [DVec2; 3],
    pub(super) w: [f64; 3],
    pub(super) rest: f64,
}

impl<'a> Plane<'a> {
    pub(super) fn new(
        mesh: &'a TriMesh,
        frames: &'a [[DVec2; 3]],
        neighbours: &[[u32; 3]],
    ) -> Plane<'a> {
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
    pub(super) fn global_xy(&self, xy: &mut [DVec2]) {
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
    pub(super) fn arap_global(&self, rot: &[DVec2], out: &mut [DVec2]) {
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
    pub(super) fn arap_local(&self, uv: &[DVec2], rot: &mut [DVec2]) -> f64 {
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
    pub(super) fn spring_local(&self, uv: &[DVec2], rhs: &mut [DVec2]) -> f64 {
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
    pub(super) fn solve(&self, mut rot: Vec<DVec2>, arap: usize, springs: usize) -> Vec<DVec2> {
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
pub(super) fn edge_laplacian(n: usize, edges: &[(u32, u32, f64, f64)], pin: u32) -> Csr {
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
