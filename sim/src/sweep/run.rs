//! A study's execution: each point planned with the proposed method and verified
//! ([`plan_point`]), all points of all studies on one thread pool ([`sweep`]), and the
//! study's files written: `<study>.csv` sorted by point (the same for any `--jobs`),
//! `<study>-timings.csv` and `<study>.svg`.

use super::draw::{draw_lines, draw_top_views};
use super::error::SweepError;
use super::figure::{Figure, figure};
use super::rows::{HEADER, Row, csv_text};
use super::study::{Point, Study, Values, points};
use crate::output::write_atomic;
use models::Scenario;
use planner::plan::Mode;
use rayon::prelude::*;
use scenarios::Definition;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Options of a sweep.
#[derive(Debug, Clone)]
pub struct SweepOptions {
    /// Layout seeds per point of a line study; `None`: [`Study::default_seeds`].
    pub seeds: Option<usize>,
    /// Worker threads.
    pub jobs: usize,
    /// Output folder.
    pub out: PathBuf,
    /// Show a progress bar (on a terminal only).
    pub progress: bool,
    /// The swept values (`None`: [`Values::default_for`] each study); with several studies, the
    /// same values apply to all of them.
    pub values: Option<Values>,
}

/// The outcome of one point: its rows, and the plan for the top-view studies.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Rows (the plan row first).
    pub rows: Vec<Row>,
    /// The planned scenario and plan (top-view studies only).
    pub plan: Option<(Scenario, planner::Plan)>,
    /// Planning time (ms); not in the CSV.
    pub plan_ms: f64,
}

/// Plans and verifies one point; the plan is kept for the top-view studies.
pub fn run_point(study: Study, base_name: &str, p: &Point) -> Outcome {
    plan_point(study, base_name, p, matches!(study, Study::Wave | Study::K))
}

/// Plans and verifies one point, keeping the plan in the outcome when `keep_plan` is set.
pub fn plan_point(study: Study, base_name: &str, p: &Point, keep_plan: bool) -> Outcome {
    let s = &p.scenario;
    let failed = |e: String| Outcome {
        rows: vec![Row::failed(p, base_name, e)],
        plan: None,
        plan_ms: 0.0,
    };
    if let Err(e) = s.validate() {
        return failed(format!("invalid point: {e}"));
    }
    let t = std::time::Instant::now();
    let mission = match planner::plan(s) {
        Ok(m) => m,
        Err(e) => return failed(e.to_string()),
    };
    let plan_ms = t.elapsed().as_secs_f64() * 1e3;
    let report = planner::verify(s, &mission.plan);
    let e = report.energy_kj;
    let plan = &mission.plan;
    let hover_slots = plan
        .slots
        .iter()
        .filter(|x| x.mode == Mode::Hovering)
        .count();
    let head = Row {
        total_kj: e.total,
        uav_propulsion_kj: e.uav_propulsion,
        uav_radio_kj: e.uav_radio,
        usv_kj: e.usv,
        mission_s: report.slots as f64 * s.params.slot,
        hover_points: plan.hover_points.len(),
        hover_slots,
        verified: report.ok(),
        error: String::new(),
        ..Row::failed(p, base_name, String::new())
    };
    let mut rows = vec![head.clone()];
    if study == Study::Power {
        for slot in &plan.slots {
            let comm_w = models::array::power(&slot.w.0);
            let sensing_w = slot
                .v
                .values()
                .fold(0.0, |acc, b| acc + models::array::power(&b.0));
            let j = slot.energy_j;
            rows.push(Row {
                slot: slot.n,
                time_s: (slot.n as f64 - 1.0) * s.params.slot,
                mode: match slot.mode {
                    Mode::Flying => "flying",
                    Mode::Hovering => "hovering",
                }
                .into(),
                total_kj: (j.uav_propulsion + j.uav_radio + j.usv) / 1e3,
                uav_propulsion_kj: j.uav_propulsion / 1e3,
                uav_radio_kj: j.uav_radio / 1e3,
                usv_kj: j.usv / 1e3,
                comm_w,
                sensing_w,
                ..head.clone()
            });
        }
    }
    Outcome {
        rows,
        plan: keep_plan.then(|| (s.clone(), mission.plan)),
        plan_ms,
    }
}

/// The result of one study.
#[derive(Debug, Clone)]
pub struct StudyResult {
    /// The study.
    pub study: Study,
    /// Rows as written to the CSV (sorted by point, then slot).
    pub rows: Vec<Row>,
    /// What was plotted.
    pub figure: Figure,
    /// Points that failed.
    pub failed_points: usize,
    /// Points in the study.
    pub points: usize,
}

/// Runs the studies on the base scenario and writes `<out>/<study>.csv`, `<study>.svg` and
/// `<study>-timings.csv` for each. All points of all studies share one thread pool.
pub fn sweep(
    studies: &[Study],
    def: &Definition,
    options: &SweepOptions,
) -> Result<Vec<StudyResult>, SweepError> {
    let mut jobs: Vec<(Study, Point)> = Vec::new();
    for &study in studies {
        let seeds = if study.is_line() {
            options.seeds.unwrap_or(study.default_seeds())
        } else {
            1
        };
        let values = options
            .values
            .clone()
            .unwrap_or_else(|| Values::default_for(study));
        jobs.extend(
            points(study, def, seeds, &values)?
                .into_iter()
                .map(|p| (study, p)),
        );
    }
    let bar = crate::progress::study_bar(options.progress, jobs.len());
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.jobs.max(1))
        .build()
        .map_err(|e| SweepError::Write(e.to_string()))?;
    let base_name = def.scenario.name.as_str();
    // The points share subproblems (the same layout under several settings); plans are the
    // same with the memo as without.
    let _memo = planner::share_solves(planner::memo::STUDY_BUDGET_BYTES);
    let outcomes: Vec<Outcome> = pool.install(|| {
        jobs.par_iter()
            .map(|(study, p)| {
                let o = run_point(*study, base_name, p);
                bar.inc(1);
                o
            })
            .collect()
    });
    bar.finish_and_clear();
    let mut results = Vec::new();
    for &study in studies {
        let mine: Vec<(&Point, &Outcome)> = jobs
            .iter()
            .zip(&outcomes)
            .filter(|((s, _), _)| *s == study)
            .map(|((_, p), o)| (p, o))
            .collect();
        let mut rows: Vec<Row> = mine.iter().flat_map(|(_, o)| o.rows.clone()).collect();
        rows.sort_by_key(|r| (r.point, r.slot));
        let figure = figure(study, &rows);
        let name = study.name();
        let text = if rows.is_empty() {
            format!("{HEADER}\n")
        } else {
            csv_text(&rows, true).map_err(SweepError::Write)?
        };
        write_atomic(&options.out.join(format!("{name}.csv")), text.as_bytes())
            .map_err(|e| SweepError::Write(e.to_string()))?;
        let mut timings = String::from("point,plan_ms\n");
        for (p, o) in &mine {
            let _ = writeln!(timings, "{},{:.1}", p.index, o.plan_ms);
        }
        write_atomic(
            &options.out.join(format!("{name}-timings.csv")),
            timings.as_bytes(),
        )
        .map_err(|e| SweepError::Write(e.to_string()))?;
        let svg = options.out.join(format!("{name}.svg"));
        let plans: Vec<(&Row, &Scenario, &planner::Plan)> = mine
            .iter()
            .filter_map(|(_, o)| o.plan.as_ref().map(|(s, p)| (&o.rows[0], s, p)))
            .collect();
        match study {
            Study::Wave | Study::K => draw_top_views(&svg, &figure, &plans, &def.scenario),
            _ => draw_lines(&svg, &figure, &def.scenario.name),
        }
        .map_err(SweepError::Write)?;
        results.push(StudyResult {
            study,
            failed_points: rows
                .iter()
                .filter(|r| r.slot == 0 && !r.error.is_empty())
                .count(),
            points: mine.len(),
            rows,
            figure,
        });
    }
    Ok(results)
}
