//! Offline: optima of the order-optimality test instances (see tests/tests/order_optimality.rs).
use planner::hover::order::{OrderOptions, cost_matrix, path_cost};
use planner::hover::{dfj, order_search};
fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let def = scenarios::builtin("paper-default").unwrap();
    let scenarios::TargetLayout::Gaussian { center, sigma, .. } = def.layout else {
        unreachable!()
    };
    for &k in &args {
        for seed in [1u64, 2] {
            let layout = scenarios::TargetLayout::Gaussian {
                count: k,
                center,
                sigma: sigma * (k as f64 / 15.0).sqrt(),
                seed,
            };
            let s = &def.scenario;
            let mut nodes = vec![s.start];
            nodes.extend(layout.generate());
            nodes.push(s.end);
            let cost = cost_matrix(&s.params, &s.current, &nodes, &OrderOptions::default());
            let t = std::time::Instant::now();
            let seq = order_search::search(&cost);
            let ms = t.elapsed().as_secs_f64() * 1e3;
            let t = std::time::Instant::now();
            let e = dfj::solve(&cost, &seq).unwrap();
            println!(
                "({k}, {seed}, {:.6}), // {:.1} s, {} nodes; search {:.1} ms +{:.4}%",
                e.cost,
                t.elapsed().as_secs_f64(),
                e.nodes,
                ms,
                100.0 * (path_cost(&cost, &seq) / e.cost - 1.0)
            );
        }
    }
}
