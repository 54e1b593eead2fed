//! Bodies: the parametric mannequin, sizes from ANSUR II, girths of a body mesh.
//! Knows nothing of garments.

pub mod arm;
pub mod chart;
pub mod girth;
pub mod measure;
pub mod morph;
pub mod parametric;
pub mod pose;
pub mod resize;
pub mod segment;
pub mod sizes;

pub use parametric::{BodyParams, BodyShape, GeneratedBody, generate_body};
pub use sizes::{Sex, Size};
