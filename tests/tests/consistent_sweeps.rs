//! Relaxing a requirement never costs more: a plan that meets a tighter setting meets the
//! looser one too, so the planner's search must find at least as cheap a plan there.
//!
//! Every point of the `z-gamma-s`, `gamma-c` and `power` sweeps (`sim sweep`, default values)
//! is planned independently, on `paper-default`, on two more layouts of its generator (seeds 2
//! and 3) and on `paper-default` with the horizontal array. Within a study and a layout, no
//! point whose every requirement is at most as strict as another's (Z and p_max at least as
//! large; Γ_s, Γ_s^total and Γ_c at most as large) may cost more than 0.5% above it.
//!
//! The lines hold 0.5% exactly since the search screens each clustering at its capped stand-off
//! radii too (`planner.search.standoff_caps`, `models::SearchOptions`; Γ_c = 10 against 11 at
//! Γ_s^total = 12 dB on `paper-default` was +0.53%), refines what it refines under every
//! smaller Z where held clusters come near (`planner.search.tighter_margin`; Z = 3
//! against Z = 2 at Γ_s = 5 dB under the horizontal array was +1.81%), and refines two at least
//! of the clusterings whose probe fails at the start (`planner.search.unprobed_refined`;
//! a horizontal `gamma-c` pair was +0.64%). P3's SCA and the stages are local methods, and the
//! search refines the best few structures by a screen, so the margin is measured, not proved:
//! outside these lines the horizontal array's layouts 2 and 3 of the generator still have looser
//! points dearer (issue 14's closing notes).

use models::params::ArrayGeometry;
use sim::sweep::{Study, Values, points};

/// The requirements of a point: Z, Γ_s (dB), Γ_s^total (dB), Γ_c, p_max.
type Requirements = (usize, f64, f64, f64, f64);

fn requirements(p: &models::Params) -> Requirements {
    (
        p.z_max,
        p.gamma_s_db,
        p.gamma_s_total_db,
        p.gamma_c,
        p.p_max,
    )
}

/// Whether `a` is at most as strict as `b` in every requirement, and differs.
fn looser(a: &Requirements, b: &Requirements) -> bool {
    a.0 >= b.0 && a.1 <= b.1 && a.2 <= b.2 && a.3 <= b.3 && a.4 >= b.4 && a != b
}

/// One planned point: study, layout label, requirements, verified energy (kJ).
type Planned = (Study, String, Requirements, f64);

fn plan_all(jobs: Vec<(Study, String, models::Scenario)>) -> Vec<Planned> {
    // The points share subproblems; the memo answers those without changing any plan.
    let _memo = planner::share_solves(planner::memo::STUDY_BUDGET_BYTES);
    let plan = |(study, label, s): (Study, String, models::Scenario)| -> Planned {
        let m = planner::plan(&s).unwrap_or_else(|e| panic!("{label} {study:?}: {e}"));
        let r = planner::verify(&s, &m.plan);
        assert!(r.ok(), "{label} {study:?}: {:?}", r.margins);
        (study, label, requirements(&s.params), r.energy_kj.total)
    };
    let (a, b): (Vec<_>, Vec<_>) = jobs.into_iter().enumerate().partition(|(i, _)| i % 2 == 0);
    let (mut out, other) = std::thread::scope(|sc| {
        let h = sc.spawn(|| b.into_iter().map(|(i, j)| (i, plan(j))).collect::<Vec<_>>());
        let mine: Vec<_> = a.into_iter().map(|(i, j)| (i, plan(j))).collect();
        (mine, h.join().unwrap())
    });
    out.extend(other);
    out.sort_by_key(|r| r.0);
    out.into_iter().map(|r| r.1).collect()
}

#[test]
fn a_looser_requirement_never_costs_more() {
    let def = scenarios::builtin("paper-default").unwrap();
    let mut horizontal = def.clone();
    horizontal.scenario.params.array = ArrayGeometry::Horizontal;
    let mut jobs = Vec::new();
    for study in [Study::ZGammaS, Study::GammaC, Study::Power] {
        let values = Values::default_for(study);
        for (d, seeds, array) in [(&def, 3, "vertical"), (&horizontal, 1, "horizontal")] {
            let mut seen: Vec<(u64, Requirements)> = Vec::new();
            for p in points(study, d, seeds, &values).unwrap() {
                let key = (p.seed, requirements(&p.scenario.params));
                if seen.contains(&key) {
                    continue;
                }
                seen.push(key);
                jobs.push((study, format!("{array}, seed {}", p.seed), p.scenario));
            }
        }
    }
    let planned = plan_all(jobs);
    let mut bad = Vec::new();
    let mut pairs = 0;
    for a in &planned {
        for b in &planned {
            if a.0 == b.0 && a.1 == b.1 && looser(&a.2, &b.2) {
                pairs += 1;
                let what = format!(
                    "{:?} {}: {:?} costs {:.2} kJ, tighter {:?} {:.2} kJ",
                    a.0, a.1, a.2, a.3, b.2, b.3
                );
                if a.3 > b.3 * 1.005 {
                    bad.push(what);
                }
            }
        }
    }
    // Per layout, by the default values: z-gamma-s 192 pairs, gamma-c 48; power (its points
    // keep the scenario's own layout) one pair per array.
    assert_eq!(pairs, 4 * 240 + 2);
    assert!(
        bad.is_empty(),
        "{} of {pairs} pairs:\n{}",
        bad.len(),
        bad.join("\n")
    );
}
