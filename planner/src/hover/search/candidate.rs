//! What the search's steps produce and compare: a refined [`Candidate`], the key that makes
//! two the same ([`CandidateKey`]), one P3 run's [`Refinement`], and a probed candidate's
//! figure (P3's estimate plus the hover slots the P6 probe adds, [`probed_figure`]), by which
//! steps 4 and 5 decide what to refine more.

use crate::hover::plan::{HoverOptions, Prepared};
use crate::hover::points::HoverPlan;
use crate::hover::probe::probed_figure;
use crate::hover::refine::RefineError;

/// A refined candidate hover plan and how it was made.
#[derive(Debug, Clone)]
pub struct Candidate {
    /// What the candidate is, for reports.
    pub label: String,
    /// Its hover plan (P3 converged).
    pub hover: HoverPlan,
    /// Whether its hover points were held at their starts.
    pub held: bool,
    /// The slots the P6 probe adds to each hover
    /// ([`crate::hover::probe::probe_extra_slots`], in full), where the search probed it.
    pub probe: Option<Vec<Option<usize>>>,
}

/// What makes two refined candidates the same (the search keeps the first of each).
#[derive(Debug, Clone, PartialEq)]
pub(super) struct CandidateKey {
    /// The hover points' target sets, in visiting order.
    pub targets: Vec<Vec<usize>>,
    /// Whether a single target's point was started aside, with the USV under the UAV.
    pub aside: bool,
    /// Whether the hover points were held at their starts.
    pub held: bool,
    /// The radius (m, as bits) the points were kept within, if any.
    pub radius: Option<u64>,
    /// Whether P3 was given P6's hover lengths at its start.
    pub probed: bool,
    /// The stand-off cap (m, as bits), if any.
    pub standoff_cap: Option<u64>,
    /// Whether P3 ran again with P6's hover lengths at its solution (step 5).
    pub again: bool,
}

/// One P3 refinement of the search: its key, the candidate (or why P3 failed) and what P3 was
/// given, for step 5.
pub(super) struct Refinement {
    pub key: CandidateKey,
    pub result: Result<Candidate, RefineError>,
    pub prepared: Option<(Prepared, HoverOptions)>,
}

/// What step 3 and step 4 refine for one job: the structure as it is, then under every binding
/// stand-off cap.
pub(super) type Refined = Vec<Refinement>;

/// A probed candidate's figure (J): P3's estimate plus the hover slots the probe adds at hover
/// power; and whether P6 meets every hover (the probe found a length for each).
pub(super) fn figure(p: &models::Params, c: &Candidate) -> (f64, bool) {
    let x = c.probe.as_deref().unwrap_or(&[]);
    (probed_figure(p, &c.hover, x), x.iter().all(Option::is_some))
}

/// The least figure ([`figure`]) of the probed candidates of `refined` whose every hover P6
/// meets.
pub(super) fn least_complete(p: &models::Params, refined: &[Refined]) -> f64 {
    refined
        .iter()
        .flatten()
        .filter_map(|r| r.result.as_ref().ok())
        .filter(|c| c.probe.is_some())
        .map(|c| figure(p, c))
        .filter(|f| f.1)
        .map(|f| f.0)
        .fold(f64::INFINITY, f64::min)
}
