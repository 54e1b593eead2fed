//! Sparse symmetric systems on meshes: a compressed-row matrix on a mesh's own vertex-to-vertex
//! pattern (assembled without sorting), faer's sparse Cholesky factored once for many
//! right-hand sides, and conjugate gradients as a fallback.

/// A symmetric sparse matrix in compressed rows.
pub struct Csr {
    pub start: Vec<usize>,
    pub col: Vec<u32>,
    pub val: Vec<f64>,
}

impl Csr {
    pub fn mul(&self, x: &[f64], y: &mut [f64]) {
        for (i, yi) in y.iter_mut().enumerate() {
            let mut s = 0.0;
            for k in self.start[i]..self.start[i + 1] {
                s += self.val[k] * x[self.col[k] as usize];
            }
            *yi = s;
        }
    }
    pub fn diagonal(&self) -> Vec<f64> {
        (0..self.start.len() - 1)
            .map(|i| {
                (self.start[i]..self.start[i + 1])
                    .find(|&k| self.col[k] as usize == i)
                    .map_or(1.0, |k| self.val[k])
            })
            .collect()
    }
}

/// A symmetric positive definite matrix factored once (sparse Cholesky, faer), for solving
/// many right-hand sides.
pub struct Spd {
    n: usize,
    llt: faer::sparse::linalg::solvers::Llt<usize, f64>,
}

impl Spd {
    /// Factors `a` (`n` × `n`, at most one entry per row and column, as `Csr::mesh_pattern`
    /// and the slices of one make; symmetric, so its rows are its columns and faer reads them
    /// as they are, with no triplets sorted); `None` if it is not positive definite.
    pub fn new(n: usize, a: &Csr) -> Option<Spd> {
        use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
        if a.start.len() != n + 1 || a.col.iter().any(|&c| c as usize >= n) {
            return None;
        }
        debug_assert!(
            {
                let mut seen = vec![usize::MAX; n];
                (0..n).all(|r| {
                    (a.start[r]..a.start[r + 1]).all(|k| {
                        let c = a.col[k] as usize;
                        std::mem::replace(&mut seen[c], r) != r
                    })
                })
            },
            "a repeated entry in a row"
        );
        let rows: Vec<usize> = a.col.iter().map(|&c| c as usize).collect();
        let symbolic =
            SymbolicSparseColMat::<usize>::new_unsorted_checked(n, n, a.start.clone(), None, rows);
        let m = SparseColMatRef::<usize, f64>::new(symbolic.as_ref(), &a.val);
        let llt = m.sp_cholesky(faer::Side::Lower).ok()?;
        Some(Spd { n, llt })
    }
    /// Solves in place for each column.
    pub fn solve(&self, cols: &mut [&mut Vec<f64>]) {
        use faer::prelude::Solve;
        let mut rhs = faer::Mat::<f64>::from_fn(self.n, cols.len(), |i, j| cols[j][i]);
        self.llt.solve_in_place(rhs.as_mut());
        for (j, c) in cols.iter_mut().enumerate() {
            for (i, v) in c.iter_mut().enumerate() {
                *v = rhs[(i, j)];
            }
        }
    }
}

/// Conjugate gradients on `a x = b` from the given `x`; stops at relative residual `tol`.
pub fn cg(a: &Csr, b: &[f64], x: &mut [f64], tol: f64, max_iter: usize) -> usize {
    let n = b.len();
    let inv_d: Vec<f64> = a
        .diagonal()
        .iter()
        .map(|&d| if d.abs() > 1e-300 { 1.0 / d } else { 1.0 })
        .collect();
    let mut r = vec![0.0; n];
    a.mul(x, &mut r);
    for i in 0..n {
        r[i] = b[i] - r[i];
    }
    let bnorm = b.iter().map(|v| v * v).sum::<f64>().sqrt().max(1e-300);
    let mut z: Vec<f64> = (0..n).map(|i| r[i] * inv_d[i]).collect();
    let mut p = z.clone();
    let mut rz: f64 = (0..n).map(|i| r[i] * z[i]).sum();
    let mut ap = vec![0.0; n];
    for it in 0..max_iter {
        let rnorm = r.iter().map(|v| v * v).sum::<f64>().sqrt();
        if rnorm / bnorm < tol {
            return it;
        }
        a.mul(&p, &mut ap);
        let pap: f64 = (0..n).map(|i| p[i] * ap[i]).sum();
        if pap.abs() < 1e-300 {
            return it;
        }
        let alpha = rz / pap;
        for i in 0..n {
            x[i] += alpha * p[i];
            r[i] -= alpha * ap[i];
        }
        for i in 0..n {
            z[i] = r[i] * inv_d[i];
        }
        let rz2: f64 = (0..n).map(|i| r[i] * z[i]).sum();
        let beta = rz2 / rz;
        rz = rz2;
        for i in 0..n {
            p[i] = z[i] + beta * p[i];
        }
    }
    max_iter
}

impl Csr {
    /// The pattern of a mesh's vertex-to-vertex coupling (each vertex with itself and its edge
    /// neighbours), `block` unknowns per vertex, values zero.
    pub fn mesh_pattern(n: usize, triangles: &[[u32; 3]], block: usize) -> Csr {
        // Every vertex with itself and both ends of each of its triangles' edges, bucketed by
        // counting (no allocation per vertex), then each bucket sorted and deduplicated.
        let mut count = vec![1u32; n + 1];
        for t in triangles {
            for &v in t {
                count[v as usize] += 2;
            }
        }
        let mut at = Vec::with_capacity(n + 1);
        let mut total = 0usize;
        for c in &count[..n] {
            at.push(total);
            total += *c as usize;
        }
        at.push(total);
        let mut raw = vec![0u32; total];
        let mut fill = at.clone();
        for v in 0..n {
            raw[fill[v]] = v as u32;
            fill[v] += 1;
        }
        for t in triangles {
            for k in 0..3 {
                let (a, b, c) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
                let f = &mut fill[a as usize];
                raw[*f] = b;
                raw[*f + 1] = c;
                *f += 2;
            }
        }
        let mut start = Vec::with_capacity(n * block + 1);
        let mut col = Vec::with_capacity(total * block * block);
        start.push(0);
        for v in 0..n {
            let nb = &mut raw[at[v]..at[v + 1]];
            nb.sort_unstable();
            let mut last = u32::MAX;
            let row_start = col.len();
            for &w in nb.iter() {
                if w != last {
                    for c in 0..block {
                        col.push(w * block as u32 + c as u32);
                    }
                    last = w;
                }
            }
            let row_len = col.len() - row_start;
            start.push(col.len());
            for _ in 1..block {
                col.extend_from_within(row_start..row_start + row_len);
                start.push(col.len());
            }
        }
        let val = vec![0.0; col.len()];
        Csr { start, col, val }
    }
    /// Adds `v` at (r, c), which must be in the pattern.
    pub fn add(&mut self, r: u32, c: u32, v: f64) {
        let row = &self.col[self.start[r as usize]..self.start[r as usize + 1]];
        let k = row.binary_search(&c).expect("in the pattern");
        self.val[self.start[r as usize] + k] += v;
    }
}
