//! The geometry core: meshes, validation, import/export, implicit surfaces, slicing, clipping
//! and inside tests. Knows nothing of bodies or garments, and nothing of Bevy.

pub mod bvh;
pub mod clip;
pub mod cut;
pub mod flatten;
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
pub use validate::{ValidMesh, ValidationError, ValidationReport, validate};
