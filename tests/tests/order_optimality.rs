//! The Bi-TSPN visiting order (eq. (cost)) is exact up to Held-Karp's 16 hover points and
//! within 0.5% of the exact optimum above that, on the planner's own cost matrices: layouts of
//! the `paper-default` generator with 17-58 targets, one hover point each (19-60 nodes with
//! the start and the end), the spread scaled with √K to keep the density.
//!
//! Up to 30 targets the optimum is computed here by the DFJ branch and cut
//! (`planner::hover::dfj`); above that it was computed offline by the same solver (release
//! build, with reduced-cost fixing: 0.2-53 s each, 760 s for layout 1 of 55 targets) and is pinned
//! below. `cargo test --release -p tests --test
//! order_optimality -- --ignored` recomputes and prints every optimum.

use nalgebra::Vector2;
use planner::hover::order::{
    HELD_KARP_MAX, OrderMethod, OrderOptions, cost_matrix, order, path_cost,
};
use planner::hover::{dfj, order_search};

/// The nodes (start, targets, end) of the instance with `k` targets and layout seed `seed`.
fn instance(k: usize, seed: u64) -> (models::Scenario, Vec<Vector2<f64>>) {
    let def = scenarios::builtin("paper-default").unwrap();
    let scenarios::TargetLayout::Gaussian { center, sigma, .. } = def.layout else {
        panic!("paper-default has a Gaussian layout")
    };
    let layout = scenarios::TargetLayout::Gaussian {
        count: k,
        center,
        sigma: sigma * (k as f64 / 15.0).sqrt(),
        seed,
    };
    let s = def.scenario.clone();
    let mut nodes = vec![s.start];
    nodes.extend(layout.generate());
    nodes.push(s.end);
    (s, nodes)
}

fn matrix(k: usize, seed: u64) -> Vec<Vec<f64>> {
    let (s, nodes) = instance(k, seed);
    cost_matrix(&s.params, &s.current, &nodes, &OrderOptions::default())
}

/// Optima (J) of the instances above 30 targets, from the DFJ branch and cut.
const OPTIMA: [(usize, u64, f64); 12] = [
    (34, 1, 74955.407820),
    (34, 2, 81222.042466),
    (40, 1, 88023.562129),
    (40, 2, 94978.991140),
    (45, 1, 95160.168754),
    (45, 2, 105249.090249),
    (50, 1, 106051.809492),
    (50, 2, 112117.036606),
    (55, 1, 121305.891944),
    (55, 2, 124055.711114),
    (58, 1, 126067.450114),
    (58, 2, 130111.480067),
];

#[test]
fn the_order_is_exact_up_to_16_hover_points() {
    for (k, seed) in [(12, 1), (15, 1), (16, 2)] {
        assert!(k <= HELD_KARP_MAX);
        let (s, nodes) = instance(k, seed);
        let o = order(
            &s.params,
            &s.current,
            &nodes[0],
            &nodes[1..=k],
            &nodes[k + 1],
            &OrderOptions::default(),
        );
        assert_eq!(o.method, OrderMethod::HeldKarp);
        let exact = dfj::solve(&o.cost, &o.sequence).unwrap();
        assert!(
            o.cost_total <= exact.cost * (1.0 + 1e-9),
            "K = {k}: {} vs {}",
            o.cost_total,
            exact.cost
        );
    }
}

#[test]
fn the_order_is_within_half_a_percent_above_16_hover_points() {
    let mut checked = 0;
    for k in [17, 20, 25, 30] {
        for seed in [1, 2] {
            let cost = matrix(k, seed);
            let seq = order_search::search(&cost);
            let got = path_cost(&cost, &seq);
            let exact = dfj::solve(&cost, &seq).unwrap();
            assert!(
                got <= exact.cost * 1.005,
                "K = {k}, seed {seed}: {got} vs optimum {}",
                exact.cost
            );
            checked += 1;
        }
    }
    for (k, seed, optimum) in OPTIMA {
        let cost = matrix(k, seed);
        let got = path_cost(&cost, &order_search::search(&cost));
        assert!(
            got <= optimum * 1.005,
            "K = {k}, seed {seed}: {got} vs optimum {optimum}"
        );
        // The pinned optimum is a real path's cost: the search cannot beat it by more than
        // rounding (else the matrix changed and the optima must be recomputed).
        assert!(
            got >= optimum * (1.0 - 1e-9),
            "K = {k}, seed {seed}: {got} below the pinned optimum {optimum}: recompute OPTIMA"
        );
        checked += 1;
    }
    assert_eq!(checked, 20);
}

#[test]
#[ignore = "minutes: recomputes the pinned optima (run in release)"]
fn recompute_the_pinned_optima() {
    for (k, seed, _) in OPTIMA {
        let cost = matrix(k, seed);
        let seq = order_search::search(&cost);
        let t = std::time::Instant::now();
        let exact = dfj::solve(&cost, &seq).unwrap();
        println!(
            "    ({k}, {seed}, {:.6}), // {:.1} s, {} B&B nodes, search +{:.4}%",
            exact.cost,
            t.elapsed().as_secs_f64(),
            exact.nodes,
            100.0 * (path_cost(&cost, &seq) / exact.cost - 1.0)
        );
    }
}
