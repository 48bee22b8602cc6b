//! The study's execution: every plan the configuration's rows need, planned once per distinct
//! scenario on a thread pool ([`measure`]), the comparisons through the three methods and the
//! sweep points through [`crate::sweep::points`] and [`crate::sweep::plan_point`], each plan
//! verified before it counts.

use super::arrays::ArrayCase;
use super::config::Config;
use super::measured::{Measured, PlanOutcome, PlanStats, PointKey, point_key};
use super::rows::Need;
use crate::sweep::{self, Point, Study};
use models::Scenario;
use planner::{Method, Mission, VerifyReport};
use rayon::prelude::*;
use scenarios::{Definition, TargetLayout};
use std::collections::HashMap;
use std::fmt::Write as _;

/// One planning job: the three methods on a layout, or the proposed method at a sweep point.
enum Job {
    Compare {
        array: usize,
        seed: u64,
        def: Box<Definition>,
    },
    Point {
        array: usize,
        study: Study,
        point: Box<Point>,
        base_name: String,
    },
}

/// What a job produced.
enum JobResult {
    Compare(
        [PlanOutcome; 3],
        Option<Vec<(Method, Mission, VerifyReport)>>,
    ),
    Point(PlanOutcome),
}

/// The base scenario with layout seed `seed` and the array.
pub(super) fn layout_def(base: &Definition, seed: u64, array: &ArrayCase) -> Definition {
    let mut def = base.clone();
    def.layout = def.layout.with_seed(seed);
    if !matches!(def.layout, TargetLayout::Positions { .. }) {
        def.scenario.targets = def.layout.generate();
    }
    array.apply(&mut def.scenario);
    def
}

/// The line of a point: Γ_s in `z-gamma-s`, Γ_s^total in `gamma-c`, 0 elsewhere.
fn line_of(study: Study, s: &Scenario) -> f64 {
    match study {
        Study::ZGammaS => s.params.gamma_s_db,
        Study::GammaC => s.params.gamma_s_total_db,
        _ => 0.0,
    }
}

/// The figures of a verified plan, or that it does not verify.
fn outcome_of(scenario: &Scenario, mission: &Mission, report: &VerifyReport) -> PlanOutcome {
    let stats = PlanStats::of(scenario, &mission.plan, report);
    if stats.verified {
        Ok(stats)
    } else {
        Err("the plan does not verify".into())
    }
}

/// The result of [`measure`]: per array, what was measured, and the default layout's three
/// plans (for the trajectory picture).
pub struct Measurement {
    /// The configuration.
    pub config: Config,
    /// Per array of the configuration, in its order.
    pub arrays: Vec<Measured>,
    /// Per array, the three methods' plans on the first layout.
    pub compare_plans: Vec<Option<Vec<(Method, Mission, VerifyReport)>>>,
    /// Plans made (after removing duplicates).
    pub plans: usize,
    /// How the memo of conic solves fared over those plans.
    pub memo: planner::memo::MemoStats,
}

/// Plans everything the configuration's rows need, `jobs` plans at a time, with a progress bar
/// on a terminal when `progress` is set. `base` is the base scenario (`paper-default`).
pub fn measure(
    base: &Definition,
    config: &Config,
    jobs: usize,
    progress: bool,
) -> Result<Measurement, String> {
    let mut studies: Vec<Study> = Vec::new();
    let mut compare = false;
    for f in &config.findings {
        match f.need() {
            Need::Compare => compare = true,
            Need::Study(s) if !studies.contains(&s) => studies.push(s),
            Need::Study(_) => {}
        }
    }
    // Jobs, with a key per plan so that identical scenarios are planned once.
    let key = |s: &Scenario| serde_json::to_string(s).map_err(|e| e.to_string());
    let mut work: Vec<Job> = Vec::new();
    let mut planned: HashMap<String, usize> = HashMap::new();
    // (array, study, line, x, seed, label, job index).
    let mut wanted: Vec<(usize, PointKey, String, usize)> = Vec::new();
    for (ai, array) in config.arrays.iter().enumerate() {
        if compare {
            for &seed in &config.layouts {
                let def = layout_def(base, seed, array);
                def.scenario
                    .validate()
                    .map_err(|e| format!("{} layout {seed}: {e}", array.name))?;
                planned.insert(key(&def.scenario)?, work.len());
                work.push(Job::Compare {
                    array: ai,
                    seed,
                    def: Box::new(def),
                });
            }
        }
        for &study in &studies {
            let seeds = if study.is_line() {
                &config.line_layouts
            } else {
                &config.layouts
            };
            for &seed in seeds {
                let def = layout_def(base, seed, array);
                let points = sweep::points(study, &def, 1, &config.values_of(study))
                    .map_err(|e| e.to_string())?;
                for p in points {
                    let k = point_key(study, line_of(study, &p.scenario), p.x, seed);
                    let label = p.series.clone();
                    let sk = key(&p.scenario)?;
                    let index = match planned.get(&sk) {
                        Some(&i) => i,
                        None => {
                            planned.insert(sk, work.len());
                            work.push(Job::Point {
                                array: ai,
                                study,
                                point: Box::new(p),
                                base_name: def.scenario.name.clone(),
                            });
                            work.len() - 1
                        }
                    };
                    wanted.push((ai, k, label, index));
                }
            }
        }
    }
    // The heaviest plans first, for an even load: the comparisons, then by target count.
    let mut order: Vec<usize> = (0..work.len()).collect();
    let weight = |j: &Job| match j {
        Job::Compare { def, .. } => 3 * def.scenario.targets.len(),
        Job::Point { point, .. } => point.scenario.targets.len(),
    };
    order.sort_by_key(|&i| std::cmp::Reverse(weight(&work[i])));
    let plans: usize = work
        .iter()
        .map(|j| match j {
            Job::Compare { .. } => 3,
            Job::Point { .. } => 1,
        })
        .sum();
    let bar = if progress && std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        let bar = indicatif::ProgressBar::new(plans as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "findings {bar:30} {pos}/{len} plans, {elapsed} elapsed, about {eta} to go",
            )
            .map_err(|e| e.to_string())?,
        );
        bar
    } else {
        indicatif::ProgressBar::hidden()
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .build()
        .map_err(|e| e.to_string())?;
    let first_layout = config.layouts.first().copied();
    let memo = planner::share_solves(planner::memo::STUDY_BUDGET_BYTES);
    let results: Vec<(usize, JobResult, f64)> = pool.install(|| {
        order
            .par_iter()
            .map(|&i| {
                let t = std::time::Instant::now();
                let r = match &work[i] {
                    Job::Compare { seed, def, .. } => {
                        let s = &def.scenario;
                        let results = Method::ALL
                            .iter()
                            .map(|&method| {
                                let r = planner::plan_method(s, method)
                                    .map_err(|e| format!("{}: {e}", method.name()))
                                    .map(|mission| {
                                        let report = planner::verify(s, &mission.plan);
                                        (method, mission, report)
                                    });
                                bar.inc(1);
                                r
                            })
                            .collect::<Vec<_>>();
                        let outcomes = [0, 1, 2].map(|k| match &results[k] {
                            Ok((_, mission, report)) => outcome_of(s, mission, report),
                            Err(e) => Err(e.clone()),
                        });
                        let keep = (Some(*seed) == first_layout)
                            .then(|| results.into_iter().collect::<Result<Vec<_>, _>>().ok())
                            .flatten();
                        JobResult::Compare(outcomes, keep)
                    }
                    Job::Point {
                        study,
                        point,
                        base_name,
                        ..
                    } => {
                        let o = sweep::plan_point(*study, base_name, point, true);
                        bar.inc(1);
                        let row = &o.rows[0];
                        JobResult::Point(match (&o.plan, row.error.is_empty()) {
                            (Some((s, plan)), true) => {
                                let report = planner::verify(s, plan);
                                let stats = PlanStats::of(s, plan, &report);
                                if stats.verified {
                                    Ok(stats)
                                } else {
                                    Err("the plan does not verify".into())
                                }
                            }
                            _ => Err(row.error.clone()),
                        })
                    }
                };
                (i, r, t.elapsed().as_secs_f64())
            })
            .collect()
    });
    bar.finish_and_clear();
    let memo_stats = memo.stats();
    drop(memo);
    let mut by_job: Vec<Option<JobResult>> = (0..work.len()).map(|_| None).collect();
    let mut arrays: Vec<Measured> = vec![Measured::default(); config.arrays.len()];
    for (i, r, seconds) in results {
        let (array, what) = match &work[i] {
            Job::Compare { array, .. } => (*array, "compare"),
            Job::Point { array, study, .. } => (*array, study.name()),
        };
        *arrays[array].plan_seconds.entry(what).or_default() += seconds;
        by_job[i] = Some(r);
    }
    let mut compare_plans: Vec<Option<Vec<(Method, Mission, VerifyReport)>>> =
        (0..config.arrays.len()).map(|_| None).collect();
    // The proposed plan of a comparison is also the base point of the studies.
    let proposed_of = |r: &JobResult| match r {
        JobResult::Compare(o, _) => o[0].clone(),
        JobResult::Point(o) => o.clone(),
    };
    for (i, job) in work.iter().enumerate() {
        if let (Job::Compare { array, seed, .. }, Some(JobResult::Compare(o, _))) =
            (job, &by_job[i])
        {
            arrays[*array].compare.insert(*seed, o.clone());
        }
    }
    for (ai, k, label, index) in wanted {
        let r = by_job[index].as_ref().expect("every job ran");
        arrays[ai].points.insert(k, (label, proposed_of(r)));
    }
    for (i, job) in work.iter().enumerate() {
        if let (Job::Compare { array, .. }, Some(JobResult::Compare(_, keep))) =
            (job, by_job[i].take())
            && keep.is_some()
        {
            compare_plans[*array] = keep;
        }
    }
    Ok(Measurement {
        config: config.clone(),
        arrays,
        compare_plans,
        plans,
        memo: memo_stats,
    })
}

impl Measurement {
    /// Planning time per array and what it went to, for the terminal.
    pub fn timing(&self) -> String {
        let mut out = String::from("planning time (s, summed over threads):\n");
        for (a, m) in self.config.arrays.iter().zip(&self.arrays) {
            let total: f64 = m.plan_seconds.values().sum();
            let parts: Vec<String> = m
                .plan_seconds
                .iter()
                .map(|(k, v)| format!("{k} {v:.0}"))
                .collect();
            let _ = writeln!(out, "  {:<12} {total:>6.0}  ({})", a.name, parts.join(", "));
        }
        let m = &self.memo;
        let _ = writeln!(
            out,
            "conic solves: {}, {:.1}% of them answered from the memo ({} dropped to keep {:.0} MiB)",
            m.hits + m.misses,
            100.0 * m.hit_rate(),
            m.evicted,
            planner::memo::STUDY_BUDGET_BYTES as f64 / (1u64 << 20) as f64,
        );
        out
    }
}
