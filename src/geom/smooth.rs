//! Laplacian smoothing (seed 000 §3.2.5): each vertex moved a step λ towards the weighted mean of
//! its neighbours, v ← v + λ (Σ w_ij v_j / Σ w_ij − v), the weights recomputed from the current
//! positions every iteration. Three weightings: uniform, inverse distance (Formulas 15–17) and
//! cotangent moved along the vertex normal only (Formula 18: curvature flow, which keeps the
//! garment's outline and sampling while it evens out bumps). Taubin's λ|μ smoothing (a shrinking
//! pass then an inflating one) keeps the volume that plain smoothing loses.

use super::laplacian::{Weights, fill};
use super::mesh::TriMesh;
use super::sparse::Csr;
use glam::{DVec3, Vec3};

#[derive(Clone, Copy, Debug)]
pub struct SmoothParams {
    pub weights: Weights,
    /// Step towards the neighbours' mean (0..1).
    pub lambda: f64,
    /// Taubin's inflating step after each λ pass (negative, |μ| slightly above λ), if any.
    pub mu: Option<f64>,
    pub iterations: usize,
}

impl SmoothParams {
    pub fn laplacian(weights: Weights, iterations: usize) -> SmoothParams {
        SmoothParams {
            weights,
            lambda: 0.5,
            mu: None,
            iterations,
        }
    }
    pub fn taubin(weights: Weights, iterations: usize) -> SmoothParams {
        SmoothParams {
            weights,
            lambda: 0.5,
            mu: Some(-0.53),
            iterations,
        }
    }
}

/// The smoothed positions of `mesh`'s vertices; vertices where `fixed` is true stay put (an empty
/// `fixed` frees every vertex, boundaries included). Isolated vertices stay put.
pub fn smooth(mesh: &TriMesh, params: &SmoothParams, fixed: &[bool]) -> Vec<Vec3> {
    let n = mesh.positions.len();
    let mut l = Csr::mesh_pattern(n, &mesh.triangles, 1);
    let mut cur: Vec<DVec3> = mesh.positions.iter().map(|p| p.as_dvec3()).collect();
    let mut next = cur.clone();
    // The mesh at the current positions, for cotangent weights and normals.
    let mut work = mesh.clone();
    let held = |v: usize| fixed.get(v).copied().unwrap_or(false);
    for _ in 0..params.iterations {
        for step in std::iter::once(params.lambda).chain(params.mu) {
            // Cotangent weights come per triangle from the current positions; the others per
            // edge, as the neighbours are visited.
            let normals = (params.weights == Weights::Cotangent).then(|| {
                for (d, s) in work.positions.iter_mut().zip(&cur) {
                    *d = s.as_vec3();
                }
                fill(&mut l, &work.positions, &work.triangles, params.weights);
                work.compute_vertex_normals()
            });
            for r in 0..n {
                next[r] = cur[r];
                if held(r) {
                    continue;
                }
                let (mut sum, mut total) = (DVec3::ZERO, 0.0);
                let p = cur[r];
                for k in l.start[r]..l.start[r + 1] {
                    let c = l.col[k] as usize;
                    if c == r {
                        continue;
                    }
                    let q = cur[c];
                    let w = match params.weights {
                        Weights::Uniform => 1.0,
                        Weights::InverseDistance => 1.0 / (p.distance(q) + 1e-12),
                        // Negative cotangents (obtuse corners) would push the wrong way.
                        Weights::Cotangent => l.val[k].max(0.0),
                    };
                    sum += w * q;
                    total += w;
                }
                if total <= 0.0 {
                    continue;
                }
                let mut delta = sum / total - cur[r];
                if let Some(nr) = &normals {
                    let nv = nr[r].as_dvec3();
                    delta = nv * delta.dot(nv);
                }
                next[r] = cur[r] + step * delta;
            }
            std::mem::swap(&mut cur, &mut next);
        }
    }
    cur.iter().map(|p| p.as_vec3()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sphere with noise along its normals: every weighting takes the bumps out (what is left
    /// of the noise, against the clean sphere smoothed alike, shrinks fourfold, twofold for Taubin);
    /// Taubin keeps the mean radius within 1 % where plain smoothing shrinks it; cotangent flow
    /// moves vertices along their normals only, so the sampling does not slide.
    #[test]
    fn noise_goes_and_the_shape_stays() {
        let clean = crate::testing::uv_sphere(40, 80);
        let mut m = clean.clone();
        let mut rng = crate::testing::Xorshift(42);
        for p in m.positions.iter_mut() {
            let r = 1.0 + 0.02 * (rng.unit() - 0.5);
            *p = p.normalize() * r;
        }
        let noise = |ps: &[Vec3], reference: &[Vec3]| {
            let d: Vec<f64> = ps
                .iter()
                .zip(reference)
                .map(|(p, q)| (p.length() - q.length()) as f64)
                .collect();
            let mean = d.iter().sum::<f64>() / d.len() as f64;
            (d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / d.len() as f64).sqrt()
        };
        let radius =
            |ps: &[Vec3]| ps.iter().map(|p| p.length() as f64).sum::<f64>() / ps.len() as f64;
        let sd0 = noise(&m.positions, &clean.positions);
        for w in [
            Weights::Uniform,
            Weights::InverseDistance,
            Weights::Cotangent,
        ] {
            for params in [SmoothParams::laplacian(w, 10), SmoothParams::taubin(w, 10)] {
                let out = smooth(&m, &params, &[]);
                let reference = smooth(&clean, &params, &[]);
                let (sd, r) = (noise(&out, &reference), radius(&out));
                println!(
                    "{w:?} μ {:?}: noise {sd0:.2e} → {sd:.2e}, radius {r:.4}",
                    params.mu
                );
                // Taubin's pass band keeps more of the finer detail.
                let factor = if params.mu.is_some() { 2.0 } else { 4.0 };
                assert!(sd < sd0 / factor, "{w:?}: {sd0} → {sd}");
                if params.mu.is_some() {
                    assert!((r - 1.0).abs() < 0.01, "{w:?}: the radius is kept: {r}");
                }
                // How far the clean sphere's vertices slid along the surface (radians).
                let slide = reference
                    .iter()
                    .zip(&clean.positions)
                    .map(|(a, b)| a.normalize().angle_between(b.normalize()))
                    .fold(0.0f32, f32::max);
                println!("  slide {slide:.2e} rad");
                if w == Weights::Cotangent {
                    assert!(
                        slide < 2e-3,
                        "curvature flow moves along the normal only: {slide}"
                    );
                }
            }
        }
        // Held vertices do not move.
        let held: Vec<bool> = (0..m.positions.len()).map(|v| v % 3 == 0).collect();
        let lap = smooth(&m, &SmoothParams::laplacian(Weights::Uniform, 5), &held);
        for v in (0..m.positions.len()).step_by(3) {
            assert_eq!(lap[v], m.positions[v]);
        }
    }

    /// A plane stays a plane and an evenly sampled one does not move at all.
    #[test]
    fn a_regular_grid_is_a_fixed_point_inside() {
        let k = 10;
        let mut pos = Vec::new();
        for j in 0..=k {
            for i in 0..=k {
                pos.push(Vec3::new(i as f32 * 0.1, 0.0, j as f32 * 0.1));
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
        for w in [
            Weights::Uniform,
            Weights::InverseDistance,
            Weights::Cotangent,
        ] {
            let out = smooth(&m, &SmoothParams::taubin(w, 3), &[]);
            for (a, b) in out.iter().zip(&m.positions) {
                assert!(a.y.abs() < 1e-6, "{w:?} leaves the plane");
                let inner = b.x > 0.25 && b.x < 0.75 && b.z > 0.25 && b.z < 0.75;
                if inner && w == Weights::Cotangent {
                    assert!((*a - *b).length() < 1e-6, "{w:?} moved an inner vertex");
                }
            }
        }
    }
}
