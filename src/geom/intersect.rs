//! Self-intersection of a triangle mesh: pairs of triangles that share no vertex and cross,
//! found by testing every edge of one against the other (Möller–Trumbore, in f64) over a uniform
//! grid of triangle bounding boxes. Coplanar overlaps are not reported.

use super::mesh::TriMesh;
use glam::{DVec3, IVec3, Vec3};
use std::collections::{HashMap, HashSet};

/// Whether segment p→q crosses triangle (a, b, c) strictly inside both.
fn segment_hits_triangle(p: DVec3, q: DVec3, a: DVec3, b: DVec3, c: DVec3) -> bool {
    let d = q - p;
    let (e1, e2) = (b - a, c - a);
    let h = d.cross(e2);
    let det = e1.dot(h);
    if det.abs() < 1e-18 {
        return false;
    }
    let inv = 1.0 / det;
    let s = p - a;
    let u = s.dot(h) * inv;
    if !(1e-9..=1.0 - 1e-9).contains(&u) {
        return false;
    }
    let qv = s.cross(e1);
    let v = d.dot(qv) * inv;
    if v < 1e-9 || u + v > 1.0 - 1e-9 {
        return false;
    }
    let t = e2.dot(qv) * inv;
    (1e-9..=1.0 - 1e-9).contains(&t)
}

/// Pairs of crossing triangles (face indices, first < second), at most `limit` of them.
pub fn self_intersections(mesh: &TriMesh, limit: usize) -> Vec<(u32, u32)> {
    let n = mesh.triangles.len();
    if n < 2 {
        return Vec::new();
    }
    let mean_edge = (0..n)
        .map(|f| {
            let [a, b, c] = mesh.corners(f);
            ((a - b).length() + (b - c).length() + (c - a).length()) as f64 / 3.0
        })
        .sum::<f64>()
        / n as f64;
    let cell = (mean_edge * 2.0).max(1e-6) as f32;
    let key = |p: Vec3| (p / cell).floor().as_ivec3();
    let mut grid: HashMap<IVec3, Vec<u32>> = HashMap::new();
    for f in 0..n {
        let [a, b, c] = mesh.corners(f);
        let (lo, hi) = (key(a.min(b).min(c)), key(a.max(b).max(c)));
        for x in lo.x..=hi.x {
            for y in lo.y..=hi.y {
                for z in lo.z..=hi.z {
                    grid.entry(IVec3::new(x, y, z)).or_default().push(f as u32);
                }
            }
        }
    }
    let mut seen: HashSet<(u32, u32)> = HashSet::new();
    let mut out = Vec::new();
    let mut cells: Vec<_> = grid.into_iter().collect();
    cells.sort_by_key(|(k, _)| (k.x, k.y, k.z));
    for (_, faces) in cells {
        for i in 0..faces.len() {
            for j in i + 1..faces.len() {
                let (f, g) = (faces[i].min(faces[j]), faces[i].max(faces[j]));
                let (tf, tg) = (mesh.triangles[f as usize], mesh.triangles[g as usize]);
                if tf.iter().any(|v| tg.contains(v)) || !seen.insert((f, g)) {
                    continue;
                }
                let pf = mesh.corners(f as usize).map(|p| p.as_dvec3());
                let pg = mesh.corners(g as usize).map(|p| p.as_dvec3());
                let crosses = (0..3)
                    .any(|k| segment_hits_triangle(pf[k], pf[(k + 1) % 3], pg[0], pg[1], pg[2]))
                    || (0..3).any(|k| {
                        segment_hits_triangle(pg[k], pg[(k + 1) % 3], pf[0], pf[1], pf[2])
                    });
                if crosses {
                    out.push((f, g));
                    if out.len() >= limit {
                        return out;
                    }
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::primitives::cylinder;

    #[test]
    fn a_cylinder_is_clean_and_two_crossing_ones_are_not() {
        let a = cylinder(0.1, 1.0, 24, 6);
        assert!(self_intersections(&a, 10).is_empty());
        let mut b = a.clone();
        let mut other = cylinder(0.1, 1.0, 24, 6);
        for p in &mut other.positions {
            *p = glam::Quat::from_rotation_z(std::f32::consts::FRAC_PI_2) * (*p - Vec3::Y * 0.5)
                + Vec3::Y * 0.5;
        }
        b.append(&other);
        assert!(!self_intersections(&b, 10).is_empty());
    }
}
