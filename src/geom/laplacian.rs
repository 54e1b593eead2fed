//! The cotangent Laplacian and harmonic deformation: L_ij = ½ (cot α + cot β) over each edge's
//! two opposite angles, L_ii = −Σ_j L_ij (negative semi-definite, libigl's `cotmatrix`
//! convention). A deformation that moves some vertices by given displacements spreads them to
//! the rest by solving (−L_ff) d_f = L_fb d_b, factored once (sparse Cholesky) for every
//! right-hand side: the seam-closing and penetration-repair steps of redressing use it.

use super::mesh::TriMesh;
use super::sparse::{Csr, Spd};
use glam::{DVec3, Vec3};

/// The edge weights a Laplacian is built with.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Weights {
    /// ½ (cot α + cot β): the mesh's own geometry, independent of how it is sampled.
    #[default]
    Cotangent,
    /// 1 per edge (the umbrella operator).
    Uniform,
    /// 1 / ‖v_i − v_j‖ (seed 000, Formula 15).
    InverseDistance,
}

/// The cotangent Laplacian on the mesh's own sparsity pattern.
pub fn cotan_laplacian(mesh: &TriMesh) -> Csr {
    laplacian(mesh, Weights::Cotangent)
}

/// The Laplacian with the given edge weights (L_ij = w_ij, L_ii = −Σ_j w_ij).
pub fn laplacian(mesh: &TriMesh, weights: Weights) -> Csr {
    let mut l = Csr::mesh_pattern(mesh.positions.len(), &mesh.triangles, 1);
    fill(&mut l, &mesh.positions, &mesh.triangles, weights);
    l
}

/// Fills a mesh pattern's values with the Laplacian of `positions` (the pattern is reused
/// across iterations that move the vertices).
pub fn fill(l: &mut Csr, positions: &[Vec3], triangles: &[[u32; 3]], weights: Weights) {
    l.val.iter_mut().for_each(|v| *v = 0.0);
    if weights != Weights::Cotangent {
        let n = positions.len();
        for r in 0..n {
            let pr = positions[r].as_dvec3();
            let (a, b) = (l.start[r], l.start[r + 1]);
            let mut diag_at = a;
            let mut sum = 0.0;
            for k in a..b {
                let c = l.col[k] as usize;
                if c == r {
                    diag_at = k;
                    continue;
                }
                let w = match weights {
                    Weights::Uniform => 1.0,
                    _ => 1.0 / (pr.distance(positions[c].as_dvec3()) + 1e-12),
                };
                l.val[k] = w;
                sum += w;
            }
            l.val[diag_at] = -sum;
        }
        return;
    }
    // Each row's diagonal entry, found once; each edge's two entries found once a triangle
    // (not once per value added).
    let slot = |l: &Csr, r: u32, c: u32| -> usize {
        let (a, b) = (l.start[r as usize], l.start[r as usize + 1]);
        a + l.col[a..b].binary_search(&c).expect("in the pattern")
    };
    let diag: Vec<usize> = (0..l.start.len() as u32 - 1)
        .map(|r| slot(l, r, r))
        .collect();
    for t in triangles {
        let p = t.map(|v| positions[v as usize].as_dvec3());
        for k in 0..3 {
            // The angle at corner k is opposite edge (k+1, k+2).
            let (a, b, c) = (p[k], p[(k + 1) % 3], p[(k + 2) % 3]);
            let (e1, e2) = (b - a, c - a);
            let cross = e1.cross(e2).length();
            if cross < 1e-20 {
                continue;
            }
            let w = 0.5 * e1.dot(e2) / cross;
            let (i, j) = (t[(k + 1) % 3], t[(k + 2) % 3]);
            let (ij, ji) = (slot(l, i, j), slot(l, j, i));
            l.val[ij] += w;
            l.val[ji] += w;
            l.val[diag[i as usize]] -= w;
            l.val[diag[j as usize]] -= w;
        }
    }
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum DeformError {
    #[error("no vertex is held fixed; a harmonic deformation needs at least one")]
    NothingFixed,
    #[error("vertex {0} is held fixed but the mesh has only {1} vertices")]
    BadIndex(u32, usize),
    #[error("the system could not be factored: some free part of the mesh touches no fixed vertex")]
    Singular,
}

/// A harmonic deformation with a fixed set of constrained vertices, factored once.
pub struct Harmonic {
    n: usize,
    /// Index of each vertex among the free ones (`u32::MAX` when fixed).
    free_index: Vec<u32>,
    free: Vec<u32>,
    /// L_fb as (free row, fixed vertex, weight).
    coupling: Vec<(u32, u32, f64)>,
    factor: Spd,
    /// Non-zeros of −L_ff.
    pub nnz: usize,
}

impl Harmonic {
    pub fn new(mesh: &TriMesh, fixed: &[u32]) -> Result<Harmonic, DeformError> {
        Harmonic::with_weights(mesh, fixed, Weights::Cotangent)
    }

    /// As [`Harmonic::new`] with another choice of edge weights.
    pub fn with_weights(
        mesh: &TriMesh,
        fixed: &[u32],
        weights: Weights,
    ) -> Result<Harmonic, DeformError> {
        let n = mesh.positions.len();
        if fixed.is_empty() {
            return Err(DeformError::NothingFixed);
        }
        if let Some(&v) = fixed.iter().find(|&&v| v as usize >= n) {
            return Err(DeformError::BadIndex(v, n));
        }
        Harmonic::from_laplacian(&laplacian(mesh, weights), fixed)
    }

    /// As [`Harmonic::new`] from a Laplacian already built (`laplacian`), for one mesh's
    /// several constraint sets.
    pub fn from_laplacian(l: &Csr, fixed: &[u32]) -> Result<Harmonic, DeformError> {
        let n = l.start.len() - 1;
        if fixed.is_empty() {
            return Err(DeformError::NothingFixed);
        }
        if let Some(&v) = fixed.iter().find(|&&v| v as usize >= n) {
            return Err(DeformError::BadIndex(v, n));
        }
        let mut is_fixed = vec![false; n];
        for &v in fixed {
            is_fixed[v as usize] = true;
        }
        let mut free_index = vec![u32::MAX; n];
        let mut free = Vec::with_capacity(n);
        for v in 0..n {
            if !is_fixed[v] {
                free_index[v] = free.len() as u32;
                free.push(v as u32);
            }
        }
        // −L_ff on its own compressed rows, and L_fb.
        let m = free.len();
        let mut a = Csr {
            start: Vec::with_capacity(m + 1),
            col: Vec::new(),
            val: Vec::new(),
        };
        a.start.push(0);
        let mut coupling = Vec::new();
        for (r, &v) in free.iter().enumerate() {
            for k in l.start[v as usize]..l.start[v as usize + 1] {
                let c = l.col[k];
                let w = l.val[k];
                if is_fixed[c as usize] {
                    coupling.push((r as u32, c, w));
                } else {
                    a.col.push(free_index[c as usize]);
                    a.val.push(-w);
                }
            }
            a.start.push(a.col.len());
        }
        let nnz = a.val.len();
        let factor = Spd::new(m, &a).ok_or(DeformError::Singular)?;
        Ok(Harmonic {
            n,
            free_index,
            free,
            coupling,
            factor,
            nnz,
        })
    }

    /// Displacements of every vertex, given those of the fixed ones (`fixed_displacement(v)`).
    pub fn solve(&self, fixed_displacement: impl Fn(u32) -> Vec3) -> Vec<Vec3> {
        let m = self.free.len();
        let mut cols = [vec![0.0; m], vec![0.0; m], vec![0.0; m]];
        for &(r, v, w) in &self.coupling {
            let d = fixed_displacement(v).as_dvec3();
            for (c, col) in cols.iter_mut().enumerate() {
                col[r as usize] += w * d[c];
            }
        }
        let [x, y, z] = &mut cols;
        self.factor.solve(&mut [x, y, z]);
        (0..self.n as u32)
            .map(|v| match self.free_index[v as usize] {
                u32::MAX => fixed_displacement(v),
                i => DVec3::new(
                    cols[0][i as usize],
                    cols[1][i as usize],
                    cols[2][i as usize],
                )
                .as_vec3(),
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::primitives::cylinder;

    /// A flat grid: the Laplacian of a linear function vanishes inside, so a displacement that
    /// is linear on the rim is reproduced exactly inside (harmonic functions include linear ones).
    #[test]
    fn linear_displacements_are_reproduced_exactly() {
        let k = 20;
        let mut pos = Vec::new();
        for j in 0..=k {
            for i in 0..=k {
                // A little shear so the triangles are not all right-angled.
                pos.push(Vec3::new(
                    i as f32 * 0.01 + j as f32 * 0.002,
                    0.0,
                    j as f32 * 0.01,
                ));
            }
        }
        let id = |i: usize, j: usize| (j * (k + 1) + i) as u32;
        let mut tris = Vec::new();
        for j in 0..k {
            for i in 0..k {
                tris.push([id(i, j), id(i + 1, j + 1), id(i + 1, j)]);
                tris.push([id(i, j), id(i, j + 1), id(i + 1, j + 1)]);
            }
        }
        let m = TriMesh::new(pos, tris);
        let l = cotan_laplacian(&m);
        let rows: f64 = (0..m.positions.len())
            .map(|r| (l.start[r]..l.start[r + 1]).map(|q| l.val[q]).sum::<f64>())
            .map(f64::abs)
            .fold(0.0, f64::max);
        assert!(rows < 1e-9, "rows sum to zero: {rows}");
        let rim: Vec<u32> = m.boundary_loops().concat();
        let h = Harmonic::new(&m, &rim).unwrap();
        let f = |p: Vec3| Vec3::new(0.3 * p.x - 0.1 * p.z, 0.2 * p.z + 0.05, 0.7 * p.x);
        let d = h.solve(|v| f(m.positions[v as usize]));
        for (v, p) in m.positions.iter().enumerate() {
            assert!((d[v] - f(*p)).length() < 1e-5, "{v}");
        }
    }

    #[test]
    fn nothing_fixed_is_refused() {
        let c = cylinder(0.1, 0.2, 8, 2);
        assert_eq!(
            Harmonic::new(&c, &[]).err(),
            Some(DeformError::NothingFixed)
        );
        assert_eq!(
            Harmonic::new(&c, &[1000]).err(),
            Some(DeformError::BadIndex(1000, c.positions.len()))
        );
    }
}
