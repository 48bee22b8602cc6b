//! The command line as a user meets it: listing, bad input, exit codes.

use std::process::Command;

fn sim(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_sim"))
        .args(args)
        .output()
        .expect("sim runs")
}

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
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "name = \"bad\"\nstart = [0.0, 0.0]\nend = [1.0, 1.0]\n[params]\np_max = -3.0\n[targets]\npositions = [[1.0, 1.0]]\n").unwrap();
    let out = sim(&["plan", "--scenario-file", bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    assert!(err.contains("bad.toml") && err.contains("p_max"), "{err}");
    assert!(!err.contains("panicked"));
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
