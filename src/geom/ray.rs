//! Where a ray first meets a mesh (Möller–Trumbore over every triangle: a click on an exhibit
//! asks this once, so no acceleration structure is kept for it).

use super::mesh::TriMesh;
use glam::Vec3;

/// The first hit of the ray `origin + t·dir` (t > 0) on `mesh`: (t, triangle, point). Both
/// sides of a triangle count (cloth is seen from inside and out).
pub fn first_hit(mesh: &TriMesh, origin: Vec3, dir: Vec3) -> Option<(f32, u32, Vec3)> {
    let mut best: Option<(f32, u32)> = None;
    for (f, t) in mesh.triangles.iter().enumerate() {
        let [a, b, c] = t.map(|v| mesh.positions[v as usize]);
        if let Some(t) = ray_triangle(origin, dir, a, b, c)
            && t > 1e-6
            && best.is_none_or(|b| t < b.0)
        {
            best = Some((t, f as u32));
        }
    }
    best.map(|(t, f)| (t, f, origin + dir * t))
}

/// Where the line `origin + t·dir` meets triangle (a, b, c), as t (either sign; Möller–Trumbore);
/// `None` when it misses or runs parallel.
pub fn ray_triangle(origin: Vec3, dir: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Option<f32> {
    let (e1, e2) = (b - a, c - a);
    let p = dir.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-12 {
        return None;
    }
    let inv = 1.0 / det;
    let s = origin - a;
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = dir.dot(q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    Some(e2.dot(q) * inv)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::primitives::cylinder;

    /// A ray through a cylinder's axis meets its near wall at the radius, from any side.
    #[test]
    fn a_ray_meets_the_near_wall_of_a_cylinder() {
        let c = cylinder(0.2, 1.0, 256, 8);
        let bb = c.bounding_box();
        let mid = bb.center().y;
        for k in 0..8 {
            let a = k as f32 * 0.7;
            let dir = Vec3::new(a.cos(), 0.0, a.sin());
            let origin = Vec3::new(0.0, mid, 0.0) - dir * 2.0;
            let (t, _, p) = first_hit(&c, origin, dir).expect("a hit");
            // The polygon's wall lies between the inscribed and the given radius.
            let r = Vec3::new(p.x, 0.0, p.z).length();
            assert!(r <= 0.2 + 1e-5 && r >= 0.2 * (std::f32::consts::PI / 256.0).cos() - 1e-5);
            assert!((t - (2.0 - r)).abs() < 1e-4);
        }
        // Pointing away: nothing.
        assert!(first_hit(&c, Vec3::new(0.0, mid, 3.0), Vec3::Z).is_none());
    }
}
