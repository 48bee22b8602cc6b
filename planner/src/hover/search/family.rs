//! Step 1, the family: every clustering of [`crate::hover::cluster::family`] (Algorithm 1 at
//! every cluster count `E` and every capacity up to Z, and one hover point per target last),
//! each in a quick Bi-TSPN order (eq. (cost), [`crate::hover::order::OrderOptions::quick`]).
//!
//! Why all of them: Algorithm 1 fixes the partition from its least covering `E_in`, but which
//! partition is cheapest depends on the scenario and the array. Under the model of
//! `docs/model.md` a big cluster needs a long hover (the sensing SNR falls as `d⁴`, §5, the
//! targets share `p_s`, and P6's interference lengthens the hover beyond P3's estimate, §21),
//! so the search screens every clustering rather than trusting the least `E`. A smaller Z
//! gives a subset of the family; a shorter reach mostly does too.

use crate::hover::cluster::{Clustering, family};
use crate::hover::order::Order;
use crate::hover::plan::{HoverOptions, order_of};
use crate::progress::Progress;
use models::{CurrentField, Scenario};
use rayon::prelude::*;
use std::time::Instant;

/// The family of clusterings with their quick orders.
pub(super) struct Family {
    /// The clusterings; the last is one hover point per target.
    pub clusterings: Vec<Clustering>,
    /// Each clustering's quick Bi-TSPN order: its sequence alone (the screen needs no more;
    /// the refined structures get their orders in full again, and the cost matrices of a
    /// large family would not fit in memory).
    pub quick: Vec<Order>,
    /// When the clustering ended (the candidates' ordering time counts from it).
    pub clustered: Instant,
}

impl Family {
    /// Clusters the targets (phase "clustering") and orders every clustering quickly
    /// (phase "ordering the clusterings"), in parallel.
    pub(super) fn new(
        scenario: &Scenario,
        current: &(dyn CurrentField + Sync),
        options: &HoverOptions,
        progress: &dyn Progress,
    ) -> Self {
        progress.phase("clustering (Algorithm 1 at every E and capacity)", 0);
        let clusterings = family(&scenario.params, &scenario.targets, &options.cluster);
        let clustered = Instant::now();
        progress.phase(
            "ordering the clusterings (quick Bi-TSPN)",
            clusterings.len(),
        );
        let quick: Vec<Order> = clusterings
            .par_iter()
            .with_max_len(1)
            .map(|c| {
                let mut o = *options;
                o.order.bound = false;
                o.order.quick = true;
                let mut order = order_of(scenario, current, &o, c);
                order.cost = Vec::new();
                progress.advance(1);
                order
            })
            .collect();
        Self {
            clusterings,
            quick,
            clustered,
        }
    }

    /// The index of the clustering of one hover point per target.
    pub(super) fn singles(&self) -> usize {
        self.clusterings.len() - 1
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::progress::Silent;
    use nalgebra::Vector2;

    /// `paper-default` with six targets in three tight pairs far apart, Z = 2.
    fn pairs() -> Scenario {
        let mut s = scenarios::builtin("paper-default").unwrap().scenario;
        s.targets = [[60.0, 60.0], [240.0, 80.0], [150.0, 240.0]]
            .iter()
            .flat_map(|&[x, y]| [Vector2::new(x, y), Vector2::new(x + 6.0, y)])
            .collect();
        s.params.z_max = 2;
        s
    }

    fn pair_partition() -> Vec<Vec<usize>> {
        vec![vec![0, 1], vec![2, 3], vec![4, 5]]
    }

    #[test]
    fn the_family_holds_every_capacity_with_one_point_per_target_last_each_ordered() {
        let s = pairs();
        let family = Family::new(&s, &s.current, &HoverOptions::default(), &Silent);
        let f = &family.clusterings;
        assert_eq!(f.len(), family.quick.len());
        assert_eq!(f[family.singles()].clusters.len(), s.targets.len());
        assert!(f.iter().any(|c| c.partition() == pair_partition()));
        assert!(f.iter().all(|c| c.largest() <= s.params.z_max));
        // Each quick order visits every hover point once, between the start and the end.
        for (c, o) in f.iter().zip(&family.quick) {
            let mut inner = o.sequence[1..o.sequence.len() - 1].to_vec();
            inner.sort_unstable();
            assert_eq!(inner, (1..=c.clusters.len()).collect::<Vec<_>>());
            assert!(
                o.cost.is_empty(),
                "the quick orders keep their sequence alone"
            );
        }
    }

    #[test]
    fn a_clustering_of_the_family_becomes_a_candidate() {
        // Tight pairs: the family's pair clustering is refined, held at its centroids; one
        // hover point per target alone would give no candidate of three points.
        let s = pairs();
        let list = crate::hover::search::scenario_candidates(&s);
        let partition = |c: &crate::hover::search::Candidate| {
            let mut p: Vec<Vec<usize>> = c.hover.points.iter().map(|h| h.targets.clone()).collect();
            p.iter_mut().for_each(|t| t.sort_unstable());
            p.sort();
            p
        };
        assert!(
            list.iter()
                .any(|c| c.held && partition(c) == pair_partition()),
            "{:?}",
            list.iter().map(|c| &c.label).collect::<Vec<_>>()
        );
    }
}
