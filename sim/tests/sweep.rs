//! `sim sweep`: the CSV re-plots to the figure the sweep drew, the paper's Section VI trends hold
//! on small sweeps, and bad input is exit code 2.
//!
//! The trends were measured in release first (the current figures are in `docs/results.md`,
//! "The sweeps"); each test runs the fewest plans that show its trend on the default layout. The
//! figures in the tests' comments are those of commit bbef098 (2026-12-12), before the search
//! over hover plans: the directions still hold, the digits have moved.

use sim::sweep::{Figure, Study, StudyResult, SweepOptions, Values, figure, read_csv, sweep};
mod common;
use common::{scenario_file, sim};

fn run(study: Study, x: &[f64], lines: &[f64], seeds: usize, dir: &std::path::Path) -> StudyResult {
    let def = scenarios::builtin("paper-default").unwrap();
    let options = SweepOptions {
        seeds: Some(seeds),
        jobs: 2,
        out: dir.to_path_buf(),
        progress: false,
        values: Some(Values {
            x: x.to_vec(),
            lines: lines.to_vec(),
        }),
    };
    let mut results = sweep(&[study], &def, &options).unwrap();
    assert_eq!(results.len(), 1);
    results.pop().unwrap()
}

/// The CSV read back gives the rows and the figure the sweep plotted.
fn assert_round_trip(result: &StudyResult, dir: &std::path::Path) -> Figure {
    let name = result.study.name();
    let rows = read_csv(&dir.join(format!("{name}.csv"))).unwrap();
    assert_eq!(rows.len(), result.rows.len());
    let back = figure(result.study, &rows);
    assert_eq!(back, result.figure, "{name}: the CSV re-plots differently");
    assert!(!back.series.is_empty(), "{name}: nothing plotted");
    let svg = std::fs::read_to_string(dir.join(format!("{name}.svg"))).unwrap();
    assert!(svg.starts_with("<svg"), "{name}.svg is an SVG");
    back
}

/// The y of the only point at `x` of the series `label`.
fn energy_at(fig: &Figure, label: &str, x: f64) -> f64 {
    fig.series
        .iter()
        .find(|s| s.label == label)
        .and_then(|s| s.points.iter().find(|p| p.x == x))
        .unwrap_or_else(|| panic!("no point {label} at {x}: {fig:?}"))
        .y
}

#[test]
fn energy_grows_with_the_target_spread() {
    // bbef098, release, paper-default, seeds 1..=5: sigma 30 m: 39.53, 42.21, 39.48, 39.71, 39.06 kJ
    // (mean 40.00); sigma 80 m: 39.72, 43.58, 39.74, 49.04, 47.69 kJ (mean 43.95). Single
    // layouts barely change (seed 1), so the test compares the means of five.
    let dir = tempfile::tempdir().unwrap();
    let result = run(Study::Sigma, &[30.0, 80.0], &[], 5, dir.path());
    let fig = assert_round_trip(&result, dir.path());
    let line = &fig.series[0];
    assert_eq!(line.points.len(), 2);
    let (tight, wide) = (&line.points[0], &line.points[1]);
    assert!(
        tight.n >= 4 && wide.n >= 4,
        "too many failed points: {fig:?}"
    );
    assert!(
        wide.y > tight.y,
        "sigma 80 m: {:.2} kJ, sigma 30 m: {:.2} kJ",
        wide.y,
        tight.y
    );
    assert!(tight.lo <= tight.y && tight.y <= tight.hi);
}

#[test]
fn energy_grows_with_the_cumulative_sensing_requirement() {
    // bbef098, release, paper-default layout, Gamma_c = 13: Gamma_s_total 10, 12, 14 dB give 39.09,
    // 39.55, 41.95 kJ.
    let dir = tempfile::tempdir().unwrap();
    let result = run(Study::GammaC, &[13.0], &[10.0, 16.0], 1, dir.path());
    let fig = assert_round_trip(&result, dir.path());
    let low = energy_at(&fig, "Gamma_s_total = 10 dB", 13.0);
    let high = energy_at(&fig, "Gamma_s_total = 16 dB", 13.0);
    assert!(high > low, "16 dB: {high:.2} kJ, 10 dB: {low:.2} kJ");
}

#[test]
fn energy_grows_with_the_rate_requirement() {
    // bbef098, release, paper-default layout, Gamma_s_total = 12 dB: Gamma_c 10, 11, 12, 13
    // give 36.61, 36.84, 36.57, 39.55 kJ (rising from 10 to 13, not monotonically in between).
    let dir = tempfile::tempdir().unwrap();
    let result = run(Study::GammaC, &[10.0, 13.0], &[12.0], 1, dir.path());
    let fig = assert_round_trip(&result, dir.path());
    let low = energy_at(&fig, "Gamma_s_total = 12 dB", 10.0);
    let high = energy_at(&fig, "Gamma_s_total = 12 dB", 13.0);
    assert!(
        high > low,
        "Gamma_c 13: {high:.2} kJ, Gamma_c 10: {low:.2} kJ"
    );
}

#[test]
fn upstream_costs_more_than_downstream() {
    // bbef098, release: vw_max = +3 m/s: 33.93 kJ, -3 m/s: 92.46 kJ (the paper: 62.34 and
    // 87.20 kJ).
    let dir = tempfile::tempdir().unwrap();
    let result = run(Study::Wave, &[3.0, -3.0], &[], 1, dir.path());
    let fig = assert_round_trip(&result, dir.path());
    let down = energy_at(&fig, "v_max^w = 3 m/s", 3.0);
    let up = energy_at(&fig, "v_max^w = -3 m/s", -3.0);
    assert!(up > down, "wave-3: {up:.2} kJ, wave3: {down:.2} kJ");
}

#[test]
fn power_rows_per_slot_re_plot_and_respect_p_max() {
    let dir = tempfile::tempdir().unwrap();
    let result = run(Study::Power, &[20.0], &[], 1, dir.path());
    let fig = assert_round_trip(&result, dir.path());
    let labels: Vec<&str> = fig.series.iter().map(|s| s.label.as_str()).collect();
    assert_eq!(labels, ["communication", "sensing"]);
    let plan = &result.rows[0];
    assert_eq!(plan.slot, 0);
    assert_eq!(fig.series[0].points.len() as f64, plan.mission_s);
    for r in result.rows.iter().filter(|r| r.slot > 0) {
        assert!(r.comm_w + r.sensing_w <= 20.0 + 1e-6, "slot {}", r.slot);
        assert!(
            r.mode == "hovering" || r.sensing_w == 0.0,
            "slot {}",
            r.slot
        );
    }
}

#[test]
fn an_invalid_point_is_a_row_with_its_error() {
    let dir = tempfile::tempdir().unwrap();
    let result = run(Study::ZGammaS, &[0.0], &[3.0], 1, dir.path());
    assert_eq!((result.points, result.failed_points), (1, 1));
    let rows = read_csv(&dir.path().join("z-gamma-s.csv")).unwrap();
    let lines = |rows: &[sim::sweep::Row]| rows.iter().map(|r| r.csv()).collect::<Vec<_>>();
    assert_eq!(lines(&rows), lines(&result.rows));
    assert!(rows[0].error.contains("z_max"), "{}", rows[0].error);
    assert!(figure(Study::ZGammaS, &rows).series.is_empty());
}

#[test]
fn bad_arguments_are_exit_code_2_and_name_the_argument() {
    let cases: [(&[&str], &[&str]); 4] = [
        (&["sweep", "sigmaa"], &["sigmaa", "STUDY", "z-gamma-s"]),
        (&["sweep", "sigma", "--seeds", "0"], &["--seeds", "0"]),
        (&["sweep", "sigma", "--seeds", "many"], &["--seeds", "many"]),
        (&["sweep"], &["STUDY", "--all"]),
    ];
    for (args, words) in cases {
        let out = sim(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8(out.stderr).unwrap();
        for w in words {
            assert!(err.contains(w), "{args:?}: `{w}` not in {err}");
        }
    }
}

#[test]
fn a_study_the_scenario_cannot_carry_is_exit_code_2() {
    let (dir, file) = scenario_file(
        "fixed.toml",
        "name = \"fixed\"\nstart = [0.0, 0.0]\nend = [300.0, 300.0]\n[targets]\nkind = \"positions\"\npositions = [[100.0, 100.0]]\n",
    );
    let out = sim(&[
        "sweep",
        "sigma",
        "--scenario-file",
        file.to_str().unwrap(),
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("sigma") && err.contains("Gaussian"), "{err}");
}
