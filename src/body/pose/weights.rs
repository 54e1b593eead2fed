//! Skin weights: each vertex's share of each bone, from the body's segments, smoothed across the joints.

use super::*;

/// Up to four bones per vertex and their weights (summing to 1; unused slots weigh 0).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SkinWeights {
    pub joints: Vec<[u8; 4]>,
    pub weights: Vec<[f32; 4]>,
}

impl SkinWeights {
    pub fn len(&self) -> usize {
        self.joints.len()
    }
    pub fn is_empty(&self) -> bool {
        self.joints.is_empty()
    }

    /// From dense weights (one row of `JOINT_COUNT` per vertex): the four heaviest, renormalised.
    pub(super) fn from_dense(dense: &[[f32; JOINT_COUNT]]) -> SkinWeights {
        let mut out = SkinWeights {
            joints: Vec::with_capacity(dense.len()),
            weights: Vec::with_capacity(dense.len()),
        };
        for row in dense {
            let mut order: [usize; JOINT_COUNT] = std::array::from_fn(|j| j);
            order.sort_by(|&a, &b| row[b].total_cmp(&row[a]).then(a.cmp(&b)));
            let top: [usize; 4] = std::array::from_fn(|k| order[k]);
            let sum: f32 = top.iter().map(|&j| row[j].max(0.0)).sum();
            let (j, w) = if sum > 0.0 {
                (top.map(|j| j as u8), top.map(|j| row[j].max(0.0) / sum))
            } else {
                ([0; 4], [1.0, 0.0, 0.0, 0.0])
            };
            out.joints.push(j);
            out.weights.push(w);
        }
        out
    }

    pub(super) fn to_dense(&self) -> Vec<[f32; JOINT_COUNT]> {
        self.joints
            .iter()
            .zip(&self.weights)
            .map(|(j, w)| {
                let mut row = [0.0; JOINT_COUNT];
                for k in 0..4 {
                    row[j[k] as usize] += w[k];
                }
                row
            })
            .collect()
    }

    /// Weights for another surface lying over this one (a garment on its body): each point takes
    /// the weights of the closest point of `body` (blended over that face's corners), then they
    /// are smoothed over `mesh`'s own surface as the body's were, so the cloth bends as one.
    pub fn transfer(&self, body: &TriMesh, mesh: &TriMesh) -> SkinWeights {
        let bvh = crate::geom::bvh::Bvh::new(body);
        let dense = self.to_dense();
        let rows: Vec<[f32; JOINT_COUNT]> = mesh
            .positions
            .iter()
            .map(|&p| {
                bvh.closest(p).map_or(ROOT_ONLY, |(q, f, _)| {
                    weights_at(&dense, body, q, f as usize)
                })
            })
            .collect();
        SkinWeights::from_dense(&smooth_weights(mesh, rows))
    }
}

/// All on the root: where no skin is found to take weights from.
pub(super) const ROOT_ONLY: [f32; JOINT_COUNT] = {
    let mut row = [0.0; JOINT_COUNT];
    row[0] = 1.0;
    row
};

/// The dense weights at the point `q` of `body`'s face `f`, blended from its corners.
pub(super) fn weights_at(
    dense: &[[f32; JOINT_COUNT]],
    body: &TriMesh,
    q: Vec3,
    f: usize,
) -> [f32; JOINT_COUNT] {
    let t = body.triangles[f];
    let b = barycentric(q, t.map(|v| body.positions[v as usize]));
    let mut row = [0.0; JOINT_COUNT];
    for k in 0..3 {
        for (r, d) in row.iter_mut().zip(&dense[t[k] as usize]) {
            *r += b[k] * d;
        }
    }
    row
}

/// Barycentric coordinates of `p` (on the triangle's plane) in `t`, clamped to the triangle.
pub(super) fn barycentric(p: Vec3, t: [Vec3; 3]) -> [f32; 3] {
    let (e0, e1, d) = (t[1] - t[0], t[2] - t[0], p - t[0]);
    let (d00, d01, d11) = (e0.dot(e0), e0.dot(e1), e1.dot(e1));
    let (d20, d21) = (d.dot(e0), d.dot(e1));
    let den = d00 * d11 - d01 * d01;
    if den.abs() <= f32::EPSILON * d00 * d11 {
        return [1.0, 0.0, 0.0];
    }
    let v = ((d11 * d20 - d01 * d21) / den).clamp(0.0, 1.0);
    let w = ((d00 * d21 - d01 * d20) / den).clamp(0.0, 1.0 - v);
    [1.0 - v - w, v, w]
}

/// Averages each vertex's weights with its surface neighbours' until they spread about `BLEND`
/// m (a random walk of k steps of length h spreads √k h): k = (BLEND / mean edge)², at least 2.
pub(super) fn smooth_weights(
    mesh: &TriMesh,
    mut rows: Vec<[f32; JOINT_COUNT]>,
) -> Vec<[f32; JOINT_COUNT]> {
    let n = mesh.positions.len();
    let (mut sum, mut count) = (0.0f64, 0usize);
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k] as usize, t[(k + 1) % 3] as usize);
            sum += mesh.positions[a].distance(mesh.positions[b]) as f64;
            count += 1;
        }
    }
    let mean = if count > 0 { sum / count as f64 } else { 0.0 };
    if mean <= 1e-9 {
        return rows;
    }
    let steps = ((BLEND as f64 / mean).powi(2).round() as usize).clamp(2, 400);
    let around = crate::geom::mesh::vertex_neighbours(n, &mesh.triangles);
    let mut next = rows.clone();
    for _ in 0..steps {
        for v in 0..n {
            let nb = around.of(v);
            let mut acc = rows[v];
            for &u in nb {
                for (a, b) in acc.iter_mut().zip(&rows[u as usize]) {
                    *a += b;
                }
            }
            let k = 1.0 / (1 + nb.len()) as f32;
            next[v] = acc.map(|a| a * k);
        }
        std::mem::swap(&mut rows, &mut next);
    }
    rows
}
