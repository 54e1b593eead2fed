//! Core integration tests (no Bevy): one binary, a module per area.

mod body;
mod cardigan;
mod cli;
mod collection;
mod data;
mod decompose;
mod design;
mod drape;
mod fuzz;
#[cfg(feature = "rig")]
#[path = "../support/grbl.rs"]
mod grbl_sim;
mod house;
mod io;
mod measure;
mod morph;
mod photo;
#[path = "../support/photos.rs"]
mod photos;
mod pose;
mod redress;
#[cfg(feature = "rig")]
mod rig;
#[path = "../support/rng.rs"]
mod rng;
mod scan;
mod transfer;
mod web;
