//! Cutting a mesh open along a curve on its surface (`cut_along_polyline` for a line of points
//! drawn on it, `split_by_plane` for a plane): the zero set of a per-vertex signed field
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
    let mv: Vec<bool> = mesh.positions.iter().map(|&p| mask(p)).collect();
    let (out, sides, _) = split_along_masked(mesh, h, &mv, gap);
    (out, sides)
}

/// As `split_along_sided`, with the mask given per vertex, and each output face's source face.
pub fn split_along_masked(
    mesh: &TriMesh,
    h: impl Fn(Vec3) -> f32,
    mv: &[bool],
    gap: f32,
) -> (TriMesh, Vec<bool>, Vec<u32>) {
    let hv: Vec<f32> = mesh.positions.iter().map(|&p| h(p)).collect();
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
    // Where each source face's output faces start (they come in source order).
    let mut first: Vec<u32> = Vec::with_capacity(mesh.triangles.len() + 1);
    for (f, t) in mesh.triangles.iter().enumerate() {
        first.push(triangles.len() as u32);
        let mut cuts = [0usize; 3];
        let mut n_cuts = 0;
        for k in 0..3 {
            if is_cut(t[k], t[(k + 1) % 3]) {
                cuts[n_cuts] = k;
                n_cuts += 1;
            }
        }
        let mut emit = |tri: [u32; 3], positive: bool| {
            triangles.push(tri);
            face_of.push(f as u32);
            sides.push(positive);
        };
        match n_cuts {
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
    first.push(triangles.len() as u32);
    out.triangles = triangles;
    out.groups = mesh
        .groups
        .iter()
        .map(|g| FaceGroup {
            name: g.name.clone(),
            faces: g
                .faces
                .iter()
                .flat_map(|&f| first[f as usize]..first[f as usize + 1])
                .collect(),
        })
        .collect();
    (out, sides, face_of)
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

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum CutError {
    #[error("a cutting line needs at least two points (got {0})")]
    TooFewPoints(usize),
    #[error("point {index} of the cutting line is not a number")]
    NotFinite { index: usize },
    #[error(
        "point {index} of the cutting line lies {distance_mm:.1} mm from the surface; the line must be drawn on the mesh"
    )]
    OffSurface { index: usize, distance_mm: f32 },
}

/// Cuts `mesh` open along a polyline drawn on its surface (`points`, closed into a ring when
/// `closed`). Each segment with the surface normal at its ends spans a cutting plane; near the
/// line (within two and a half of its longest edges, facing the same way), a vertex takes the signed distance to the plane of its
/// nearest segment, and the surface is split where that changes sign (`split_along_sided`, so
/// the line may pass through an edge, through a vertex or through two edges of a triangle). An
/// open line ends at its end points: the slit stops there. A closed ring, or a line from one
/// boundary to another, divides the mesh, whose pieces are then its connected components, with
/// coincident rims.
pub fn cut_along_polyline(
    mesh: &TriMesh,
    points: &[Vec3],
    closed: bool,
    gap: f32,
) -> Result<(TriMesh, Vec<bool>), CutError> {
    if points.len() < 2 {
        return Err(CutError::TooFewPoints(points.len()));
    }
    if let Some(index) = points.iter().position(|p| !p.is_finite()) {
        return Err(CutError::NotFinite { index });
    }
    let normals = mesh.compute_vertex_normals();
    // The surface normal at each point: that of the nearest vertex; the reach of the cut: two
    // and a half of the longest edges at those vertices, so every edge the line crosses is in it.
    let mut longest = vec![0.0f32; mesh.positions.len()];
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k] as usize, t[(k + 1) % 3] as usize);
            let l = mesh.positions[a].distance(mesh.positions[b]);
            longest[a] = longest[a].max(l);
            longest[b] = longest[b].max(l);
        }
    }
    let mut point_normals = Vec::with_capacity(points.len());
    let mut radius = 0.0f32;
    for (index, &p) in points.iter().enumerate() {
        let (v, d) = mesh
            .positions
            .iter()
            .enumerate()
            .map(|(i, &q)| (i, q.distance(p)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap_or((0, f32::INFINITY));
        if d > 2.0 * longest.get(v).copied().unwrap_or(0.0) {
            return Err(CutError::OffSurface {
                index,
                distance_mm: d * 1000.0,
            });
        }
        point_normals.push(normals[v]);
        radius = radius.max(2.5 * longest[v]);
    }
    let n = points.len();
    let segs: Vec<(Vec3, Vec3, Vec3, Vec3)> = (0..if closed { n } else { n - 1 })
        .map(|i| {
            let (a, b) = (points[i], points[(i + 1) % n]);
            let normal = (point_normals[i] + point_normals[(i + 1) % n]).normalize_or_zero();
            let side = (b - a).cross(normal).normalize_or_zero();
            (a, b, side, normal)
        })
        .filter(|s| s.2 != Vec3::ZERO)
        .collect();
    if segs.is_empty() {
        return Err(CutError::TooFewPoints(1));
    }
    let last = segs.len() - 1;
    // The nearest segment to q: (index, distance, parameter along it unclamped).
    let nearest = |q: Vec3| -> (usize, f32, f32) {
        let mut best = (0, f32::INFINITY, 0.0);
        for (i, &(a, b, _, _)) in segs.iter().enumerate() {
            let ab = b - a;
            let t = (q - a).dot(ab) / ab.length_squared().max(1e-20);
            let d = q.distance(a + ab * t.clamp(0.0, 1.0));
            if d < best.1 {
                best = (i, d, t);
            }
        }
        best
    };
    let h = |q: Vec3| {
        let (i, _, _) = nearest(q);
        (q - segs[i].0).dot(segs[i].2)
    };
    // Near the line, on its side of the surface (the far side of a thin part may be as near),
    // and not past the ends of an open line.
    let mask: Vec<bool> = mesh
        .positions
        .iter()
        .zip(&normals)
        .map(|(&q, &nq)| {
            let (i, d, t) = nearest(q);
            let past_end = !closed && ((i == 0 && t < 0.0) || (i == last && t > 1.0));
            d < radius && !past_end && nq.dot(segs[i].3) > 0.3
        })
        .collect();
    let (out, sides, _) = split_along_masked(mesh, h, &mask, gap);
    Ok((out, sides))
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
            let rim = crate::testing::rim_points;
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

    /// A ring drawn on a capped cylinder, between vertex rings and exactly through one: the
    /// cylinder falls into two pieces with coincident rims and no area lost.
    #[test]
    fn a_ring_drawn_on_a_cylinder_cuts_it_in_two() {
        let c = cylinder(0.1, 1.0, 36, 9);
        for y in [0.41f32, 1.0 / 3.0 * 1.0, 5.0 / 9.0] {
            let ring: Vec<Vec3> = (0..24)
                .map(|k| {
                    let th = std::f32::consts::TAU * k as f32 / 24.0;
                    // On the facets: the circle pulled in to the polygon's apothem.
                    let r = 0.1 * (std::f32::consts::PI / 36.0).cos();
                    Vec3::new(r * th.cos(), y, r * th.sin())
                })
                .collect();
            let (cut, _) = cut_along_polyline(&c, &ring, true, 0.0).unwrap();
            let pieces = cut.connected_components();
            assert_eq!(pieces.len(), 2, "y = {y}");
            assert!((cut.area() - c.area()).abs() < 1e-6);
            let r = validate(&cut);
            assert_eq!(r.non_manifold_edges, 0);
            assert_eq!(r.inconsistent_winding_edges, 0);
            let (lo, hi) = (cut.submesh(&pieces[0]), cut.submesh(&pieces[1]));
            let rim = crate::testing::rim_points;
            assert_eq!(rim(&lo), rim(&hi), "y = {y}: the rims coincide");
            // The rim follows the drawn ring: within 2 % of an edge of its height.
            for p in lo.boundary_loops().concat() {
                assert!((lo.positions[p as usize].y - y).abs() < 0.03 / 9.0 + 1e-6);
            }
        }
    }

    /// An open line down the side of a cylinder, starting and ending on the surface away from
    /// the caps, opens a slit: one piece, one new boundary loop, area unchanged.
    #[test]
    fn an_open_line_cuts_a_slit_that_ends_at_its_end_points() {
        let c = cylinder(0.1, 1.0, 36, 9);
        let r = 0.1 * (std::f32::consts::PI / 36.0).cos();
        // A slanted line through edges and faces.
        let line: Vec<Vec3> = (0..=20)
            .map(|k| {
                let t = k as f32 / 20.0;
                let th = 0.4 + 0.6 * t;
                Vec3::new(r * th.cos(), 0.2 + 0.6 * t, -r * th.sin())
            })
            .collect();
        let (cut, _) = cut_along_polyline(&c, &line, false, 0.002).unwrap();
        assert_eq!(cut.connected_components().len(), 1);
        let loops = cut.boundary_loops();
        assert_eq!(loops.len(), 1, "one slit");
        // The slit spans the line: its ends lie near the line's ends.
        let slit: Vec<Vec3> = loops[0]
            .iter()
            .map(|&v| cut.positions[v as usize])
            .collect();
        let (lo, hi) = slit
            .iter()
            .fold((f32::MAX, f32::MIN), |(a, b), p| (a.min(p.y), b.max(p.y)));
        assert!(
            (lo - 0.2).abs() < 0.12 && (hi - 0.8).abs() < 0.12,
            "{lo} {hi}"
        );
        // Drawn 2 mm apart, the lips give up at most the slit's length (0.6 m) times the gap.
        let lost = c.area() - cut.area();
        assert!(lost > 0.0 && lost < 0.65 * 0.002, "{lost}");
        assert_eq!(validate(&cut).non_manifold_edges, 0);
    }

    #[test]
    fn a_line_off_the_surface_is_refused_in_words() {
        let c = cylinder(0.1, 1.0, 36, 9);
        let e = cut_along_polyline(
            &c,
            &[Vec3::new(0.1, 0.5, 0.0), Vec3::new(0.5, 0.5, 0.0)],
            false,
            0.0,
        )
        .unwrap_err();
        assert!(matches!(e, CutError::OffSurface { index: 1, .. }));
        assert!(e.to_string().contains("drawn on the mesh"));
        assert_eq!(
            cut_along_polyline(&c, &[Vec3::NAN, Vec3::ZERO], false, 0.0).unwrap_err(),
            CutError::NotFinite { index: 0 }
        );
    }
}
