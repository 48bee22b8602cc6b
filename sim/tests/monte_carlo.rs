//! Monte Carlo studies: independent of --jobs and of sharding, resumable, honest about failures,
//! and exact when nothing is perturbed.

use sim::monte_carlo::{StudyOptions, merge, study};
use std::path::Path;

fn small() -> scenarios::Definition {
    let text = r#"
name = "mc-small"
description = "paper-default with four targets"
extends = "paper-default"
[targets]
count = 4
"#;
    scenarios::load_str(text, "mc-small.toml", Path::new(".")).unwrap()
}

fn options(out: &Path, runs: usize, jobs: usize) -> StudyOptions {
    StudyOptions {
        runs,
        jobs,
        seed: 7,
        compare_open_loop: false,
        shard: None,
        resume: false,
        out: out.to_path_buf(),
        progress: false,
    }
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap()
}

#[test]
fn jobs_shards_and_resume_give_the_same_runs_csv() {
    let def = small();
    let dir = tempfile::tempdir().unwrap();
    let one = dir.path().join("one");
    let s = study(&def, &options(&one, 3, 1)).unwrap();
    assert_eq!(s.runs, 3);
    let reference = read(&one.join("runs.csv"));
    assert_eq!(reference.lines().count(), 4, "header and three rows");
    // --jobs 2
    let two = dir.path().join("two");
    study(&def, &options(&two, 3, 2)).unwrap();
    assert_eq!(read(&two.join("runs.csv")), reference);
    // Shards 0/3, 1/3, 2/3, merged.
    let mut shards = Vec::new();
    for k in 0..3 {
        let d = dir.path().join(format!("shard{k}"));
        study(
            &def,
            &StudyOptions {
                shard: Some((k, 3)),
                ..options(&d, 3, 1)
            },
        )
        .unwrap();
        assert_eq!(read(&d.join("runs.csv")).lines().count(), 2);
        shards.push(d);
    }
    let merged = dir.path().join("merged");
    merge(&shards, &merged).unwrap();
    assert_eq!(read(&merged.join("runs.csv")), reference);
    // A killed study: two finished rows and a torn third line in the part file.
    let killed = dir.path().join("killed");
    std::fs::create_dir_all(&killed).unwrap();
    let rows: Vec<&str> = reference.lines().skip(1).collect();
    std::fs::write(
        killed.join("runs.csv.part"),
        format!("{}\n{}\n{}", rows[0], rows[2], &rows[1][..20]),
    )
    .unwrap();
    study(
        &def,
        &StudyOptions {
            resume: true,
            ..options(&killed, 3, 2)
        },
    )
    .unwrap();
    assert_eq!(
        read(&killed.join("runs.csv")),
        reference,
        "no duplicate or missing row"
    );
    assert!(!killed.join("runs.csv.part").exists());
}

#[test]
fn without_perturbation_every_run_realizes_its_plan() {
    let text = r#"
name = "mc-none"
extends = "paper-default"
[targets]
count = 4
[monte_carlo]
current_scale_error = 0.0
current_shift = 0.0
gust_amplitude = 0.0
current_noise = 0.0
position_noise = 0.0
fading = false
thrust_fraction_min = 1.0
"#;
    let def = scenarios::load_str(text, "mc-none.toml", Path::new(".")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let s = study(&def, &options(dir.path(), 3, 2)).unwrap();
    assert_eq!(s.planned_runs, 3);
    for line in read(&dir.path().join("runs.csv")).lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let (planned, realized): (f64, f64) = (f[13].parse().unwrap(), f[14].parse().unwrap());
        assert!(
            (realized - planned).abs() <= 0.01 * planned,
            "planned {planned} realized {realized}"
        );
    }
}

#[test]
fn a_scenario_that_never_plans_gives_error_rows_and_a_failing_status() {
    // The only target sits deep inside an obstacle: the USV can never be within reach of a
    // hover point, whatever is drawn.
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("hopeless.toml");
    std::fs::write(
        &file,
        r#"
name = "hopeless"
start = [0.0, 0.0]
end = [10.0, 0.0]
[params]
beta_dbm = 11.79
[targets]
positions = [[500.0, 500.0]]
[[obstacles]]
center = [500.0, 500.0]
radius = 300.0
"#,
    )
    .unwrap();
    let out = dir.path().join("mc");
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_sim"))
        .args([
            "monte-carlo",
            "--scenario-file",
            file.to_str().unwrap(),
            "--runs",
            "2",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(
        status.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    let csv = read(&out.join("runs.csv"));
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(rows.len(), 2);
    assert!(
        rows.iter().all(|r| r.contains("P3") || r.contains("hover")),
        "{csv}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&read(&out.join("summary.json"))).unwrap();
    assert_eq!(summary["failed_runs"], 2);
}
