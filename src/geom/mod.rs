//! The geometry core: meshes, validation, import/export, implicit surfaces, slicing, clipping
//! and inside tests. Knows nothing of bodies or garments, and nothing of Bevy.

pub mod bvh;
pub mod clip;
pub mod cut;
pub mod flatten;
pub mod icp;
pub mod inside;
pub mod intersect;
pub mod io;
pub mod kdtree;
pub mod laplacian;
pub mod marching;
pub mod mesh;
pub mod primitives;
pub mod ray;
pub mod sdf;
pub mod slice;
pub mod smooth;
pub mod sparse;
pub mod validate;
pub mod wide;

pub use mesh::{Aabb, FaceGroup, TriMesh};

/// Hash maps and sets for the hot loops (keys are vertex indices, edges, coordinate bits):
/// foldhash's fast hasher with a fixed seed, so the same iteration order every run, rather
/// than SipHash.
pub type FastMap<K, V> = std::collections::HashMap<K, V, foldhash::fast::FixedState>;
pub type FastSet<K> = std::collections::HashSet<K, foldhash::fast::FixedState>;
pub use validate::{ValidMesh, ValidationError, ValidationReport, validate};
