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
