//! Cross-crate: every built-in scenario loads through the simulator's loader, validates in the
//! model, and its terminal summary reports the distance thresholds `docs/model.md` §6 pins.

use sim::{PlannerOverrides, ScenarioSource};

#[test]
fn every_builtin_loads_and_summarizes_with_the_spec_thresholds() {
    for name in scenarios::builtin_names() {
        let source = ScenarioSource::Builtin(name.to_string());
        let def = sim::load_scenario(&source, &PlannerOverrides::default()).unwrap();
        def.scenario.validate().unwrap();
        assert_eq!(
            sim::default_out_dir(&def),
            std::path::PathBuf::from("out").join(name)
        );
        let text = sim::summary::scenario_summary(&def.scenario);
        assert!(text.contains(&format!("scenario   {name}")), "{text}");
        let p_max = def.scenario.params.p_max;
        if p_max == 20.0 {
            assert!(text.contains("D_c =  145.3 m"), "{name}: {text}");
        }
        assert!(text.contains("D_c =  102.7 m"), "{name}: {text}");
        // Z lines of D_s, reach shrinking with the number of targets.
        let reaches: Vec<Option<f64>> = text
            .lines()
            .filter(|l| l.trim_start().starts_with("n = "))
            .map(|l| {
                let r = l.rsplit("reach").next().unwrap().trim();
                r.trim_end_matches(" m").parse().ok()
            })
            .collect();
        assert_eq!(reaches.len(), def.scenario.params.z_max);
        assert!(
            reaches[0].is_some(),
            "{name}: one target is always within reach"
        );
        for w in reaches.windows(2) {
            match (w[0], w[1]) {
                (Some(a), Some(b)) => assert!(b < a, "{name}: {reaches:?}"),
                (None, Some(_)) => panic!("{name}: reach reappears: {reaches:?}"),
                _ => {}
            }
        }
    }
}
