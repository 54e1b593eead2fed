//! The scanner's core (no Bevy): depth frames and their cameras (`depth`), the bilateral filter
//! (`filter`), the frame sources (TUM RGB-D and Redwood recordings, the simulated turntable
//! `sim`, the live rig), registration and TSDF fusion into a mesh (`pipeline`, `tsdf`), recording
//! frames as they come (`recording`), and the turntable's grbl codec (`grbl`), serial transport
//! (`rig`) and motor panel state (`turntable`).

pub mod depth;
pub mod filter;
pub mod grbl;
pub mod pipeline;
pub mod recording;
pub mod rig;
pub mod sim;
pub mod sources;
pub mod tsdf;
pub mod turntable;
