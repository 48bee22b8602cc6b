//! What a study's rows say: the statistics of `summary.json` (a function of `runs.csv` alone,
//! so the same for any `--jobs`, shard split or machine) and of `timings.json` (the machine's
//! wall-clock times, kept apart for that reason).

use super::Row;
use models::fading::ChannelState;
use serde::{Deserialize, Serialize};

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
    /// Runs with a hull contact in some slot.
    pub collision_runs: usize,
    /// Runs that sensed every target enough.
    pub no_target_short_rate: f64,
    /// Runs whose sensed data all reached the USV by the end (the link's buffer,
    /// `docs/model.md` §29).
    pub all_data_delivered_rate: f64,
    /// Runs that flew to the end (a battery fault can end one early).
    pub missions_completed_rate: f64,
    /// Per constraint, the runs in which it was the first broken after the first fault
    /// (empty without faults).
    pub first_broken: std::collections::BTreeMap<String, usize>,
    /// The link: channel state, per-slot outage rate, margins and power-bound slots.
    pub link: StudyLink,
    /// Open loop, when compared: success rate and overrun.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub open_loop: Option<OpenLoopSummary>,
    /// The failures: run and reason.
    pub failures: Vec<(usize, String)>,
    /// Mean wall-clock times of the runs this call ran (not in `summary.json`, which does not
    /// depend on the machine); `None` when it ran none.
    #[serde(skip)]
    pub timing: Option<StudyTiming>,
    /// The wall-clock times of every timed run of the study (`timings.json`, from
    /// `timings.csv`); `None` when no run was timed.
    #[serde(skip)]
    pub timings: Option<TimingSummary>,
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

/// Mean wall-clock times of the runs one call of [`super::study`] ran (ms).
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
    let rate = |f: &dyn Fn(&Row) -> bool| {
        if ok.is_empty() {
            0.0
        } else {
            ok.iter().filter(|r| f(r)).count() as f64 / n
        }
    };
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
        collision_runs: ok.iter().filter(|r| r.collisions > 0).count(),
        no_target_short_rate: rate(&|r| r.targets_short == 0),
        all_data_delivered_rate: rate(&|r| r.data_delivered_fraction >= 1.0 - 1e-9),
        missions_completed_rate: rate(&|r| r.mission_completed),
        first_broken: ok.iter().filter(|r| !r.first_broken.is_empty()).fold(
            std::collections::BTreeMap::new(),
            |mut m, r| {
                *m.entry(r.first_broken.clone()).or_insert(0) += 1;
                m
            },
        ),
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
        timings: None,
    }
}

/// Mean, median, 95th percentile and largest value of a wall-clock time over runs.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct TimeStats {
    /// Mean.
    pub mean: f64,
    /// Median.
    pub p50: f64,
    /// 95th percentile.
    pub p95: f64,
    /// Largest.
    pub max: f64,
}

impl TimeStats {
    /// Of a sample (non-finite values dropped; all zero when none is left). The percentiles
    /// are values of the sample (nearest rank), as in [`Stats`].
    pub fn of(xs: impl IntoIterator<Item = f64>) -> TimeStats {
        let v: Vec<f64> = xs.into_iter().filter(|x| x.is_finite()).collect();
        let s = Stats::of(v.iter().copied());
        TimeStats {
            mean: s.mean,
            p50: s.p50,
            p95: s.p95,
            max: v.iter().copied().reduce(f64::max).unwrap_or(0.0),
        }
    }
}

/// `timings.json`: where a study's time went, per run, over every run `timings.csv` holds.
/// Wall-clock times depend on the machine and its load, so they stay out of `summary.json`
/// (which one machine, many shards on many machines and a resumed study all write the same);
/// [`super::merge`] recomputes this from the shards' `timings.csv` merged.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TimingSummary {
    /// Runs timed.
    pub runs: usize,
    /// Planning per run (ms): hover selection and every stage.
    pub plan_ms: TimeStats,
    /// The closed loop per run (ms): the physics and every replan.
    pub loop_ms: TimeStats,
    /// A run's mean replan time per slot (ms).
    pub replan_mean_ms: TimeStats,
}
