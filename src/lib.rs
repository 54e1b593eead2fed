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

/// What the unit tests share.
#[cfg(test)]
pub(crate) mod testing {
    /// Marsaglia's xorshift64: a seeded, repeatable stream for made-up test input.
    pub struct Xorshift(pub u64);

    impl Xorshift {
        pub fn next_u64(&mut self) -> u64 {
            let mut s = self.0;
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            self.0 = s;
            s
        }

        /// In [0, 1), from the top 24 bits.
        pub fn unit(&mut self) -> f32 {
            (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
        }
    }
}
