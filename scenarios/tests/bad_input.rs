//! Every kind of bad scenario file gives a one-line error naming the file and the field.

use scenarios::{LoadError, load_dir, load_file, load_str};
use std::path::Path;

const GOOD: &str = r#"
name = "mine"
start = [0.0, 0.0]
end = [300.0, 300.0]
[current]
kind = "wave"
vw_max = 1.0
[targets]
positions = [[50.0, 60.0], [120.0, 140.0]]
[[obstacles]]
center = [150.0, 100.0]
radius = 10.0
"#;

fn load(text: &str) -> Result<scenarios::Definition, LoadError> {
    load_str(text, "bad.toml", Path::new("."))
}

/// Loads `text`, expects an error, and checks it is one line that mentions every needle.
fn rejects(text: &str, needles: &[&str]) -> String {
    let err = load(text).expect_err("should be rejected").to_string();
    assert!(!err.contains('\n'), "error is not one line: {err}");
    assert!(
        err.starts_with("bad.toml"),
        "error does not name the file: {err}"
    );
    for n in needles {
        assert!(err.contains(n), "error {err:?} does not mention {n:?}");
    }
    err
}

#[test]
fn the_good_file_loads() {
    let def = load(GOOD).unwrap();
    assert_eq!(def.scenario.name, "mine");
    assert_eq!(def.scenario.targets.len(), 2);
    assert_eq!(def.scenario.obstacles[0].radius, 10.0);
}

#[test]
fn unknown_keys_are_rejected_with_their_position() {
    rejects(
        &GOOD.replace("name = \"mine\"", "name = \"mine\"\ncolour = 3"),
        &["colour", "3:1"],
    );
    rejects(
        &GOOD.replace("[current]", "[params]\ngama_c = 2.0\n[current]"),
        &["gama_c"],
    );
    rejects(
        &GOOD.replace("radius = 10.0", "radius = 10.0\nheight = 3.0"),
        &["height"],
    );
    rejects(
        &GOOD.replace("vw_max = 1.0", "vw_max = 1.0\nspeed = 2"),
        &["speed"],
    );
}

#[test]
fn missing_fields_are_named() {
    rejects(&GOOD.replace("end = [300.0, 300.0]", ""), &["end"]);
    rejects(&GOOD.replace("name = \"mine\"", ""), &["name"]);
    rejects(
        &GOOD.replace(
            "positions = [[50.0, 60.0], [120.0, 140.0]]",
            "kind = \"gaussian\"\ncount = 3",
        ),
        &["targets.center"],
    );
    rejects(
        &GOOD.replace(
            "positions = [[50.0, 60.0], [120.0, 140.0]]",
            "kind = \"gaussian\"\ncount = 3\ncenter = [1.0, 2.0]",
        ),
        &["targets.sigma"],
    );
}

#[test]
fn nan_and_infinity_are_rejected() {
    rejects(
        &GOOD.replace("[current]", "[params]\nalpha = nan\n[current]"),
        &["alpha", "finite"],
    );
    rejects(
        &GOOD.replace("start = [0.0, 0.0]", "start = [inf, 0.0]"),
        &["start", "finite"],
    );
    rejects(
        &GOOD.replace("vw_max = 1.0", "vw_max = -inf"),
        &["vw_max", "finite"],
    );
    rejects(
        &GOOD.replace("[50.0, 60.0]", "[nan, 60.0]"),
        &["targets[0]", "finite"],
    );
}

#[test]
fn negative_powers_radii_and_zero_antennas_are_rejected() {
    rejects(
        &GOOD.replace("[current]", "[params]\np_max = -5.0\n[current]"),
        &["p_max", "> 0"],
    );
    rejects(
        &GOOD.replace("[current]", "[params]\np_sense = 0.0\n[current]"),
        &["p_sense"],
    );
    rejects(
        &GOOD.replace("radius = 10.0", "radius = -1.0"),
        &["obstacles[0].radius", ">= 0"],
    );
    rejects(
        &GOOD.replace("[current]", "[params]\nantennas = 0\n[current]"),
        &["antennas", "1..=64"],
    );
    rejects(
        &GOOD.replace("[current]", "[params]\nantennas = -2\n[current]"),
        &["antennas"],
    );
}

#[test]
fn start_or_end_inside_an_obstacle_is_rejected() {
    rejects(
        &GOOD.replace("center = [150.0, 100.0]", "center = [5.0, 5.0]"),
        &["start", "obstacles[0]"],
    );
    rejects(
        &GOOD.replace("center = [150.0, 100.0]", "center = [295.0, 301.0]"),
        &["end", "obstacles[0]"],
    );
}

#[test]
fn a_layout_that_cannot_be_sensed_at_all_is_rejected() {
    // D_s for one target (5 W, 3 dB) is 245.6 m at beta 14.8 dBm: an altitude of 300 m is out of reach.
    rejects(
        &GOOD.replace("[current]", "[params]\naltitude = 300.0\n[current]"),
        &["cannot be sensed", "D_s"],
    );
    rejects(
        &GOOD.replace("[current]", "[params]\ngamma_s_db = 40.0\n[current]"),
        &["cannot be sensed"],
    );
}

#[test]
fn bad_generators_and_names_are_rejected() {
    let gen_ = |body: &str| GOOD.replace("positions = [[50.0, 60.0], [120.0, 140.0]]", body);
    rejects(
        &gen_("kind = \"gaussian\"\ncount = 0\ncenter = [0.0, 0.0]\nsigma = 1.0"),
        &["targets.count"],
    );
    rejects(
        &gen_("kind = \"gaussian\"\ncount = 3\ncenter = [0.0, 0.0]\nsigma = -1.0"),
        &["targets.sigma"],
    );
    rejects(&gen_("kind = \"spiral\""), &["targets.kind", "gaussian"]);
    rejects(
        &gen_("kind = \"uniform\"\ncount = 3\nmin = [10.0, 0.0]\nmax = [0.0, 5.0]"),
        &["targets.min"],
    );
    rejects(&gen_("positions = []"), &["at least one target"]);
    rejects(
        &GOOD.replace("name = \"mine\"", "name = \"../etc\""),
        &["name"],
    );
    rejects(
        &GOOD.replace("[current]\nkind = \"wave\"", "[current]\nkind = \"tidal\""),
        &["tidal"],
    );
}

#[test]
fn extends_reports_unknown_parents_and_merges_known_ones() {
    let ext = "name = \"x\"\nextends = \"paper-default\"\n[params]\np_max = 15.0\n";
    let def = load(ext).unwrap();
    assert_eq!(def.scenario.params.p_max, 15.0);
    assert_eq!(def.scenario.targets.len(), 15);
    assert_eq!(def.scenario.params.beta_dbm, 11.79);
    rejects("name = \"x\"\nextends = \"no-such\"\n", &["no-such"]);
    rejects(
        "name = \"x\"\nextends = \"paper-default\"\n[params]\nbogus = 1\n",
        &["bogus"],
    );
}

#[test]
fn duplicate_names_in_a_folder_are_rejected() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("a.toml"), GOOD).unwrap();
    std::fs::write(dir.path().join("b.toml"), GOOD).unwrap();
    let err = load_dir(dir.path()).unwrap_err().to_string();
    assert!(err.contains("duplicate scenario name `mine`"), "{err}");
    assert!(err.contains("a.toml") && err.contains("b.toml"), "{err}");
    std::fs::write(
        dir.path().join("b.toml"),
        GOOD.replace("\"mine\"", "\"other\""),
    )
    .unwrap();
    assert_eq!(load_dir(dir.path()).unwrap().len(), 2);
}

#[test]
fn a_missing_file_is_an_error_not_a_panic() {
    let err = load_file(Path::new("/no/such/scenario.toml"))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("/no/such/scenario.toml") && err.contains("cannot read"),
        "{err}"
    );
}

#[test]
fn arbitrary_garbage_never_panics() {
    for text in [
        "",
        "[[[",
        "name = 3",
        "targets = 5",
        "\u{0}",
        "start = [1.0]",
        "obstacles = 1",
    ] {
        assert!(load(text).is_err(), "{text:?}");
    }
}

#[test]
fn the_planner_table_sets_its_choices_and_rejects_unknown_keys() {
    assert!(!load(GOOD).unwrap().scenario.planner.probed_hover_lengths);
    let chosen = format!("{GOOD}\n[planner]\nprobed_hover_lengths = true\n");
    assert!(load(&chosen).unwrap().scenario.planner.probed_hover_lengths);
    rejects(
        &format!("{GOOD}\n[planner]\nprobed_hover_length = true\n"),
        &["probed_hover_length"],
    );
    rejects(
        &format!("{GOOD}\n[planner]\nprobed_hover_lengths = 3\n"),
        &["probed_hover_lengths"],
    );
}

#[test]
fn the_hover_power_headroom_is_a_fraction_of_p_max_in_range() {
    let headroom = |text: &str| load(text).unwrap().scenario.hover_power_headroom();
    assert_eq!(headroom(GOOD), models::DEFAULT_HOVER_POWER_HEADROOM);
    let chosen = format!("{GOOD}\n[planner]\nhover_power_headroom = 0.3\n");
    assert_eq!(headroom(&chosen), 0.3);
    for bad in ["-0.1", "0.61", "1.0", "nan", "inf"] {
        rejects(
            &format!("{GOOD}\n[planner]\nhover_power_headroom = {bad}\n"),
            &["planner.hover_power_headroom", "[0, 0.6]"],
        );
    }
}

#[test]
fn the_hover_link_reserve_follows_the_fading_unless_given_and_is_in_range() {
    let scenario = |text: &str| load(text).unwrap().scenario;
    // No fading: no reserve, the default headroom.
    let plain = scenario(GOOD);
    assert_eq!(plain.hover_link_reserve_db(), 0.0);
    assert_eq!(
        plain.hover_power_headroom(),
        models::DEFAULT_HOVER_POWER_HEADROOM
    );
    // Fading in [truth]: the Rician law's fade depth at the reserve quantile, and no headroom.
    let faded = scenario(&format!(
        "{GOOD}\n[truth]\nfading = true\nrician_k_db = 10.0\n"
    ));
    let law = models::RicianFading {
        k_db: 10.0,
        correlation: 0.0,
    };
    let want = law.fade_depth_db(models::fading::LINK_RESERVE_QUANTILE);
    assert!((faded.hover_link_reserve_db() - want).abs() < 1e-12);
    assert!(want > 2.6, "K = 10 dB fades deeper than K = 15 dB: {want}");
    assert_eq!(faded.hover_power_headroom(), 0.0);
    // Given: the key wins over the fading, and the headroom given wins too.
    let given = scenario(&format!(
        "{GOOD}\n[truth]\nfading = true\n[planner]\nhover_link_reserve_db = 1.5\n\
         hover_power_headroom = 0.05\n"
    ));
    assert_eq!(given.hover_link_reserve_db(), 1.5);
    assert_eq!(given.hover_power_headroom(), 0.05);
    for bad in ["-0.5", "6.5", "nan", "inf"] {
        rejects(
            &format!("{GOOD}\n[planner]\nhover_link_reserve_db = {bad}\n"),
            &["planner.hover_link_reserve_db", "[0, 6]"],
        );
    }
}

// The model's range (`scenarios::bounds`): one test per bad scale input, each refused at load
// with the field named, and what plans today stays accepted.

#[test]
fn coordinates_beyond_10_km_are_refused() {
    // A plausible unit typo: the whole layout in 1e12 m.
    rejects(
        &GOOD
            .replace("end = [300.0, 300.0]", "end = [3e12, 3e12]")
            .replace(
                "[50.0, 60.0], [120.0, 140.0]",
                "[5e11, 6e11], [1.2e12, 1.4e12]",
            )
            .replace("center = [150.0, 100.0]", "center = [1.5e12, 1e12]"),
        &["end = [3000000000000, 3000000000000]", "10000 m"],
    );
    rejects(
        &GOOD.replace("start = [0.0, 0.0]", "start = [-10000.5, 0.0]"),
        &["start", "10000 m"],
    );
    rejects(
        &GOOD.replace("[120.0, 140.0]", "[120.0, 2e4]"),
        &["targets[1]", "10000 m"],
    );
}

#[test]
fn an_obstacle_beyond_range_or_too_large_is_refused() {
    rejects(
        &GOOD.replace("center = [150.0, 100.0]", "center = [150.0, 1e5]"),
        &["obstacles[0].center", "10000 m"],
    );
    rejects(
        &GOOD.replace(
            "center = [150.0, 100.0]\nradius = 10.0",
            "center = [-10000.0, -10000.0]\nradius = 12000.0",
        ),
        &["obstacles[0].radius = 12000", "at most 10000 m"],
    );
}

#[test]
fn too_many_obstacles_are_refused() {
    let many: String = (0..1001)
        .map(|i| format!("[[obstacles]]\ncenter = [{}.0, -500.0]\nradius = 1.0\n", i))
        .collect();
    rejects(
        &GOOD.replace(
            "[[obstacles]]\ncenter = [150.0, 100.0]\nradius = 10.0\n",
            &many,
        ),
        &["obstacles", "1001 given", "at most 1000"],
    );
}

#[test]
fn generators_beyond_range_are_refused_before_drawing() {
    let gen_ = |body: &str| GOOD.replace("positions = [[50.0, 60.0], [120.0, 140.0]]", body);
    rejects(
        &gen_("kind = \"gaussian\"\ncount = 15\ncenter = [1.5e12, 1.5e12]\nsigma = 50.0"),
        &["targets.center", "10000 m"],
    );
    rejects(
        &gen_("kind = \"gaussian\"\ncount = 15\ncenter = [150.0, 150.0]\nsigma = 5e13"),
        &["targets.sigma", "at most 10000 m"],
    );
    rejects(
        &gen_("kind = \"uniform\"\ncount = 15\nmin = [0.0, 0.0]\nmax = [3e12, 3e12]"),
        &["targets.max", "10000 m"],
    );
}

#[test]
fn too_many_targets_are_refused() {
    let gen_ = |body: &str| GOOD.replace("positions = [[50.0, 60.0], [120.0, 140.0]]", body);
    rejects(
        &gen_("kind = \"uniform\"\ncount = 10001\nmin = [0.0, 0.0]\nmax = [2000.0, 2000.0]"),
        &["targets.count = 10001", "1..=10000"],
    );
    let positions: Vec<String> = (0..10_001)
        .map(|i| format!("[{}.0, {}.0]", i % 100, i / 100))
        .collect();
    rejects(
        &gen_(&format!("positions = [{}]", positions.join(", "))),
        &["targets.positions", "10001 given", "at most 10000"],
    );
}

#[test]
fn an_altitude_beyond_range_is_refused() {
    rejects(
        &GOOD.replace(
            "[current]",
            "[params]\naltitude = 2e4\nbeta_dbm = 80.0\nrho0_dbm = 80.0\n[current]",
        ),
        &["params.altitude = 20000", "at most 10000 m"],
    );
}

#[test]
fn a_slot_out_of_range_is_refused() {
    rejects(
        &GOOD.replace(
            "[current]",
            "[params]\nslot = 3600.0\npulse = 18.0\n[current]",
        ),
        &["params.slot = 3600", "[0.01, 10] s"],
    );
    rejects(
        &GOOD.replace(
            "[current]",
            "[params]\nslot = 0.001\npulse = 0.000005\n[current]",
        ),
        &["params.slot = 0.001", "[0.01, 10] s"],
    );
}

#[test]
fn a_uav_faster_than_its_rotor_tips_is_refused() {
    rejects(
        &GOOD.replace("[current]", "[params]\nv_uav_max = 1e12\n[current]"),
        &["params.v_uav_max", "below params.u_tip = 120"],
    );
}

#[test]
fn water_speeds_beyond_range_are_refused() {
    rejects(
        &GOOD.replace("[current]", "[params]\nv_usv_max = 1000.0\n[current]"),
        &["params.v_usv_max = 1000", "at most 50 m/s"],
    );
    rejects(
        &GOOD.replace("vw_max = 1.0", "vw_max = -300.0"),
        &["current.vw_max = -300", "50 m/s"],
    );
}

#[test]
fn a_mission_longer_than_100000_slots_is_refused() {
    // The USV crosses 25.5 km at 10 m/s in 0.02 s slots: at least 127 280 slots.
    let text = GOOD
        .replace("start = [0.0, 0.0]", "start = [-9000.0, -9000.0]")
        .replace("end = [300.0, 300.0]", "end = [9000.0, 9000.0]")
        .replace(
            "[current]",
            "[params]\nslot = 0.02\npulse = 0.0001\n[current]",
        );
    rejects(
        &text,
        &["params.slot = 0.02", "127280 slots", "100000 allowed"],
    );
    // The same in 0.05 s slots (50 912) is inside the range.
    load(&text.replace(
        "slot = 0.02\npulse = 0.0001",
        "slot = 0.05\npulse = 0.00025",
    ))
    .unwrap();
}

#[test]
fn what_plans_today_stays_inside_the_range() {
    for d in scenarios::all_builtin().unwrap() {
        scenarios::bounds::check(&d.scenario).unwrap();
    }
    // The eleven generated paper-default layouts of the comparison (seeds 1-11).
    for seed in 1..=11 {
        let text = format!("name = \"x\"\nextends = \"paper-default\"\n[targets]\nseed = {seed}\n");
        assert_eq!(load(&text).unwrap().scenario.targets.len(), 15);
    }
    // 1000 targets over a 2 km square, and a layout at the corners of the range.
    let big = GOOD.replace(
        "positions = [[50.0, 60.0], [120.0, 140.0]]",
        "kind = \"uniform\"\ncount = 1000\nmin = [0.0, 0.0]\nmax = [2000.0, 2000.0]\nseed = 1",
    );
    let big = load(&big).unwrap().scenario;
    assert_eq!(big.targets.len(), 1000);
    assert!(scenarios::bounds::slots_lower_bound(&big) >= 125.0);
    load(
        &GOOD
            .replace("start = [0.0, 0.0]", "start = [-10000.0, -10000.0]")
            .replace("end = [300.0, 300.0]", "end = [10000.0, 10000.0]")
            .replace("[120.0, 140.0]", "[10000.0, -10000.0]"),
    )
    .unwrap();
}

#[test]
fn the_link_keys_of_truth_and_monte_carlo_load_and_bad_values_are_named() {
    use models::ChannelState;
    let def = load(GOOD).unwrap();
    assert!(!def.scenario.truth.fading, "no fading unless asked for");
    assert_eq!(def.scenario.truth.channel_state, ChannelState::Estimated);
    assert_eq!(def.monte_carlo.channel_state, ChannelState::Estimated);
    let chosen = format!(
        "{GOOD}\n[truth]\nfading = true\nrician_k_db = 10.0\ncoherence_time = 4.0\n\
         channel_state = \"delayed\"\ncsi_nmse_db = -25.0\noutage_probability = 1e-3\n\
         [monte_carlo]\nchannel_state = \"none\"\nfading_correlation = 0.0\n"
    );
    let def = load(&chosen).unwrap();
    let link = def.scenario.truth.link(def.scenario.params.slot).unwrap();
    assert_eq!(link.state, ChannelState::Delayed);
    assert!((link.fading.correlation - (-0.25f64).exp()).abs() < 1e-15);
    assert!((link.pilot_nmse - 10f64.powf(-2.5)).abs() < 1e-15);
    assert_eq!(link.outage, 1e-3);
    assert_eq!(def.monte_carlo.channel_state, ChannelState::None);
    assert_eq!(def.monte_carlo.fading_correlation, Some(0.0));
    for (table, line, needles) in [
        (
            "truth",
            "channel_state = \"perfect\"",
            vec!["perfect", "estimated"],
        ),
        ("monte_carlo", "channel_state = 3", vec!["channel_state"]),
        (
            "truth",
            "fading_correlation = 1.5",
            vec!["truth.fading_correlation = 1.5", "[0, 1]"],
        ),
        (
            "monte_carlo",
            "fading_correlation = 0.5\ncoherence_time = 2.0",
            vec!["monte_carlo", "not both"],
        ),
        (
            "truth",
            "coherence_time = 0.0",
            vec!["truth.coherence_time = 0", "> 0 s"],
        ),
        (
            "truth",
            "csi_nmse_db = nan",
            vec!["truth.csi_nmse_db = NaN", "[-200, 30]"],
        ),
        (
            "monte_carlo",
            "outage_probability = 0.7",
            vec!["monte_carlo.outage_probability = 0.7", "(0, 0.5)"],
        ),
        (
            "truth",
            "rician_k_db = 99.0",
            vec!["truth.rician_k_db = 99", "[-30, 60]"],
        ),
    ] {
        rejects(&format!("{GOOD}\n[{table}]\n{line}\n"), &needles);
    }
}

#[test]
fn a_value_with_a_newline_is_quoted_on_the_errors_one_line() {
    // Found by the `load` fuzz target: the array's value was quoted as a TOML multi-line string.
    let text = GOOD.replace(
        "[current]",
        "[params]\narray = \"QQ\\nar\"\nantennas_x = 2\nantennas_y = 2\n[current]",
    );
    rejects(&text, &["params.antennas_x", "\"QQ\\nar\""]);
}

#[test]
fn a_wrong_type_in_an_extending_file_names_the_key() {
    // Merged with its base, the file has no text to point into: the key's path says where.
    rejects(
        "extends = \"paper-default\"\nname = \"x\"\n[params]\ngamma_c = \"high\"\n",
        &["params.gamma_c", "invalid type"],
    );
    rejects(
        "extends = \"paper-default\"\nname = \"x\"\n[truth]\nnoise = [1]\n",
        &["truth.noise"],
    );
}

#[test]
fn the_planner_s_options_load_from_their_sub_tables_and_are_refused_out_of_range() {
    let def = load(&format!(
        "{GOOD}\n[planner.search]\nscreen_margin = 0.05\nstandoff_caps = [90.0, 100.0]\n\
         [planner.replanner]\nmax_hover_extension = 6\n"
    ))
    .unwrap();
    let options = &def.scenario.planner.options;
    assert_eq!(options.search.screen_margin, 0.05);
    assert_eq!(options.search.standoff_caps, [90.0, 100.0]);
    assert_eq!(options.replanner.max_hover_extension, 6);
    assert_eq!(options.mission, models::MissionOptions::default());
    for (table, key, bad, range) in [
        ("search", "screen_margin", "1.5", "[0, 1]"),
        ("search", "pre_screened", "0", "[1, 100000]"),
        ("search", "standoff_caps", "[0.5]", "each in [1, 10000]"),
        ("mission", "skip_above", "nan", "[0, 1]"),
        ("replanner", "relaxed_outages", "[0.1, 0.01]", "increasing"),
    ] {
        rejects(
            &format!("{GOOD}\n[planner.{table}]\n{key} = {bad}\n"),
            &[&format!("planner.{table}.{key}"), range],
        );
    }
    rejects(
        &format!("{GOOD}\n[planner.search]\nscreen_margn = 0.05\n"),
        &["screen_margn"],
    );
}

#[test]
fn the_faults_tables_load_and_bad_values_are_named() {
    use models::Vehicle;
    let def = load(GOOD).unwrap();
    assert!(def.scenario.faults.is_none() && def.monte_carlo.faults.is_none());
    let chosen = format!(
        "{GOOD}\n[faults.thrust]\nfrom_slot = 60\nfraction = 0.5\n\
         [faults.dropout]\nvehicle = \"usv\"\nfrom_slot = 40\nslots = 10\n\
         [faults.blockage]\nfrom_slot = 80\nslots = 5\nloss_db = 15.0\n\
         [faults.battery]\ncapacity_kj = 34.0\nreserve_kj = 0.6\n\
         [monte_carlo.faults]\nblockage_db = 15.0\nbattery_margin = 0.1\n"
    );
    let def = load(&chosen).unwrap();
    let f = def.scenario.faults;
    assert_eq!(f.thrust.unwrap().fraction, 0.5);
    assert_eq!(f.dropout.unwrap().vehicle, Vehicle::Usv);
    assert_eq!(f.blockage_loss_db(82), 15.0);
    assert_eq!(f.battery.unwrap().reserve_kj, 0.6);
    assert_eq!(def.monte_carlo.faults.blockage_db, Some(15.0));
    assert_eq!(def.monte_carlo.faults.battery_margin, Some(0.1));
    for (table, line, needles) in [
        (
            "faults.thrust",
            "from_slot = 3\nfraction = 1.5",
            vec!["faults.thrust.fraction = 1.5", "(0, 1]"],
        ),
        (
            "faults.dropout",
            "vehicle = \"boat\"\nfrom_slot = 3\nslots = 2",
            vec!["boat", "usv"],
        ),
        (
            "faults.blockage",
            "from_slot = 3\nslots = 0\nloss_db = 10.0",
            vec!["faults.blockage.slots = 0", "[1, 100000]"],
        ),
        (
            "faults.blockage",
            "from_slot = 3\nslots = 2",
            vec!["loss_db"],
        ),
        (
            "faults.battery",
            "capacity_kj = 10.0\nreserve_kj = 12.0",
            vec!["faults.battery.reserve_kj = 12", "capacity_kj = 10"],
        ),
        (
            "monte_carlo.faults",
            "blockage_db = 90.0",
            vec!["monte_carlo.faults.blockage_db = 90", "(0, 60]"],
        ),
        ("faults", "flood = true", vec!["flood"]),
    ] {
        rejects(&format!("{GOOD}\n[{table}]\n{line}\n"), &needles);
    }
}
