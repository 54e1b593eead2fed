//! Anderson acceleration of the rounds' fixed-point iteration.

use super::*;

/// A local/global iteration sped up by Anderson acceleration, with a guard: `local` takes a
/// point, readies the global step in `state` and returns the point's energy; `global` writes
/// the plain step's image. An accelerated point whose energy is not below the last one's is
/// replaced by the plain step it came from (local/global steps never raise the energy). Stops
/// after `rounds` or once the energy falls by less than a millionth; returns the last point
/// whose energy was checked.
pub(super) fn accelerated<S>(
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
pub(super) const ANDERSON_DEPTH: usize = 5;
pub(super) const MAX_DEPTH: usize = 8;

/// Anderson acceleration of a fixed-point iteration x ↦ G(x): the next point is G(x) corrected
/// by the combination of the last few steps that best cancels the residual G(x) − x.
pub(super) struct Anderson {
    pub(super) depth: usize,
    /// The last residual and image (valid once `started`).
    pub(super) f: Vec<DVec2>,
    pub(super) g: Vec<DVec2>,
    pub(super) started: bool,
    /// Differences of successive residuals and of successive images, oldest first, with the
    /// residual differences' dot products (`depth` × `depth`, row-major, first `df.len()`).
    pub(super) df: Vec<Vec<DVec2>>,
    pub(super) dg: Vec<Vec<DVec2>>,
    pub(super) gram: Vec<f64>,
    /// Buffers of dropped differences, kept for reuse.
    pub(super) spare: Vec<Vec<DVec2>>,
}

impl Anderson {
    pub(super) fn new(depth: usize, n: usize) -> Anderson {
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

    pub(super) fn reset(&mut self) {
        self.started = false;
        self.spare.append(&mut self.df);
        self.spare.append(&mut self.dg);
    }

    pub(super) fn buffer(&mut self) -> Vec<DVec2> {
        self.spare
            .pop()
            .unwrap_or_else(|| vec![DVec2::ZERO; self.f.len()])
    }

    /// Replaces the current point `x` by the next one, from its image `g`.
    pub(super) fn step(&mut self, x: &mut [DVec2], g: &[DVec2]) {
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
pub(super) fn solve_small(a: &mut [f64], b: &mut [f64], m: usize) -> Option<Vec<f64>> {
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
