//! Fitting garments to bodies (seed 001 "Garment redressing", seed 000 §3.2), one file per
//! stage: [`size`] (does it fit?), [`place`] (on the shoulders, ICP of the yoke, settling),
//! [`sew`] (the seam pairs closed), [`recover`] (penetration recovery to the skin offset), and
//! [`redress`], the job that runs them in order and writes the report; then [`drape`], the
//! cloth simulation that lets the dressed garment settle under its own weight, in a [`fabric`]
//! read from data. Around them: a visitor's
//! [`try_on`] (an avatar to their size, then the redress), garments carried from one body to
//! another ([`transfer`]), layered dressing ([`layer`]), the gap map's groups ([`gap`]) and a
//! cardigan cut for a body read from a file ([`fit_to_mesh`]). ICP itself is geometry
//! (`geom::icp`).

pub mod contact;
pub mod drape;
pub mod fabric;
pub mod fit_to_mesh;
pub mod gap;
pub mod layer;
pub mod params;
pub mod place;
pub mod recover;
pub mod redress;
pub mod sew;
pub mod size;
pub mod transfer;
pub mod try_on;
