//! Cross-crate: every built-in scenario loads through the simulator's loader, validates in the
//! model, and its terminal summary reports the distance thresholds `docs/model.md` §6 pins.

use sim::cli::ScenarioArgs;

#[test]
fn every_builtin_loads_and_summarizes_with_the_spec_thresholds() {
    for name in scenarios::builtin_names() {
        let args = ScenarioArgs {
            scenario: Some(name.to_string()),
            scenario_file: None,
            out: None,
            probed_hover_lengths: false,
        };
        let def = sim::load_scenario(&args).unwrap();
        def.scenario.validate().unwrap();
        assert_eq!(
            sim::out_dir(&args, &def),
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
