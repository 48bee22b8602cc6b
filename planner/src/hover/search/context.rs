//! What every step of the search reads: the scenario and its current, the hover and search
//! options, where progress goes, and the instants the candidates' timing counts from. One
//! value passed down, so that the steps' signatures name only what they add.

use crate::hover::plan::HoverOptions;
use crate::progress::Progress;
use models::{CurrentField, Scenario, SearchOptions};
use std::time::Instant;

/// The search's inputs, shared by its steps.
#[derive(Clone, Copy)]
pub(super) struct Context<'a> {
    /// The scenario planned.
    pub scenario: &'a Scenario,
    /// The current the plans are made under.
    pub current: &'a (dyn CurrentField + Sync),
    /// Algorithm 1's, the orders' and P3's options.
    pub options: &'a HoverOptions,
    /// The search's tuned numbers (`[planner.search]`).
    pub search: &'a SearchOptions,
    /// Where each step reports its phase.
    pub progress: &'a dyn Progress,
    /// When the search started (the candidates' clustering time counts from it).
    pub started: Instant,
    /// When the family was clustered (their ordering time counts from it).
    pub clustered: Instant,
}
