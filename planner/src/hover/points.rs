//! The hover plan's types: the hover points in visiting order, and the plan that Section III
//! hands to the stages (shared by selection, the P6 probe, the stages and `plan.json`).

use super::cluster::Clustering;
use super::order::Order;
use super::refine::{RefineReport, Refined};
use nalgebra::Vector2;
use serde::Serialize;

/// One hover point of the plan, in visiting order.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HoverPoint {
    /// Refined UAV hover position `q_e` (m).
    pub position: Vector2<f64>,
    /// The cluster centroid it was refined from (m).
    pub centroid: Vector2<f64>,
    /// Targets sensed from here (scenario indices).
    pub targets: Vec<usize>,
    /// Whole hover slots.
    pub hover_slots: usize,
    /// USV position when the hover starts, `b^f_e` (m).
    pub usv_arrive: Vector2<f64>,
    /// USV position when the hover ends, `b^h_e` (m).
    pub usv_leave: Vector2<f64>,
}

/// Wall-clock time of each step (ms).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct HoverTiming {
    /// Algorithm 1.
    pub cluster: f64,
    /// Cost matrix and sequence.
    pub order: f64,
    /// P3.
    pub refine: f64,
}

/// Output of hover-point selection (Section III).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HoverPlan {
    /// Hover points in visiting order.
    pub points: Vec<HoverPoint>,
    /// Whole flying slots per leg (E + 1; leg e ends at hover point e, the last at the end).
    pub flying_slots: Vec<usize>,
    /// UAV path length per leg (m).
    pub path_length: Vec<f64>,
    /// Energy estimate χ_Δ (J) at the rounded durations (eq. (chi_Delta), with the radiated
    /// power of A.I/A.II).
    pub estimated_energy_j: f64,
    /// The clustering.
    pub clustering: Clustering,
    /// The visiting order (cost matrix, sequence).
    pub order: Order,
    /// P3's continuous solution, before rounding.
    pub refined: Refined,
    /// P3's iteration report.
    pub refine: RefineReport,
    /// Stand-off radius per hover point (m), see [`super::standoff`].
    pub standoff: Vec<f64>,
    /// Solve times.
    pub timing_ms: HoverTiming,
}

impl HoverPlan {
    /// Total mission slots.
    pub fn total_slots(&self) -> usize {
        self.flying_slots.iter().sum::<usize>()
            + self.points.iter().map(|p| p.hover_slots).sum::<usize>()
    }

    /// First and last slot (1-based, inclusive) of each hover, in visiting order.
    pub fn hover_slot_ranges(&self) -> Vec<(usize, usize)> {
        let mut n = 0;
        let mut out = Vec::with_capacity(self.points.len());
        for (e, p) in self.points.iter().enumerate() {
            n += self.flying_slots[e];
            out.push((n + 1, n + p.hover_slots));
            n += p.hover_slots;
        }
        out
    }
}
