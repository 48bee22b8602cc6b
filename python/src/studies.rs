//! The simulator and the studies: a closed-loop (or open-loop) run, a Monte Carlo study, the
//! comparison of methods and the paper's sweeps, each returning its table as numpy columns.

use crate::convert::{bad_input, csv_columns, plan_error, to_py};
use crate::plan::Plan;
use crate::scenario::Scenario;
use pyo3::exceptions::{PyOSError, PyRuntimeError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::{Path, PathBuf};

/// A folder for a study's files that nobody asked to keep; removed when dropped.
struct Scratch(PathBuf);

impl Scratch {
    fn new(kind: &str) -> Scratch {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos());
        Scratch(std::env::temp_dir().join(format!(
            "isac-uav-usv-{kind}-{}-{nanos}",
            std::process::id()
        )))
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// The output folder asked for, or a scratch folder.
fn folder(out: Option<PathBuf>, kind: &str) -> (PathBuf, Option<Scratch>) {
    match out {
        Some(p) => (p, None),
        None => {
            let s = Scratch::new(kind);
            (s.0.clone(), Some(s))
        }
    }
}

fn read(path: &Path) -> PyResult<String> {
    std::fs::read_to_string(path)
        .map_err(|e| PyOSError::new_err(format!("{}: {e}", path.display())))
}

/// Flies a plan through the Rapier world (`sim run` without its files): `plan`'s, or the
/// paper's plan of `scenario`. Returns `(columns of slots.csv, summary.json)`.
#[pyfunction]
#[pyo3(signature = (scenario = None, plan = None, replan = true, seed = None, recording = None, substeps = None))]
pub fn simulate<'py>(
    py: Python<'py>,
    scenario: Option<&Scenario>,
    plan: Option<&Plan>,
    replan: bool,
    seed: Option<u64>,
    recording: Option<PathBuf>,
    substeps: Option<usize>,
) -> PyResult<(Bound<'py, PyDict>, Py<PyAny>)> {
    if recording.is_some() && !sim::RECORDING {
        return Err(PyRuntimeError::new_err(sim::NO_RECORDING));
    }
    let substeps = substeps.unwrap_or(sim::world::WorldOptions::default().substeps);
    if !(1..=100).contains(&substeps) {
        return Err(bad_input(format!(
            "substeps = {substeps} is out of range: allowed 1 to 100"
        )));
    }
    let mut def = match (scenario, plan) {
        (_, Some(p)) => scenarios::Definition {
            scenario: p.scenario.clone(),
            layout: scenarios::TargetLayout::Positions {
                positions: p.scenario.targets.clone(),
            },
            source: String::new(),
            monte_carlo: scenarios::MonteCarloSpec::none(),
        },
        (Some(s), None) => s.def.clone(),
        (None, None) => return Err(bad_input("simulate: give a scenario or a plan")),
    };
    if let Some(s) = seed {
        def.scenario.truth.seed = s;
    }
    let s = def.scenario.clone();
    let (text, summary) = py.detach(|| {
        crate::in_own_pool(|| {
            let (records, summary, value) = match plan {
                Some(p) => {
                    let options = sim::run::RunOptions {
                        replan,
                        world: sim::world::WorldOptions {
                            substeps,
                            ..Default::default()
                        },
                        ..Default::default()
                    };
                    let (records, summary) =
                        sim::run::simulate(&s, &p.mission.plan, &options, None);
                    let value = sim::job::summary_value(&p.mission, &p.verify, &summary)
                        .map_err(PyRuntimeError::new_err)?;
                    (records, summary, value)
                }
                None => {
                    let options = sim::job::JobOptions {
                        out: None,
                        replan,
                        recording: false,
                        substeps,
                        progress: false,
                    };
                    let r = sim::job::run_scenario(&def, &options).map_err(plan_error)?;
                    let value = sim::job::summary_value(&r.mission, &r.verify, &r.summary)
                        .map_err(PyRuntimeError::new_err)?;
                    #[cfg(feature = "recording")]
                    if let Some(path) = &recording {
                        sim::record::write_recording(path, &s, &r.mission.plan, &r.records)
                            .map_err(PyOSError::new_err)?;
                    }
                    (r.records, r.summary, value)
                }
            };
            #[cfg(feature = "recording")]
            if let (Some(path), Some(p)) = (&recording, plan) {
                sim::record::write_recording(path, &s, &p.mission.plan, &records)
                    .map_err(PyOSError::new_err)?;
            }
            let _ = summary;
            Ok::<_, PyErr>((sim::run::slots_csv(&records), value))
        })
    })?;
    let _ = &recording;
    Ok((
        csv_columns(py, &text)?,
        crate::convert::json_to_py(py, &summary)?,
    ))
}

/// A Monte Carlo study (`sim monte-carlo`): `runs` runs drawn from `seed` with the scenario's
/// `[monte_carlo]` ranges, on `jobs` threads. Writes its folder to `out` (a scratch folder,
/// removed afterwards, when `None`). Returns `(columns of runs.csv, summary.json)`.
#[pyfunction]
#[pyo3(signature = (scenario, runs = 100, seed = 1, jobs = None, out = None, compare_open_loop = false, progress = false))]
pub fn monte_carlo<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    runs: usize,
    seed: u64,
    jobs: Option<usize>,
    out: Option<PathBuf>,
    compare_open_loop: bool,
    progress: bool,
) -> PyResult<(Bound<'py, PyDict>, Py<PyAny>)> {
    if !(1..=1_000_000).contains(&runs) {
        return Err(bad_input(format!(
            "runs = {runs} is out of range: allowed 1 to 1000000"
        )));
    }
    let jobs = jobs.unwrap_or_else(sim::default_jobs);
    if !(1..=1024).contains(&jobs) {
        return Err(bad_input(format!(
            "jobs = {jobs} is out of range: allowed 1 to 1024"
        )));
    }
    let (dir, _scratch) = folder(out, "monte-carlo");
    let options = sim::monte_carlo::StudyOptions {
        runs,
        jobs,
        seed,
        compare_open_loop,
        shard: None,
        resume: false,
        out: dir.clone(),
        progress,
    };
    let def = scenario.def.clone();
    let summary = py
        .detach(|| sim::monte_carlo::study(&def, &options))
        .map_err(PyRuntimeError::new_err)?;
    let text = read(&dir.join(sim::monte_carlo::RUNS_FILE))?;
    Ok((csv_columns(py, &text)?, to_py(py, &summary)?))
}

/// The three methods side by side (`sim compare`): one dict per method.
#[pyfunction]
pub fn compare(py: Python<'_>, scenario: &Scenario) -> PyResult<Py<PyAny>> {
    let def = scenario.def.clone();
    let rows = py
        .detach(|| {
            crate::in_own_pool(|| {
                sim::compare::compare(&def)
                    .map(|r| sim::compare::rows(&r, def.scenario.params.slot))
            })
        })
        .map_err(plan_error)?;
    to_py(py, &rows)
}

/// The paper's sweeps (`sim sweep`): each study's rows as columns, by study name. Writes the
/// CSV and SVG files to `out` (a scratch folder when `None`).
#[pyfunction]
#[pyo3(signature = (studies, scenario, seeds = None, jobs = None, out = None, progress = false))]
pub fn sweep<'py>(
    py: Python<'py>,
    studies: Vec<String>,
    scenario: &Scenario,
    seeds: Option<usize>,
    jobs: Option<usize>,
    out: Option<PathBuf>,
    progress: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let studies = studies
        .iter()
        .map(|s| s.parse::<sim::sweep::Study>())
        .collect::<Result<Vec<_>, _>>()
        .map_err(bad_input)?;
    let (dir, _scratch) = folder(out, "sweep");
    let options = sim::sweep::SweepOptions {
        seeds,
        jobs: jobs.unwrap_or_else(sim::default_jobs),
        out: dir,
        progress,
        values: None,
    };
    let def = scenario.def.clone();
    let results = py
        .detach(|| sim::sweep::sweep(&studies, &def, &options))
        .map_err(|e| match e {
            sim::sweep::SweepError::BadInput { .. } => bad_input(e),
            other => PyOSError::new_err(other.to_string()),
        })?;
    let d = PyDict::new(py);
    for r in &results {
        let text = sim::sweep::csv_text(&r.rows, true).map_err(PyRuntimeError::new_err)?;
        d.set_item(r.study.name(), csv_columns(py, &text)?)?;
    }
    Ok(d)
}
