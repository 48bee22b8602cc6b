//! The leader-follower baseline (the paper's Section VI): the UAV's path is planned first, on
//! its own, as a TSPN (Zeng et al. 2018): the same clusters, visited in the order that minimizes
//! the UAV's energy alone (eq. (cost) without its USV term, so ignoring the USV and the current),
//! hovering at the cluster centroids. Then the USV follows: P3 allocates the stage times and the
//! USV's stage end points with the UAV's hover points fixed, and every flying stage is P4 with the
//! UAV's trajectory fixed (straight legs at constant speed) and only the USV and the
//! communication power free; hovers are the same P5. Same beamforming, same verifier.
//!
//! The switches live where they act: `OrderOptions::usv_weight`, `RefineInput::fixed_hover` and
//! `FlyingStage::fixed_uav`; [`hover_plan`] and [`crate::baseline::plan_method`] set them.

use crate::hover::HoverPlan;
use crate::hover::cluster::cluster;
use crate::hover::plan::{HoverOptions, fixed_hover_plan};
use crate::hover::refine::RefineError;
use models::{CurrentField, Scenario};

/// The hover plan: Algorithm 1's clusters, in the order of least UAV energy (the UAV's TSPN:
/// no USV term, no current), held at their centroids.
pub fn hover_plan(
    scenario: &Scenario,
    current: &dyn CurrentField,
) -> Result<HoverPlan, RefineError> {
    let mut options = HoverOptions::default();
    options.order.usv_weight = 0.0;
    let clustering = cluster(&scenario.params, &scenario.targets, &options.cluster);
    fixed_hover_plan(scenario, current, &options, clustering)
}
