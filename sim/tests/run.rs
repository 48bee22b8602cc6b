//! The co-simulator end to end: closed loop on the model, a stronger true current, determinism,
//! and the recording read back with rerun's own decoder.

use sim::run::{RunOptions, simulate, slots_csv};

fn wave3() -> models::Scenario {
    scenarios::builtin("wave3").unwrap().scenario
}

#[test]
fn wave3_closed_loop_on_the_model_holds_every_constraint_and_the_energy() {
    let s = wave3();
    let m = planner::plan(&s).unwrap();
    let (records, summary) = simulate(&s, &m.plan, &RunOptions::default(), None);
    assert_eq!(records.len(), m.plan.slots.len());
    for r in &records {
        assert!(r.rate_ok, "slot {}: rate {}", r.n, r.rate);
        assert!(
            r.power_ok,
            "slot {}: power {}",
            r.n,
            r.comm_power + r.sensing_power
        );
        assert!(
            r.speed_ok,
            "slot {}: speeds {} {}",
            r.n, r.uav_speed, r.usv_speed
        );
        assert!(
            r.clearance >= 0.0,
            "slot {}: clearance {}",
            r.n,
            r.clearance
        );
        assert!(!r.contact, "slot {}: collision", r.n);
    }
    assert_eq!(summary.targets_short, 0, "{:?}", summary.targets);
    assert_eq!(summary.slots_all_ok, records.len());
    let rel =
        (summary.realized_total_kj - summary.planned_total_kj).abs() / summary.planned_total_kj;
    assert!(
        rel < 0.05,
        "realized {} vs planned {} kJ",
        summary.realized_total_kj,
        summary.planned_total_kj
    );
    assert!(
        summary.end_error_m[0] < 2.0 && summary.end_error_m[1] < 2.0,
        "{:?}",
        summary.end_error_m
    );
}

#[test]
fn with_a_stronger_true_current_replanning_keeps_at_least_as_many_slots_feasible() {
    let mut s = wave3();
    s.truth.scale = 1.2;
    let m = planner::plan(&s).unwrap();
    let (_, closed) = simulate(&s, &m.plan, &RunOptions::default(), None);
    let open_options = RunOptions {
        replan: false,
        ..RunOptions::default()
    };
    let (_, open) = simulate(&s, &m.plan, &open_options, None);
    assert!(
        closed.slots_all_ok >= open.slots_all_ok,
        "closed {} vs open {} slots with every constraint",
        closed.slots_all_ok,
        open.slots_all_ok
    );
    // The realized energy is reported, with the true current: more than the model's plan.
    assert!(closed.realized_total_kj.is_finite() && closed.realized_kj.usv > 0.0);
    assert!(
        closed.end_error_m[1] < open.end_error_m[1] + 1e-9,
        "replanning reaches the end"
    );
}

#[test]
fn the_same_scenario_gives_byte_identical_slots_csv() {
    let s = scenarios::builtin("paper-default").unwrap().scenario;
    let a = {
        let m = planner::plan(&s).unwrap();
        slots_csv(&simulate(&s, &m.plan, &RunOptions::default(), None).0)
    };
    let b = {
        let m = planner::plan(&s).unwrap();
        slots_csv(&simulate(&s, &m.plan, &RunOptions::default(), None).0)
    };
    assert_eq!(a, b);
    assert!(a.lines().count() > 100);
}

/// Checks a recording for the scene, both paths of both vehicles, the link and every series.
#[cfg(feature = "recording")]
fn the_recording_holds_the_scene_and_the_series(path: &std::path::Path) {
    let entities = sim::record::read_entity_paths(path).unwrap();
    for e in [
        "/world/targets",
        "/world/obstacles",
        "/world/current",
        "/world/hover_points",
        "/world/uav/planned",
        "/world/uav/realized",
        "/world/usv/planned",
        "/world/usv/realized",
        "/world/link",
        "/plots/power/comm",
        "/plots/power/sensing",
        "/plots/rate",
        "/plots/energy/planned",
        "/plots/energy/realized",
    ] {
        assert!(
            entities.contains(e),
            "{e} not in the recording: {entities:?}"
        );
    }
    assert!(entities.iter().any(|e| e.starts_with("/plots/snr/")));
}

#[test]
fn the_main_job_writes_every_output_and_the_recording_decodes() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("w3");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_sim"))
        .args(["--scenario", "wave3", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(run.status.success());
    for f in [
        "plan.json",
        "slots.csv",
        "summary.json",
        "trajectory.svg",
        "energy.svg",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert!(summary["planned_total_kj"].as_f64().unwrap() > 0.0);
    assert!(summary["realized_total_kj"].as_f64().unwrap() > 0.0);
    let stderr = String::from_utf8(run.stderr).unwrap();
    let notes = stderr.matches("`recording` feature").count();
    #[cfg(feature = "recording")]
    {
        the_recording_holds_the_scene_and_the_series(&out.join("recording.rrd"));
        assert_eq!(notes, 0, "{stderr}");
    }
    // Built without the feature: the same outputs but the recording, and one note that says why.
    #[cfg(not(feature = "recording"))]
    {
        assert!(!out.join("recording.rrd").exists());
        assert_eq!(notes, 1, "{stderr}");
        assert!(stderr.contains("note: recording.rrd skipped"), "{stderr}");
    }
    // Open loop, without a recording: no note either way.
    let out2 = dir.path().join("open");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_sim"))
        .args([
            "run",
            "--scenario",
            "wave3",
            "--no-replan",
            "--no-recording",
            "--out",
            out2.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(run.status.success());
    assert!(!out2.join("recording.rrd").exists());
    assert!(out2.join("summary.json").is_file());
    let stderr = String::from_utf8(run.stderr).unwrap();
    assert!(!stderr.contains("recording"), "{stderr}");
}
