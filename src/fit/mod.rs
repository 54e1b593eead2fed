//! Fitting garments to bodies (seed 001 "Garment redressing", seed 000 §3.2): rigid positioning
//! by ICP so far; sizing, sewing and penetration recovery follow.

pub mod icp;
pub mod redress;
