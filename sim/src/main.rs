//! `sim`: plan and co-simulate an ISAC UAV-USV inspection mission. See `sim --help`.

use clap::Parser;
use sim::cli::{Cli, Command, ScenarioArgs};
use std::process::ExitCode;

/// Exit status of bad input (unknown scenario, bad file, bad arguments).
const EXIT_BAD_INPUT: u8 = 2;
/// Exit status when the requested work is not possible (planning not built, failed plan).
const EXIT_FAILED: u8 = 1;

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Some(Command::List) => list(),
        Some(Command::Run(args)) => not_yet(&args, "run"),
        Some(Command::Plan(args)) => not_yet(&args.scenario, "plan"),
        None => not_yet(&cli.run, "run"),
    }
}

fn list() -> ExitCode {
    match scenarios::all_builtin() {
        Ok(defs) => {
            let width = defs
                .iter()
                .map(|d| d.scenario.name.len())
                .max()
                .unwrap_or(0);
            for d in defs {
                println!("{:<width$}  {}", d.scenario.name, d.scenario.description);
            }
            ExitCode::SUCCESS
        }
        Err(e) => fail(EXIT_BAD_INPUT, &e.to_string()),
    }
}

fn not_yet(args: &ScenarioArgs, what: &str) -> ExitCode {
    let def = match sim::load_scenario(args) {
        Ok(d) => d,
        Err(e) => return fail(EXIT_BAD_INPUT, &e.to_string()),
    };
    print!("{}", sim::summary::scenario_summary(&def.scenario));
    fail(
        EXIT_FAILED,
        &format!("`{what}`: the planner is not built yet (scenario is valid)"),
    )
}

fn fail(code: u8, message: &str) -> ExitCode {
    eprintln!("error: {message}");
    ExitCode::from(code)
}
