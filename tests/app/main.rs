//! App integration tests: headless `App`s with `MinimalPlugins` and the plugins under test, and
//! a real rendered frame through lavapipe under Xvfb.

mod common;
mod curator;
mod exhibits;
#[cfg(feature = "rig")]
#[path = "../support/grbl.rs"]
mod grbl_sim;
mod kiosk;
#[path = "../support/photos.rs"]
mod photos;
mod scanner;
mod shot;
mod try_on;
