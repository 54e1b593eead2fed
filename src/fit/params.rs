//! The redress's parameters, read by every stage (`place`, `recover`) and by the job that runs
//! them (`redress`): one place, so no stage imports the job.

#[derive(Clone, Copy, Debug)]
pub struct RedressParams {
    /// Clearance (m) every garment vertex keeps from the skin.
    pub skin_offset: f32,
    /// Rings of neighbours round the moved vertices that follow them.
    pub rings: usize,
    pub icp_iterations: usize,
    /// At most this many rounds of penetration recovery (each pushes out what is still within
    /// the offset; six clear a dressed cardigan on every tested body).
    pub recovery_rounds: usize,
    /// A vertex is pushed to this many skin offsets, not exactly to it, so the harmonic
    /// spreading of its neighbours does not pull it back under; settling stops as far out.
    pub push_beyond: f32,
    /// ICP's correction of the shoulder placement is refused beyond this shift (m) or turn
    /// (degrees): larger means it paired cloth with the wrong skin.
    pub max_icp_shift: f64,
    pub max_icp_turn_deg: f64,
    /// Settling lowers the garment at most this many times (each by its smallest clearance).
    pub settle_rounds: usize,
    /// The garment already lies where it belongs on this body (carried over by
    /// `fit::transfer`): no placement, ICP or settling, straight on to sewing and recovery.
    pub keep_placement: bool,
}

impl Default for RedressParams {
    fn default() -> Self {
        RedressParams {
            skin_offset: 0.003,
            rings: 3,
            icp_iterations: 10,
            recovery_rounds: 6,
            push_beyond: 1.2,
            max_icp_shift: 0.04,
            max_icp_turn_deg: 8.0,
            settle_rounds: 6,
            keep_placement: false,
        }
    }
}
