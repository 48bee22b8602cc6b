//! Monte Carlo robustness studies: how often does a plan still work, and what does it cost, when
//! the world is not the model?
//!
//! Run `i` of a study with seed `S` draws everything from its own seed `splitmix(S ^ splitmix(i))`,
//! so results depend neither on `--jobs` nor on the order runs finish: a target layout (from the
//! scenario's generator), a true current (amplitude and pattern errors, a gust, a random flow),
//! position-measurement noise, Rician fading on the link (a process correlated slot to slot,
//! with the replanner's channel state and outage target), and a weaker USV drive; the ranges
//! come from the scenario's `[monte_carlo]` table. Each run plans, flies closed loop (and open loop
//! with `--compare-open-loop`), and yields one row of `runs.csv`; a run whose planning fails is a
//! row with its error. Finished rows are appended to `runs.csv.part` at once, so an interrupted
//! study resumes (`--resume`) without redoing or losing them; at the end `runs.csv` is written
//! sorted by run, and `summary.json` and `overrun.svg` beside it. `--shard I/N` runs every N-th
//! run from I, and `merge` combines shard folders into the study a single machine would write.
//!
//! Every folder also gets `study.json` ([`StudyMeta`]) before its first run: the scenario's
//! fingerprint, the run count, the seed and the shard. With it `merge` names every shard that is
//! missing, never started or did not finish (and merges nothing then), and `--resume` refuses a
//! folder that holds another study.

use crate::output::{write_atomic, write_json};
use crate::run::{RunOptions, simulate};
use models::rng::mix as splitmix;
use crate::world::WorldOptions;
use models::fading::{ChannelState, resolve_correlation};
use models::{Scenario, Truth};
use rayon::prelude::*;
use scenarios::Definition;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Options of a study.
#[derive(Debug, Clone)]
pub struct StudyOptions {
    /// Number of runs of the whole study.
    pub runs: usize,
    /// Worker threads.
    pub jobs: usize,
    /// Study seed.
    pub seed: u64,
    /// Also fly every plan open loop.
    pub compare_open_loop: bool,
    /// `(I, N)`: only runs `i` with `i % N == I`.
    pub shard: Option<(usize, usize)>,
    /// Keep the finished rows of an earlier, interrupted study in the same folder.
    pub resume: bool,
    /// Output folder.
    pub out: PathBuf,
    /// Show a progress bar (on a terminal).
    pub progress: bool,
}

/// The values drawn for one run.
#[derive(Debug, Clone, PartialEq)]
pub struct Draw {
    /// Seed of the run.
    pub seed: u64,
    /// Seed of the target layout (0 when the layout is fixed).
    pub layout_seed: u64,
    /// Amplitude factor of the true current.
    pub current_scale: f64,
    /// Pattern shift (m).
    pub current_shift: [f64; 2],
    /// Gust amplitude (m/s).
    pub gust_amplitude: f64,
    /// Gust period (s).
    pub gust_period: f64,
    /// Gust direction (degrees).
    pub gust_direction_deg: f64,
    /// Random flow (m/s).
    pub current_noise: f64,
    /// Position measurement noise (m).
    pub position_noise: f64,
    /// Rician K-factor (dB), NaN without fading.
    pub rician_k_db: f64,
    /// USV thrust limit fraction.
    pub thrust_fraction: f64,
    /// Per-slot correlation of the fading's scattered part, NaN without fading.
    pub fading_correlation: f64,
    /// What the replanner knows of the link; `None` without fading.
    pub channel_state: Option<ChannelState>,
    /// NMSE of the pilot estimate (dB).
    pub csi_nmse_db: f64,
    /// Design outage probability per slot.
    pub outage_probability: f64,
}

fn uniform(seed: u64, k: u64) -> f64 {
    (splitmix(seed ^ splitmix(k.wrapping_mul(0x2545_F491_4F6C_DD1D))) >> 11) as f64
        / (1u64 << 53) as f64
}

/// The seed of run `i`.
pub fn run_seed(study_seed: u64, i: usize) -> u64 {
    splitmix(study_seed ^ splitmix(i as u64))
}

/// Draws run `i`'s perturbations.
pub fn draw(def: &Definition, study_seed: u64, i: usize) -> Draw {
    let mc = &def.monte_carlo;
    let seed = run_seed(study_seed, i);
    let u = |k| uniform(seed, k);
    let sym = |k, a: f64| a * (2.0 * u(k) - 1.0);
    Draw {
        seed,
        layout_seed: if mc.redraw_layout && def.layout.is_random() {
            splitmix(seed ^ 1)
        } else {
            0
        },
        current_scale: 1.0 + sym(2, mc.current_scale_error),
        current_shift: [sym(3, mc.current_shift), sym(4, mc.current_shift)],
        gust_amplitude: mc.gust_amplitude * u(5),
        gust_period: 20.0 + 40.0 * u(6),
        gust_direction_deg: 360.0 * u(7),
        current_noise: mc.current_noise,
        position_noise: mc.position_noise,
        rician_k_db: if mc.fading { mc.rician_k_db } else { f64::NAN },
        thrust_fraction: mc.thrust_fraction_min + (1.0 - mc.thrust_fraction_min) * u(8),
        fading_correlation: if mc.fading {
            resolve_correlation(
                mc.fading_correlation,
                mc.coherence_time,
                def.scenario.params.slot,
            )
        } else {
            f64::NAN
        },
        channel_state: mc.fading.then_some(mc.channel_state),
        csi_nmse_db: mc.csi_nmse_db,
        outage_probability: mc.outage_probability,
    }
}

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
    /// Planning time (ms); not written to `runs.csv`.
    pub plan_ms: f64,
    /// Replan p99 (ms); not written to `runs.csv`.
    pub replan_p99_ms: f64,
    /// Replan mean (ms); not written to `runs.csv`.
    pub replan_mean_ms: f64,
    /// Closed-loop simulation wall time (ms, replans included); not written to `runs.csv`.
    pub loop_ms: f64,
}

const TIMINGS_HEADER: &str = "run,plan_ms,loop_ms,replan_mean_ms,replan_p99_ms";

const HEADER: &str = "run,seed,layout_seed,current_scale,current_shift_x,current_shift_y,gust_amplitude,gust_period,gust_direction_deg,current_noise,position_noise,rician_k_db,thrust_fraction,planned_kj,realized_kj,overrun_pct,rate_outage_slots,targets_short,collisions,slots,open_realized_kj,open_rate_outage_slots,open_targets_short,open_collisions,fading_correlation,channel_state,csi_nmse_db,outage_probability,margin_db_mean,power_bound_slots,outage_relaxed_slots,violation_slots,inserted_slots,closed_in_slots,error";

impl Row {
    fn csv(&self) -> String {
        let d = &self.draw;
        format!(
            "{},{},{},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{},{},{},{},{:.6},{},{},{},{:.6},{},{:.6},{:e},{:.6},{},{},{},{},{},\"{}\"",
            self.run,
            d.seed,
            d.layout_seed,
            d.current_scale,
            d.current_shift[0],
            d.current_shift[1],
            d.gust_amplitude,
            d.gust_period,
            d.gust_direction_deg,
            d.current_noise,
            d.position_noise,
            d.rician_k_db,
            d.thrust_fraction,
            self.planned_kj,
            self.realized_kj,
            self.overrun_pct,
            self.rate_outage_slots,
            self.targets_short,
            self.collisions,
            self.slots,
            self.open_realized_kj,
            self.open_rate_outage_slots,
            self.open_targets_short,
            self.open_collisions,
            d.fading_correlation,
            d.channel_state.map_or("off", ChannelState::name),
            d.csi_nmse_db,
            d.outage_probability,
            self.margin_db_mean,
            self.power_bound_slots,
            self.outage_relaxed_slots,
            self.violation_slots,
            self.inserted_slots,
            self.closed_in_slots,
            self.error.replace('"', "'").replace('\n', " "),
        )
    }
}

/// Run `i`'s draw, its scenario (the redrawn layout and the `[truth]` of the draw) and the
/// simulator's options: what [`run_one`] plans and flies, for a user who wants to fly one run
/// of a study again.
pub fn run_setup(def: &Definition, study_seed: u64, i: usize) -> (Draw, Scenario, RunOptions) {
    let d = draw(def, study_seed, i);
    let mut s = def.scenario.clone();
    if d.layout_seed != 0 {
        s.targets = def.layout.with_seed(d.layout_seed).generate();
    }
    s.truth = Truth {
        scale: d.current_scale,
        shift: d.current_shift,
        gust_amplitude: d.gust_amplitude,
        gust_period: d.gust_period,
        gust_direction_deg: d.gust_direction_deg,
        noise: d.current_noise,
        seed: d.seed,
        fading: d.channel_state.is_some(),
        rician_k_db: if d.rician_k_db.is_nan() {
            Truth::default().rician_k_db
        } else {
            d.rician_k_db
        },
        fading_correlation: d
            .fading_correlation
            .is_finite()
            .then_some(d.fading_correlation),
        coherence_time: None,
        channel_state: d.channel_state.unwrap_or_default(),
        csi_nmse_db: d.csi_nmse_db,
        outage_probability: d.outage_probability,
    };
    let options = RunOptions {
        world: WorldOptions {
            usv_thrust_scale: d.thrust_fraction,
            ..WorldOptions::default()
        },
        measurement_noise: d.position_noise,
        noise_seed: d.seed ^ 0xA5A5,
        ..RunOptions::default()
    };
    (d, s, options)
}

/// Plans and flies run `i`.
pub fn run_one(def: &Definition, study_seed: u64, i: usize, compare_open_loop: bool) -> Row {
    let (d, s, options) = run_setup(def, study_seed, i);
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

/// Statistics of one quantity over the successful runs.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Stats {
    /// Mean.
    pub mean: f64,
    /// Standard deviation.
    pub std: f64,
    /// 5th percentile.
    pub p5: f64,
    /// Median.
    pub p50: f64,
    /// 95th percentile.
    pub p95: f64,
}

impl Stats {
    /// Of a sample (NaNs dropped).
    pub fn of(xs: impl IntoIterator<Item = f64>) -> Stats {
        let mut v: Vec<f64> = xs.into_iter().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return Stats::default();
        }
        v.sort_by(f64::total_cmp);
        let n = v.len() as f64;
        let mean = v.iter().sum::<f64>() / n;
        let std = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0)).sqrt();
        let q = |f: f64| v[((v.len() - 1) as f64 * f).round() as usize];
        Stats {
            mean,
            std,
            p5: q(0.05),
            p50: q(0.5),
            p95: q(0.95),
        }
    }
}

/// `summary.json` of a study.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StudySummary {
    /// Scenario.
    pub scenario: String,
    /// Rows.
    pub runs: usize,
    /// Runs that planned and flew.
    pub planned_runs: usize,
    /// Runs whose planning failed.
    pub failed_runs: usize,
    /// Runs that met every constraint in every slot (rate, power, speed, obstacles, no
    /// collision) and sensed every target enough (closed loop).
    pub success_rate: f64,
    /// Realized over planned (%).
    pub energy_overrun_pct: Stats,
    /// Realized energy (kJ).
    pub realized_kj: Stats,
    /// Rate-outage slots.
    pub rate_outage_slots: Stats,
    /// Targets short.
    pub targets_short: Stats,
    /// Collisions.
    pub collisions: Stats,
    /// The link: channel state, per-slot outage rate, margins and power-bound slots.
    pub link: StudyLink,
    /// Open loop, when compared: success rate and overrun.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub open_loop: Option<OpenLoopSummary>,
    /// The failures: run and reason.
    pub failures: Vec<(usize, String)>,
    /// Wall-clock times of the runs done by this call (not in `summary.json`, which does not
    /// depend on the machine; per run in `timings.csv`).
    #[serde(skip)]
    pub timing: Option<StudyTiming>,
}

/// The link over a study's closed-loop runs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StudyLink {
    /// What the replanner knew (`off` without fading; `mixed` if rows differ).
    pub channel_state: String,
    /// Design outage probability per slot ε.
    pub outage_probability: f64,
    /// Rate-outage slots over all slots of the planned runs: the per-slot outage rate.
    pub outage_rate: f64,
    /// Per-run mean fading margin (dB).
    pub margin_db: Stats,
    /// Slots per run where `p_max` could not cover the outage-bounded link with the sensing.
    pub power_bound_slots: Stats,
    /// Slots per run where the link's outage probability was relaxed.
    pub outage_relaxed_slots: Stats,
    /// Slots per run the loop inserted into hovers.
    pub inserted_slots: Stats,
    /// Slots per run where the UAV closed in on the USV for the link.
    pub closed_in_slots: Stats,
}

/// Mean wall-clock times of a study's runs (ms).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StudyTiming {
    /// Runs timed.
    pub runs: usize,
    /// Planning (hover selection and every stage).
    pub plan_ms: f64,
    /// Closed-loop simulation, replans included.
    pub loop_ms: f64,
    /// In-loop replan, per slot.
    pub replan_ms: f64,
}

/// Open-loop figures of a study.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OpenLoopSummary {
    /// Runs with no rate outage, no target short and no collision.
    pub success_rate: f64,
    /// Realized over planned (%).
    pub energy_overrun_pct: Stats,
    /// Rate-outage slots.
    pub rate_outage_slots: Stats,
}

/// Summarizes rows (sorted by run).
pub fn summarize(scenario: &str, rows: &[Row]) -> StudySummary {
    let ok: Vec<&Row> = rows.iter().filter(|r| r.error.is_empty()).collect();
    let n = ok.len().max(1) as f64;
    let success = ok
        .iter()
        .filter(|r| {
            r.rate_outage_slots == 0
                && r.targets_short == 0
                && r.collisions == 0
                && r.violation_slots == 0
        })
        .count();
    let open = ok
        .iter()
        .any(|r| r.open_realized_kj.is_finite())
        .then(|| OpenLoopSummary {
            success_rate: ok
                .iter()
                .filter(|r| {
                    r.open_rate_outage_slots == 0
                        && r.open_targets_short == 0
                        && r.open_collisions == 0
                })
                .count() as f64
                / n,
            energy_overrun_pct: Stats::of(
                ok.iter()
                    .map(|r| 100.0 * (r.open_realized_kj - r.planned_kj) / r.planned_kj),
            ),
            rate_outage_slots: Stats::of(ok.iter().map(|r| r.open_rate_outage_slots as f64)),
        });
    StudySummary {
        scenario: scenario.to_string(),
        runs: rows.len(),
        planned_runs: ok.len(),
        failed_runs: rows.len() - ok.len(),
        success_rate: if ok.is_empty() {
            0.0
        } else {
            success as f64 / n
        },
        energy_overrun_pct: Stats::of(ok.iter().map(|r| r.overrun_pct)),
        realized_kj: Stats::of(ok.iter().map(|r| r.realized_kj)),
        rate_outage_slots: Stats::of(ok.iter().map(|r| r.rate_outage_slots as f64)),
        targets_short: Stats::of(ok.iter().map(|r| r.targets_short as f64)),
        collisions: Stats::of(ok.iter().map(|r| r.collisions as f64)),
        link: StudyLink {
            channel_state: {
                let name = |r: &Row| r.draw.channel_state.map_or("off", ChannelState::name);
                match ok.first() {
                    Some(first) if ok.iter().all(|r| name(r) == name(first)) => {
                        name(first).to_string()
                    }
                    Some(_) => "mixed".to_string(),
                    None => String::new(),
                }
            },
            outage_probability: ok.first().map_or(f64::NAN, |r| r.draw.outage_probability),
            outage_rate: ok.iter().map(|r| r.rate_outage_slots).sum::<usize>() as f64
                / ok.iter().map(|r| r.slots).sum::<usize>().max(1) as f64,
            margin_db: Stats::of(ok.iter().map(|r| r.margin_db_mean)),
            power_bound_slots: Stats::of(ok.iter().map(|r| r.power_bound_slots as f64)),
            outage_relaxed_slots: Stats::of(ok.iter().map(|r| r.outage_relaxed_slots as f64)),
            inserted_slots: Stats::of(ok.iter().map(|r| r.inserted_slots as f64)),
            closed_in_slots: Stats::of(ok.iter().map(|r| r.closed_in_slots as f64)),
        },
        open_loop: open,
        failures: rows
            .iter()
            .filter(|r| !r.error.is_empty())
            .map(|r| (r.run, r.error.clone()))
            .collect(),
        timing: None,
    }
}

/// Reads the rows of a `runs.csv` (or `.part`) text: run index → line. A torn last line (no
/// newline) is dropped.
fn read_rows(text: &str) -> BTreeMap<usize, String> {
    let mut out = BTreeMap::new();
    let complete = if text.ends_with('\n') {
        text
    } else {
        &text[..text.rfind('\n').map_or(0, |i| i + 1)]
    };
    for line in complete.lines().skip_while(|l| l.starts_with("run,")) {
        if let Some(Ok(run)) = line.split(',').next().map(str::parse::<usize>) {
            out.insert(run, line.to_string());
        }
    }
    out
}

/// Parses a `runs.csv` line back into the numbers the summary needs.
fn parse_row(line: &str) -> Option<Row> {
    // Fields before the quoted error never contain commas.
    let (head, error) = line.split_once(",\"")?;
    let f: Vec<&str> = head.split(',').collect();
    if f.len() < 24 {
        return None;
    }
    let x = |i: usize| {
        f.get(i)
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(f64::NAN)
    };
    let n = |i: usize| f.get(i).and_then(|v| v.parse::<usize>().ok()).unwrap_or(0);
    let state = match f.get(25).copied() {
        Some("none") => Some(ChannelState::None),
        Some("delayed") => Some(ChannelState::Delayed),
        Some("estimated") => Some(ChannelState::Estimated),
        _ => None,
    };
    Some(Row {
        run: n(0),
        draw: Draw {
            seed: f[1].parse().ok()?,
            layout_seed: f[2].parse().ok()?,
            current_scale: x(3),
            current_shift: [x(4), x(5)],
            gust_amplitude: x(6),
            gust_period: x(7),
            gust_direction_deg: x(8),
            current_noise: x(9),
            position_noise: x(10),
            rician_k_db: x(11),
            thrust_fraction: x(12),
            fading_correlation: x(24),
            channel_state: state,
            csi_nmse_db: x(26),
            outage_probability: x(27),
        },
        planned_kj: x(13),
        realized_kj: x(14),
        overrun_pct: x(15),
        rate_outage_slots: n(16),
        targets_short: n(17),
        collisions: n(18),
        slots: n(19),
        open_realized_kj: x(20),
        open_rate_outage_slots: n(21),
        open_targets_short: n(22),
        open_collisions: n(23),
        margin_db_mean: x(28),
        power_bound_slots: n(29),
        outage_relaxed_slots: n(30),
        violation_slots: n(31),
        inserted_slots: n(32),
        closed_in_slots: n(33),
        error: error.trim_end_matches('"').to_string(),
        plan_ms: 0.0,
        replan_p99_ms: 0.0,
        replan_mean_ms: 0.0,
        loop_ms: 0.0,
    })
}

/// Writes `runs.csv`, `summary.json` and `overrun.svg` from the rows (by run index).
pub fn finish(
    out: &Path,
    scenario: &str,
    lines: &BTreeMap<usize, String>,
) -> Result<StudySummary, String> {
    let mut text = String::from(HEADER);
    text.push('\n');
    for line in lines.values() {
        text.push_str(line);
        text.push('\n');
    }
    write_atomic(&out.join("runs.csv"), text.as_bytes()).map_err(|e| e.to_string())?;
    let rows: Vec<Row> = lines.values().filter_map(|l| parse_row(l)).collect();
    let summary = summarize(scenario, &rows);
    write_json(&out.join("summary.json"), &summary).map_err(|e| e.to_string())?;
    crate::plots::histogram(
        &out.join("overrun.svg"),
        &format!(
            "{scenario}: energy overrun over {} runs",
            summary.planned_runs
        ),
        "realized / planned - 1 (%)",
        &rows
            .iter()
            .filter(|r| r.error.is_empty())
            .map(|r| r.overrun_pct)
            .collect::<Vec<_>>(),
    )?;
    Ok(summary)
}

/// Runs a study (or a shard of it).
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
    let part = out.join("runs.csv.part");
    let mut done: BTreeMap<usize, String> = BTreeMap::new();
    if options.resume {
        for f in [out.join("runs.csv"), part.clone()] {
            if let Ok(text) = std::fs::read_to_string(&f) {
                done.extend(read_rows(&text));
            }
        }
    }
    // Rewrite the part file with the complete rows only (drops a torn line), then append.
    let mut text = String::new();
    for line in done.values() {
        text.push_str(line);
        text.push('\n');
    }
    write_atomic(&part, text.as_bytes()).map_err(|e| e.to_string())?;
    let todo: Vec<usize> = (0..options.runs)
        .filter(|i| options.shard.is_none_or(|(k, n)| i % n == k))
        .filter(|i| !done.contains_key(i))
        .collect();
    let file = std::fs::OpenOptions::new()
        .append(true)
        .open(&part)
        .map_err(|e| format!("{}: {e}", part.display()))?;
    let sink = Mutex::new(file);
    // Timings are machine-dependent, so they stay out of runs.csv; appended per run too.
    let timings_path = out.join("timings.csv");
    let fresh_timings = !options.resume || !timings_path.exists();
    let mut timings = std::fs::OpenOptions::new()
        .create(true)
        .append(!fresh_timings)
        .write(true)
        .truncate(fresh_timings)
        .open(&timings_path)
        .map_err(|e| format!("{}: {e}", timings_path.display()))?;
    if fresh_timings {
        writeln!(timings, "{TIMINGS_HEADER}")
            .map_err(|e| format!("{}: {e}", timings_path.display()))?;
    }
    let timings = Mutex::new(timings);
    let bar = if options.progress && std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        indicatif::ProgressBar::new(todo.len() as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.jobs.max(1))
        .build()
        .map_err(|e| e.to_string())?;
    let fresh: Vec<(usize, String, [f64; 3])> = pool.install(|| {
        todo.par_iter()
            .map(|&i| {
                let row = run_one(def, options.seed, i, options.compare_open_loop);
                let line = row.csv();
                if let Ok(mut f) = sink.lock() {
                    let _ = writeln!(f, "{line}");
                    let _ = f.flush();
                }
                if let Ok(mut f) = timings.lock() {
                    let _ = writeln!(
                        f,
                        "{i},{:.3},{:.3},{:.3},{:.3}",
                        row.plan_ms, row.loop_ms, row.replan_mean_ms, row.replan_p99_ms
                    );
                }
                bar.inc(1);
                (i, line, [row.plan_ms, row.loop_ms, row.replan_mean_ms])
            })
            .collect()
    });
    bar.finish_and_clear();
    let timed = fresh.len();
    let mean = |k: usize| fresh.iter().map(|f| f.2[k]).sum::<f64>() / timed.max(1) as f64;
    let timing = (timed > 0).then(|| StudyTiming {
        runs: timed,
        plan_ms: mean(0),
        loop_ms: mean(1),
        replan_ms: mean(2),
    });
    done.extend(fresh.into_iter().map(|(i, line, _)| (i, line)));
    let mut summary = finish(out, &def.scenario.name, &done)?;
    summary.timing = timing;
    let _ = std::fs::remove_file(&part);
    Ok(summary)
}

/// The file that names the study a folder holds.
pub const STUDY_FILE: &str = "study.json";

/// `study.json`: which study (or which shard of one) a folder holds. [`study`] writes it before
/// its first run, so that [`merge`] can tell a shard that never started, one that was
/// interrupted and one that finished apart, and check that the shards belong together.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct StudyMeta {
    /// Scenario name.
    pub scenario: String,
    /// Fingerprint of the loaded scenario (parameters, targets, layout, planner choices and the
    /// `[monte_carlo]` ranges): shards of one study plan and draw the same things.
    pub definition: String,
    /// Runs of the whole study.
    pub runs: usize,
    /// Study seed.
    pub seed: u64,
    /// Whether every plan is also flown open loop.
    pub compare_open_loop: bool,
    /// `[I, N]` of a shard; absent for a whole study.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<(usize, usize)>,
}

impl StudyMeta {
    /// The study that `options` run on `def`.
    pub fn of(def: &Definition, options: &StudyOptions) -> StudyMeta {
        StudyMeta {
            scenario: def.scenario.name.clone(),
            definition: fingerprint(def),
            runs: options.runs,
            seed: options.seed,
            compare_open_loop: options.compare_open_loop,
            shard: options.shard,
        }
    }

    /// `(I, N)`, `(0, 1)` for a whole study.
    pub fn shard_or_whole(&self) -> (usize, usize) {
        self.shard.unwrap_or((0, 1))
    }

    /// The runs this folder must hold when it is finished.
    pub fn expected_runs(&self) -> impl Iterator<Item = usize> + use<> {
        let (k, n) = self.shard_or_whole();
        (0..self.runs).filter(move |i| i % n == k)
    }

    /// What tells this study from `other`: `(field, this, other)` of the first field that
    /// differs. `same_shard` also compares the shard index, not only the shard count.
    fn difference(
        &self,
        other: &StudyMeta,
        same_shard: bool,
    ) -> Option<(&'static str, String, String)> {
        let shard = |m: &StudyMeta| match (m.shard, same_shard) {
            (None, true) => "none".to_string(),
            (Some((i, n)), true) => format!("{i}/{n}"),
            (_, false) => m.shard_or_whole().1.to_string(),
        };
        let fields = |m: &StudyMeta| {
            [
                ("scenario", m.scenario.clone()),
                ("scenario fingerprint", m.definition.clone()),
                ("--runs", m.runs.to_string()),
                ("--seed", m.seed.to_string()),
                ("--compare-open-loop", m.compare_open_loop.to_string()),
                (if same_shard { "--shard" } else { "shard count" }, shard(m)),
            ]
        };
        fields(self)
            .into_iter()
            .zip(fields(other))
            .find(|((_, a), (_, b))| a != b)
            .map(|((name, a), (_, b))| (name, a, b))
    }
}

/// FNV-1a (64 bit) of the definition's debug form, which prints every number exactly.
fn fingerprint(def: &Definition) -> String {
    let text = format!("{:?}|{:?}|{:?}", def.scenario, def.layout, def.monte_carlo);
    let hash = text.bytes().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    });
    format!("{hash:016x}")
}

fn read_meta(dir: &Path) -> Result<Option<StudyMeta>, String> {
    let path = dir.join(STUDY_FILE);
    match std::fs::read_to_string(&path) {
        Ok(text) => serde_json::from_str(&text)
            .map(Some)
            .map_err(|e| format!("{}: not a study file: {e}", path.display())),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(format!("{}: {e}", path.display())),
    }
}

/// Why a shard keeps a study from being merged.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ShardProblem {
    /// A folder given that holds no study (no `study.json`): the shard never started, or the
    /// folder is not a study's.
    NotStarted {
        /// The folder.
        dir: PathBuf,
    },
    /// A shard that started and did not finish (`runs.csv.part` is there, or `runs.csv` is not):
    /// killed, timed out, or still running. `--resume` finishes it.
    Unfinished {
        /// The folder.
        dir: PathBuf,
        /// `(I, N)`.
        shard: (usize, usize),
        /// Its runs that finished.
        done: usize,
        /// Its runs.
        expected: usize,
    },
    /// A shard of the study that none of the folders given holds.
    NotGiven {
        /// `(I, N)`.
        shard: (usize, usize),
    },
}

impl std::fmt::Display for ShardProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ShardProblem::NotStarted { dir } => {
                write!(f, "{}: not started (no {STUDY_FILE})", dir.display())?;
                if !dir.exists() {
                    write!(f, ", no such folder")?;
                }
                Ok(())
            }
            ShardProblem::Unfinished {
                dir,
                shard: (i, n),
                done,
                expected,
            } => write!(
                f,
                "{} (shard {i}/{n}): {done} of {expected} runs, interrupted or still running \
                 (finish it with --resume)",
                dir.display()
            ),
            ShardProblem::NotGiven { shard: (i, n) } => {
                write!(f, "shard {i}/{n}: in none of the folders given")
            }
        }
    }
}

/// Why shard folders were not merged. Nothing is written in either case.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum MergeError {
    /// The study is not complete: these shards are missing or unfinished.
    #[error("not merged, the study is incomplete: {}", list(.0))]
    Incomplete(Vec<ShardProblem>),
    /// The folders cannot make one study: unreadable, of different studies, or overlapping.
    #[error("{0}")]
    Invalid(String),
}

fn list(problems: &[ShardProblem]) -> String {
    problems
        .iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join("; ")
}

/// Merges shard folders into one study: `runs.csv`, `summary.json`, `overrun.svg` and
/// `study.json` in `out`, the files one process running the whole study writes.
///
/// Every shard `0..N` of the study must be given and finished; otherwise nothing is written and
/// the error lists each missing or unfinished shard ([`MergeError::Incomplete`]). Folders of
/// different studies (scenario, runs, seed, shard count), two folders of one shard, and a row
/// that does not belong to its shard are [`MergeError::Invalid`].
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<StudySummary, MergeError> {
    let mut problems = Vec::new();
    let mut study: Option<(StudyMeta, &Path)> = None;
    let mut given: BTreeMap<usize, &Path> = BTreeMap::new();
    let mut lines = BTreeMap::new();
    for d in dirs {
        let Some(meta) = read_meta(d).map_err(MergeError::Invalid)? else {
            if d.join("runs.csv").exists() {
                return Err(MergeError::Invalid(format!(
                    "{}: runs.csv without {STUDY_FILE} (written by an older sim?): rerun the shard",
                    d.display()
                )));
            }
            problems.push(ShardProblem::NotStarted { dir: d.clone() });
            continue;
        };
        match &study {
            Some((first, first_dir)) => {
                if let Some((field, a, b)) = first.difference(&meta, false) {
                    return Err(MergeError::Invalid(format!(
                        "{} and {} are not shards of one study: {field} {a} and {b}",
                        first_dir.display(),
                        d.display()
                    )));
                }
            }
            None => study = Some((meta.clone(), d)),
        }
        let shard = meta.shard_or_whole();
        if let Some(other) = given.insert(shard.0, d) {
            return Err(MergeError::Invalid(format!(
                "shard {}/{} is in two folders: {} and {}",
                shard.0,
                shard.1,
                other.display(),
                d.display()
            )));
        }
        let read = |name: &str| match std::fs::read_to_string(d.join(name)) {
            Ok(text) => Ok(Some(read_rows(&text))),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(MergeError::Invalid(format!(
                "{}: {e}",
                d.join(name).display()
            ))),
        };
        // A study rewrites `runs.csv.part` with every row it keeps before its first run and
        // removes it after writing `runs.csv`: while it is there, it holds the finished rows.
        let (csv, part) = (read("runs.csv")?, read("runs.csv.part")?);
        let expected: Vec<usize> = meta.expected_runs().collect();
        let unfinished = csv.is_none() || part.is_some();
        let rows = part.or(csv).unwrap_or_default();
        if let Some(run) = rows.keys().find(|r| expected.binary_search(r).is_err()) {
            return Err(MergeError::Invalid(format!(
                "{}: run {run} is not one of shard {}/{} of a {}-run study",
                d.display(),
                shard.0,
                shard.1,
                meta.runs
            )));
        }
        if unfinished || rows.len() < expected.len() {
            problems.push(ShardProblem::Unfinished {
                dir: d.clone(),
                shard,
                done: rows.len(),
                expected: expected.len(),
            });
            continue;
        }
        lines.extend(rows);
    }
    if let Some((meta, _)) = &study {
        let n = meta.shard_or_whole().1;
        problems.extend(
            (0..n)
                .filter(|k| !given.contains_key(k))
                .map(|k| ShardProblem::NotGiven { shard: (k, n) }),
        );
    }
    let Some((meta, _)) = study else {
        return Err(if problems.is_empty() {
            MergeError::Invalid("no shard folder given".to_string())
        } else {
            MergeError::Incomplete(problems)
        });
    };
    if !problems.is_empty() {
        return Err(MergeError::Incomplete(problems));
    }
    std::fs::create_dir_all(out)
        .map_err(|e| MergeError::Invalid(format!("{}: {e}", out.display())))?;
    let merged = StudyMeta {
        shard: None,
        ..meta
    };
    write_json(&out.join(STUDY_FILE), &merged).map_err(|e| MergeError::Invalid(e.to_string()))?;
    finish(out, &merged.scenario, &lines).map_err(MergeError::Invalid)
}
