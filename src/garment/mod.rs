//! Garments: the procedural Hakka cardigan. Knows nothing of bodies beyond the shape it is
//! given to dress.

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
