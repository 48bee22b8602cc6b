//! Monte Carlo studies: independent of --jobs and of sharding, resumable, honest about failures,
//! and exact when nothing is perturbed.

mod common;
use common::scenario_file;
use sim::monte_carlo::{MergeError, ShardProblem, StudyOptions, merge, study};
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
fn merge_names_missing_and_unfinished_shards_and_merges_nothing() {
    let def = small();
    let dir = tempfile::tempdir().unwrap();
    let shard = |k: usize, resume: bool| StudyOptions {
        shard: Some((k, 2)),
        resume,
        ..options(&dir.path().join(format!("shard-{k}")), 4, 1)
    };
    let (s0, s1) = (dir.path().join("shard-0"), dir.path().join("shard-1"));
    study(&def, &shard(0, false)).unwrap();
    study(&def, &shard(1, false)).unwrap();
    let whole = dir.path().join("whole");
    merge(&[s0.clone(), s1.clone()], &whole).unwrap();
    let reference = read(&whole.join("runs.csv"));
    assert_eq!(reference.lines().count(), 5, "header and four rows");
    let meta: serde_json::Value = serde_json::from_str(&read(&whole.join("study.json"))).unwrap();
    assert_eq!(meta["runs"], 4);
    assert!(
        meta.get("shard").is_none(),
        "a merged study is a whole one: {meta}"
    );

    // A shard folder left out, and one that was never created.
    let out = dir.path().join("merged");
    let never = dir.path().join("shard-9");
    assert_eq!(
        merge(std::slice::from_ref(&s0), &out),
        Err(MergeError::Incomplete(vec![ShardProblem::NotGiven {
            shard: (1, 2)
        }]))
    );
    assert_eq!(
        merge(&[s0.clone(), never.clone()], &out),
        Err(MergeError::Incomplete(vec![
            ShardProblem::NotStarted { dir: never.clone() },
            ShardProblem::NotGiven { shard: (1, 2) }
        ]))
    );
    // Shard 1 killed after its first run: the part file holds one row and a torn line.
    let rows: Vec<String> = read(&s1.join("runs.csv"))
        .lines()
        .skip(1)
        .map(String::from)
        .collect();
    std::fs::remove_file(s1.join("runs.csv")).unwrap();
    std::fs::write(
        s1.join("runs.csv.part"),
        format!("{}\n{}", rows[0], &rows[1][..10]),
    )
    .unwrap();
    let unfinished = ShardProblem::Unfinished {
        dir: s1.clone(),
        shard: (1, 2),
        done: 1,
        expected: 2,
    };
    assert_eq!(
        merge(&[s0.clone(), s1.clone()], &out),
        Err(MergeError::Incomplete(vec![unfinished.clone()]))
    );
    assert!(!out.exists(), "nothing is written from an incomplete study");
    // The command line: exit status 1, every problem named on one line.
    let cli = std::process::Command::new(env!("CARGO_BIN_EXE_sim"))
        .args(["monte-carlo", "merge"])
        .args([&s0, &s1, &never])
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&cli.stderr);
    assert_eq!(cli.status.code(), Some(1), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.contains(&unfinished.to_string()), "{stderr}");
    assert!(stderr.contains("shard-9: not started"), "{stderr}");
    assert!(!out.exists());

    // A resumed study of other parameters is refused before it runs anything.
    let other = StudyOptions {
        seed: 8,
        ..shard(1, true)
    };
    let e = study(&def, &other).unwrap_err();
    assert!(e.contains("--seed 7, not 8"), "{e}");
    // Resumed, shard 1 runs its one unfinished run, and the merge is the whole study's.
    let resumed = study(&def, &shard(1, true)).unwrap();
    assert_eq!(resumed.timing.map(|t| t.runs), Some(1));
    merge(&[s0.clone(), s1.clone()], &out).unwrap();
    assert_eq!(read(&out.join("runs.csv")), reference);
    assert_eq!(
        read(&out.join("summary.json")),
        read(&whole.join("summary.json"))
    );

    // Shards of two different studies, and one shard twice, are bad input.
    let copy = dir.path().join("copy");
    std::fs::create_dir_all(&copy).unwrap();
    for f in ["runs.csv", "study.json"] {
        std::fs::copy(s1.join(f), copy.join(f)).unwrap();
    }
    let e = merge(&[s0.clone(), s1.clone(), copy.clone()], &out).unwrap_err();
    assert!(
        matches!(&e, MergeError::Invalid(m) if m.contains("shard 1/2 is in two folders")),
        "{e}"
    );
    let text = read(&copy.join("study.json")).replace("\"seed\": 7", "\"seed\": 9");
    std::fs::write(copy.join("study.json"), text).unwrap();
    let e = merge(&[s0.clone(), copy.clone()], &out).unwrap_err();
    assert!(
        matches!(&e, MergeError::Invalid(m) if m.contains("not shards of one study: --seed 7 and 9")),
        "{e}"
    );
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
    let (dir, file) = scenario_file(
        "hopeless.toml",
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
    );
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
