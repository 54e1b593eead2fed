//! Cutting a mesh open along a curve on its surface: the zero set of a per-vertex signed field
//! `h`, where `mask` allows it. Every mask-allowed edge whose ends lie on opposite sides gets a
//! crossing point (found by bisection on `h`) in two copies, one for each side, so the surface
//! parts there; a triangle with one cut edge only is split at its far corner, which becomes the
//! tip of the slit. The copies may be drawn apart by `gap` (m) along the surface, so the opening
//! can be seen. Seed 000 §4.2 and seed 001 Fig. 9 split triangles the same three ways (a line
//! through an edge, through a vertex, through two edges); vertices exactly on the curve count as
//! positive, which folds the through-a-vertex case into the others.

use super::mesh::{FaceGroup, TriMesh, edge_key};
use super::sdf::bisect_crossing;
use glam::{Vec2, Vec3};
use std::collections::HashMap;

pub fn split_along(
    mesh: &TriMesh,
    h: impl Fn(Vec3) -> f32,
    mask: impl Fn(Vec3) -> bool,
    gap: f32,
) -> TriMesh {
    split_along_sided(mesh, h, mask, gap).0
}

/// As `split_along`, with each output triangle's side (true: `h >= 0`).
pub fn split_along_sided(
    mesh: &TriMesh,
    h: impl Fn(Vec3) -> f32,
    mask: impl Fn(Vec3) -> bool,
    gap: f32,
) -> (TriMesh, Vec<bool>) {
    let hv: Vec<f32> = mesh.positions.iter().map(|&p| h(p)).collect();
    let mv: Vec<bool> = mesh.positions.iter().map(|&p| mask(p)).collect();
    let pos = |v: u32| hv[v as usize] >= 0.0;
    let is_cut = |a: u32, b: u32| pos(a) != pos(b) && mv[a as usize] && mv[b as usize];
    let mut out = mesh.clone();
    out.normals = None;
    let mut copies: HashMap<(u32, u32), [u32; 2]> = HashMap::new();
    let mut crossing = |a: u32, b: u32, out: &mut TriMesh| -> [u32; 2] {
        *copies.entry(edge_key(a, b)).or_insert_with(|| {
            let (lo, hi) = if pos(a) { (b, a) } else { (a, b) };
            let (pa, pb) = (mesh.positions[lo as usize], mesh.positions[hi as usize]);
            let t = bisect_crossing(&h, pa, pb);
            let p = pa.lerp(pb, t);
            // Apart along the edge: each copy moves towards its own side.
            // Never past a third of the way to either end, so no triangle folds over.
            let len = (pb - pa).length();
            let dir = (pb - pa).normalize_or_zero();
            let base = out.positions.len() as u32;
            if gap > 0.0 {
                out.positions.push(p - dir * (0.5 * gap).min(t * len / 3.0)); // negative side
                out.positions
                    .push(p + dir * (0.5 * gap).min((1.0 - t) * len / 3.0)); // positive side
            } else {
                out.positions.extend([p, p]);
            }
            if let Some(uv) = out.uvs.as_mut() {
                let src = mesh.uvs.as_ref().expect("uvs");
                let u = src[lo as usize].lerp(src[hi as usize], t);
                uv.push(u);
                uv.push(u);
            }
            [base, base + 1]
        })
    };
    let side = |positive: bool| positive as usize;
    let mut triangles: Vec<[u32; 3]> = Vec::with_capacity(mesh.triangles.len() + 64);
    let mut face_of: Vec<u32> = Vec::with_capacity(mesh.triangles.len() + 64);
    let mut sides: Vec<bool> = Vec::with_capacity(mesh.triangles.len() + 64);
    for (f, t) in mesh.triangles.iter().enumerate() {
        let cuts: Vec<usize> = (0..3).filter(|&k| is_cut(t[k], t[(k + 1) % 3])).collect();
        let mut emit = |tri: [u32; 3], positive: bool| {
            triangles.push(tri);
            face_of.push(f as u32);
            sides.push(positive);
        };
        match cuts.len() {
            2 => {
                let odd = (0..3)
                    .find(|&i| pos(t[i]) != pos(t[(i + 1) % 3]) && pos(t[i]) != pos(t[(i + 2) % 3]))
                    .unwrap_or(0);
                let (a, b, c) = (t[odd], t[(odd + 1) % 3], t[(odd + 2) % 3]);
                let ab = crossing(a, b, &mut out);
                let ac = crossing(a, c, &mut out);
                let (sa, sb) = (side(pos(a)), side(pos(b)));
                emit([a, ab[sa], ac[sa]], pos(a));
                emit([ab[sb], b, c], pos(b));
                emit([ab[sb], c, ac[sb]], pos(b));
            }
            1 => {
                let k = cuts[0];
                let (a, b, c) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
                let x = crossing(a, b, &mut out);
                emit([a, x[side(pos(a))], c], pos(a));
                emit([x[side(pos(b))], b, c], pos(b));
            }
            _ => emit(*t, pos(t[0])),
        }
    }
    let mut new_faces: Vec<Vec<u32>> = vec![Vec::new(); mesh.triangles.len()];
    for (i, &f) in face_of.iter().enumerate() {
        new_faces[f as usize].push(i as u32);
    }
    out.triangles = triangles;
    out.groups = mesh
        .groups
        .iter()
        .map(|g| FaceGroup {
            name: g.name.clone(),
            faces: g
                .faces
                .iter()
                .flat_map(|&f| new_faces[f as usize].iter().copied())
                .collect(),
        })
        .collect();
    (out, sides)
}

/// Splits `mesh` by `plane` into the part on its negative side and the part on its positive side;
/// the two cut rims have coincident vertices (positions bit-identical), so the halves fit back
/// together exactly.
pub fn split_by_plane(mesh: &TriMesh, plane: &crate::geom::slice::Plane) -> (TriMesh, TriMesh) {
    let (cut, sides) = split_along_sided(mesh, |p| plane.distance(p), |_| true, 0.0);
    let (mut neg, mut pos) = (Vec::new(), Vec::new());
    for (f, &positive) in sides.iter().enumerate() {
        if positive {
            pos.push(f as u32)
        } else {
            neg.push(f as u32)
        }
    }
    (
        crate::geom::clip::keep_faces(&cut, &neg),
        crate::geom::clip::keep_faces(&cut, &pos),
    )
}

/// Signed distance in 2D from `q` to an open polyline: positive to the left of its direction.
pub fn signed_distance_to_polyline(path: &[Vec2], q: Vec2) -> f32 {
    let mut best = (f32::INFINITY, 1.0f32);
    for w in path.windows(2) {
        let (a, b) = (w[0], w[1]);
        let ab = b - a;
        let t = ((q - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0);
        let d = (q - (a + ab * t)).length();
        if d < best.0 {
            let s = ab.perp_dot(q - a);
            best = (d, if s >= 0.0 { 1.0 } else { -1.0 });
        }
    }
    best.0 * best.1
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::primitives::cylinder;
    use crate::geom::validate::validate;

    #[test]
    fn a_plane_splits_a_cylinder_into_halves_that_fit() {
        use crate::geom::slice::Plane;
        let c = cylinder(0.1, 1.0, 36, 9);
        // Through vertices (y = 1/3 is a ring), through edges, and tilted through both.
        for plane in [
            Plane::horizontal(1.0 / 3.0),
            Plane::horizontal(0.41),
            Plane {
                origin: Vec3::new(0.0, 0.5, 0.0),
                normal: Vec3::new(0.3, 1.0, 0.2).normalize(),
            },
        ] {
            let (lo, hi) = split_by_plane(&c, &plane);
            assert!((lo.area() + hi.area() - c.area()).abs() < 1e-9);
            let rim = |m: &TriMesh| {
                let mut v: Vec<[u32; 3]> = m
                    .boundary_loops()
                    .concat()
                    .iter()
                    .map(|&i| m.positions[i as usize].to_array().map(f32::to_bits))
                    .collect();
                v.sort_unstable();
                v
            };
            assert_eq!(rim(&lo), rim(&hi), "the rims coincide");
            assert_eq!(lo.boundary_loops().len(), 1);
            // A vertex on the plane counts as above: the cut passes just below it.
            assert!(lo.positions.iter().all(|&p| plane.distance(p) <= 1e-6));
            assert!(
                hi.positions
                    .iter()
                    .all(|&p| plane.distance(p) >= -0.03 * 1.0 / 9.0)
            );
        }
    }

    #[test]
    fn a_slit_down_a_cylinder_opens_it_into_one_boundary() {
        let c = cylinder(0.1, 1.0, 36, 9);
        // Cut along the line x > 0, z = 0 (the seam at angle 0), from top to bottom.
        let cut = split_along(
            &c,
            |p| p.z,
            |p| p.x > 0.02 && p.y > 1e-4 && p.y < 1.0 - 1e-4,
            0.0,
        );
        let r = validate(&cut);
        assert_eq!(r.non_manifold_edges, 0);
        assert!(r.boundary_edges >= 2 * 9, "{r:?}");
        assert!((cut.area() - c.area()).abs() < 1e-9);
        assert_eq!(r.inconsistent_winding_edges, 0);
    }
}
