//! Polygonising an implicit surface on a regular grid (marching cubes), watertight and manifold
//! by construction.
//!
//! Instead of the classic 256-case table, each cube's polygons are traced from its faces: on every
//! face the crossing points are joined so that each inside corner is cut off on its own (the
//! ambiguous face with two diagonal inside corners is separated), every face segment oriented
//! with the inside on its left seen from outside the cube. Two cubes sharing a face make the same
//! choice and traverse each segment in opposite directions, so the polygons meet edge to edge and
//! wind consistently; each polygon is fanned into triangles. Vertices live on grid edges and are
//! shared through per-axis edge tables. Inside is `f < 0`; triangles face towards `f > 0`.
//! A NaN value marks a point where the field is unknown (a voxel no depth frame saw): cubes
//! touching one make no polygons, so the surface ends there with a boundary.

use super::mesh::TriMesh;
use glam::{UVec3, Vec3};

/// A sampled scalar field on `dims` grid points from `origin` with spacing `step` (m).
pub struct Grid {
    pub origin: Vec3,
    pub step: f32,
    pub dims: UVec3,
    pub values: Vec<f32>,
}

impl Grid {
    /// Samples `f` over the box, padded by one cell so a surface inside the box closes.
    pub fn sample(min: Vec3, max: Vec3, step: f32, f: impl Fn(Vec3) -> f32) -> Grid {
        let origin = min - Vec3::splat(step);
        let dims = (((max - min) / step).ceil().as_uvec3()) + UVec3::splat(3);
        let mut values = Vec::with_capacity((dims.x * dims.y * dims.z) as usize);
        for k in 0..dims.z {
            for j in 0..dims.y {
                for i in 0..dims.x {
                    let v = f(origin + Vec3::new(i as f32, j as f32, k as f32) * step);
                    // No sample exactly on the surface: a zero would put a vertex on a grid
                    // point, shared by several edges, and make zero-area triangles.
                    values.push(if v == 0.0 { 1e-12 } else { v });
                }
            }
        }
        Grid {
            origin,
            step,
            dims,
            values,
        }
    }

    fn index(&self, i: u32, j: u32, k: u32) -> usize {
        ((k * self.dims.y + j) * self.dims.x + i) as usize
    }
}

/// The corners of a cube, bit 0 = +x, bit 1 = +y, bit 2 = +z.
fn corner_offset(c: usize) -> UVec3 {
    UVec3::new((c & 1) as u32, ((c >> 1) & 1) as u32, ((c >> 2) & 1) as u32)
}

/// The six faces, each as four corners counter-clockwise seen from outside the cube.
fn faces() -> [[usize; 4]; 6] {
    let mut out = [[0usize; 4]; 6];
    let mut n = 0;
    for axis in 0..3 {
        for side in 0..2 {
            let (mut b, mut c) = ((axis + 1) % 3, (axis + 2) % 3);
            if side == 0 {
                std::mem::swap(&mut b, &mut c);
            }
            let corner = |ub: usize, uc: usize| (side << axis) | (ub << b) | (uc << c);
            out[n] = [corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)];
            n += 1;
        }
    }
    out
}

/// Polygonises `grid`'s zero level set. `project` may move each new vertex (e.g. a Newton step
/// onto the exact surface); pass `|p| p` for none.
pub fn marching_cubes(grid: &Grid, project: impl Fn(Vec3) -> Vec3) -> TriMesh {
    let d = grid.dims;
    let npts = grid.values.len();
    let mut edge_vertex: [Vec<u32>; 3] = [
        vec![u32::MAX; npts],
        vec![u32::MAX; npts],
        vec![u32::MAX; npts],
    ];
    let mut positions: Vec<Vec3> = Vec::new();
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    let faces = faces();
    let mut next = [usize::MAX; 12 * 12];
    let mut vertex_of = |a: UVec3, b: UVec3, positions: &mut Vec<Vec3>| -> u32 {
        // The edge from grid point a to b (b = a + one axis step).
        let axis = if b.x != a.x {
            0
        } else if b.y != a.y {
            1
        } else {
            2
        };
        let ia = grid.index(a.x, a.y, a.z);
        let slot = &mut edge_vertex[axis][ia];
        if *slot == u32::MAX {
            let (fa, fb) = (grid.values[ia], grid.values[grid.index(b.x, b.y, b.z)]);
            let t = (fa / (fa - fb)).clamp(0.01, 0.99);
            let pa = grid.origin + a.as_vec3() * grid.step;
            let p = pa + (b.as_vec3() - a.as_vec3()) * grid.step * t;
            *slot = positions.len() as u32;
            positions.push(project(p));
        }
        *slot
    };
    // Edge ids within a cube: edge from corner c along axis `axis` is c * 3 + axis (c has bit 0).
    let edge_id = |c0: usize, c1: usize| -> usize {
        let (lo, hi) = if c0 < c1 { (c0, c1) } else { (c1, c0) };
        let axis = (hi ^ lo).trailing_zeros() as usize;
        lo * 3 + axis
    };
    for k in 0..d.z - 1 {
        for j in 0..d.y - 1 {
            for i in 0..d.x - 1 {
                let base = UVec3::new(i, j, k);
                let mut inside = [false; 8];
                let mut mask = 0u8;
                let mut unknown = false;
                for c in 0..8 {
                    let p = base + corner_offset(c);
                    let v = grid.values[grid.index(p.x, p.y, p.z)];
                    unknown |= v.is_nan();
                    inside[c] = v < 0.0;
                    mask |= (inside[c] as u8) << c;
                }
                // A cube with an unobserved corner (NaN: a scan's unseen voxel) is left open.
                if mask == 0 || mask == 255 || unknown {
                    continue;
                }
                // Face segments: from each exit edge (inside → outside going counter-clockwise)
                // to the entry edge found walking back over the inside corners.
                let mut seg_from: Vec<usize> = Vec::with_capacity(8);
                for f in &faces {
                    for s in 0..4 {
                        let (q, qn) = (f[s], f[(s + 1) % 4]);
                        if inside[q] && !inside[qn] {
                            let exit = edge_id(q, qn);
                            let mut back = s;
                            loop {
                                let prev = (back + 3) % 4;
                                if !inside[f[prev]] {
                                    let entry = edge_id(f[prev], f[back]);
                                    next[exit] = entry;
                                    seg_from.push(exit);
                                    break;
                                }
                                back = prev;
                            }
                        }
                    }
                }
                // Chain the segments into polygons and fan them (reversed: the rule above puts
                // the inside on the left, which faces the polygon inwards).
                let mut used = [false; 36];
                for &start in &seg_from {
                    if used[start] {
                        continue;
                    }
                    let mut poly: Vec<u32> = Vec::with_capacity(8);
                    let mut e = start;
                    loop {
                        used[e] = true;
                        let (c0, axis) = (e / 3, e % 3);
                        let a = base + corner_offset(c0);
                        let mut b = a;
                        b[axis] += 1;
                        poly.push(vertex_of(a, b, &mut positions));
                        e = next[e];
                        if e == start || used[e] {
                            break;
                        }
                    }
                    for t in 1..poly.len().saturating_sub(1) {
                        triangles.push([poly[0], poly[t + 1], poly[t]]);
                    }
                }
            }
        }
    }
    TriMesh::new(positions, triangles)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::validate::validate;

    #[test]
    fn sphere_is_watertight_outward_and_of_the_right_area() {
        let r = 0.3f32;
        let g = Grid::sample(Vec3::splat(-r), Vec3::splat(r), 0.02, |p| p.length() - r);
        let m = marching_cubes(&g, |p| p.normalize() * r);
        let rep = validate(&m);
        assert!(rep.watertight, "{rep:?}");
        assert_eq!(rep.components, 1);
        assert_eq!(rep.degenerate_triangles, 0);
        let exact = 4.0 * std::f64::consts::PI * (r as f64).powi(2);
        assert!(
            (m.area() - exact).abs() / exact < 0.01,
            "area {} vs {exact}",
            m.area()
        );
        assert!(m.signed_volume() > 0.0);
    }

    #[test]
    fn two_touching_blobs_stay_manifold() {
        // Two spheres whose gap is under a cell: ambiguous faces everywhere near the neck.
        let f = |p: Vec3| {
            (p - Vec3::X * 0.105)
                .length()
                .min((p + Vec3::X * 0.105).length())
                - 0.1
        };
        let g = Grid::sample(
            Vec3::new(-0.21, -0.1, -0.1),
            Vec3::new(0.21, 0.1, 0.1),
            0.013,
            f,
        );
        let rep = validate(&marching_cubes(&g, |p| p));
        assert!(rep.watertight, "{rep:?}");
    }
}
