//! The co-simulator of the ISAC UAV-USV inspection team: it loads a scenario, plans it with the
//! paper's method ([`planner`]), verifies the plan, flies it in a Rapier world with the in-loop
//! replanner, and writes and returns what happened; and it runs the studies built on that (a
//! comparison of methods, the paper's sweeps and findings, Monte Carlo robustness studies).
//!
//! The `sim` binary is a thin command line over these functions; each takes plain values (a
//! [`Definition`], an options struct) and returns its results as values as well as writing
//! them to files.
//!
//! # Example
//!
//! Load a built-in scenario, plan it, verify the plan, fly it closed loop and read the results:
//!
//! ```
//! use sim::{PlannerOverrides, ScenarioSource, load_scenario};
//! use sim::run::{RunOptions, simulate};
//!
//! let def = load_scenario(
//!     &ScenarioSource::Builtin("paper-default".into()),
//!     &PlannerOverrides::default(),
//! )?;
//! let scenario = &def.scenario;
//! let mission = planner::plan(scenario)?;
//! let report = planner::verify(scenario, &mission.plan);
//! assert!(report.ok(), "every constraint of (P1) holds");
//!
//! let (slots, summary) = simulate(scenario, &mission.plan, &RunOptions::default(), None);
//! assert_eq!(slots.len(), summary.slots);
//! println!(
//!     "planned {:.2} kJ, realized {:.2} kJ, rate below Γ_c in {} of {} slots",
//!     summary.planned_total_kj, summary.realized_total_kj, summary.rate_outage_slots, summary.slots
//! );
//! assert!((summary.realized_total_kj / summary.planned_total_kj - 1.0).abs() < 0.1);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! [`job::run_scenario`] does the same and writes `out/<scenario>/` as `sim run` does;
//! [`compare::compare`], [`sweep::sweep`], [`findings::measure`] and [`monte_carlo::study`] are
//! the studies.
//!
//! # Features
//!
//! `recording` (on by default): the rerun recording `recording.rrd` (`record`). Built without
//! it (`--no-default-features`, a much shorter first build), everything else is the same and
//! [`job::run_scenario`] notes once that it skipped the recording ([`NO_RECORDING`]).

pub mod buffer;
pub mod compare;
mod csv_cells;
pub mod env;
pub mod faults;
pub mod findings;
pub mod job;
pub(crate) mod link;
pub mod monte_carlo;
pub mod output;
pub(crate) mod plots;
pub(crate) mod progress;
#[cfg(feature = "recording")]
pub mod record;
pub mod report;
pub mod run;
pub mod summary;
pub mod sweep;
pub mod world;

pub use scenarios::{Definition, LoadError};
use std::path::PathBuf;

/// Whether this build writes recordings (the `recording` cargo feature).
pub const RECORDING: bool = cfg!(feature = "recording");

/// What [`job::run_scenario`] notes, once, when a build without the `recording` feature is
/// asked for a recording.
pub const NO_RECORDING: &str = "recording.rrd skipped: this sim was built without the \
     `recording` feature (rebuild with default features to write it; --no-recording silences \
     this note)";

/// Where a scenario comes from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ScenarioSource {
    /// A built-in scenario by name (`paper-default`, `wave3`, ...; [`scenarios::builtin_names`]).
    Builtin(String),
    /// A scenario file (TOML; the README's format). `extends` paths are relative to its folder.
    File(PathBuf),
    /// Scenario text, read as if from the file `file` in the folder `dir` (which `extends` paths
    /// are relative to, and which errors name).
    Toml {
        /// The TOML text.
        text: String,
        /// The name errors give the text (a file name).
        file: String,
        /// The folder `extends` paths are relative to.
        dir: PathBuf,
    },
}

/// Values that replace the scenario's `[planner]` table, key by key (`None` keeps the
/// scenario's own value). They are checked like the table's keys: a value out of range is a
/// [`LoadError`] naming the key and its range.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PlannerOverrides {
    /// `planner.probed_hover_lengths`.
    pub probed_hover_lengths: Option<bool>,
    /// `planner.hover_power_headroom` (a fraction of `p_max`).
    pub hover_power_headroom: Option<f64>,
    /// `planner.hover_link_reserve_db` (dB).
    pub hover_link_reserve_db: Option<f64>,
}

/// Loads and validates a scenario, then applies `overrides` to its `[planner]` table.
pub fn load_scenario(
    source: &ScenarioSource,
    overrides: &PlannerOverrides,
) -> Result<Definition, LoadError> {
    let mut def = match source {
        ScenarioSource::Builtin(name) => scenarios::builtin(name),
        ScenarioSource::File(path) => scenarios::load_file(path),
        ScenarioSource::Toml { text, file, dir } => scenarios::load_str(text, file, dir),
    }?;
    let planner = &mut def.scenario.planner;
    if let Some(v) = overrides.probed_hover_lengths {
        planner.probed_hover_lengths = v;
    }
    if let Some(v) = overrides.hover_power_headroom {
        planner.hover_power_headroom = Some(v);
    }
    if let Some(v) = overrides.hover_link_reserve_db {
        planner.hover_link_reserve_db = Some(v);
    }
    planner.validate().map_err(|e| LoadError::Invalid {
        file: def.source.clone(),
        message: e.to_string(),
    })?;
    Ok(def)
}

/// The default output folder of a scenario: `out/<scenario>`.
pub fn default_out_dir(def: &Definition) -> PathBuf {
    PathBuf::from("out").join(&def.scenario.name)
}

/// The number of worker threads a study uses when not told: the machine's cores.
pub fn default_jobs() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}
