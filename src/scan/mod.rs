//! The scanner's core (no Bevy): depth frames and their cameras, filtering, back-projection to
//! point clouds, and the frame sources (TUM RGB-D and Redwood readers so far).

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
