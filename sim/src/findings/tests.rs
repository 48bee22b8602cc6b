//! Unit tests of the findings: the trend tests and the verdict, the row table, and the judging
//! of every row on constructed measurements (no planning).

use super::measured::point_key;
use super::*;
use crate::sweep::Study;
use std::collections::BTreeSet;

fn line(ys: &[f64]) -> Vec<(f64, f64)> {
    ys.iter().enumerate().map(|(i, y)| (i as f64, *y)).collect()
}

#[test]
fn trends_need_a_real_change_and_the_right_slope() {
    assert!(rises(&line(&[39.0, 39.5, 40.2])));
    assert!(!rises(&line(&[39.0, 39.1, 39.2])), "0.5% is not a rise");
    // The ends rise but the line mostly falls: not a rise.
    assert!(!rises(&line(&[40.0, 45.0, 30.0, 30.0, 30.0, 40.5])));
    assert!(falls(&line(&[40.0, 38.0, 36.0])));
    assert!(!falls(&line(&[40.0, 41.0, 42.0])));
    assert!(flat(&line(&[39.0, 39.5, 39.8, 39.2])));
    assert!(!flat(&line(&[39.0, 41.0])));
    assert!(!rises(&line(&[39.0])), "one point has no trend");
    assert!(!rises(&line(&[39.0, f64::NAN])));
}

#[test]
fn a_verdict_needs_the_mean_and_a_majority_of_layouts() {
    let bigger = |s: &[f64]| s[1] > s[0];
    let d = |s: &[f64]| format!("{} {}", s[0], s[1]);
    let v = verdict(
        &[Some(vec![1.0, 2.0]), Some(vec![1.0, 2.0]), None],
        bigger,
        d,
    );
    assert!(v.holds);
    assert_eq!((v.layouts, v.agree, v.failed), (2, 2, 1));
    assert_eq!(v.ours, "1 2");
    // True of the mean (an outlier) but of one layout in three: does not hold.
    let v = verdict(
        &[
            Some(vec![1.0, 10.0]),
            Some(vec![2.0, 1.0]),
            Some(vec![2.0, 1.0]),
        ],
        bigger,
        d,
    );
    assert!(!v.holds);
    assert_eq!(v.agree, 1);
    // True of two layouts in three but not of the mean: does not hold.
    let v = verdict(
        &[
            Some(vec![1.0, 1.1]),
            Some(vec![1.0, 1.1]),
            Some(vec![9.0, 1.0]),
        ],
        bigger,
        d,
    );
    assert!(!v.holds);
    let v = verdict(&[None], bigger, d);
    assert!(!v.holds);
    assert_eq!(v.failed, 1);
}

fn stats(total_kj: f64, hover_points: usize, hover_slots: usize) -> PlanStats {
    PlanStats {
        total_kj,
        mission_s: 180.0 + total_kj,
        hover_points,
        hover_slots,
        target_distance_m: 100.0 / hover_points as f64,
        verified: true,
    }
}

/// A measurement with the paper's numbers: everything the paper says holds.
fn paper_like(config: &Config) -> Measured {
    let mut m = Measured::default();
    for &seed in &config.layouts {
        m.compare.insert(
            seed,
            [
                Ok(stats(40.91, 5, 30)),
                Ok(stats(58.06, 15, 30)),
                Ok(stats(50.94, 5, 30)),
            ],
        );
    }
    let mut put = |study: Study, line: f64, x: f64, seed: u64, s: PlanStats| {
        m.points
            .insert(point_key(study, line, x, seed), (String::new(), Ok(s)));
    };
    for &seed in &config.layouts {
        put(Study::Power, 0.0, 20.0, seed, stats(40.9, 5, 30));
        put(Study::Power, 0.0, 15.0, seed, stats(45.0, 7, 40));
        for (i, &k) in config.values[&Study::K].x.iter().enumerate() {
            put(Study::K, 0.0, k, seed, stats(40.0 + 10.0 * i as f64, 5, 30));
        }
        put(Study::Wave, 0.0, 3.0, seed, stats(62.34, 5, 30));
        put(Study::Wave, 0.0, -3.0, seed, stats(87.20, 5, 30));
    }
    for &seed in &config.line_layouts {
        for (i, &x) in config.values[&Study::Sigma].x.iter().enumerate() {
            put(Study::Sigma, 0.0, x, seed, stats(39.0 + i as f64, 5, 30));
        }
        let z = &config.values[&Study::ZGammaS];
        for &l in &z.lines {
            for &x in &z.x {
                let (e, hp, hs) = if l < 3.0 {
                    (50.0 - x, 4, 32)
                } else {
                    (45.0 + 0.01 * x, 10, 30)
                };
                put(Study::ZGammaS, l, x, seed, stats(e, hp, hs));
            }
        }
        let g = &config.values[&Study::GammaC];
        for &l in &g.lines {
            for &x in &g.x {
                put(Study::GammaC, l, x, seed, stats(x + l, 5, 30));
            }
        }
    }
    m
}

#[test]
fn the_papers_own_numbers_hold_every_row() {
    for config in [Config::full(), Config::quick()] {
        let m = paper_like(&config);
        for f in Finding::ALL {
            let v = judge(f, &m, &config);
            assert!(v.holds, "{} ({}): {v:?}", f.id(), config.name);
            assert_eq!(v.layouts, config.layouts_of(f).len());
        }
    }
}

#[test]
fn main_branch_comparison_numbers_fail_the_margins_but_keep_the_ranking() {
    // paper-default on main with the vertical array: 38.97 / 40.32 / 45.36 kJ.
    let config = Config::quick();
    let mut m = paper_like(&config);
    m.compare.insert(
        1,
        [
            Ok(stats(38.97, 15, 30)),
            Ok(stats(40.32, 15, 30)),
            Ok(stats(45.36, 5, 30)),
        ],
    );
    let v = |f| judge(f, &m, &config);
    assert!(v(Finding::ProposedCheapest).holds);
    assert!(!v(Finding::BaselineOrder).holds);
    assert!(!v(Finding::SavingVsSequential).holds);
    assert!(v(Finding::SavingVsLeaderFollower).holds, "14.1% >= 9.8%");
    assert!(!v(Finding::FewerHoverPoints).holds);
    assert_eq!(
        v(Finding::SavingVsSequential).ours,
        "3.3% (38.97 against 40.32 kJ)"
    );
    // A failed plan leaves the layout out.
    m.compare.get_mut(&1).unwrap()[2] = Err("leader-follower: no".into());
    let r = judge(Finding::ProposedCheapest, &m, &config);
    assert!(!r.holds);
    assert_eq!((r.layouts, r.failed), (0, 1));
}

#[test]
fn holding_rows_reads_back_a_table() {
    let config = Config::quick();
    let m = Measurement {
        config: config.clone(),
        arrays: vec![
            paper_like(&config),
            Measured::default(),
            Measured::default(),
            Measured::default(),
        ],
        compare_plans: vec![None, None, None, None],
        plans: 0,
        memo: Default::default(),
    };
    let t = table(&m, "paper-default");
    assert_eq!(t.best_array, "vertical");
    assert_eq!(t.holding("vertical"), Finding::ALL.len());
    assert_eq!(t.holding("planar-4x4"), 0);
    let json = serde_json::to_string(&t).unwrap();
    let back = holding_rows(&json).unwrap();
    assert_eq!(back["vertical"], Finding::ALL.to_vec());
    assert!(back["horizontal"].is_empty());
    assert!(
        t.markdown()
            .contains("| **rows that hold** | | 18 of 18 | 0 of 18 |")
    );
}

#[test]
fn each_finding_is_one_row_of_the_table() {
    for (i, r) in ROWS.iter().enumerate() {
        assert_eq!(r.finding as usize, i, "`{}` is out of place", r.id);
        assert_eq!(r.finding.row().id, r.id);
        assert_eq!(Finding::by_id(r.id), Some(r.finding));
    }
    let ids: BTreeSet<&str> = ROWS.iter().map(|r| r.id).collect();
    assert_eq!(ids.len(), ROWS.len(), "identifiers are unique");
    assert_eq!(Finding::ALL.map(|f| f.id()), ROWS.map(|r| r.id));
    assert_eq!(Finding::by_id("no-such-row"), None);
    assert_eq!(
        Finding::SavingVsSequential.rule(),
        "1 − proposed/baseline ≥ 50% of the paper's 29.5%, i.e. ≥ 14.8%"
    );
    assert_eq!(
        Finding::Wave.rule(),
        "energy: −3 m/s > +3 m/s, by more than 1% of the two's mean"
    );
    assert_eq!(Finding::GammaC.need(), Need::Study(Study::GammaC));
}
