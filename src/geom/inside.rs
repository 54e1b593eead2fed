//! Inside/outside of a closed mesh by ray parity: vertical rays (+Y) against the triangles
//! binned in a 2D grid over x–z. Independent of any signed-distance code, so tests can use it to
//! check that a garment keeps clear of a body. Each query casts three rays from slightly
//! different x–z points and takes the majority, so a ray grazing an edge cannot flip the answer.

use super::mesh::TriMesh;
use glam::{DVec2, Vec3};

pub struct InsideTest {
    /// Its own copy, so the structure can live beside the mesh it was built for.
    mesh: TriMesh,
    min: DVec2,
    cell: f64,
    nx: usize,
    nz: usize,
    bins: Vec<Vec<u32>>,
}

impl InsideTest {
    /// `mesh` should be closed; open meshes give parity answers that mean little.
    pub fn new(mesh: &TriMesh) -> InsideTest {
        let bb = mesh.bounding_box();
        let min = DVec2::new(bb.min.x as f64, bb.min.z as f64);
        let size = DVec2::new(bb.size().x as f64, bb.size().z as f64).max(DVec2::splat(1e-6));
        let target = (mesh.triangles.len() as f64 / 4.0).max(1.0);
        let cell = (size.x * size.y / target).sqrt().max(1e-6);
        let nx = ((size.x / cell).ceil() as usize).clamp(1, 4096);
        let nz = ((size.y / cell).ceil() as usize).clamp(1, 4096);
        let mut bins = vec![Vec::new(); nx * nz];
        let cell_of =
            |v: f64, lo: f64, n: usize| (((v - lo) / cell).floor().max(0.0) as usize).min(n - 1);
        for (f, t) in mesh.triangles.iter().enumerate() {
            let ps = t.map(|v| mesh.positions[v as usize]);
            let (x0, x1) = (
                ps.iter().map(|p| p.x).fold(f32::MAX, f32::min),
                ps.iter().map(|p| p.x).fold(f32::MIN, f32::max),
            );
            let (z0, z1) = (
                ps.iter().map(|p| p.z).fold(f32::MAX, f32::min),
                ps.iter().map(|p| p.z).fold(f32::MIN, f32::max),
            );
            for i in cell_of(x0 as f64, min.x, nx)..=cell_of(x1 as f64, min.x, nx) {
                for k in cell_of(z0 as f64, min.y, nz)..=cell_of(z1 as f64, min.y, nz) {
                    bins[k * nx + i].push(f as u32);
                }
            }
        }
        InsideTest {
            mesh: mesh.clone(),
            min,
            cell,
            nx,
            nz,
            bins,
        }
    }

    fn crossings_above(&self, q: Vec3, jitter: DVec2) -> usize {
        let qx = q.x as f64 + jitter.x;
        let qz = q.z as f64 + jitter.y;
        let i = ((qx - self.min.x) / self.cell).floor();
        let k = ((qz - self.min.y) / self.cell).floor();
        if i < 0.0 || k < 0.0 || i >= self.nx as f64 || k >= self.nz as f64 {
            return 0;
        }
        let mut count = 0;
        for &f in &self.bins[k as usize * self.nx + i as usize] {
            let t = self.mesh.triangles[f as usize];
            let [a, b, c] = t.map(|v| self.mesh.positions[v as usize].as_dvec3());
            let p = |v: glam::DVec3| DVec2::new(v.x - qx, v.z - qz);
            let (pa, pb, pc) = (p(a), p(b), p(c));
            let (w0, w1, w2) = (pb.perp_dot(pc), pc.perp_dot(pa), pa.perp_dot(pb));
            let inside = (w0 > 0.0 && w1 > 0.0 && w2 > 0.0) || (w0 < 0.0 && w1 < 0.0 && w2 < 0.0);
            if !inside {
                continue;
            }
            let s = w0 + w1 + w2;
            let y = (w0 * a.y + w1 * b.y + w2 * c.y) / s;
            if y > q.y as f64 {
                count += 1;
            }
        }
        count
    }

    pub fn is_inside(&self, q: Vec3) -> bool {
        let jitters = [
            DVec2::new(1.3e-7, 0.7e-7),
            DVec2::new(-0.9e-7, 1.1e-7),
            DVec2::new(0.4e-7, -1.7e-7),
        ];
        let votes = jitters
            .iter()
            .filter(|&&j| self.crossings_above(q, j) % 2 == 1)
            .count();
        votes >= 2
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::primitives::cylinder;

    #[test]
    fn cylinder_inside_and_outside() {
        let c = cylinder(0.2, 1.0, 40, 5);
        let t = InsideTest::new(&c);
        assert!(t.is_inside(Vec3::new(0.0, 0.5, 0.0)));
        assert!(t.is_inside(Vec3::new(0.19, 0.2, 0.0)));
        assert!(!t.is_inside(Vec3::new(0.21, 0.5, 0.0)));
        assert!(!t.is_inside(Vec3::new(0.0, 1.01, 0.0)));
        assert!(!t.is_inside(Vec3::new(0.0, -0.01, 0.0)));
        // A vertex of the mesh's own ring, exactly on an edge in projection.
        assert!(!t.is_inside(Vec3::new(0.0, 1.5, 0.0)));
    }
}
