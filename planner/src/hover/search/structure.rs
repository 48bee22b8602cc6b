//! The structures the search refines: a clustering, an order weight and how far P3 may move
//! its hover points ([`Shape`]); and the P3 jobs ([`Job`]) each clustering gets.

use crate::hover::cluster::Clustering;
use crate::hover::plan::HoverOptions;

/// How a structure's hover points may move in P3.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Shape {
    /// Not at all.
    Held,
    /// Within `near_above` of their starts.
    Near,
    /// Freely, each single target's point started away from its target with the USV under
    /// the UAV ([`crate::hover::plan::prepare_ordered`]'s `separate`).
    Free,
}

/// One structure of the search: a clustering of the family (or of step 4's), an order weight,
/// the starts and the shape.
#[derive(Debug, Clone, Copy)]
pub(super) struct Structure {
    /// Its clustering's index in the pool (the family, then step 4's).
    pub clustering: usize,
    /// The USV term's weight in eq. (cost): 1 (Bi-TSPN) or 0 (UAV energy).
    pub usv_weight: f64,
    /// How its hover points may move in P3.
    pub shape: Shape,
}

impl Structure {
    /// What the structure is, for reports (`probed`: P3 given P6's hover lengths).
    pub(super) fn label(&self, clustering: &Clustering, probed: bool, near_above: f64) -> String {
        let e = clustering.clusters.len();
        let largest = clustering.largest();
        let points = if largest == 1 {
            format!("E = {e}, one target each")
        } else {
            format!("E = {e}, up to {largest} targets each")
        };
        let order = if self.usv_weight > 0.0 {
            "Bi-TSPN order"
        } else {
            "UAV-energy order"
        };
        let shape = match (self.shape, largest == 1) {
            (Shape::Held, true) => "above every target (held)".to_string(),
            (Shape::Held, false) => "at the centroids (held)".to_string(),
            (Shape::Near, _) => format!("within {near_above} m of every target"),
            (Shape::Free, _) => "free, single targets sensed aside".to_string(),
        };
        let lengths = if probed {
            ", P3 with P6's hover lengths"
        } else {
            ""
        };
        format!("{points}, {order}, {shape}{lengths}")
    }

    /// `options` with the structure's order weight, the orders' bounds off.
    pub(super) fn options(&self, options: &HoverOptions) -> HoverOptions {
        let mut o = *options;
        o.order.usv_weight = self.usv_weight;
        // The orders' bounds are computed for the kept candidate only (mission::plan).
        o.order.bound = false;
        o
    }
}

/// One P3 job of the search: a structure, with P3's own hover times or P6's hover lengths
/// (`probed`).
#[derive(Debug, Clone, Copy)]
pub(super) struct Job {
    /// What P3 refines.
    pub structure: Structure,
    /// Whether P3 is given P6's hover lengths at its start.
    pub probed: bool,
}

/// The P3 jobs for clustering `i` of the family (step 3, [`super::refine`]). A clustering
/// of several targets per point: held at its centroids, with P3's own hover times. One target
/// per point: held above the targets (sequential access's plan), and within `near_above` m
/// of them with P6's hover lengths, in the Bi-TSPN and in the UAV-energy order. Clusters are
/// not given P6's lengths at the start: those are pessimistic for clusters, whose USV P3 then
/// moves, and exact for one target above it.
///
/// With `[planner] probed_hover_lengths` (`all_probed`), clusterings of several targets are
/// also refined with P6's hover lengths.
pub(super) fn jobs_for(i: usize, singles: bool, all_probed: bool) -> Vec<Job> {
    let s = |usv_weight: f64, shape: Shape| Structure {
        clustering: i,
        usv_weight,
        shape,
    };
    let job = |structure: Structure, probed: bool| Job { structure, probed };
    if !singles {
        let mut jobs = vec![job(s(1.0, Shape::Held), false)];
        if all_probed {
            jobs.push(job(s(1.0, Shape::Held), true));
        }
        return jobs;
    }
    vec![
        job(s(1.0, Shape::Held), false),
        job(s(1.0, Shape::Near), true),
        job(s(0.0, Shape::Near), true),
    ]
}
