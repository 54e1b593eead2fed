//! Core integration tests (no Bevy): one binary, a module per area.

mod body;
mod cardigan;
mod collection;
mod data;
mod io;
