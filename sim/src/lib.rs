//! The co-simulator: command line, scenario loading, the physics world with the in-loop
//! replanner, accounting, outputs, plots, sweeps and Monte Carlo studies.
//!
//! Cargo feature `recording` (on by default): the rerun recording `recording.rrd`
//! ([`record`]). Built without it (`--no-default-features`, a much shorter first build),
//! everything else is the same and `sim run` notes once that it skipped the recording
//! ([`NO_RECORDING`]).

pub mod cli;
pub mod compare;
pub mod findings;
pub mod job;
pub mod link;
pub mod monte_carlo;
pub mod output;
pub mod plots;
pub mod progress;
#[cfg(feature = "recording")]
pub mod record;
pub mod report;
pub mod run;
pub mod summary;
pub mod sweep;
pub mod world;

use cli::ScenarioArgs;

/// Whether this build writes recordings (the `recording` cargo feature).
pub const RECORDING: bool = cfg!(feature = "recording");

/// What `sim run` says, once, when a build without the `recording` feature is asked for a
/// recording (as `run` is unless given `--no-recording`).
pub const NO_RECORDING: &str = "recording.rrd skipped: this sim was built without the \
     `recording` feature (rebuild with default features to write it; --no-recording silences \
     this note)";
use scenarios::{Definition, LoadError};
use std::path::PathBuf;

/// Loads the scenario named by `--scenario` or `--scenario-file`.
/// `--probed-hover-lengths` sets the scenario's `[planner]` choice of that name.
pub fn load_scenario(args: &ScenarioArgs) -> Result<Definition, LoadError> {
    let mut def = match (&args.scenario, &args.scenario_file) {
        (Some(name), None) => scenarios::builtin(name),
        (None, Some(path)) => scenarios::load_file(path),
        _ => Err(LoadError::Invalid {
            file: "command line".into(),
            message: "give --scenario NAME or --scenario-file PATH (see `sim list`)".into(),
        }),
    }?;
    def.scenario.planner.probed_hover_lengths |= args.probed_hover_lengths;
    Ok(def)
}

/// The output folder: `--out`, or `out/<scenario>`.
pub fn out_dir(args: &ScenarioArgs, def: &Definition) -> PathBuf {
    args.out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&def.scenario.name))
}
