//! Fitting garments to bodies (seed 001 "Garment redressing", seed 000 §3.2): ICP, the redress
//! job (sizing, positioning, sewing, penetration recovery), and a visitor's try-on (an avatar to
//! their size, then the redress).

pub mod gap;
pub mod icp;
pub mod layer;
pub mod redress;
pub mod transfer;
pub mod try_on;
