//! Sparse symmetric systems on meshes: a compressed-row matrix on a mesh's own vertex-to-vertex
//! pattern (assembled without sorting), faer's sparse Cholesky factored once for many
//! right-hand sides, our own L D Lᵀ for pairs of right-hand sides (a flattening's two plane
//! coordinates), and conjugate gradients as a fallback.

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

/// A symmetric positive definite matrix factored once (sparse Cholesky, faer: AMD ordering,
/// simplicial or supernodal as faer judges), for solving many right-hand sides.
pub struct Spd {
    n: usize,
    symbolic: faer::sparse::linalg::cholesky::SymbolicCholesky<usize>,
    values: Vec<f64>,
}

impl Spd {
    /// Factors `a` (`n` × `n`, at most one entry per row and column, as `Csr::mesh_pattern`
    /// and the slices of one make; symmetric, so its rows are its columns and faer reads them
    /// as they are, with no triplets sorted); `None` if it is not positive definite.
    pub fn new(n: usize, a: &Csr) -> Option<Spd> {
        use faer::dyn_stack::{MemBuffer, MemStack};
        use faer::sparse::linalg::cholesky::{SymmetricOrdering, factorize_symbolic_cholesky};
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
        let pattern =
            SymbolicSparseColMat::<usize>::new_unsorted_checked(n, n, a.start.clone(), None, rows);
        let m = SparseColMatRef::<usize, f64>::new(pattern.as_ref(), &a.val);
        let symbolic = factorize_symbolic_cholesky(
            pattern.as_ref(),
            faer::Side::Lower,
            SymmetricOrdering::Amd,
            Default::default(),
        )
        .ok()?;
        let mut values = vec![0.0; symbolic.len_val()];
        let par = faer::get_global_parallelism();
        let mut mem = MemBuffer::try_new(
            symbolic.factorize_numeric_llt_scratch::<f64>(par, Default::default()),
        )
        .ok()?;
        symbolic
            .factorize_numeric_llt(
                &mut values,
                m,
                faer::Side::Lower,
                Default::default(),
                par,
                MemStack::new(&mut mem),
                Default::default(),
            )
            .ok()?;
        Some(Spd {
            n,
            symbolic,
            values,
        })
    }

    /// Entries of L, the diagonal included.
    pub fn fill(&self) -> usize {
        self.values.len()
    }

    /// Solves in place for each column.
    pub fn solve(&self, cols: &mut [&mut Vec<f64>]) {
        use faer::dyn_stack::{MemBuffer, MemStack};
        use faer::sparse::linalg::cholesky::LltRef;
        let mut rhs = faer::Mat::<f64>::from_fn(self.n, cols.len(), |i, j| cols[j][i]);
        let par = faer::get_global_parallelism();
        let mut mem = MemBuffer::new(self.symbolic.solve_in_place_scratch::<f64>(cols.len(), par));
        LltRef::new(&self.symbolic, &self.values).solve_in_place_with_conj(
            faer::Conj::No,
            rhs.as_mut(),
            par,
            MemStack::new(&mut mem),
        );
        for (j, c) in cols.iter_mut().enumerate() {
            for (i, v) in c.iter_mut().enumerate() {
                *v = rhs[(i, j)];
            }
        }
    }
}

/// A symmetric positive definite matrix factored once as P A Pᵀ = L D Lᵀ (faer's minimum degree
/// ordering P, then an up-looking simplicial factorisation straight into compact columns), for
/// solving pairs of right-hand sides (the two plane coordinates of a flattening) in one pass over
/// L. Lighter than `Spd` when only pairs are solved: no copies of the permuted matrix, no second
/// layout of the factor.
pub struct PairSolver {
    /// `perm[k]`: the original unknown eliminated k-th.
    perm: Vec<u32>,
    /// Column j of the unit lower triangular L: rows `rows[start[j]..start[j + 1]]` (all > j and
    /// < n, in the permuted order), values `vals[…]`; D's diagonal in `d`.
    start: Vec<u32>,
    rows: Vec<u32>,
    vals: Vec<f64>,
    d: Vec<f64>,
}

impl PairSolver {
    /// Factors `a` (`n` × `n`, symmetric, at most one entry per row and column); `None` if it is
    /// not positive definite or too large for 32-bit indices.
    pub fn new(n: usize, a: &Csr) -> Option<PairSolver> {
        use faer::dyn_stack::{MemBuffer, MemStack};
        if a.start.len() != n + 1
            || a.col.iter().any(|&c| c as usize >= n)
            || a.col.len() >= u32::MAX as usize
        {
            return None;
        }
        // The ordering.
        let rows: Vec<usize> = a.col.iter().map(|&c| c as usize).collect();
        let pattern = faer::sparse::SymbolicSparseColMat::<usize>::new_unsorted_checked(
            n,
            n,
            a.start.clone(),
            None,
            rows,
        );
        let (mut fwd, mut inv) = (vec![0usize; n], vec![0usize; n]);
        let mut mem =
            MemBuffer::try_new(faer::sparse::linalg::amd::order_maybe_unsorted_scratch::<
                usize,
            >(n, a.col.len()))
            .ok()?;
        faer::sparse::linalg::amd::order_maybe_unsorted(
            &mut fwd,
            &mut inv,
            pattern.as_ref(),
            Default::default(),
            MemStack::new(&mut mem),
        )
        .ok()?;
        // Symbolic: the elimination tree and each column's count (row k of the permuted matrix
        // reaches up the tree from each of its entries left of the diagonal).
        const NONE: u32 = u32::MAX;
        let mut parent = vec![NONE; n];
        let mut flag = vec![NONE; n];
        let mut count = vec![0u32; n];
        for k in 0..n {
            flag[k] = k as u32;
            let r = fwd[k];
            for &c in &a.col[a.start[r]..a.start[r + 1]] {
                let mut i = inv[c as usize];
                if i >= k {
                    continue;
                }
                while flag[i] != k as u32 {
                    if parent[i] == NONE {
                        parent[i] = k as u32;
                    }
                    count[i] += 1;
                    flag[i] = k as u32;
                    i = parent[i] as usize;
                }
            }
        }
        let mut start = Vec::with_capacity(n + 1);
        let mut total = 0u64;
        for &c in &count {
            start.push(total as u32);
            total += c as u64;
        }
        if total >= u32::MAX as u64 {
            return None;
        }
        start.push(total as u32);
        // Numeric, row by row (up-looking): row k of L from a sparse triangular solve over the
        // pattern the tree gives.
        let mut rows = vec![0u32; total as usize];
        let mut vals = vec![0.0f64; total as usize];
        let mut d = vec![0.0f64; n];
        let mut y = vec![0.0f64; n];
        // Where column i's next entry goes (from `start[i]`; it ends at `start[i + 1]`).
        let mut next: Vec<usize> = start[..n].iter().map(|&s| s as usize).collect();
        let mut pattern = vec![0u32; n];
        flag.fill(NONE);
        let (yp, rp, vp) = (y.as_mut_ptr(), rows.as_mut_ptr(), vals.as_mut_ptr());
        for k in 0..n {
            let mut top = n;
            flag[k] = k as u32;
            let r = fwd[k];
            for e in a.start[r]..a.start[r + 1] {
                let mut i = inv[a.col[e] as usize];
                if i > k {
                    continue;
                }
                y[i] += a.val[e];
                let mut len = 0;
                while flag[i] != k as u32 {
                    pattern[len] = i as u32;
                    len += 1;
                    flag[i] = k as u32;
                    i = parent[i] as usize;
                }
                while len > 0 {
                    len -= 1;
                    top -= 1;
                    pattern[top] = pattern[len];
                }
            }
            // The pivot before elimination: the diagonal entry (its rounding is the yardstick
            // for a pivot that has cancelled to nothing, as a singular matrix's last one does).
            let akk = y[k];
            let mut dk = akk;
            y[k] = 0.0;
            for &i in &pattern[top..n] {
                let i = i as usize;
                let (p0, p1) = (start[i] as usize, next[i]);
                // SAFETY: i < k < n = y.len(); column i's entries so far are p0..p1, below
                // start[i + 1] <= rows.len() = vals.len() (the symbolic pass counted exactly
                // the pattern visited here), and the rows written are earlier k, all < n.
                unsafe {
                    let yi = *yp.add(i);
                    *yp.add(i) = 0.0;
                    for e in p0..p1 {
                        *yp.add(*rp.add(e) as usize) -= *vp.add(e) * yi;
                    }
                    let l = yi / d[i];
                    dk -= l * yi;
                    *rp.add(p1) = k as u32;
                    *vp.add(p1) = l;
                }
                next[i] = p1 + 1;
            }
            if !(dk > 1e-13 * akk.abs() && dk.is_finite()) {
                return None;
            }
            d[k] = dk;
        }
        Some(PairSolver {
            perm: fwd.iter().map(|&v| v as u32).collect(),
            start,
            rows,
            vals,
            d,
        })
    }

    /// Entries of L below its diagonal.
    pub fn fill(&self) -> usize {
        self.vals.len()
    }

    /// The elimination order: `order()[k]` is the unknown eliminated k-th. A caller that keeps
    /// its unknowns in this order solves with [`PairSolver::solve_xy_in_order`] and no
    /// reordering.
    pub fn order(&self) -> &[u32] {
        &self.perm
    }

    /// Solves A x = b in place for the two right-hand sides held as the coordinates of `xy`.
    pub fn solve_xy(&self, xy: &mut [glam::DVec2]) {
        assert_eq!(xy.len(), self.d.len());
        let mut y: Vec<glam::DVec2> = self.perm.iter().map(|&i| xy[i as usize]).collect();
        self.solve_xy_in_order(&mut y);
        for (&i, v) in self.perm.iter().zip(y) {
            xy[i as usize] = v;
        }
    }

    /// As [`PairSolver::solve_xy`], with `y` (right-hand sides in, solutions out) held in the
    /// elimination order: `y[k]` is unknown `order()[k]`.
    pub fn solve_xy_in_order(&self, y: &mut [glam::DVec2]) {
        let n = self.d.len();
        assert_eq!(y.len(), n);
        let (rows, vals) = (self.rows.as_ptr(), self.vals.as_ptr());
        let yp = y.as_mut_ptr();
        // SAFETY: every row of L is < n = y.len() (rows are written only as k < n in `new`), and
        // `start` runs from 0 to rows.len() = vals.len() without decreasing.
        unsafe {
            // L y' = y.
            for j in 0..n {
                let yj = *yp.add(j);
                let (a, b) = (self.start[j] as usize, self.start[j + 1] as usize);
                for e in a..b {
                    *yp.add(*rows.add(e) as usize) -= yj * *vals.add(e);
                }
            }
            // D y'' = y', Lᵀ x = y''.
            for j in (0..n).rev() {
                let mut sum = *yp.add(j) / self.d[j];
                let (a, b) = (self.start[j] as usize, self.start[j + 1] as usize);
                for e in a..b {
                    sum -= *yp.add(*rows.add(e) as usize) * *vals.add(e);
                }
                *yp.add(j) = sum;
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

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec2;

    /// A grid's graph Laplacian plus a little of the identity (SPD, AMD reorders it): the pair
    /// solver's L D Lᵀ gives what faer's column solve gives, and satisfies A x = b; without the
    /// identity (singular) it is refused.
    #[test]
    fn the_pair_solve_matches_the_column_solve_and_the_system() {
        let (w, h) = (23usize, 17usize);
        let id = |i: usize, j: usize| (j * w + i) as u32;
        let mut tris = Vec::new();
        for j in 0..h - 1 {
            for i in 0..w - 1 {
                tris.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                tris.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        let n = w * h;
        let mut a = Csr::mesh_pattern(n, &tris, 1);
        for t in &tris {
            for k in 0..3 {
                let (i, j) = (t[k], t[(k + 1) % 3]);
                let wgt = 1.0 + ((i * 7 + j * 3) % 5) as f64;
                a.add(i, i, wgt);
                a.add(j, j, wgt);
                a.add(i, j, -wgt);
                a.add(j, i, -wgt);
            }
        }
        for v in 0..n as u32 {
            a.add(v, v, 0.01);
        }
        let f = Spd::new(n, &a).expect("positive definite");
        let b: Vec<DVec2> = (0..n)
            .map(|v| DVec2::new((v as f64 * 0.37).sin(), (v as f64 * 0.11).cos() - 0.5))
            .collect();
        let pair = PairSolver::new(n, &a).expect("positive definite");
        let mut xy = b.clone();
        pair.solve_xy(&mut xy);
        let mut xs: Vec<f64> = b.iter().map(|p| p.x).collect();
        let mut ys: Vec<f64> = b.iter().map(|p| p.y).collect();
        f.solve(&mut [&mut xs, &mut ys]);
        let mut ax = vec![0.0; n];
        let mut ay = vec![0.0; n];
        a.mul(&xy.iter().map(|p| p.x).collect::<Vec<_>>(), &mut ax);
        a.mul(&xy.iter().map(|p| p.y).collect::<Vec<_>>(), &mut ay);
        for v in 0..n {
            assert!((xy[v].x - xs[v]).abs() < 1e-9 * (1.0 + xs[v].abs()), "{v}");
            assert!((xy[v].y - ys[v]).abs() < 1e-9 * (1.0 + ys[v].abs()), "{v}");
            assert!(
                (ax[v] - b[v].x).abs() < 1e-9 && (ay[v] - b[v].y).abs() < 1e-9,
                "{v}"
            );
        }
        // Held in the elimination order, the same solution bit for bit.
        let mut inner: Vec<DVec2> = pair.order().iter().map(|&v| b[v as usize]).collect();
        pair.solve_xy_in_order(&mut inner);
        for (k, &v) in pair.order().iter().enumerate() {
            assert_eq!(inner[k], xy[v as usize], "{v}");
        }
        // The same fill as faer's factor with the same ordering, less the diagonal.
        assert_eq!(pair.fill() + n, f.fill());
        // Without the identity the Laplacian is singular (constants in its null space): refused.
        for v in 0..n as u32 {
            a.add(v, v, -0.01);
        }
        assert!(PairSolver::new(n, &a).is_none());
    }
}
