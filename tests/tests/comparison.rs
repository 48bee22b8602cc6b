//! The proposed method against the paper's baselines (Section VI) on `paper-default` and on ten
//! generated layouts of the same generator: every plan verifies, the proposed plan costs less
//! than leader-follower on every layout, and less than sequential access on most of them and
//! never more. (Sequential access, one held hover above each target, is one of the proposed
//! method's own candidates, so on a layout where nothing beats it the two plans are the same.)

use planner::{Method, verify};
use scenarios::TargetLayout;

/// Total energies (kJ) of the three methods, each verified.
fn totals(s: &models::Scenario) -> [f64; 3] {
    Method::ALL.map(|m| {
        let mission = planner::plan_method(s, m).unwrap_or_else(|e| panic!("{}: {e}", s.name));
        let r = verify(s, &mission.plan);
        assert!(r.ok(), "{} {}: {:?}", s.name, m.name(), r.margins);
        r.energy_kj.total
    })
}

fn layouts() -> Vec<models::Scenario> {
    let def = scenarios::builtin("paper-default").unwrap();
    let mut out = vec![def.scenario.clone()];
    for seed in 2..12 {
        let mut s = def.scenario.clone();
        s.name = format!("paper-default, seed {seed}");
        s.targets = def.layout.with_seed(seed).generate();
        assert!(matches!(def.layout, TargetLayout::Gaussian { .. }));
        out.push(s);
    }
    out
}

#[test]
fn proposed_costs_less_than_both_baselines() {
    let list = layouts();
    let (a, b): (Vec<_>, Vec<_>) = list.iter().enumerate().partition(|(i, _)| i % 2 == 0);
    let run = |part: Vec<(usize, &models::Scenario)>| -> Vec<(usize, [f64; 3])> {
        part.into_iter().map(|(i, s)| (i, totals(s))).collect()
    };
    let (mut results, other) = std::thread::scope(|sc| {
        let h = sc.spawn(|| run(b));
        (run(a), h.join().unwrap())
    });
    results.extend(other);
    results.sort_by_key(|r| r.0);
    let mut strict_sa = 0;
    for (i, [proposed, sa, lf]) in &results {
        let name = &list[*i].name;
        eprintln!("{name}: proposed {proposed:.2}, SA {sa:.2}, LF {lf:.2} kJ");
        assert!(proposed < lf, "{name}: proposed {proposed} vs LF {lf}");
        assert!(
            *proposed <= sa * (1.0 + 1e-9),
            "{name}: proposed {proposed} vs SA {sa}"
        );
        if proposed < &(sa * (1.0 - 1e-3)) {
            strict_sa += 1;
        }
    }
    assert!(
        strict_sa >= 8,
        "proposed below SA by more than 0.1% on only {strict_sa} of {} layouts",
        results.len()
    );
    let mean_gain = results
        .iter()
        .map(|(_, [proposed, sa, _])| 1.0 - proposed / sa)
        .sum::<f64>()
        / results.len() as f64;
    assert!(mean_gain > 0.05, "mean saving over SA {mean_gain}");
    // The search over hover plans (issue 14): below the 418.65 kJ that the old candidate
    // ranking reached with P6's hover lengths in P3 (432.30 kJ without; 416.91 measured).
    let sum: f64 = results.iter().map(|(_, [proposed, ..])| proposed).sum();
    assert!(sum < 418.65, "the eleven layouts sum to {sum} kJ");
}
