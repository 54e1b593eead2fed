//! Analytic test shapes with known answers: capped cylinders (girth 2nr·sin(π/n)) and boxes.

use super::mesh::TriMesh;
use glam::Vec3;

/// A closed, outward-wound cylinder around the Y axis from y = 0 to `height`, `sides` around and
/// `rings` bands along, capped with a centre vertex at each end.
pub fn cylinder(radius: f32, height: f32, sides: usize, rings: usize) -> TriMesh {
    elliptic_cylinder(radius, radius, height, sides, rings)
}

/// As `cylinder`, with semi-axes `a` along X and `b` along Z.
pub fn elliptic_cylinder(a: f32, b: f32, height: f32, sides: usize, rings: usize) -> TriMesh {
    let mut p = Vec::new();
    let mut t = Vec::new();
    for r in 0..=rings {
        let y = height * r as f32 / rings as f32;
        for s in 0..sides {
            let th = std::f32::consts::TAU * s as f32 / sides as f32;
            p.push(Vec3::new(a * th.cos(), y, -b * th.sin()));
        }
    }
    let id = |r: usize, s: usize| (r * sides + s % sides) as u32;
    for r in 0..rings {
        for s in 0..sides {
            // Counter-clockwise seen from outside: the angle runs clockwise seen from +Y here.
            t.push([id(r, s), id(r, s + 1), id(r + 1, s + 1)]);
            t.push([id(r, s), id(r + 1, s + 1), id(r + 1, s)]);
        }
    }
    let bottom = p.len() as u32;
    p.push(Vec3::ZERO);
    let top = p.len() as u32;
    p.push(Vec3::new(0.0, height, 0.0));
    for s in 0..sides {
        t.push([bottom, id(0, s + 1), id(0, s)]);
        t.push([top, id(rings, s), id(rings, s + 1)]);
    }
    TriMesh::new(p, t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::validate::validate;

    #[test]
    fn cylinder_is_closed_and_outward() {
        let c = cylinder(0.2, 1.0, 24, 3);
        let r = validate(&c);
        assert!(r.watertight, "{r:?}");
        assert!(c.signed_volume() > 0.0);
    }
}
