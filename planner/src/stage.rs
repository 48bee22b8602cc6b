//! Stage optimization, the paper's Section IV: [`beams`] (P6, hovering beams for one slot).

pub mod beams;
pub mod flying;
pub mod hovering;
pub mod schedule;
pub mod usv;

/// Extra clearance (m) the planner keeps from every obstacle's safety circle, so that the
/// simulated hull's tracking error (a few decimetres) does not cross it.
pub const OBSTACLE_BUFFER: f64 = 0.5;
