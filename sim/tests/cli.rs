//! The command line as a user meets it: listing, bad input, exit codes.

mod common;
use common::{scenario_file, sim};

#[test]
fn list_prints_the_ten_builtin_scenarios() {
    let out = sim(&["list"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let names: Vec<&str> = text
        .lines()
        .map(|l| l.split_whitespace().next().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "paper-default",
            "wave3",
            "wave-3",
            "k32",
            "k56",
            "sigma30",
            "sigma50",
            "gs1",
            "gs5",
            "pmax15"
        ]
    );
    assert!(
        text.contains("vw_max = 3 m/s"),
        "descriptions are printed: {text}"
    );
}

#[test]
fn a_bad_file_exits_non_zero_with_a_one_line_reason() {
    let (_dir, bad) = scenario_file(
        "bad.toml",
        "name = \"bad\"\nstart = [0.0, 0.0]\nend = [1.0, 1.0]\n[params]\np_max = -3.0\n[targets]\npositions = [[1.0, 1.0]]\n",
    );
    let out = sim(&["plan", "--scenario-file", bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    assert!(err.contains("bad.toml") && err.contains("p_max"), "{err}");
    assert!(!err.contains("panicked"));
}

#[test]
fn a_planner_option_out_of_range_exits_2_naming_the_key_and_its_range() {
    let (_dir, bad) = scenario_file(
        "bad.toml",
        "name = \"bad\"\nstart = [0.0, 0.0]\nend = [1.0, 1.0]\n[targets]\npositions = [[1.0, 1.0]]\n[planner.search]\nscreen_margin = 2.0\n",
    );
    let out = sim(&["plan", "--scenario-file", bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    assert!(
        err.contains("bad.toml")
            && err.contains("planner.search.screen_margin")
            && err.contains("[0, 1]"),
        "{err}"
    );
}

#[test]
fn a_layout_in_1e12_m_is_refused_at_load_with_exit_code_2() {
    // A unit typo: every position in 1e12 m. Refused before any planning (scenarios::bounds),
    // naming the first field out of range.
    let (dir, file) = scenario_file(
        "typo.toml",
        "name = \"typo\"\nstart = [0.0, 0.0]\nend = [3e12, 3e12]\n[targets]\npositions = [[5e11, 6e11], [1.2e12, 1.4e12]]\n",
    );
    for cmd in ["run", "plan"] {
        let out = sim(&[cmd, "--scenario-file", file.to_str().unwrap(), "--out"]
            .into_iter()
            .chain([dir.path().join(cmd).to_str().unwrap()])
            .collect::<Vec<_>>());
        assert_eq!(out.status.code(), Some(2), "{cmd}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.lines().count(), 1, "one line: {err}");
        assert!(
            err.contains("typo.toml")
                && err.contains("end = [3000000000000")
                && err.contains("10000 m"),
            "{err}"
        );
        assert!(!dir.path().join(cmd).exists(), "nothing written: {cmd}");
    }
}

#[test]
fn a_swept_value_beyond_the_range_is_exit_code_2() {
    let dir = tempfile::tempdir().unwrap();
    let out = sim(&[
        "sweep",
        "sigma",
        "--scenario",
        "paper-default",
        "--values",
        "50,1e12",
        "--seeds",
        "1",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    assert!(
        err.contains("value 1000000000000") && err.contains("targets[0]"),
        "{err}"
    );
}

#[test]
fn an_unknown_scenario_names_the_available_ones() {
    let out = sim(&["--scenario", "wave4"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("wave4") && err.contains("wave3"), "{err}");
}

#[test]
fn missing_scenario_argument_is_bad_input() {
    let out = sim(&["plan"]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn compare_plans_all_three_methods_and_writes_its_files() {
    let dir = tempfile::tempdir().unwrap();
    let out = sim(&[
        "compare",
        "--scenario",
        "paper-default",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    for m in ["proposed", "sequential-access", "leader-follower"] {
        assert!(
            text.lines()
                .any(|l| l.starts_with(m) && l.trim_end().ends_with("yes")),
            "{m} verified: {text}"
        );
    }
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("compare.json")).unwrap())
            .unwrap();
    assert_eq!(v["methods"].as_array().unwrap().len(), 3);
    assert!(
        v["methods"]
            .as_array()
            .unwrap()
            .iter()
            .all(|m| m["verified"] == true)
    );
    assert!(dir.path().join("compare.svg").is_file());
}

#[test]
fn probed_hover_lengths_on_the_command_line_set_the_planner_choice() {
    let dir = tempfile::tempdir().unwrap();
    let plan = |extra: &[&str]| {
        let mut args = vec![
            "plan",
            "--scenario",
            "paper-default",
            "--out",
            dir.path().to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let out = sim(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = String::from_utf8(out.stdout).unwrap();
        let total: f64 = text
            .lines()
            .find(|l| l.starts_with("energy (kJ):"))
            .and_then(|l| l.split("total").nth(1))
            .and_then(|t| t.split_whitespace().next())
            .and_then(|t| t.parse().ok())
            .unwrap_or_else(|| panic!("no total in {text}"));
        (text, total)
    };
    let (probed, probed_kj) = plan(&["--probed-hover-lengths"]);
    let (default, default_kj) = plan(&[]);
    assert!(
        probed.contains("hover lengths probed with P6 before P3"),
        "{probed}"
    );
    assert!(!default.contains("hover lengths probed"), "{default}");
    // A larger search (clusters with the hover lengths of P6 too) never plans dearer.
    assert!(probed_kj <= default_kj, "{probed_kj} vs {default_kj}");
}

#[test]
fn a_plan_longer_than_the_progress_delay_prints_no_progress_into_a_pipe() {
    // 150 targets plan for several seconds, longer than the 2 s after which a terminal shows
    // progress; stderr here is a pipe, so nothing at all may reach it.
    let (dir, file) = scenario_file(
        "wide.toml",
        "name = \"wide\"\nstart = [0.0, 0.0]\nend = [800.0, 800.0]\n[params]\nbeta_dbm = 11.79\n\
         [targets]\nkind = \"uniform\"\ncount = 150\nmin = [0.0, 0.0]\nmax = [800.0, 800.0]\nseed = 2\n",
    );
    let started = std::time::Instant::now();
    let out = sim(&[
        "plan",
        "--scenario-file",
        file.to_str().unwrap(),
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{out:?}");
    assert!(
        out.stderr.is_empty(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(dir.path().join("plan.json").exists());
    eprintln!("planned in {:.1} s", started.elapsed().as_secs_f64());
}
