//! The sequential-access baseline (Khalili et al. 2024, as the paper's Section VI sets it up):
//! the UAV hovers directly above every target, one target per hover point, so every sensing
//! distance is the altitude H (the worst case `E = K` of Algorithm 1). The order is the same
//! exact Bi-TSPN, the time allocation the same P3 (with the hover points held fixed), and the
//! stages the same P4/P5, so only the hover-point choice differs from the proposed method.

use crate::hover::HoverPlan;
use crate::hover::cluster::one_per_target;
use crate::hover::plan::{HoverOptions, fixed_hover_plan};
use crate::hover::refine::RefineError;
use models::{CurrentField, Scenario};

/// The hover plan: one hover point straight above every target, held there.
pub fn hover_plan(
    scenario: &Scenario,
    current: &dyn CurrentField,
) -> Result<HoverPlan, RefineError> {
    let clustering = one_per_target(&scenario.targets);
    fixed_hover_plan(scenario, current, &HoverOptions::default(), clustering)
}
