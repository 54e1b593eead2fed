//! Garments: the procedural Hakka cardigan (`cardigan`), a garment cut into its patches with
//! their seams and flattened pattern pieces (`decompose`, `neckline`, `pattern`), a garment made
//! from two photos (`photo`) and one drawn on a body (`design`). Knows nothing of bodies beyond
//! the parametric shape the cardigan is cut round.

pub mod cardigan;

pub use cardigan::{
    CardiganStyle, Collar, Colour, GeneratedCardigan, Length, generate_cardigan,
    generate_cardigan_at,
};
pub mod decompose;
pub mod design;
mod neckline;
pub mod pattern;
pub mod photo;
