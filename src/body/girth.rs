//! Girth of a body at a height: the closed slice loop around a given axis point, measured as a
//! tape would (the perimeter of its convex hull) beside the raw loop perimeter.

use crate::geom::mesh::TriMesh;
use crate::geom::slice::{Plane, slice};
use glam::{DVec2, Vec2};
use serde::Serialize;

#[derive(Clone, Copy, Debug, Serialize)]
pub struct Girth {
    /// Tape-measure girth: perimeter of the loop's convex hull (m).
    pub tape: f64,
    /// Perimeter of the loop itself (m).
    pub loop_perimeter: f64,
}

/// The girth of the closed loop at height `y` that encloses `axis` (x, z); `None` when no closed
/// loop there encloses it.
pub fn torso_girth_at(mesh: &TriMesh, y: f32, axis: Vec2) -> Option<Girth> {
    let plane = Plane::horizontal(y);
    let loops = slice(&mesh.positions, &mesh.triangles, &plane);
    // The 2D basis of a horizontal plane is (x, z): see `Plane::basis`.
    let q = DVec2::new(axis.x as f64, axis.y as f64);
    loops
        .iter()
        .filter(|l| l.closed && l.contains_2d(&plane, q))
        .map(|l| Girth {
            tape: l.hull_perimeter(&plane),
            loop_perimeter: l.perimeter(),
        })
        .min_by(|a, b| a.loop_perimeter.total_cmp(&b.loop_perimeter))
}
