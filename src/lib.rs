//! hakka-museum: a navigable 3D virtual museum of Hakka cardigans (客家大襟衫).
//!
//! The core (`geom`, `body`, `garment`, `collection`) has no Bevy in it; the museum app is in
//! `app`, behind the default feature `app`. See ARCHITECTURE.md.

#[cfg(feature = "app")]
pub mod app;
pub mod body;
pub mod collection;
pub mod fit;
pub mod garment;
pub mod geom;
pub mod job;
pub mod kiosk;
pub mod par;
pub mod picture;
pub mod scan;

pub use glam;

/// What the unit tests share: the pipeline tests' seeded stream, and a mesh's rim as exact
/// points.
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
}

// The pipeline binary's own copy of the stream; the unit tests read it rather than keep a second
// (`unit_f64` is the pipeline's alone).
#[cfg(test)]
#[allow(dead_code)]
#[path = "../tests/support/rng.rs"]
mod test_rng;
