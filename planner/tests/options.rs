//! The planner's options as data: they round-trip through serde, a non-default one reaches the
//! search, and `plan()` of a scenario plans with the scenario's own.

use planner::{PlannerOptions, plan, plan_with};

#[test]
fn the_default_options_round_trip_through_serde() {
    let defaults = PlannerOptions::default();
    let text = serde_json::to_string(&defaults).unwrap();
    let back: PlannerOptions = serde_json::from_str(&text).unwrap();
    assert_eq!(back, defaults);
    // A table written in part keeps the defaults of the rest.
    let part: PlannerOptions =
        serde_json::from_str(r#"{"search": {"screen_margin": 0.05}}"#).unwrap();
    assert_eq!(part.search.screen_margin, 0.05);
    assert_eq!(part.search.standoff_caps, defaults.search.standoff_caps);
    assert_eq!(part.replanner, defaults.replanner);
    // An unknown key is refused.
    let err =
        serde_json::from_str::<PlannerOptions>(r#"{"search": {"screen_marg": 0.05}}"#).unwrap_err();
    assert!(err.to_string().contains("screen_marg"), "{err}");
}

/// Whether a candidate's label is one hover point per target.
fn one_per_target(label: &str) -> bool {
    label.contains("one target each")
}

#[test]
fn a_search_that_refines_no_clustering_plans_one_hover_point_per_target() {
    // `wave3` refines clusterings of several targets per point with the defaults; with no room
    // for them (`max_refined` and `unprobed_refined` 0) only one point per target is left.
    let s = scenarios::builtin("wave3").unwrap().scenario;
    let default = plan_with(&s, &PlannerOptions::default()).unwrap();
    assert!(
        default.candidates.iter().any(|c| !one_per_target(&c.label)),
        "the default search refines clusters on wave3: {:#?}",
        default.candidates
    );
    let mut options = PlannerOptions::default();
    options.search.max_refined = 0;
    options.search.unprobed_refined = 0;
    let narrow = plan_with(&s, &options).unwrap();
    assert!(
        narrow.candidates.iter().all(|c| one_per_target(&c.label)),
        "{:#?}",
        narrow.candidates
    );
    assert_eq!(narrow.plan.hover_points.len(), s.targets.len());
    assert!(planner::verify(&s, &narrow.plan).ok());
    // The scenario's own options are what `plan()` plans with.
    let mut tuned = s.clone();
    tuned.planner.options = options;
    let labels = |m: &planner::Mission| -> Vec<String> {
        m.candidates.iter().map(|c| c.label.clone()).collect()
    };
    assert_eq!(labels(&plan(&tuned).unwrap()), labels(&narrow));
    assert_eq!(labels(&plan(&s).unwrap()), labels(&default));
}

#[test]
fn a_scenario_files_planner_table_reaches_the_search() {
    // `paper-default` from a file whose `[planner.search]` leaves no room for clusterings: only
    // one hover point per target is planned, where the defaults refine clusters too.
    let text = "name = \"narrow\"\nextends = \"paper-default\"\n\
                [planner.search]\nmax_refined = 0\nunprobed_refined = 0\n";
    let def = scenarios::load_str(text, "narrow.toml", std::path::Path::new(".")).unwrap();
    assert_eq!(def.scenario.planner.options.search.max_refined, 0);
    assert_eq!(def.scenario.planner.options.search.unprobed_refined, 0);
    let default = plan(&scenarios::builtin("paper-default").unwrap().scenario).unwrap();
    assert!(
        default.candidates.iter().any(|c| !one_per_target(&c.label)),
        "the default search refines clusters on paper-default: {:#?}",
        default.candidates
    );
    let narrow = plan(&def.scenario).unwrap();
    assert!(
        narrow.candidates.iter().all(|c| one_per_target(&c.label)),
        "{:#?}",
        narrow.candidates
    );
    assert_eq!(narrow.plan.hover_points.len(), def.scenario.targets.len());
    assert!(planner::verify(&def.scenario, &narrow.plan).ok());
}

#[test]
fn an_option_out_of_range_is_refused_before_planning() {
    let s = scenarios::builtin("wave3").unwrap().scenario;
    let mut options = PlannerOptions::default();
    options.mission.skip_above = -0.1;
    let err = plan_with(&s, &options).unwrap_err();
    assert!(matches!(err, planner::PlanError::Options(_)), "{err:?}");
    assert_eq!(
        err.to_string(),
        "planner.mission.skip_above = -0.1: must be in [0, 1]"
    );
}
