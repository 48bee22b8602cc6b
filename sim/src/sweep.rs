//! `sim sweep`: the parameter studies of the paper's Section VI, one CSV and one SVG each.
//!
//! | study | paper figure | what changes | plotted |
//! |---|---|---|---|
//! | `sigma` | Fig. (WeKfangcha) | target spread σ (m), several layout seeds per value | mean energy, min-max band |
//! | `z-gamma-s` | Fig. (WeKfangcha1) | Z, for Γ_s ∈ {1, 3, 5} dB | energy, one line per Γ_s |
//! | `gamma-c` | Fig. (tongxinbianhua) | Γ_c (bit/s/Hz), for several Γ_s^total | energy, one line per Γ_s^total |
//! | `power` | Fig. (SCa), (SCc) | p_max ∈ {20, 15} W | per-slot radiated S&C power |
//! | `wave` | Fig. (WeV) | v_max^w ∈ {+3, −3} m/s | top views |
//! | `k` | Fig. (WeK_sum) | K ∈ {32, 56} | top views |
//!
//! Every study starts from one base scenario (`paper-default` unless `--scenario` says otherwise)
//! and changes one or two things per point; each point is planned with the proposed method
//! (`planner::plan`) and checked with `planner::verify`, whose recomputed energy is what the CSV
//! holds. A point whose scenario is invalid or whose planning fails is a row with its `error`
//! filled in, and the plot leaves it out. Points run in parallel; rows are sorted by point, and the
//! CSV holds no timings (those go to `<study>-timings.csv`), so the CSV does not depend on
//! `--jobs` or on which point finished first.
//!
//! The plotted values are computed from the rows alone ([`figure`]), both when the sweep plots
//! and when [`read_csv`] reads a CSV back, so a CSV re-plots to the same figure.

use crate::csv_cells::{number, quoted, shortest_or_empty};
use crate::output::write_atomic;
use crate::plots::{Track, line_key, plan_tracks, top_view_panels_of, write_svg};
use models::{Current, Scenario};
use planner::plan::Mode;
use plotters::prelude::*;
use rayon::prelude::*;
use scenarios::{Definition, TargetLayout};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// One of the paper's Section VI studies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Study {
    /// Energy against the target spread σ (several layout seeds per value).
    Sigma,
    /// Energy against Z, the most targets sensed at once, for Γ_s ∈ {1, 3, 5} dB.
    ZGammaS,
    /// Energy against Γ_c for several Γ_s^total.
    GammaC,
    /// Radiated sensing and communication power over time for p_max = 20 W and 15 W.
    Power,
    /// Top views for v_max^w = +3 and −3 m/s.
    Wave,
    /// Top views for K = 32 and 56 targets.
    K,
}

impl std::str::FromStr for Study {
    type Err = String;

    /// The study of this [`Study::name`].
    fn from_str(name: &str) -> Result<Study, String> {
        Study::ALL
            .into_iter()
            .find(|s| s.name() == name)
            .ok_or_else(|| {
                let names: Vec<&str> = Study::ALL.iter().map(|s| s.name()).collect();
                format!("unknown study `{name}`; allowed: {}", names.join(", "))
            })
    }
}

impl Study {
    /// Every study, in the order `--all` runs them.
    pub const ALL: [Study; 6] = [
        Study::Sigma,
        Study::ZGammaS,
        Study::GammaC,
        Study::Power,
        Study::Wave,
        Study::K,
    ];

    /// The name on the command line and of the output files.
    pub fn name(self) -> &'static str {
        match self {
            Study::Sigma => "sigma",
            Study::ZGammaS => "z-gamma-s",
            Study::GammaC => "gamma-c",
            Study::Power => "power",
            Study::Wave => "wave",
            Study::K => "k",
        }
    }

    /// Whether the study draws lines of energy against a swept value (and averages over seeds).
    pub fn is_line(self) -> bool {
        matches!(self, Study::Sigma | Study::ZGammaS | Study::GammaC)
    }

    /// Layout seeds per point when `--seeds` is not given.
    pub fn default_seeds(self) -> usize {
        match self {
            Study::Sigma => 5,
            _ => 1,
        }
    }

    /// The x-axis label of the plot.
    fn x_label(self) -> &'static str {
        match self {
            Study::Sigma => "target spread sigma (m)",
            Study::ZGammaS => "Z, most targets sensed at once",
            Study::GammaC => "Gamma_c (bit/s/Hz)",
            Study::Power => "time (s)",
            Study::Wave => "v_max^w (m/s)",
            Study::K => "K, number of targets",
        }
    }
}

/// What went wrong with a study as a whole (a single failed point is a row, not an error).
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The base scenario cannot carry the study (for example `sigma` on explicit positions).
    #[error("study {study}: {message}")]
    BadInput {
        /// Study name.
        study: &'static str,
        /// What is wrong and what would be right.
        message: String,
    },
    /// An output could not be written.
    #[error("{0}")]
    Write(String),
    /// A CSV could not be read back.
    #[error("{}: line {line}: {message}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// 1-based line number (0: the file as a whole).
        line: usize,
        /// What is wrong.
        message: String,
    },
}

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

/// The swept values of one study; which fields are used depends on the study.
#[derive(Debug, Clone, PartialEq)]
pub struct Values {
    /// The x values (σ in m, Z, Γ_c in bit/s/Hz, p_max in W, v_max^w in m/s, K).
    pub x: Vec<f64>,
    /// The line parameter (Γ_s in dB for `z-gamma-s`, Γ_s^total in dB for `gamma-c`).
    pub lines: Vec<f64>,
}

impl Values {
    /// The defaults of a study: the paper's values where it gives them, a modest grid otherwise.
    pub fn default_for(study: Study) -> Values {
        let v = |x: &[f64], lines: &[f64]| Values {
            x: x.to_vec(),
            lines: lines.to_vec(),
        };
        match study {
            Study::Sigma => v(&[30.0, 40.0, 50.0, 60.0, 70.0, 80.0], &[]),
            Study::ZGammaS => v(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0], &[1.0, 3.0, 5.0]),
            Study::GammaC => v(&[10.0, 11.0, 12.0, 13.0], &[10.0, 12.0, 14.0]),
            Study::Power => v(&[20.0, 15.0], &[]),
            Study::Wave => v(&[3.0, -3.0], &[]),
            Study::K => v(&[32.0, 56.0], &[]),
        }
    }
}

/// One point of a study: a scenario to plan.
#[derive(Debug, Clone)]
pub struct Point {
    /// Index of the point within its study (the CSV's sort key).
    pub index: usize,
    /// The figure line the point belongs to.
    pub series: String,
    /// The swept value.
    pub x: f64,
    /// Layout seed (0 when the layout is fixed).
    pub seed: u64,
    /// The scenario, changed for this point (not yet validated).
    pub scenario: Scenario,
}

/// One row of `<study>.csv`. A whole-plan row has `slot = 0`; the `power` study adds one row per
/// slot (`slot = n ≥ 1`), whose energy columns are that slot's energy. NaN is an empty cell.
/// The columns are the fields, by name (the crate's `csv_cells` gives the cells' formats).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Index of the point (plan) within the study.
    pub point: usize,
    /// The figure line (`Gamma_s = 3 dB`, `p_max = 20 W`, ...).
    pub series: String,
    /// The swept value (σ, Z, Γ_c, p_max, v_max^w or K).
    #[serde(serialize_with = "shortest_or_empty", deserialize_with = "number")]
    pub x: f64,
    /// Layout seed (0 when the layout is fixed).
    pub seed: u64,
    /// Base scenario name.
    pub scenario: String,
    /// 0 for the plan's row, n for slot n.
    pub slot: usize,
    /// Start of the slot (s); NaN in a plan row.
    #[serde(serialize_with = "shortest_or_empty", deserialize_with = "number")]
    pub time_s: f64,
    /// `flying` or `hovering` in a slot row; empty in a plan row.
    pub mode: String,
    /// Total energy (kJ), recomputed by the verifier (plan row) or the slot's (slot row).
    #[serde(serialize_with = "shortest_or_empty", deserialize_with = "number")]
    pub total_kj: f64,
    /// UAV propulsion energy (kJ).
    #[serde(serialize_with = "shortest_or_empty", deserialize_with = "number")]
    pub uav_propulsion_kj: f64,
    /// UAV radiated energy (kJ).
    #[serde(serialize_with = "shortest_or_empty", deserialize_with = "number")]
    pub uav_radio_kj: f64,
    /// USV energy (kJ).
    #[serde(serialize_with = "shortest_or_empty", deserialize_with = "number")]
    pub usv_kj: f64,
    /// Mission time (s).
    #[serde(serialize_with = "shortest_or_empty", deserialize_with = "number")]
    pub mission_s: f64,
    /// Hover points of the plan.
    pub hover_points: usize,
    /// Hover slots of the plan.
    pub hover_slots: usize,
    /// Whether the verifier accepts the plan.
    pub verified: bool,
    /// Communication power ‖w‖² of the slot (W); NaN in a plan row.
    #[serde(serialize_with = "shortest_or_empty", deserialize_with = "number")]
    pub comm_w: f64,
    /// Sensing power Σ‖v_k‖² of the slot (W); NaN in a plan row.
    #[serde(serialize_with = "shortest_or_empty", deserialize_with = "number")]
    pub sensing_w: f64,
    /// Why the point failed; empty when it did not.
    #[serde(serialize_with = "quoted")]
    pub error: String,
}

/// The CSV header: the columns of [`Row`], in order.
pub const HEADER: &str = "point,series,x,seed,scenario,slot,time_s,mode,total_kj,uav_propulsion_kj,uav_radio_kj,usv_kj,mission_s,hover_points,hover_slots,verified,comm_w,sensing_w,error";

impl Row {
    fn failed(p: &Point, base: &str, error: String) -> Row {
        Row {
            point: p.index,
            series: p.series.clone(),
            x: p.x,
            seed: p.seed,
            scenario: base.replace([',', '"'], "_"),
            slot: 0,
            time_s: f64::NAN,
            mode: String::new(),
            total_kj: f64::NAN,
            uav_propulsion_kj: f64::NAN,
            uav_radio_kj: f64::NAN,
            usv_kj: f64::NAN,
            mission_s: f64::NAN,
            hover_points: 0,
            hover_slots: 0,
            verified: false,
            comm_w: f64::NAN,
            sensing_w: f64::NAN,
            error: error.replace(['"', ','], "'").replace('\n', " "),
        }
    }

    /// The row as one CSV line (no newline).
    pub fn csv(&self) -> String {
        csv_text(std::slice::from_ref(self), false)
            .map(|t| t.trim_end_matches('\n').to_string())
            .unwrap_or_default()
    }
}

/// The text of `<study>.csv`: the header and one line per row.
pub fn csv_text(rows: &[Row], header: bool) -> Result<String, String> {
    crate::csv_cells::to_text(rows, header)
}

/// Reads the rows of a `<study>.csv` text (columns by name); `file` names it in errors.
pub fn rows_of_csv(text: &str, file: &Path) -> Result<Vec<Row>, SweepError> {
    let mut reader = crate::csv_cells::reader(text);
    let mut rows = Vec::new();
    for row in reader.deserialize::<Row>() {
        rows.push(row.map_err(|e| SweepError::Read {
            path: file.to_path_buf(),
            line: e.position().map_or(0, |p| p.line() as usize),
            message: match e.kind() {
                csv::ErrorKind::Deserialize { err, .. } => err.to_string(),
                _ => e.to_string(),
            },
        })?);
    }
    Ok(rows)
}

/// Reads a `<study>.csv` back.
pub fn read_csv(path: &Path) -> Result<Vec<Row>, SweepError> {
    let text = std::fs::read_to_string(path).map_err(|e| SweepError::Read {
        path: path.to_path_buf(),
        line: 0,
        message: e.to_string(),
    })?;
    rows_of_csv(&text, path)
}

/// A plotted point: mean of the successful rows at one x, with their extremes.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotPoint {
    /// x value.
    pub x: f64,
    /// Mean y.
    pub y: f64,
    /// Smallest y.
    pub lo: f64,
    /// Largest y.
    pub hi: f64,
    /// Rows averaged.
    pub n: usize,
}

/// One plotted line.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// The panel it is drawn in (empty: the only panel).
    pub panel: String,
    /// Legend label.
    pub label: String,
    /// Points, by increasing x for energy lines, by time for power.
    pub points: Vec<PlotPoint>,
}

/// What a study plots, computed from its rows alone.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// The study.
    pub study: Study,
    /// The lines.
    pub series: Vec<Series>,
}

/// The plotted values of a study from its rows: energy lines (mean, min and max over the seeds of
/// each x) for the line studies and the top-view studies (one point per panel), per-slot power
/// for `power`. Failed points are left out.
pub fn figure(study: Study, rows: &[Row]) -> Figure {
    fn line(series: &mut Vec<Series>, panel: &str, label: &str) -> usize {
        if let Some(i) = series
            .iter()
            .position(|s| s.panel == panel && s.label == label)
        {
            i
        } else {
            series.push(Series {
                panel: panel.to_string(),
                label: label.to_string(),
                points: Vec::new(),
            });
            series.len() - 1
        }
    }
    let mut series: Vec<Series> = Vec::new();
    let ok = rows.iter().filter(|r| r.error.is_empty());
    if study == Study::Power {
        let slot_rows: Vec<&Row> = ok.filter(|r| r.slot > 0).collect();
        for r in &slot_rows {
            let c = line(&mut series, &r.series, "communication");
            let s = line(&mut series, &r.series, "sensing");
            let at = |y| PlotPoint {
                x: r.time_s,
                y,
                lo: y,
                hi: y,
                n: 1,
            };
            series[c].points.push(at(r.comm_w));
            series[s].points.push(at(r.sensing_w));
        }
        return Figure { study, series };
    }
    let mut groups: Vec<(String, f64, Vec<f64>)> = Vec::new();
    for r in ok.filter(|r| r.slot == 0) {
        match groups
            .iter_mut()
            .find(|(s, x, _)| *s == r.series && *x == r.x)
        {
            Some(g) => g.2.push(r.total_kj),
            None => groups.push((r.series.clone(), r.x, vec![r.total_kj])),
        }
    }
    for (label, x, ys) in groups {
        let i = line(&mut series, "", &label);
        series[i].points.push(PlotPoint {
            x,
            y: ys.iter().sum::<f64>() / ys.len() as f64,
            lo: ys.iter().copied().fold(f64::INFINITY, f64::min),
            hi: ys.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            n: ys.len(),
        });
    }
    if study.is_line() {
        for s in &mut series {
            s.points.sort_by(|a, b| a.x.total_cmp(&b.x));
        }
    }
    Figure { study, series }
}

/// The layout seeds of a point: `seeds` seeds from the layout's own, or 0 for a fixed layout.
fn layout_seeds(layout: &TargetLayout, seeds: usize) -> Vec<u64> {
    match layout {
        TargetLayout::Gaussian { seed, .. } | TargetLayout::Uniform { seed, .. } => {
            (0..seeds as u64).map(|i| seed.wrapping_add(i)).collect()
        }
        TargetLayout::Positions { .. } => vec![0],
    }
}

/// The scenario with the layout drawn with `seed` (unchanged for a fixed layout).
fn with_layout(base: &Scenario, layout: &TargetLayout, seed: u64) -> Scenario {
    let mut s = base.clone();
    if seed != 0 {
        s.targets = layout.with_seed(seed).generate();
    }
    s
}

fn fmt_value(x: f64) -> String {
    format!("{x}")
}

/// The points of a study on the base scenario `def`.
pub fn points(
    study: Study,
    def: &Definition,
    seeds: usize,
    values: &Values,
) -> Result<Vec<Point>, SweepError> {
    let bad = |message: String| SweepError::BadInput {
        study: study.name(),
        message,
    };
    if values.x.is_empty() {
        return Err(bad("no values to sweep (--values)".into()));
    }
    if matches!(study, Study::ZGammaS | Study::GammaC) && values.lines.is_empty() {
        return Err(bad("no lines to draw (--lines)".into()));
    }
    if let Some(v) = values
        .x
        .iter()
        .chain(&values.lines)
        .find(|v| !v.is_finite())
    {
        return Err(bad(format!("{v}: every value must be a finite number")));
    }
    if study == Study::Sigma
        && let Some(v) = values.x.iter().find(|v| **v < 0.0)
    {
        return Err(bad(format!("sigma = {v} m: the spread must be >= 0")));
    }
    let base = &def.scenario;
    let mut out = Vec::new();
    let mut push = |series: String, x: f64, seed: u64, scenario: Scenario| {
        out.push(Point {
            index: out.len(),
            series,
            x,
            seed,
            scenario,
        })
    };
    let seed_list = layout_seeds(&def.layout, seeds);
    match study {
        Study::Sigma => {
            let TargetLayout::Gaussian {
                count,
                center,
                seed,
                ..
            } = def.layout
            else {
                return Err(bad(format!(
                    "scenario `{}` has no Gaussian target layout to spread (use one with [targets] kind = \"gaussian\")",
                    base.name
                )));
            };
            for &sigma in &values.x {
                let layout = TargetLayout::Gaussian {
                    count,
                    center,
                    sigma,
                    seed,
                };
                for &s in &seed_list {
                    let mut sc = base.clone();
                    sc.targets = layout.with_seed(s).generate();
                    push("proposed".into(), sigma, s, sc);
                }
            }
        }
        Study::ZGammaS | Study::GammaC => {
            for &line in &values.lines {
                for &x in &values.x {
                    for &s in &seed_list {
                        let mut sc = with_layout(base, &def.layout, s);
                        let series = if study == Study::ZGammaS {
                            sc.params.gamma_s_db = line;
                            sc.params.z_max = if x >= 0.0 && x.fract() == 0.0 {
                                x as usize
                            } else {
                                return Err(bad(format!("Z = {x}: need a whole number >= 1")));
                            };
                            format!("Gamma_s = {} dB", fmt_value(line))
                        } else {
                            sc.params.gamma_s_total_db = line;
                            sc.params.gamma_c = x;
                            format!("Gamma_s_total = {} dB", fmt_value(line))
                        };
                        push(series, x, s, sc);
                    }
                }
            }
        }
        Study::Power => {
            for &p in &values.x {
                let mut sc = base.clone();
                sc.params.p_max = p;
                push(format!("p_max = {} W", fmt_value(p)), p, 0, sc);
            }
        }
        Study::Wave => {
            for &v in &values.x {
                let mut sc = base.clone();
                sc.current = Current::Wave { vw_max: v };
                push(format!("v_max^w = {} m/s", fmt_value(v)), v, 0, sc);
            }
        }
        Study::K => {
            for &k in &values.x {
                if !((1.0..=1000.0).contains(&k) && k.fract() == 0.0) {
                    return Err(bad(format!("K = {k}: need a whole number in 1..=1000")));
                }
                let layout = match &def.layout {
                    TargetLayout::Gaussian { count, .. } | TargetLayout::Uniform { count, .. }
                        if *count > 0 =>
                    {
                        let mut l = def.layout.clone();
                        if let TargetLayout::Gaussian { count, .. }
                        | TargetLayout::Uniform { count, .. } = &mut l
                        {
                            *count = k as usize;
                        }
                        l
                    }
                    _ => {
                        return Err(bad(format!(
                            "scenario `{}` has explicit target positions; K needs a generated layout",
                            base.name
                        )));
                    }
                };
                let mut sc = base.clone();
                sc.targets = layout.generate();
                push(format!("K = {k}"), k, 0, sc);
            }
        }
    }
    // A value that takes a scenario out of the model's range refuses the sweep, as the same
    // value in a scenario file would be refused at load (issue 17).
    for p in &out {
        scenarios::bounds::check(&p.scenario)
            .map_err(|e| bad(format!("value {}: {e}", fmt_value(p.x))))?;
    }
    Ok(out)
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

const PALETTE: [RGBColor; 6] = [
    RGBColor(0, 110, 230),
    RGBColor(255, 120, 0),
    RGBColor(40, 160, 60),
    RGBColor(200, 40, 40),
    RGBColor(140, 80, 200),
    RGBColor(90, 90, 90),
];

/// Line plots: one panel per distinct `panel` of the figure, stacked; a min-max band where a
/// point averages several rows. `scenario` names the base scenario in the titles.
pub fn draw_lines(path: &Path, fig: &Figure, scenario: &str) -> Result<(), String> {
    let mut panels: Vec<&str> = Vec::new();
    for s in &fig.series {
        if !panels.contains(&s.panel.as_str()) {
            panels.push(&s.panel);
        }
    }
    if panels.is_empty() {
        panels.push("");
    }
    let y_label = if fig.study == Study::Power {
        "radiated power (W)"
    } else {
        "total energy (kJ)"
    };
    let height = 420 * panels.len() as u32;
    let to_err = |e: &dyn std::fmt::Display| e.to_string();
    write_svg(path, (860, height), |root| {
        let areas = root.split_evenly((panels.len(), 1));
        for (area, panel) in areas.iter().zip(&panels) {
            let lines: Vec<&Series> = fig.series.iter().filter(|s| s.panel == *panel).collect();
            let all = lines.iter().flat_map(|s| &s.points);
            let (mut x0, mut x1, mut y0, mut y1) = (
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
            );
            for p in all {
                x0 = x0.min(p.x);
                x1 = x1.max(p.x);
                y0 = y0.min(p.lo);
                y1 = y1.max(p.hi);
            }
            if !x0.is_finite() {
                (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
            }
            let (dx, dy) = ((x1 - x0).max(1e-9) * 0.05, (y1 - y0).max(1e-3) * 0.1);
            let y_floor = if fig.study == Study::Power {
                0.0
            } else {
                y0 - dy
            };
            let title = if panel.is_empty() {
                format!("{scenario}: {}", fig.study.name())
            } else {
                format!("{scenario}: {panel}")
            };
            let mut chart = ChartBuilder::on(area)
                .caption(title, ("sans-serif", 20))
                .margin(12)
                .x_label_area_size(36)
                .y_label_area_size(52)
                .build_cartesian_2d(x0 - dx..x1 + dx, y_floor..y1 + dy)
                .map_err(|e| to_err(&e))?;
            chart
                .configure_mesh()
                .x_desc(fig.study.x_label())
                .y_desc(y_label)
                .draw()
                .map_err(|e| to_err(&e))?;
            for (i, s) in lines.iter().enumerate() {
                let color = PALETTE[i % PALETTE.len()];
                if s.points.iter().any(|p| p.n > 1) {
                    let band: Vec<(f64, f64)> = s
                        .points
                        .iter()
                        .map(|p| (p.x, p.hi))
                        .chain(s.points.iter().rev().map(|p| (p.x, p.lo)))
                        .collect();
                    chart
                        .draw_series(std::iter::once(Polygon::new(
                            band,
                            color.mix(0.18).filled(),
                        )))
                        .map_err(|e| to_err(&e))?;
                }
                let pts: Vec<(f64, f64)> = s.points.iter().map(|p| (p.x, p.y)).collect();
                chart
                    .draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))
                    .map_err(|e| to_err(&e))?
                    .label(s.label.clone())
                    .legend(line_key(color));
                if fig.study != Study::Power {
                    chart
                        .draw_series(pts.iter().map(|&p| Circle::new(p, 3, color.filled())))
                        .map_err(|e| to_err(&e))?;
                }
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .position(SeriesLabelPosition::UpperLeft)
                .draw()
                .map_err(|e| to_err(&e))?;
        }
        Ok(())
    })
}

/// Top views side by side, titled with the energy the figure holds for each panel.
fn draw_top_views(
    path: &Path,
    fig: &Figure,
    plans: &[(&Row, &Scenario, &planner::Plan)],
    base: &Scenario,
) -> Result<(), String> {
    let tracks: Vec<Vec<Track<'_>>> = plans
        .iter()
        .map(|(_, s, p)| plan_tracks(s, p, None))
        .collect();
    let panels: Vec<(String, &Scenario, &planner::Plan, &[Track<'_>])> = plans
        .iter()
        .zip(&tracks)
        .map(|((row, s, p), t)| {
            let kj = fig
                .series
                .iter()
                .find(|x| x.label == row.series)
                .and_then(|x| x.points.first())
                .map_or(f64::NAN, |x| x.y);
            (
                format!("{}: {kj:.2} kJ, {:.0} s", row.series, row.mission_s),
                *s,
                *p,
                t.as_slice(),
            )
        })
        .collect();
    if panels.is_empty() {
        // Every point failed: an empty chart says so rather than leaving an old picture.
        return draw_lines(path, fig, &base.name);
    }
    top_view_panels_of(path, &panels)
}

/// The terminal table of a study.
pub fn table(result: &StudyResult) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{}: {} points, {} failed",
        result.study.name(),
        result.points,
        result.failed_points
    );
    if result.study == Study::Power {
        let _ = writeln!(
            out,
            "  {:<16} {:>9} {:>7} {:>7} {:>12} {:>12}",
            "series", "total kJ", "hovers", "time s", "max comm W", "max sense W"
        );
        for head in result.rows.iter().filter(|r| r.slot == 0) {
            let slots = result
                .rows
                .iter()
                .filter(|r| r.point == head.point && r.slot > 0);
            let (c, s) = slots.fold((f64::NAN, f64::NAN), |(c, s), r| {
                (c.max(r.comm_w), s.max(r.sensing_w))
            });
            let _ = writeln!(
                out,
                "  {:<16} {:>9.2} {:>7} {:>7.0} {:>12.2} {:>12.2}{}",
                head.series,
                head.total_kj,
                head.hover_points,
                head.mission_s,
                c,
                s,
                flag(head)
            );
        }
        return out;
    }
    let _ = writeln!(
        out,
        "  {:<22} {:>8} {:>9} {:>9} {:>9} {:>5}",
        "series", "x", "mean kJ", "min kJ", "max kJ", "ok"
    );
    for s in &result.figure.series {
        for p in &s.points {
            let total = result
                .rows
                .iter()
                .filter(|r| r.slot == 0 && r.series == s.label && r.x == p.x)
                .count();
            let _ = writeln!(
                out,
                "  {:<22} {:>8} {:>9.2} {:>9.2} {:>9.2} {:>2}/{:<2}",
                s.label,
                fmt_value(p.x),
                p.y,
                p.lo,
                p.hi,
                p.n,
                total
            );
        }
    }
    for r in result
        .rows
        .iter()
        .filter(|r| r.slot == 0 && (!r.error.is_empty() || !r.verified))
    {
        let _ = writeln!(
            out,
            "  point {} ({}, x = {}, seed {}): {}",
            r.point,
            r.series,
            fmt_value(r.x),
            r.seed,
            if r.error.is_empty() {
                "plan does not verify"
            } else {
                &r.error
            }
        );
    }
    out
}

fn flag(r: &Row) -> &'static str {
    if !r.error.is_empty() {
        "  FAILED"
    } else if !r.verified {
        "  (not verified)"
    } else {
        ""
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_row_survives_its_csv_line() {
        let def = scenarios::builtin("paper-default").unwrap();
        let p = &points(Study::Power, &def, 1, &Values::default_for(Study::Power)).unwrap()[1];
        let mut r = Row::failed(p, "paper-default", "bad, \"very\"\nbad".into());
        assert_eq!(r.error, "bad' 'very' bad");
        let parse = |line: &str| {
            rows_of_csv(&format!("{HEADER}\n{line}\n"), Path::new("t.csv")).unwrap()[0].clone()
        };
        assert_eq!(parse(&r.csv()).csv(), r.csv());
        assert_eq!(
            r.csv(),
            "1,p_max = 15 W,15,0,paper-default,0,,,,,,,,0,0,false,,,\"bad' 'very' bad\""
        );
        r.total_kj = 0.1 + 0.2;
        r.error.clear();
        let back = parse(&r.csv());
        assert_eq!(back.total_kj.to_bits(), r.total_kj.to_bits());
        assert!(back.comm_w.is_nan());
        assert_eq!(back.series, "p_max = 15 W");
        assert!(
            r.csv().ends_with(",\"\""),
            "an empty error is still a quoted cell"
        );
        // The header is the fields' names, in the file's historic order.
        assert_eq!(
            csv_text(&[back], true).unwrap().lines().next(),
            Some(HEADER)
        );
    }

    #[test]
    fn a_bad_cell_is_an_error_naming_the_file_and_line() {
        let text =
            format!("{HEADER}\n0,proposed,30,1,paper-default,0,,,forty,,,,,0,0,true,,,\"\"\n");
        let e = rows_of_csv(&text, Path::new("sigma.csv")).unwrap_err();
        let m = e.to_string();
        assert!(m.starts_with("sigma.csv: line 2: "), "{m}");
        assert!(m.contains("`forty` is not a number"), "{m}");
    }

    #[test]
    fn derived_points_match_the_builtin_variants() {
        let def = scenarios::builtin("paper-default").unwrap();
        let cases = [
            (Study::Wave, 0, "wave3"),
            (Study::Wave, 1, "wave-3"),
            (Study::K, 0, "k32"),
            (Study::K, 1, "k56"),
            (Study::Power, 1, "pmax15"),
        ];
        for (study, i, name) in cases {
            let p = &points(study, &def, 1, &Values::default_for(study)).unwrap()[i];
            let b = scenarios::builtin(name).unwrap().scenario;
            assert_eq!(p.scenario.params, b.params, "{name}");
            assert_eq!(p.scenario.targets, b.targets, "{name}");
            assert_eq!(p.scenario.current, b.current, "{name}");
            assert_eq!(p.scenario.obstacles, b.obstacles, "{name}");
        }
    }
}
