//! A study's files: `runs.csv` (and `runs.csv.part` while it runs), `timings.csv`,
//! `summary.json`, `timings.json` and `overrun.svg`, read and written by column name through
//! the `csv` crate ([`crate::csv_cells`] for the cells' formats).

use super::summary::{StudySummary, TimeStats, TimingSummary, summarize};
use super::{Draw, Row};
use crate::csv_cells::{self, exponent, fixed3, fixed6, number, quoted};
use crate::output::{write_atomic, write_json};
use models::fading::ChannelState;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::collections::BTreeMap;
use std::path::Path;

/// The rows of a study's `runs.csv`.
pub const RUNS_FILE: &str = "runs.csv";
/// The finished rows of a study still running (or killed), appended as they finish.
pub const PART_FILE: &str = "runs.csv.part";
/// Each run's wall-clock times.
pub const TIMINGS_FILE: &str = "timings.csv";
/// Their statistics ([`TimingSummary`]).
pub const TIMING_SUMMARY_FILE: &str = "timings.json";

/// A line of `runs.csv`: the columns, by name, in the file's order (run, the draw, the closed
/// loop's outcome, the open loop's, the link's draw and outcome, the error).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
struct RunLine {
    run: usize,
    seed: u64,
    layout_seed: u64,
    #[serde(serialize_with = "fixed6", deserialize_with = "number")]
    current_scale: f64,
    #[serde(serialize_with = "fixed6", deserialize_with = "number")]
    current_shift_x: f64,
    #[serde(serialize_with = "fixed6", deserialize_with = "number")]
    current_shift_y: f64,
    #[serde(serialize_with = "fixed6", deserialize_with = "number")]
    gust_amplitude: f64,
    #[serde(serialize_with = "fixed6", deserialize_with = "number")]
    gust_period: f64,
    #[serde(serialize_with = "fixed6", deserialize_with = "number")]
    gust_direction_deg: f64,
    #[serde(serialize_with = "fixed6", deserialize_with = "number")]
    current_noise: f64,
    #[serde(serialize_with = "fixed6", deserialize_with = "number")]
    position_noise: f64,
    #[serde(serialize_with = "fixed6", deserialize_with = "number")]
    rician_k_db: f64,
    #[serde(serialize_with = "fixed6", deserialize_with = "number")]
    thrust_fraction: f64,
    #[serde(serialize_with = "fixed6", deserialize_with = "number")]
    planned_kj: f64,
    #[serde(serialize_with = "fixed6", deserialize_with = "number")]
    realized_kj: f64,
    #[serde(serialize_with = "fixed6", deserialize_with = "number")]
    overrun_pct: f64,
    rate_outage_slots: usize,
    targets_short: usize,
    collisions: usize,
    slots: usize,
    #[serde(serialize_with = "fixed6", deserialize_with = "number")]
    open_realized_kj: f64,
    open_rate_outage_slots: usize,
    open_targets_short: usize,
    open_collisions: usize,
    #[serde(serialize_with = "fixed6", deserialize_with = "number")]
    fading_correlation: f64,
    #[serde(serialize_with = "state_cell", deserialize_with = "state_of_cell")]
    channel_state: Option<ChannelState>,
    #[serde(serialize_with = "fixed6", deserialize_with = "number")]
    csi_nmse_db: f64,
    #[serde(serialize_with = "exponent", deserialize_with = "number")]
    outage_probability: f64,
    #[serde(serialize_with = "fixed6", deserialize_with = "number")]
    margin_db_mean: f64,
    power_bound_slots: usize,
    outage_relaxed_slots: usize,
    violation_slots: usize,
    inserted_slots: usize,
    closed_in_slots: usize,
    #[serde(serialize_with = "quoted")]
    error: String,
    #[serde(
        default = "unknown",
        serialize_with = "fixed6",
        deserialize_with = "number"
    )]
    data_delivered_fraction: f64,
    #[serde(
        default = "unknown",
        serialize_with = "fixed6",
        deserialize_with = "number"
    )]
    largest_backlog: f64,
    #[serde(default)]
    longest_delay_slots: usize,
    #[serde(default)]
    drain_slots: usize,
    #[serde(default = "completed")]
    mission_completed: bool,
    #[serde(default)]
    fault: String,
    #[serde(default)]
    fault_slot: usize,
    #[serde(default)]
    first_broken: String,
    #[serde(default)]
    first_broken_slot: usize,
}

/// A row from before the battery fault completed its mission.
fn completed() -> bool {
    true
}

/// What a row from before the data buffer holds of it.
fn unknown() -> f64 {
    f64::NAN
}

/// The channel state's cell: its name, `off` without fading.
fn state_cell<S: Serializer>(state: &Option<ChannelState>, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(state.map_or("off", ChannelState::name))
}

fn state_of_cell<'de, D: Deserializer<'de>>(d: D) -> Result<Option<ChannelState>, D::Error> {
    let text = String::deserialize(d)?;
    let states = [
        ChannelState::None,
        ChannelState::Delayed,
        ChannelState::Estimated,
    ];
    match states.into_iter().find(|s| s.name() == text) {
        Some(s) => Ok(Some(s)),
        None if text == "off" => Ok(None),
        None => Err(serde::de::Error::custom(format!(
            "channel_state `{text}`: allowed: off, none, delayed, estimated"
        ))),
    }
}

impl RunLine {
    fn of(r: &Row) -> RunLine {
        let d = &r.draw;
        RunLine {
            run: r.run,
            seed: d.seed,
            layout_seed: d.layout_seed,
            current_scale: d.current_scale,
            current_shift_x: d.current_shift[0],
            current_shift_y: d.current_shift[1],
            gust_amplitude: d.gust_amplitude,
            gust_period: d.gust_period,
            gust_direction_deg: d.gust_direction_deg,
            current_noise: d.current_noise,
            position_noise: d.position_noise,
            rician_k_db: d.rician_k_db,
            thrust_fraction: d.thrust_fraction,
            planned_kj: r.planned_kj,
            realized_kj: r.realized_kj,
            overrun_pct: r.overrun_pct,
            rate_outage_slots: r.rate_outage_slots,
            targets_short: r.targets_short,
            collisions: r.collisions,
            slots: r.slots,
            open_realized_kj: r.open_realized_kj,
            open_rate_outage_slots: r.open_rate_outage_slots,
            open_targets_short: r.open_targets_short,
            open_collisions: r.open_collisions,
            fading_correlation: d.fading_correlation,
            channel_state: d.channel_state,
            csi_nmse_db: d.csi_nmse_db,
            outage_probability: d.outage_probability,
            margin_db_mean: r.margin_db_mean,
            power_bound_slots: r.power_bound_slots,
            outage_relaxed_slots: r.outage_relaxed_slots,
            violation_slots: r.violation_slots,
            inserted_slots: r.inserted_slots,
            closed_in_slots: r.closed_in_slots,
            error: r.error.clone(),
            data_delivered_fraction: r.data_delivered_fraction,
            largest_backlog: r.largest_backlog,
            longest_delay_slots: r.longest_delay_slots,
            drain_slots: r.drain_slots,
            mission_completed: r.mission_completed,
            fault: r.fault.clone(),
            fault_slot: r.fault_slot,
            first_broken: r.first_broken.clone(),
            first_broken_slot: r.first_broken_slot,
        }
    }

    /// The row, without its timings (which `runs.csv` does not hold).
    fn row(self) -> Row {
        Row {
            run: self.run,
            draw: Draw {
                seed: self.seed,
                layout_seed: self.layout_seed,
                current_scale: self.current_scale,
                current_shift: [self.current_shift_x, self.current_shift_y],
                gust_amplitude: self.gust_amplitude,
                gust_period: self.gust_period,
                gust_direction_deg: self.gust_direction_deg,
                current_noise: self.current_noise,
                position_noise: self.position_noise,
                rician_k_db: self.rician_k_db,
                thrust_fraction: self.thrust_fraction,
                fading_correlation: self.fading_correlation,
                channel_state: self.channel_state,
                csi_nmse_db: self.csi_nmse_db,
                outage_probability: self.outage_probability,
            },
            planned_kj: self.planned_kj,
            realized_kj: self.realized_kj,
            overrun_pct: self.overrun_pct,
            rate_outage_slots: self.rate_outage_slots,
            targets_short: self.targets_short,
            collisions: self.collisions,
            slots: self.slots,
            open_realized_kj: self.open_realized_kj,
            open_rate_outage_slots: self.open_rate_outage_slots,
            open_targets_short: self.open_targets_short,
            open_collisions: self.open_collisions,
            margin_db_mean: self.margin_db_mean,
            power_bound_slots: self.power_bound_slots,
            outage_relaxed_slots: self.outage_relaxed_slots,
            inserted_slots: self.inserted_slots,
            closed_in_slots: self.closed_in_slots,
            violation_slots: self.violation_slots,
            error: self.error,
            data_delivered_fraction: self.data_delivered_fraction,
            largest_backlog: self.largest_backlog,
            longest_delay_slots: self.longest_delay_slots,
            drain_slots: self.drain_slots,
            mission_completed: self.mission_completed,
            fault: self.fault,
            fault_slot: self.fault_slot,
            first_broken: self.first_broken,
            first_broken_slot: self.first_broken_slot,
            plan_ms: 0.0,
            replan_p99_ms: 0.0,
            replan_mean_ms: 0.0,
            loop_ms: 0.0,
        }
    }
}

/// A line of `timings.csv`: one run's wall-clock times (ms).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub(crate) struct TimingLine {
    pub run: usize,
    #[serde(serialize_with = "fixed3", deserialize_with = "number")]
    pub plan_ms: f64,
    #[serde(serialize_with = "fixed3", deserialize_with = "number")]
    pub loop_ms: f64,
    #[serde(serialize_with = "fixed3", deserialize_with = "number")]
    pub replan_mean_ms: f64,
    #[serde(serialize_with = "fixed3", deserialize_with = "number")]
    pub replan_p99_ms: f64,
}

impl TimingLine {
    pub(crate) fn of(r: &Row) -> TimingLine {
        TimingLine {
            run: r.run,
            plan_ms: r.plan_ms,
            loop_ms: r.loop_ms,
            replan_mean_ms: r.replan_mean_ms,
            replan_p99_ms: r.replan_p99_ms,
        }
    }
}

/// The text of `rows` as `runs.csv` lines, with the header or (for the part file) without.
pub(crate) fn runs_text<'a>(
    rows: impl IntoIterator<Item = &'a Row>,
    header: bool,
) -> Result<String, String> {
    let lines: Vec<RunLine> = rows.into_iter().map(RunLine::of).collect();
    csv_cells::to_text(&lines, header)
}

/// The text of `timings` as `timings.csv` lines, with the header or without.
pub(crate) fn timings_text<'a>(
    timings: impl IntoIterator<Item = &'a TimingLine>,
    header: bool,
) -> Result<String, String> {
    let lines: Vec<TimingLine> = timings.into_iter().copied().collect();
    if header && lines.is_empty() {
        // The writer writes a header with the first row; a file of no runs still names its
        // columns.
        let names = csv_cells::header_of(&TimingLine::default())?;
        return Ok(format!("{}\n", names.join(",")));
    }
    csv_cells::to_text(&lines, header)
}

/// The complete lines of a file being appended to: a torn last line (no newline: the process
/// was killed while writing it) is dropped.
fn complete_lines(text: &str) -> &str {
    if text.ends_with('\n') {
        text
    } else {
        &text[..text.rfind('\n').map_or(0, |i| i + 1)]
    }
}

/// Reads the rows of `runs.csv` (with its header) or of `runs.csv.part` (`part`: without one),
/// by run index; the rows hold the file's (rounded) numbers and no timings.
pub(crate) fn read_runs(
    text: &str,
    part: bool,
    file: &Path,
) -> Result<BTreeMap<usize, Row>, String> {
    let text = complete_lines(text);
    // The part file has no header line: its rows are read under today's header (the csv
    // crate deserializes a headerless file by position, which a row of nested fields cannot
    // be read by), cut to the first line's cells: a part file an earlier sim appended to
    // lacks the columns added since, which then take their defaults.
    let with_header;
    let text = if part {
        let mut names = csv_cells::header_of(&RunLine::default())?;
        let first = csv::ReaderBuilder::new()
            .has_headers(false)
            .from_reader(text.as_bytes())
            .records()
            .next()
            .and_then(Result::ok)
            .map_or(names.len(), |r| r.len());
        names.truncate(first);
        with_header = format!("{}\n{text}", names.join(","));
        with_header.as_str()
    } else {
        text
    };
    let mut reader = csv_cells::reader(text);
    let mut rows = BTreeMap::new();
    for line in reader.deserialize::<RunLine>() {
        let line = line.map_err(|e| format!("{}: {e}", file.display()))?;
        rows.insert(line.run, line.row());
    }
    Ok(rows)
}

/// Reads `timings.csv` by run index (the last line of a run wins; a torn last line is dropped).
pub(crate) fn read_timings(text: &str, file: &Path) -> Result<BTreeMap<usize, TimingLine>, String> {
    let mut rows = BTreeMap::new();
    for line in csv_cells::reader(complete_lines(text)).deserialize::<TimingLine>() {
        let line = line.map_err(|e| format!("{}: {e}", file.display()))?;
        rows.insert(line.run, line);
    }
    Ok(rows)
}

/// Reads a file of the study if it is there (`None` when it is not).
pub(crate) fn read_if_there(path: &Path) -> Result<Option<String>, String> {
    match std::fs::read_to_string(path) {
        Ok(text) => Ok(Some(text)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(format!("{}: {e}", path.display())),
    }
}

/// The statistics of `timings.json`.
pub fn timing_summary<'a>(timings: impl IntoIterator<Item = &'a TimingLine>) -> TimingSummary {
    let t: Vec<&TimingLine> = timings.into_iter().collect();
    TimingSummary {
        runs: t.len(),
        plan_ms: TimeStats::of(t.iter().map(|l| l.plan_ms)),
        loop_ms: TimeStats::of(t.iter().map(|l| l.loop_ms)),
        replan_mean_ms: TimeStats::of(t.iter().map(|l| l.replan_mean_ms)),
    }
}

/// Writes `runs.csv`, `summary.json` and `overrun.svg` from the rows (by run index), and
/// `timings.csv` and `timings.json` from the timings of those runs. The summary is of the rows
/// as `runs.csv` holds them (six decimals), so a study resumed or merged from files summarizes
/// exactly as one that ran at once.
pub(crate) fn finish(
    out: &Path,
    scenario: &str,
    rows: &BTreeMap<usize, Row>,
    timings: &BTreeMap<usize, TimingLine>,
) -> Result<StudySummary, String> {
    let runs = out.join(RUNS_FILE);
    let text = runs_text(rows.values(), true)?;
    write_atomic(&runs, text.as_bytes()).map_err(|e| e.to_string())?;
    let rows: Vec<Row> = read_runs(&text, false, &runs)?.into_values().collect();
    let mut summary = summarize(scenario, &rows);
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
    let timed: Vec<&TimingLine> = timings
        .values()
        .filter(|t| rows.binary_search_by_key(&t.run, |r| r.run).is_ok())
        .collect();
    let text = timings_text(timed.iter().copied(), true)?;
    write_atomic(&out.join(TIMINGS_FILE), text.as_bytes()).map_err(|e| e.to_string())?;
    let timing = timing_summary(timed);
    write_json(&out.join(TIMING_SUMMARY_FILE), &timing).map_err(|e| e.to_string())?;
    summary.timings = (timing.runs > 0).then_some(timing);
    Ok(summary)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The header of `runs.csv` as every sim since the link columns were added wrote it:
    /// scripts read the file by these names and positions.
    const HEADER: &str = "run,seed,layout_seed,current_scale,current_shift_x,current_shift_y,gust_amplitude,gust_period,gust_direction_deg,current_noise,position_noise,rician_k_db,thrust_fraction,planned_kj,realized_kj,overrun_pct,rate_outage_slots,targets_short,collisions,slots,open_realized_kj,open_rate_outage_slots,open_targets_short,open_collisions,fading_correlation,channel_state,csi_nmse_db,outage_probability,margin_db_mean,power_bound_slots,outage_relaxed_slots,violation_slots,inserted_slots,closed_in_slots,error";

    /// The columns the data buffer and the faults added after them.
    const ADDED: &str = ",data_delivered_fraction,largest_backlog,longest_delay_slots,drain_slots,mission_completed,fault,fault_slot,first_broken,first_broken_slot";

    /// Two lines as an earlier sim wrote them (one run that flew, one that failed to plan).
    const LINES: &str = "0,1478260437011203453,13398124427553720102,1.181568,-1.412290,6.342418,0.114815,25.316226,280.707011,0.050000,0.300000,15.000000,0.856394,38.071766,39.157116,2.850804,0,0,0,136,NaN,0,0,0,0.900000,estimated,-30.000000,1e-4,2.873530,3,1,0,1,0,\"\"\n\
        1,2,3,1.000000,0.000000,0.000000,0.000000,20.000000,0.000000,0.000000,0.000000,NaN,1.000000,NaN,NaN,NaN,0,0,0,0,NaN,0,0,0,NaN,off,-30.000000,1e-4,NaN,0,0,0,0,0,\"P3: no hover point, 'within' reach\"\n";

    /// What today's sim writes of those two rows: the added columns unknown (`NaN`) or at
    /// their defaults.
    fn today(lines: &str) -> String {
        lines
            .lines()
            .map(|l| format!("{l},NaN,NaN,0,0,true,,0,,0\n"))
            .collect()
    }

    #[test]
    fn runs_csv_keeps_its_columns_and_bytes() {
        let text = format!("{HEADER}\n{LINES}");
        let rows = read_runs(&text, false, Path::new("runs.csv")).unwrap();
        assert_eq!(rows.len(), 2);
        let flew = &rows[&0];
        assert_eq!(flew.draw.seed, 1_478_260_437_011_203_453);
        assert_eq!(flew.draw.channel_state, Some(ChannelState::Estimated));
        assert_eq!(flew.draw.outage_probability, 1e-4);
        assert_eq!(flew.slots, 136);
        assert_eq!(flew.inserted_slots, 1);
        assert!(flew.open_realized_kj.is_nan());
        assert!(flew.data_delivered_fraction.is_nan() && flew.mission_completed);
        let failed = &rows[&1];
        assert_eq!(failed.draw.channel_state, None);
        assert_eq!(failed.error, "P3: no hover point, 'within' reach");
        // Written again: the old columns byte for byte, the added ones after them.
        let now = format!("{HEADER}{ADDED}\n{}", today(LINES));
        assert_eq!(runs_text(rows.values(), true).unwrap(), now);
        assert_eq!(runs_text(rows.values(), false).unwrap(), today(LINES));
        // Today's file reads back to the same rows.
        let again = read_runs(&now, false, Path::new("runs.csv")).unwrap();
        assert_eq!(runs_text(again.values(), true).unwrap(), now);
        // The part file has no header; its torn last line is dropped.
        let torn = format!("{}0,14782604", today(LINES));
        let part = read_runs(&torn, true, Path::new("runs.csv.part")).unwrap();
        assert_eq!(part.len(), 2);
        // (Rows hold NaN, which no row equals: compared as the text they write.)
        assert_eq!(runs_text(part.values(), true).unwrap(), now);
        // A part file an earlier sim appended to (no added columns) resumes too.
        let old = read_runs(&format!("{LINES}0,14782604"), true, Path::new("p")).unwrap();
        assert_eq!(runs_text(old.values(), true).unwrap(), now);
    }

    #[test]
    fn a_bad_line_is_an_error_naming_the_file() {
        let text = format!("{HEADER}\n{}", LINES.replace("estimated", "guessed"));
        let e = read_runs(&text, false, Path::new("x/runs.csv")).unwrap_err();
        assert!(e.starts_with("x/runs.csv: "), "{e}");
        assert!(e.contains("channel_state `guessed`"), "{e}");
    }

    #[test]
    fn timings_read_back_and_summarize() {
        let lines: Vec<TimingLine> = (0..20)
            .map(|i| TimingLine {
                run: i,
                plan_ms: 100.0 * (i + 1) as f64,
                loop_ms: 10.0,
                replan_mean_ms: 1.5,
                replan_p99_ms: 3.0,
            })
            .collect();
        let text = timings_text(&lines, true).unwrap();
        assert!(text.starts_with("run,plan_ms,loop_ms,replan_mean_ms,replan_p99_ms\n0,100.000,"));
        let back = read_timings(&format!("{text}3,1"), Path::new("t")).unwrap();
        assert_eq!(back.len(), 20);
        let s = timing_summary(back.values());
        assert_eq!(s.runs, 20);
        assert_eq!(s.plan_ms.max, 2000.0);
        assert_eq!(s.plan_ms.mean, 1050.0);
        assert_eq!(s.plan_ms.p95, 1900.0);
        assert_eq!(s.loop_ms.p50, 10.0);
        assert_eq!(
            timings_text(&[], true).unwrap(),
            "run,plan_ms,loop_ms,replan_mean_ms,replan_p99_ms\n"
        );
    }
}
