//! Stage optimization, the paper's Section IV: [`beams`] (P6, hovering beams for one slot).

pub mod beams;
pub mod flying;
pub mod hovering;
pub mod schedule;
pub mod usv;
