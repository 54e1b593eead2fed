//! hakka-museum: a navigable 3D virtual museum of Hakka cardigans (客家大襟衫).
//!
//! The core has no Bevy in it: `geom` (meshes, slicing, ICP, flattening, distances, file formats),
//! `body` (parametric and MakeHuman bodies, measurement, segmentation, posing), `garment` (the
//! cardigan generator, decomposition, patterns, photos, design), `fit` (sizing, placing, sewing,
//! recovery, the drape, the try-on), `scan` (depth frames to a fused mesh, the turntable rig),
//! `collection` (exhibits on disk), `hall` (the hall's plan), `web` (the static site), `job`
//! (steppable work and work off the frame). The museum app is in `app`, behind the default
//! feature `app`. ARCHITECTURE.md has the map ("where is X").

#[cfg(feature = "app")]
pub mod app;
pub mod body;
pub mod clock;
pub mod collection;
pub mod fit;
pub mod garment;
pub mod geom;
pub mod hall;
pub mod job;
mod keys;
pub mod kiosk;
pub mod par;
pub mod picture;
pub mod scan;
pub mod web;

pub use glam;

/// What the unit tests share: the pipeline tests' seeded stream, a mesh's rim as exact points,
/// a grid and a cut made by hand.
#[cfg(test)]
pub(crate) mod testing {
    pub use super::test_rng::Xorshift;

    /// The points of `m`'s boundary loops as their coordinates' bits, sorted: two meshes whose
    /// rims coincide exactly give the same list.
    pub fn rim_points(m: &crate::geom::TriMesh) -> Vec<[u32; 3]> {
        let mut p: Vec<[u32; 3]> = m
            .boundary_loops()
            .concat()
            .iter()
            .map(|&v| m.positions[v as usize].to_array().map(f32::to_bits))
            .collect();
        p.sort_unstable();
        p
    }

    /// A unit sphere, latitude by longitude: a pole at +Y, `rings - 1` rings of `sides` vertices
    /// (ring `r` at `r / rings` of the way to the other pole), the pole at −Y; outward faces.
    pub fn uv_sphere(rings: usize, sides: usize) -> crate::geom::TriMesh {
        use glam::Vec3;
        let mut pos = vec![Vec3::Y];
        for r in 1..rings {
            let t = std::f32::consts::PI * r as f32 / rings as f32;
            for s in 0..sides {
                let a = std::f32::consts::TAU * s as f32 / sides as f32;
                pos.push(Vec3::new(t.sin() * a.cos(), t.cos(), t.sin() * a.sin()));
            }
        }
        pos.push(-Vec3::Y);
        let at = |r: usize, s: usize| (1 + (r - 1) * sides + s % sides) as u32;
        let last = pos.len() as u32 - 1;
        let mut tris = Vec::new();
        for s in 0..sides {
            tris.push([0, at(1, s + 1), at(1, s)]);
            tris.push([last, at(rings - 1, s), at(rings - 1, s + 1)]);
        }
        for r in 1..rings - 1 {
            for s in 0..sides {
                tris.push([at(r, s), at(r, s + 1), at(r + 1, s + 1)]);
                tris.push([at(r, s), at(r + 1, s + 1), at(r + 1, s)]);
            }
        }
        crate::geom::TriMesh::new(pos, tris)
    }

    /// A flat grid of `cols` × `rows` squares of 1 cm in the plane z = `z`, its columns from
    /// x = `x0` cm: vertices row by row, `y * (cols + 1) + x`, and each square's two triangles
    /// in turn, row by row ([v, v + 1, v + cols + 2] and [v, v + cols + 2, v + cols + 1]).
    pub fn grid_cm(x0: u32, cols: u32, rows: u32, z: f32) -> crate::geom::TriMesh {
        let mut m = crate::geom::TriMesh::default();
        for y in 0..=rows {
            for x in 0..=cols {
                m.positions
                    .push(glam::Vec3::new((x0 + x) as f32 * 0.01, y as f32 * 0.01, z));
            }
        }
        let id = |x: u32, y: u32| y * (cols + 1) + x;
        for y in 0..rows {
            for x in 0..cols {
                m.triangles.push([id(x, y), id(x + 1, y), id(x + 1, y + 1)]);
                m.triangles.push([id(x, y), id(x + 1, y + 1), id(x, y + 1)]);
            }
        }
        m
    }

    /// Cut apart as `split_along_masked` leaves a cut: the faces `inside` takes get their own
    /// copy (at the same position) of each vertex `may` takes that they share with the other
    /// faces. Returns (vertex, copy) pairs, in vertex order.
    pub fn cut_apart(
        m: &mut crate::geom::TriMesh,
        inside: impl Fn(usize) -> bool,
        may: impl Fn(u32) -> bool,
    ) -> Vec<(u32, u32)> {
        let n = m.positions.len();
        let (mut by_inside, mut by_outside) = (vec![false; n], vec![false; n]);
        for (f, t) in m.triangles.iter().enumerate() {
            let side = if inside(f) {
                &mut by_inside
            } else {
                &mut by_outside
            };
            for &v in t {
                side[v as usize] = true;
            }
        }
        let mut copy = vec![u32::MAX; n];
        let mut pairs = Vec::new();
        for v in 0..n {
            if by_inside[v] && by_outside[v] && may(v as u32) {
                copy[v] = m.positions.len() as u32;
                m.positions.push(m.positions[v]);
                pairs.push((v as u32, copy[v]));
            }
        }
        for f in 0..m.triangles.len() {
            if inside(f) {
                for c in m.triangles[f].iter_mut() {
                    if copy[*c as usize] != u32::MAX {
                        *c = copy[*c as usize];
                    }
                }
            }
        }
        pairs
    }
}

// The pipeline binary's own copy of the stream; the unit tests read it rather than keep a second
// (`unit_f64` is the pipeline's alone).
#[cfg(test)]
#[allow(dead_code)]
#[path = "../tests/support/rng.rs"]
mod test_rng;
