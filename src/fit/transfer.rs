//! Style-maintaining transfer (seed 000 §3.2): a garment fitted on one body carried to another
//! body of the same mesh (the MakeHuman bodies, and every avatar `body::morph` makes, share one),
//! keeping its style — where it hangs loose, where it hugs — instead of placing it afresh.
//!
//! **Reference point sets** (Formulas 2–6). Each garment vertex p is written in the frames of
//! the body triangle nearest it and that triangle's edge neighbours (k ≤ 4 groups). A group is the
//! triangle's three corners g₁, g₂, g₃ and a fourth point p_b beneath them (the paper's skeleton
//! point; the bodies here carry no skeleton, so p_b is the triangle's centroid moved inwards along
//! its normal by √(2·area), a point that moves, turns and scales with the skin there):
//! p = p_b + Σ λᵢ (gᵢ − p_b). On the target body the same triangles give the same λ a new place;
//! the k places are averaged (Formula 6). On the source body this returns p exactly; under a
//! rigid motion or a uniform scaling of the body, the garment follows exactly.
//!
//! **Shape and relative position** (Formulas 7–11), minimised by the paper's two-step alternation:
//! E = Σ_t Σ_{edges of t} |(x_a − x_b) − R_t (s_a − s_b)|² + w Σ_v |x_v − p̂_v|², where s is the
//! garment as it was on the source body, R_t the rotation nearest each triangle's deformation
//! gradient (its normal counted as the paper's fourth vertex p₄, so the gradient has full rank)
//! and p̂ the reference-set places (E_rl and E_fit taken together: held to the place the body
//! gives, in every direction). Local step: each R_t by polar decomposition; global step: one
//! sparse system, factored once. Collisions are then the redress job's penetration recovery
//! (`RedressParams::keep_placement`).

use glam::{DMat3, DVec3, Vec3};

use crate::geom::bvh::Bvh;
use crate::geom::mesh::TriMesh;
use crate::geom::sparse::{Csr, Spd};

/// How strongly each vertex is held to its reference-set place against the garment's own shape
/// (relative to one triangle edge's weight).
pub const HOLD: f64 = 1.0;
/// Local/global rounds.
pub const ROUNDS: usize = 8;

#[derive(Debug, thiserror::Error)]
pub enum TransferError {
    #[error(
        "the two bodies are not the same mesh ({0} and {1} vertices, or their triangles differ): a garment can only be carried between bodies made from one base mesh"
    )]
    Topology(usize, usize),
    #[error("the garment has no triangles")]
    Empty,
    #[error("the garment's shape could not be solved for (its mesh has no stiffness)")]
    Solve,
}

/// A triangle's frame: the fourth point p_b and the three corners less p_b as columns.
fn frame(pos: &[Vec3], t: [u32; 3]) -> Option<(DVec3, DMat3)> {
    let [a, b, c] = t.map(|v| pos[v as usize].as_dvec3());
    let n = (b - a).cross(c - a);
    let area2 = n.length();
    if area2 < 1e-12 {
        return None;
    }
    let base = (a + b + c) / 3.0 - n / area2 * area2.sqrt();
    let m = DMat3::from_cols(a - base, b - base, c - base);
    (m.determinant().abs() > 1e-18).then_some((base, m))
}

/// Every garment vertex as up to four (body triangle, λ) groups.
pub struct ReferenceSets {
    groups: Vec<Vec<(u32, DVec3)>>,
    triangles: Vec<[u32; 3]>,
    vertices: usize,
}

impl ReferenceSets {
    /// The sets of `garment` as it lies on `body`.
    pub fn new(body: &TriMesh, garment: &TriMesh) -> ReferenceSets {
        let bvh = Bvh::new(body);
        let adjacency = body.edge_adjacency();
        let groups = crate::par::map_chunks(&garment.positions, |chunk| {
            chunk
                .iter()
                .map(|&p| {
                    let Some((_, f, _)) = bvh.closest(p) else {
                        return Vec::new();
                    };
                    let t = body.triangles[f as usize];
                    let mut faces = vec![f];
                    for k in 0..3 {
                        let key = crate::geom::mesh::edge_key(t[k], t[(k + 1) % 3]);
                        for &g in adjacency.faces_of_edge.get(&key).into_iter().flatten() {
                            if !faces.contains(&g) {
                                faces.push(g);
                            }
                        }
                    }
                    let pd = p.as_dvec3();
                    faces
                        .into_iter()
                        .filter_map(|g| {
                            let (base, m) = frame(&body.positions, body.triangles[g as usize])?;
                            Some((g, m.inverse() * (pd - base)))
                        })
                        .collect()
                })
                .collect()
        });
        ReferenceSets {
            groups,
            triangles: body.triangles.clone(),
            vertices: body.positions.len(),
        }
    }

    /// Each garment vertex's place on `body` (Formulas 5 and 6); `None` where no group of it
    /// has a frame there (a triangle collapsed on the target).
    pub fn place(&self, body: &TriMesh) -> Result<Vec<Option<Vec3>>, TransferError> {
        if body.positions.len() != self.vertices || body.triangles != self.triangles {
            return Err(TransferError::Topology(self.vertices, body.positions.len()));
        }
        Ok(self
            .groups
            .iter()
            .map(|gs| {
                let mut sum = DVec3::ZERO;
                let mut k = 0;
                for &(f, lambda) in gs {
                    if let Some((base, m)) = frame(&body.positions, body.triangles[f as usize]) {
                        sum += base + m * lambda;
                        k += 1;
                    }
                }
                (k > 0).then(|| (sum / k as f64).as_vec3())
            })
            .collect())
    }
}

/// `garment`, fitted on `source`, carried to `target` (the same mesh as `source`): reference
/// sets, then the shape energy; not yet cleared of the skin (run the redress job with
/// `keep_placement` for sewing and penetration recovery).
pub fn transfer(
    source: &TriMesh,
    target: &TriMesh,
    garment: &TriMesh,
) -> Result<TriMesh, TransferError> {
    if source.positions.len() != target.positions.len() || source.triangles != target.triangles {
        return Err(TransferError::Topology(
            source.positions.len(),
            target.positions.len(),
        ));
    }
    if garment.triangles.is_empty() {
        return Err(TransferError::Empty);
    }
    let sets = ReferenceSets::new(source, garment);
    let placed = sets.place(target)?;
    // A vertex without a place keeps its offset from the body's centre of mass.
    let shift = target.bounding_box().center() - source.bounding_box().center();
    let anchors: Vec<DVec3> = placed
        .iter()
        .zip(&garment.positions)
        .map(|(p, &s)| p.unwrap_or(s + shift).as_dvec3())
        .collect();
    let n = garment.positions.len();
    let src: Vec<DVec3> = garment.positions.iter().map(|p| p.as_dvec3()).collect();
    // (L + w I), L the triangle-edge graph Laplacian (each edge once per triangle it bounds).
    let mut a = Csr::mesh_pattern(n, &garment.triangles, 1);
    for t in &garment.triangles {
        for k in 0..3 {
            let (i, j) = (t[k], t[(k + 1) % 3]);
            for (r, c, v) in [(i, i, 1.0), (j, j, 1.0), (i, j, -1.0), (j, i, -1.0)] {
                a.add(r, c, v);
            }
        }
    }
    for v in 0..n as u32 {
        a.add(v, v, HOLD);
    }
    let solver = Spd::new(n, &a).ok_or(TransferError::Solve)?;
    let src_normals: Vec<(DVec3, f64)> = garment
        .triangles
        .iter()
        .map(|t| {
            let [p, q, r] = t.map(|v| src[v as usize]);
            let c = (q - p).cross(r - p);
            let l = c.length();
            (c / l.max(1e-18), l)
        })
        .collect();
    let mut x = anchors.clone();
    for _ in 0..ROUNDS {
        // Local: the rotation nearest each triangle's deformation gradient.
        let rotations: Vec<DMat3> = garment
            .triangles
            .iter()
            .zip(&src_normals)
            .map(|(t, &(ns, area2))| {
                let [p, q, r] = t.map(|v| x[v as usize]);
                let nx = (q - p).cross(r - p).normalize_or_zero();
                let mut m = DMat3::from_cols_array(&[0.0; 9]);
                for k in 0..3 {
                    let (i, j) = (t[k] as usize, t[(k + 1) % 3] as usize);
                    m += outer(x[i] - x[j], src[i] - src[j]);
                }
                m += outer(nx, ns) * area2;
                nearest_rotation(m)
            })
            .collect();
        // Global: (L + w I) x = Σ R (s_a − s_b) + w p̂.
        let mut b: Vec<DVec3> = anchors.iter().map(|p| *p * HOLD).collect();
        for (t, r) in garment.triangles.iter().zip(&rotations) {
            for k in 0..3 {
                let (i, j) = (t[k] as usize, t[(k + 1) % 3] as usize);
                let e = *r * (src[i] - src[j]);
                b[i] += e;
                b[j] -= e;
            }
        }
        let mut cols: [Vec<f64>; 3] = std::array::from_fn(|c| b.iter().map(|v| v[c]).collect());
        let [cx, cy, cz] = &mut cols;
        solver.solve(&mut [cx, cy, cz]);
        for (v, p) in x.iter_mut().enumerate() {
            *p = DVec3::new(cols[0][v], cols[1][v], cols[2][v]);
        }
    }
    let mut out = garment.clone();
    out.positions = x.iter().map(|p| p.as_vec3()).collect();
    out.normals = None;
    Ok(out)
}

fn outer(a: DVec3, b: DVec3) -> DMat3 {
    DMat3::from_cols(a * b.x, a * b.y, a * b.z)
}

/// The rotation nearest `m` (its polar factor, by Higham's scaled Newton iteration); the identity
/// where `m` is singular or a reflection (a flipped triangle keeps no orientation to follow).
fn nearest_rotation(m: DMat3) -> DMat3 {
    let det = m.determinant();
    if !det.is_finite() || det <= 1e-30 {
        return DMat3::IDENTITY;
    }
    let mut r = m;
    for _ in 0..20 {
        let inv_t = r.inverse().transpose();
        let fr = |a: DMat3| {
            (a.x_axis.length_squared() + a.y_axis.length_squared() + a.z_axis.length_squared())
                .sqrt()
        };
        let g = (fr(inv_t) / fr(r)).sqrt();
        let next = (r * g + inv_t * (1.0 / g)) * 0.5;
        let change = fr(next - r);
        r = next;
        if change < 1e-10 {
            break;
        }
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The polar factor of a rotation times a symmetric stretch is that rotation.
    #[test]
    fn the_nearest_rotation_undoes_a_stretch() {
        let rot = DMat3::from_axis_angle(DVec3::new(1.0, 2.0, -0.5).normalize(), 0.7);
        let stretch = DMat3::from_cols(
            DVec3::new(2.0, 0.3, 0.0),
            DVec3::new(0.3, 1.0, 0.1),
            DVec3::new(0.0, 0.1, 0.5),
        );
        let got = nearest_rotation(rot * stretch);
        let d = got - rot;
        let err = d.x_axis.length() + d.y_axis.length() + d.z_axis.length();
        assert!(err < 1e-9, "{err}");
    }

    /// A tube round a body cylinder: on the same body the sets give it back exactly; on the body
    /// turned, moved and scaled 1.2×, the garment turned, moved and scaled the same way.
    #[test]
    fn reference_sets_follow_a_similarity_of_the_body() {
        use crate::geom::primitives::cylinder;
        let body = cylinder(0.15, 1.0, 48, 20);
        let garment = cylinder(0.18, 0.6, 40, 12);
        let mut garment = garment;
        for p in garment.positions.iter_mut() {
            p.y += 0.2;
        }
        let sets = ReferenceSets::new(&body, &garment);
        let same = sets.place(&body).unwrap();
        for (a, b) in same.iter().zip(&garment.positions) {
            assert!(a.unwrap().distance(*b) < 1e-5);
        }
        let q = glam::Quat::from_axis_angle(Vec3::new(0.3, 1.0, 0.2).normalize(), 0.9);
        let motion = |p: Vec3| q * (p * 1.2) + Vec3::new(0.4, -0.1, 0.25);
        let mut moved = body.clone();
        moved.positions.iter_mut().for_each(|p| *p = motion(*p));
        let placed = sets.place(&moved).unwrap();
        for (a, b) in placed.iter().zip(&garment.positions) {
            assert!(a.unwrap().distance(motion(*b)) < 1e-4);
        }
        let mut other = cylinder(0.15, 1.0, 47, 20);
        other.positions.truncate(10);
        assert!(matches!(
            sets.place(&other),
            Err(TransferError::Topology(_, _))
        ));
    }
}
