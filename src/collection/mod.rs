//! The collection on disk: one folder per exhibit with `exhibit.ron` (the manifest) and
//! `garment.glb` (the cardigan dressed on its mannequin). Writes go to a temporary folder that is
//! renamed into place, so a crash or a kill never leaves a half-written exhibit; readers skip and
//! report anything they cannot read, so one broken exhibit never closes the hall.

pub mod builtin;
pub mod display;
pub mod import;
pub mod manifest;
pub mod store;

pub use manifest::{Exhibit, Measurements, Text};
pub use store::{
    LoadedCollection, LoadedExhibit, SkippedExhibit, StoreError, load_collection, recover,
    remove_exhibit, write_exhibit,
};
