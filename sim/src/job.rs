//! The main job (`sim run`): plan, verify, fly, and write every output of `out/<scenario>/`;
//! and `sim plan`'s plan and verification alone.

use crate::output::{write_atomic, write_json};
use crate::run::{RunOptions, RunSummary, SlotRecord, simulate, slots_csv};
use crate::world::WorldOptions;
use planner::{Mission, VerifyReport};
use scenarios::Definition;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// Options of [`run_scenario`]: `sim run`'s options.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct JobOptions {
    /// The output folder; `None` writes nothing (the results are returned all the same).
    pub out: Option<PathBuf>,
    /// Re-plan every slot (closed loop); `false` flies the offline plan open loop.
    pub replan: bool,
    /// Write `recording.rrd` (with the `recording` feature; without it a note says it was
    /// skipped).
    pub recording: bool,
    /// Physics substeps per slot.
    pub substeps: usize,
    /// Show the planner's phases as a bar on a terminal (never into a pipe).
    pub progress: bool,
}

impl Default for JobOptions {
    /// `sim run`'s defaults, writing nothing and showing no progress.
    fn default() -> Self {
        JobOptions {
            out: None,
            replan: true,
            recording: true,
            substeps: WorldOptions::default().substeps,
            progress: false,
        }
    }
}

/// What a run produced.
#[derive(Debug)]
pub struct JobResult {
    /// The plan and its stage reports.
    pub mission: Mission,
    /// The verifier's report on the plan.
    pub verify: VerifyReport,
    /// Per-slot records.
    pub records: Vec<SlotRecord>,
    /// The accounting.
    pub summary: RunSummary,
    /// Files written.
    pub files: Vec<PathBuf>,
    /// Notes for the user (stderr), such as [`crate::NO_RECORDING`].
    pub notes: Vec<&'static str>,
}

/// Plans `def` with the proposed method, verifies the plan, flies it and, with `options.out`,
/// writes `plan.json`, `slots.csv`, `timings.csv`, `summary.json`, the recording (unless
/// `options.recording` is off, or built without the `recording` feature: then a note says so)
/// and the plots there. A plan the verifier rejects is still flown and returned: see
/// [`JobResult::verify`].
pub fn run_scenario(def: &Definition, options: &JobOptions) -> Result<JobResult, String> {
    let s = &def.scenario;
    let mission = {
        let progress = crate::progress::TerminalProgress::new(options.progress);
        planner::plan_with_progress(s, &s.planner.options, &progress).map_err(|e| e.to_string())?
    };
    let verify = planner::verify(s, &mission.plan);
    let run_options = RunOptions {
        replan: options.replan,
        world: WorldOptions {
            substeps: options.substeps,
            ..WorldOptions::default()
        },
        ..RunOptions::default()
    };
    let (records, summary) = simulate(s, &mission.plan, &run_options, None);
    let notes = if !options.recording || crate::RECORDING {
        Vec::new()
    } else {
        vec![crate::NO_RECORDING]
    };
    let mut result = JobResult {
        mission,
        verify,
        records,
        summary,
        files: Vec::new(),
        notes,
    };
    if let Some(out) = &options.out {
        result.files = write_outputs(def, &result, out, options.recording)?;
    }
    Ok(result)
}

/// Plans `def` with `method` and verifies the plan (`sim plan`), showing the planner's phases
/// on a terminal with `progress`.
pub fn plan_scenario(
    def: &Definition,
    method: planner::Method,
    progress: bool,
) -> Result<(Mission, VerifyReport), planner::PlanError> {
    let s = &def.scenario;
    let mission = {
        let progress = crate::progress::TerminalProgress::new(progress);
        planner::plan_method_with_progress(s, method, &progress)?
    };
    let report = planner::verify(s, &mission.plan);
    Ok((mission, report))
}

/// `summary.json`: the run's accounting, whether the verifier accepted the plan, its margins
/// and the mission's stages.
pub fn summary_value(
    mission: &Mission,
    verify: &VerifyReport,
    summary: &RunSummary,
) -> Result<serde_json::Value, String> {
    let mut value = serde_json::to_value(summary).map_err(|e| e.to_string())?;
    value["plan_verified"] = serde_json::Value::Bool(verify.ok());
    value["plan_margins"] = serde_json::to_value(&verify.margins).map_err(|e| e.to_string())?;
    value["stages"] = serde_json::to_value(&mission.stages).map_err(|e| e.to_string())?;
    Ok(value)
}

/// Writes a run's files into `out` and returns their paths.
fn write_outputs(
    def: &Definition,
    r: &JobResult,
    out: &Path,
    recording: bool,
) -> Result<Vec<PathBuf>, String> {
    let s = &def.scenario;
    let (mission, verify, records, summary) = (&r.mission, &r.verify, &r.records, &r.summary);
    let mut files = Vec::new();
    let e = |e: crate::output::WriteError| e.to_string();
    let path = out.join("plan.json");
    write_json(&path, &mission.plan).map_err(e)?;
    files.push(path);
    let path = out.join("slots.csv");
    write_atomic(&path, slots_csv(records).as_bytes()).map_err(e)?;
    files.push(path);
    // Per-slot replan times: wall-clock, so kept out of the deterministic slots.csv.
    let path = out.join("timings.csv");
    let mut timings = String::from("n,replan_ms,replan\n");
    for r in records {
        timings.push_str(&format!(
            "{},{:.4},{}\n",
            r.n,
            r.solve_ms,
            r.replan.split(':').next().unwrap_or("")
        ));
    }
    write_atomic(&path, timings.as_bytes()).map_err(e)?;
    files.push(path);
    let path = out.join("summary.json");
    write_json(&path, &summary_value(mission, verify, summary)?).map_err(e)?;
    files.push(path);
    #[cfg(feature = "recording")]
    if recording {
        let path = out.join("recording.rrd");
        crate::record::write_recording(&path, s, &mission.plan, records)?;
        files.push(path);
    }
    #[cfg(not(feature = "recording"))]
    let _ = recording;
    let path = out.join("trajectory.svg");
    let tracks = crate::plots::plan_tracks(s, &mission.plan, Some(records));
    crate::plots::top_view(
        &path,
        &format!("{}: planned vs realized", s.name),
        s,
        &mission.plan,
        &tracks,
    )?;
    files.push(path);
    let path = out.join("energy.svg");
    crate::plots::energy_over_time(
        &path,
        &format!("{}: energy and radiated power", s.name),
        records,
    )?;
    files.push(path);
    Ok(files)
}

/// The terminal table of a run.
pub fn run_table(r: &JobResult) -> String {
    let s = &r.summary;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "run: {}, {}, {} slots ({} hover points)",
        s.scenario,
        if s.closed_loop {
            "closed loop (in-loop MPC)"
        } else {
            "open loop (--no-replan)"
        },
        s.slots,
        r.mission.plan.hover_points.len()
    );
    let _ = writeln!(out, "energy (kJ)       planned   realized    diff");
    let rows = [
        (
            "UAV propulsion",
            s.planned_kj.uav_propulsion,
            s.realized_kj.uav_propulsion,
        ),
        ("UAV radio", s.planned_kj.uav_radio, s.realized_kj.uav_radio),
        ("USV", s.planned_kj.usv, s.realized_kj.usv),
        ("total", s.planned_kj.total, s.realized_kj.total),
    ];
    for (name, a, b) in rows {
        let _ = writeln!(
            out,
            "  {name:<15} {a:>8.2} {b:>10.2} {:>+7.2}%",
            100.0 * (b - a) / a.max(1e-12)
        );
    }
    let pm = &r.verify;
    let worst = |name: &str| pm.margin(name).map_or(f64::NAN, |m| m.worst);
    let _ = writeln!(
        out,
        "plan margins: rate {:+.3} bit/s/Hz, sensing {:+.2} dB, power {:+.2} W, obstacle {:+.2} m ({})",
        worst("rate"),
        worst("sensing"),
        worst("power"),
        worst("obstacle"),
        if pm.ok() {
            "all constraints hold"
        } else {
            "VIOLATED"
        }
    );
    let met = s.targets.iter().filter(|t| t.met).count();
    let worst_target = s
        .targets
        .iter()
        .map(|t| t.snr_db - t.required_db)
        .fold(f64::INFINITY, f64::min);
    let _ = writeln!(
        out,
        "realized: rate >= Gamma_c in {}/{} slots (worst margin {:+.3}); sensing met {}/{} targets (worst {:+.2} dB); power over budget {}; speed over limit {}; collisions {}; all constraints in {}/{} slots",
        s.slots - s.rate_outage_slots,
        s.slots,
        s.worst_rate_margin,
        met,
        s.targets.len(),
        worst_target,
        s.power_violations,
        s.speed_violations,
        s.collisions,
        s.slots_all_ok,
        s.slots
    );
    let _ = writeln!(out, "{}", link_line(s));
    let _ = writeln!(
        out,
        "arrival: UAV {:.2} m, USV {:.2} m from the end point; {} replan fallbacks",
        s.end_error_m[0], s.end_error_m[1], s.fallbacks
    );
    let t = &s.replan_ms;
    let _ = writeln!(
        out,
        "solve times: plan {:.0} ms; replan mean {:.2} ms, p50 {:.2}, p99 {:.2}, max {:.2}; loop {:.0} ms",
        s.plan_ms, t.mean, t.p50, t.p99, t.max, s.loop_ms
    );
    let names: Vec<String> = r
        .files
        .iter()
        .filter_map(|f| f.file_name().map(|n| n.to_string_lossy().into_owned()))
        .collect();
    let dir = r
        .files
        .first()
        .and_then(|f| f.parent())
        .map_or(String::new(), |d| d.display().to_string());
    let _ = writeln!(out, "wrote {dir}/{{{}}}", names.join(", "));
    out
}

/// The link's line of the terminal table: the fading and channel state, the per-slot outage
/// rate, the fading margin used, what `p_max` traded, and the offline hovers' reserve.
fn link_line(s: &RunSummary) -> String {
    let l = &s.link;
    let t = &s.truth;
    let reserve = format!(
        "offline hovers reserved {:.2} W of p_max (least left {:.2} W) and planned the link \
         {:.2} dB below the nominal channel",
        l.hover_reserve_w, l.hover_reserve_min_w, l.hover_link_reserve_db
    );
    if !t.fading {
        return format!("link: no fading (iota = 1); {reserve}");
    }
    let outages = s.rate_outage_slots;
    format!(
        "link: Rician K = {:.1} dB, correlation {:.2}, channel state {} (pilot NMSE {:.1} dB), \
         eps {:.0e}: outage {outages}/{} slots (rate {:.3}%, design expected {:.3}); fading margin \
         mean {:.2} dB, max {:.2} dB; p_max bound in {} slots (outage relaxed in {}, sensing kept \
         {:.0}%; hovers lengthened by {} slots; link given up for sensing in {}; the UAV closed in on the \
         USV in {}); {reserve}",
        t.rician_k_db,
        l.correlation,
        l.channel_state,
        t.csi_nmse_db,
        l.outage_probability,
        s.slots,
        100.0 * l.outage_rate,
        l.expected_outage_slots,
        l.margin_db_mean,
        l.margin_db_max,
        l.power_bound_slots,
        l.outage_relaxed_slots,
        100.0 * l.sensing_kept_when_bound,
        l.inserted_slots,
        l.link_lost_slots,
        l.closed_in_slots,
    )
}
