//! A study's execution: each run planned and flown, and the runs of a study (or of a shard)
//! on a thread pool, appended to the part file as they finish so that a killed study resumes.

use super::files::{self, PART_FILE, RUNS_FILE, TIMINGS_FILE, TimingLine};
use super::identity::{STUDY_FILE, StudyMeta, read_meta};
use super::summary::{StudySummary, StudyTiming};
use super::{Draw, StudyOptions, faults_of, run_setup};
use crate::output::{write_atomic, write_json};
use crate::run::{RunOptions, simulate};
use rayon::prelude::*;
use scenarios::Definition;
use std::collections::BTreeMap;
use std::io::Write;
use std::sync::Mutex;

/// One row of `runs.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Run index.
    pub run: usize,
    /// What was drawn.
    pub draw: Draw,
    /// Planned total energy (kJ).
    pub planned_kj: f64,
    /// Realized total energy, closed loop (kJ).
    pub realized_kj: f64,
    /// Realized over planned (%).
    pub overrun_pct: f64,
    /// Slots with the rate below Γ_c.
    pub rate_outage_slots: usize,
    /// Targets short of Γ_s^total.
    pub targets_short: usize,
    /// Slots with a hull contact.
    pub collisions: usize,
    /// Mission slots.
    pub slots: usize,
    /// Open-loop realized energy (kJ), NaN when not compared.
    pub open_realized_kj: f64,
    /// Open-loop rate outages.
    pub open_rate_outage_slots: usize,
    /// Open-loop targets short.
    pub open_targets_short: usize,
    /// Open-loop collisions.
    pub open_collisions: usize,
    /// Mean fading margin of the closed loop's beams (dB).
    pub margin_db_mean: f64,
    /// Slots where `p_max` could not cover the outage-bounded link with all of the sensing.
    pub power_bound_slots: usize,
    /// Of those, slots where the link's outage probability was relaxed.
    pub outage_relaxed_slots: usize,
    /// Slots the loop inserted into hovers (a hover lengthened rather than the link relaxed).
    pub inserted_slots: usize,
    /// Slots where the UAV closed in on the USV for the link.
    pub closed_in_slots: usize,
    /// Slots where some constraint failed (rate, power, speed, obstacle or a collision).
    pub violation_slots: usize,
    /// Why the run failed; empty when it did not.
    pub error: String,
    /// Sensed data delivered over produced (closed loop).
    pub data_delivered_fraction: f64,
    /// Largest backlog of the link's buffer (bit/Hz).
    pub largest_backlog: f64,
    /// Most slots sensed data waited.
    pub longest_delay_slots: usize,
    /// Slots at the end point sending the buffer's data.
    pub drain_slots: usize,
    /// The loop flew to the end (the battery did not run flat).
    pub mission_completed: bool,
    /// The first fault (`thrust`, `dropout`, `blockage`, `battery`), empty without one.
    pub fault: String,
    /// Its slot (0 without one).
    pub fault_slot: usize,
    /// The first constraint broken from the fault's slot on, empty when none was.
    pub first_broken: String,
    /// Its slot (0 when none was).
    pub first_broken_slot: usize,
    /// Planning time (ms); not written to `runs.csv`.
    pub plan_ms: f64,
    /// Replan p99 (ms); not written to `runs.csv`.
    pub replan_p99_ms: f64,
    /// Replan mean (ms); not written to `runs.csv`.
    pub replan_mean_ms: f64,
    /// Closed-loop simulation wall time (ms, replans included); not written to `runs.csv`.
    pub loop_ms: f64,
}

/// Plans and flies run `i`.
pub fn run_one(def: &Definition, study_seed: u64, i: usize, compare_open_loop: bool) -> Row {
    let (d, mut s, options) = run_setup(def, study_seed, i);
    let mut row = Row {
        run: i,
        draw: d.clone(),
        planned_kj: f64::NAN,
        realized_kj: f64::NAN,
        overrun_pct: f64::NAN,
        rate_outage_slots: 0,
        targets_short: 0,
        collisions: 0,
        slots: 0,
        open_realized_kj: f64::NAN,
        open_rate_outage_slots: 0,
        open_targets_short: 0,
        open_collisions: 0,
        margin_db_mean: f64::NAN,
        power_bound_slots: 0,
        outage_relaxed_slots: 0,
        inserted_slots: 0,
        closed_in_slots: 0,
        violation_slots: 0,
        error: String::new(),
        data_delivered_fraction: f64::NAN,
        largest_backlog: f64::NAN,
        longest_delay_slots: 0,
        drain_slots: 0,
        mission_completed: false,
        fault: String::new(),
        fault_slot: 0,
        first_broken: String::new(),
        first_broken_slot: 0,
        plan_ms: 0.0,
        replan_p99_ms: 0.0,
        replan_mean_ms: 0.0,
        loop_ms: 0.0,
    };
    if let Err(e) = s.validate() {
        row.error = e.to_string();
        return row;
    }
    let t_plan = std::time::Instant::now();
    let planned = planner::plan(&s);
    row.plan_ms = t_plan.elapsed().as_secs_f64() * 1e3;
    let mission = match planned {
        Ok(m) => m,
        Err(e) => {
            row.error = e.to_string();
            return row;
        }
    };
    s.faults = faults_of(def, &d, &mission.plan);
    // The link's Rician fading process and channel state are in `s.truth` (crate::link).
    let (_, closed) = simulate(&s, &mission.plan, &options, None);
    row.planned_kj = closed.planned_total_kj;
    row.realized_kj = closed.realized_total_kj;
    row.overrun_pct = closed.energy_overrun_pct;
    row.rate_outage_slots = closed.rate_outage_slots;
    row.targets_short = closed.targets_short;
    row.collisions = closed.collisions;
    row.slots = closed.slots;
    row.replan_p99_ms = closed.replan_ms.p99;
    row.replan_mean_ms = closed.replan_ms.mean;
    row.loop_ms = closed.loop_ms;
    row.margin_db_mean = closed.link.margin_db_mean;
    row.power_bound_slots = closed.link.power_bound_slots;
    row.outage_relaxed_slots = closed.link.outage_relaxed_slots;
    row.inserted_slots = closed.link.inserted_slots;
    row.closed_in_slots = closed.link.closed_in_slots;
    row.violation_slots = closed.slots - closed.slots_all_ok;
    row.data_delivered_fraction = closed.data.delivered_fraction;
    row.largest_backlog = closed.data.largest_backlog;
    row.longest_delay_slots = closed.data.longest_delay_slots;
    row.drain_slots = closed.data.drain_slots;
    row.mission_completed = closed.mission_completed;
    if let Some(f) = &closed.faults {
        if let Some(a) = &f.first_fault {
            (row.fault, row.fault_slot) = (a.what.clone(), a.slot);
        }
        if let Some(a) = &f.first_broken {
            (row.first_broken, row.first_broken_slot) = (a.what.clone(), a.slot);
        }
    }
    if compare_open_loop {
        let open_options = RunOptions {
            replan: false,
            ..options
        };
        let (_, open) = simulate(&s, &mission.plan, &open_options, None);
        row.open_realized_kj = open.realized_total_kj;
        row.open_rate_outage_slots = open.rate_outage_slots;
        row.open_targets_short = open.targets_short;
        row.open_collisions = open.collisions;
    }
    row
}

/// Runs a study (or a shard of it) and writes its files into `options.out`: `study.json`
/// first, each run's row to `runs.csv.part` and its times to `timings.csv` as it finishes,
/// and at the end `runs.csv`, `summary.json`, `overrun.svg` and `timings.json`.
///
/// With `options.resume`, the finished rows of an interrupted study of the same definition in
/// the folder are kept and only the others run; a folder of another study is refused, naming
/// the first field that differs.
pub fn study(def: &Definition, options: &StudyOptions) -> Result<StudySummary, String> {
    let out = &options.out;
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let meta = StudyMeta::of(def, options);
    if options.resume
        && let Some(old) = read_meta(out)?
        && let Some((field, there, asked)) = old.difference(&meta, true)
    {
        return Err(format!(
            "cannot resume {}: it holds another study ({field} {there}, not {asked}); give \
             another --out, or leave out --resume to start anew",
            out.display()
        ));
    }
    write_json(&out.join(STUDY_FILE), &meta).map_err(|e| e.to_string())?;
    let part = out.join(PART_FILE);
    let timings_path = out.join(TIMINGS_FILE);
    let mut done: BTreeMap<usize, Row> = BTreeMap::new();
    let mut timings: BTreeMap<usize, TimingLine> = BTreeMap::new();
    if options.resume {
        for (path, is_part) in [(out.join(RUNS_FILE), false), (part.clone(), true)] {
            if let Some(text) = files::read_if_there(&path)? {
                done.extend(files::read_runs(&text, is_part, &path)?);
            }
        }
        if let Some(text) = files::read_if_there(&timings_path)? {
            timings = files::read_timings(&text, &timings_path)?;
        }
    }
    // Rewrite the part and timing files with the complete rows only (drops a torn line), then
    // append.
    let text = files::runs_text(done.values(), false)?;
    write_atomic(&part, text.as_bytes()).map_err(|e| e.to_string())?;
    let text = files::timings_text(timings.values(), true)?;
    write_atomic(&timings_path, text.as_bytes()).map_err(|e| e.to_string())?;
    let todo: Vec<usize> = (0..options.runs)
        .filter(|i| options.shard.is_none_or(|(k, n)| i % n == k))
        .filter(|i| !done.contains_key(i))
        .collect();
    let append = |path: &std::path::Path| {
        std::fs::OpenOptions::new()
            .append(true)
            .open(path)
            .map(Mutex::new)
            .map_err(|e| format!("{}: {e}", path.display()))
    };
    let (sink, timing_sink) = (append(&part)?, append(&timings_path)?);
    let bar = crate::progress::study_bar(options.progress, todo.len());
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.jobs.max(1))
        .build()
        .map_err(|e| e.to_string())?;
    let fresh: Vec<Result<Row, String>> = pool.install(|| {
        todo.par_iter()
            .map(|&i| {
                let row = run_one(def, options.seed, i, options.compare_open_loop);
                let line = files::runs_text([&row], false)?;
                let time = files::timings_text([&TimingLine::of(&row)], false)?;
                // A row that cannot be appended is still in runs.csv at the end; only a kill
                // before then loses it.
                if let Ok(mut f) = sink.lock() {
                    let _ = f.write_all(line.as_bytes());
                    let _ = f.flush();
                }
                if let Ok(mut f) = timing_sink.lock() {
                    let _ = f.write_all(time.as_bytes());
                }
                bar.inc(1);
                Ok(row)
            })
            .collect()
    });
    bar.finish_and_clear();
    let fresh: Vec<Row> = fresh.into_iter().collect::<Result<_, _>>()?;
    let timed = fresh.len();
    let mean = |f: fn(&Row) -> f64| fresh.iter().map(f).sum::<f64>() / timed.max(1) as f64;
    let timing = (timed > 0).then(|| StudyTiming {
        runs: timed,
        plan_ms: mean(|r| r.plan_ms),
        loop_ms: mean(|r| r.loop_ms),
        replan_ms: mean(|r| r.replan_mean_ms),
    });
    for row in fresh {
        timings.insert(row.run, TimingLine::of(&row));
        done.insert(row.run, row);
    }
    let mut summary = files::finish(out, &def.scenario.name, &done, &timings)?;
    summary.timing = timing;
    let _ = std::fs::remove_file(&part);
    Ok(summary)
}
