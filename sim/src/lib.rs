//! The co-simulator: command line, scenario loading and summaries. The physics world, the
//! in-loop replanner and the recordings arrive with the planner (see the README's status).

pub mod cli;
pub mod compare;
pub mod findings;
pub mod job;
pub mod monte_carlo;
pub mod output;
pub mod plots;
pub mod record;
pub mod report;
pub mod run;
pub mod summary;
pub mod sweep;
pub mod world;

use cli::ScenarioArgs;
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
